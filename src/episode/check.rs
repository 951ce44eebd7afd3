//! `replay --check`: everything a loaded episode claims, checked.

use crate::session::Outcome;
use crate::solver::Solver;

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
    /// The level's joint optimum, recomputed.
    pub t_star: u32,
    /// T\* / T, except for a quit episode.
    pub c: Option<f64>,
    /// `None` for an incomplete file.
    pub outcome: Option<Outcome>,
    pub complete: bool,
}

/// Checks a loaded episode (whose states [`super::load`] has already
/// compared step by step) against the level's joint optimum, recomputed
/// with the exact solver: the footer's T\* and C must be right. The
/// planners of the AI models are never run.
pub fn check(ep: &Episode) -> Result<CheckReport, EpisodeError> {
    check_against(ep, Solver::new(&ep.level).joint_optimum().cost())
}

/// [`check`] for a caller that knows the level's joint optimum `t_star`
/// (a listing of many episodes of one level solves it once).
pub fn check_against(ep: &Episode, t_star: u32) -> Result<CheckReport, EpisodeError> {
    let t = ep.last().t();
    if let Some(f) = &ep.footer {
        let at = |message: String| EpisodeError { file: ep.file.clone(), line: ep.footer_line, message };
        if f.t_star != t_star {
            return Err(at(format!("the footer says T*={} but the level's joint optimum is {t_star}", f.t_star)));
        }
        let expected = Footer::new(f.outcome, f.t, t_star).c;
        let same = match (f.c, expected) {
            (Some(a), Some(b)) => (a - b).abs() <= 1e-9,
            (None, None) => true,
            _ => false,
        };
        if !same {
            let show = |c: Option<f64>| c.map_or("none".to_string(), |c| format!("{c:.4}"));
            return Err(at(format!("the footer says C={} but T*/T gives {}", show(f.c), show(expected))));
        }
    }
    let outcome = ep.outcome();
    let c = match outcome {
        Some(o) => Footer::new(o, t, t_star).c,
        None => None,
    };
    Ok(CheckReport { steps_checked: ep.total_steps(), attempts: ep.attempts.len(), t, t_star, c, outcome, complete: ep.is_complete() })
}
