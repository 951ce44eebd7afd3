//! `replay --check`: everything a loaded episode claims, checked.

use crate::session::{Outcome, benchmark_score};
use crate::solver::{Par, SolveLimits, Solver};

use super::format::Footer;
use super::load::{Episode, EpisodeError};

/// What a check found: the figures of the last attempt.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// Steps whose state was re-simulated and compared, over all attempts.
    pub steps_checked: usize,
    pub attempts: usize,
    /// The last attempt's length.
    pub t: u32,
    /// The level's par, recomputed: T\*, or its bounds past the solve budget.
    pub par: Par,
    /// T\* / T, except for a quit episode; with bounds, scored against the
    /// lower bound (at most the true C).
    pub c: Option<f64>,
    /// `None` for an incomplete file.
    pub outcome: Option<Outcome>,
    pub complete: bool,
}

/// Checks a loaded episode (whose states [`super::load`] has already
/// compared step by step) against the level's par, recomputed within the
/// default solve limits (memory only: the core has no clock). The planners
/// of the AI models are never run.
pub fn check(ep: &Episode) -> Result<CheckReport, EpisodeError> {
    check_against(ep, SolveLimits::default().solve_without_clock(&Solver::new(&ep.level)).par)
}

/// [`check`] for a caller that knows the level's par (a listing of many
/// episodes of one level solves it once; the binary solves it on its
/// clock). The footer's T\* must agree with it and its C must be T\*/T:
/// an exact T\* equal, bounds (`T*_bounds`, a par past the recorder's
/// budget) containing it. Where `par` is itself only bounds, a footer they
/// do not prove is an error that says so, never taken at its word.
pub fn check_against(ep: &Episode, par: Par) -> Result<CheckReport, EpisodeError> {
    let t = ep.last().t();
    if let Some(f) = &ep.footer {
        let at = |message: String| EpisodeError { file: ep.file.clone(), line: ep.footer_line, message };
        agree(f.par(), par).map_err(at)?;
        let expected = Footer::with_par(f.outcome, f.t, f.par()).c;
        // A footer holds C to six decimals: a value that rounds to the same
        // six decimals is the same C, however a writer printed it.
        let close = |a: f64, b: f64| (a - b).abs() < 5e-7;
        let same = match (f.c, expected) {
            (Some(a), Some(b)) => close(a, b),
            (None, None) => true,
            // Files written before an episode out of steps lost its C hold
            // T*/max_steps there: still valid, and listed with no C.
            (Some(a), None) => f.outcome == Outcome::OutOfSteps && close(a, benchmark_score(f.outcome, f.t as usize, f.par().lower())),
            (None, Some(_)) => false,
        };
        if !same {
            let show = |c: Option<f64>| c.map_or("none".to_string(), |c| format!("{c:.6}"));
            return Err(at(format!("the footer says C={} but T*/T gives {}", show(f.c), show(expected))));
        }
    }
    let outcome = ep.outcome();
    let c = outcome.and_then(|o| Footer::with_par(o, t, par).c);
    Ok(CheckReport { steps_checked: ep.total_steps(), attempts: ep.attempts.len(), t, par, c, outcome, complete: ep.is_complete() })
}

/// Whether a footer's par (`claimed`) agrees with the recomputed one
/// (`known`): `Err` says how it does not, or why it cannot be told.
fn agree(claimed: Par, known: Par) -> Result<(), String> {
    let says = |p: Par| match p {
        Par::Exact(t) => format!("T*={t}"),
        Par::Bounds { .. } => format!("T* {p}"),
    };
    // The claim contradicts what is proved: T* lies outside it.
    let contradicts = claimed.lower() > known.upper().unwrap_or(u32::MAX) || claimed.upper().is_some_and(|u| u < known.lower());
    if contradicts || (claimed.exact().is_some() && known.exact().is_some() && claimed != known) {
        let known = match known {
            Par::Exact(t) => format!("the level's joint optimum is {t}"),
            Par::Bounds { .. } => format!("the solve proved T* {known}"),
        };
        return Err(format!("the footer says {} but {known}", says(claimed)));
    }
    // Proved: an exact T* that is the claim or lies within its bounds; or a
    // claimed lower bound (and upper) that the proved lower bound covers.
    let proved = match (claimed, known) {
        (_, Par::Exact(_)) => true,
        (Par::Bounds { lower, upper }, Par::Bounds { lower: l, .. }) => lower <= l && upper.is_none_or(|u| u >= l),
        (Par::Exact(_), Par::Bounds { .. }) => false,
    };
    if proved {
        Ok(())
    } else {
        Err(format!(
            "its score cannot be checked: the footer says {} but the solve budget proved only T* {known}; raise --solve-timeout or --solve-memory",
            says(claimed)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds(lower: u32, upper: Option<u32>) -> Par {
        Par::Bounds { lower, upper }
    }

    #[test]
    fn bounds_in_a_footer_agree_with_the_t_star_they_contain() {
        assert_eq!(agree(bounds(40, Some(71)), Par::Exact(45)), Ok(()));
        assert_eq!(agree(bounds(40, None), Par::Exact(40)), Ok(()));
        assert_eq!(agree(Par::Exact(45), Par::Exact(45)), Ok(()));
        assert_eq!(
            agree(bounds(46, Some(71)), Par::Exact(45)),
            Err("the footer says T* ≥ 46 ≤ 71 but the level's joint optimum is 45".into())
        );
        assert_eq!(
            agree(bounds(40, Some(44)), Par::Exact(45)),
            Err("the footer says T* ≥ 40 ≤ 44 but the level's joint optimum is 45".into())
        );
        assert_eq!(agree(Par::Exact(44), Par::Exact(45)), Err("the footer says T*=44 but the level's joint optimum is 45".into()));
    }

    #[test]
    fn bounds_against_bounds_are_proved_contradicted_or_unknown() {
        assert_eq!(agree(bounds(40, Some(71)), bounds(42, Some(70))), Ok(()));
        assert_eq!(agree(bounds(40, None), bounds(40, None)), Ok(()));
        assert_eq!(
            agree(bounds(80, Some(90)), bounds(42, Some(70))),
            Err("the footer says T* ≥ 80 ≤ 90 but the solve proved T* ≥ 42 ≤ 70".into())
        );
        assert_eq!(agree(Par::Exact(30), bounds(42, Some(70))), Err("the footer says T*=30 but the solve proved T* ≥ 42 ≤ 70".into()));
        for (claimed, known) in [(bounds(44, Some(71)), bounds(42, Some(70))), (Par::Exact(50), bounds(42, Some(70)))] {
            let e = agree(claimed, known).unwrap_err();
            assert!(
                e.starts_with("its score cannot be checked: the footer says ") && e.ends_with("raise --solve-timeout or --solve-memory"),
                "{e}"
            );
        }
    }
}
