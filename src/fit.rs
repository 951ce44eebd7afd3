//! `cobot fit`: the `profile` human's parameters (β, switch, idle) by
//! maximum likelihood on recorded human actions.
//!
//! The likelihood is that of [`crate::human::profile`]'s process, computed
//! exactly by a forward filter over its hidden item: at each step the
//! belief over the item it heads for is carried over (a taken item's mass
//! is redrawn uniformly), mixed with the uniform redraw of probability
//! `switch`, and the action has P(a | g) = idle·[a = Wait] +
//! (1 − idle)·softmax(−β·Q_g)(a). Steps with nothing to fetch or deliver
//! are left out. Q values do not depend on the parameters, so they are
//! computed once per step, and kept as each action's gap to the best, a
//! whole number of steps: a likelihood then needs one `exp` per distinct
//! gap in the data, not six per goal and step.

use serde::Serialize;

use crate::agent::SubGoal;
use crate::ai::human_model::{q_value, sub_goals};
use crate::episode::Episode;
use crate::human::HumanParams;
use crate::solver::Solver;
use crate::world::{Action, JointState};

/// One human action with what the likelihood needs of its state.
struct Obs {
    goals: Vec<SubGoal>,
    /// Per goal, softmax(−β·Q_g) of the action taken, by gaps.
    soft: Vec<Gaps>,
    /// The action taken is `Wait` (which idling explains too).
    waited: bool,
    /// The human's item is drawn afresh (start, or it carried one before).
    fresh: bool,
    /// Per goal, its place among the previous step's goals.
    carry: Vec<Option<usize>>,
}

/// The recorded human actions of some episodes.
#[derive(Default)]
pub struct Data {
    obs: Vec<Obs>,
    pub episodes: usize,
    /// The distinct gaps Q_g(s, a) − min_a' Q_g(s, a') in the data; [`Gaps`]
    /// index it.
    gaps: Vec<u32>,
}

/// The six actions' gaps to the best for one goal: how many actions have
/// each gap, and the gap of the action taken (indices into `Data::gaps`).
struct Gaps {
    taken: usize,
    counts: Vec<(usize, u8)>,
}

/// Log-likelihoods below this per step are clamped (a probability-0 action).
const FLOOR: f64 = -50.0;

impl Data {
    /// Adds every attempt of an episode (the human's actions only).
    pub fn add(&mut self, ep: &Episode) {
        let solver = Solver::new(&ep.level);
        for attempt in &ep.attempts {
            let actions: Vec<Action> = attempt.steps.iter().map(|s| s.human).collect();
            self.add_attempt(&solver, &attempt.states, &actions);
        }
        self.episodes += 1;
    }

    /// Adds one attempt: `states[t]` is the state the human chose
    /// `actions[t]` in.
    pub fn add_attempt(&mut self, solver: &Solver, states: &[JointState], actions: &[Action]) {
        let mut prev: Option<(Vec<SubGoal>, bool)> = None;
        for (s, action) in states.iter().zip(actions) {
            let Some(h) = s.human else { break };
            let goals = sub_goals(&h, s.floor);
            if goals.is_empty() {
                prev = None;
                continue;
            }
            let soft = goals.iter().map(|g| self.gaps_of(Action::ALL.map(|a| q_value(solver, &h, s.floor, *g, a)), *action)).collect();
            let fresh = prev.as_ref().is_none_or(|(_, held)| *held);
            let carry = match &prev {
                Some((pg, _)) => goals.iter().map(|g| pg.iter().position(|p| p == g)).collect(),
                None => vec![None; goals.len()],
            };
            self.obs.push(Obs { goals: goals.clone(), soft, waited: *action == Action::Wait, fresh, carry });
            prev = Some((goals, h.holding.is_some()));
        }
    }

    fn gap_index(&mut self, gap: u32) -> usize {
        self.gaps.iter().position(|g| *g == gap).unwrap_or_else(|| {
            self.gaps.push(gap);
            self.gaps.len() - 1
        })
    }

    fn gaps_of(&mut self, q: [u32; 6], action: Action) -> Gaps {
        let min = q.iter().copied().min().unwrap_or(0);
        let mut counts: Vec<(usize, u8)> = Vec::new();
        for x in q {
            let i = self.gap_index(x - min);
            match counts.iter_mut().find(|(j, _)| *j == i) {
                Some((_, n)) => *n += 1,
                None => counts.push((i, 1)),
            }
        }
        Gaps { taken: self.gap_index(q[action.index()] - min), counts }
    }

    /// Human actions in the data.
    pub fn steps(&self) -> usize {
        self.obs.len()
    }

    /// The log-likelihood of the data under `p` (β, switch, idle).
    pub fn log_likelihood(&self, p: &HumanParams) -> f64 {
        let mut ll = 0.0;
        // Two buffers swapped each step: the fit evaluates this thousands of times.
        let mut belief: Vec<f64> = Vec::new();
        let mut post: Vec<f64> = Vec::new();
        let weight: Vec<f64> = self.gaps.iter().map(|d| (-p.beta * *d as f64).exp()).collect();
        for o in &self.obs {
            let n = o.goals.len();
            let u = 1.0 / n as f64;
            let uniform = o.fresh || o.goals == [SubGoal::Deliver];
            // A taken item's mass is redrawn uniformly; the rest switches with P = switch.
            let kept = |g: usize| o.carry[g].map_or(0.0, |i| belief.get(i).copied().unwrap_or(0.0));
            let mass: f64 = if uniform { 0.0 } else { (0..n).map(kept).sum() };
            post.clear();
            let mut total = 0.0;
            for (g, gaps) in o.soft.iter().enumerate() {
                let prior = if uniform { u } else { (1.0 - p.switch) * kept(g) + p.switch * mass * u + (1.0 - mass) * u };
                let total_w: f64 = gaps.counts.iter().map(|(i, n)| *n as f64 * weight[*i]).sum();
                let soft = weight[gaps.taken] / total_w;
                let pa = p.idle * o.waited as u8 as f64 + (1.0 - p.idle) * soft;
                let x = prior * pa;
                post.push(x);
                total += x;
            }
            ll += if total > 0.0 { total.ln().max(FLOOR) } else { FLOOR };
            if total > 0.0 {
                post.iter_mut().for_each(|x| *x /= total);
            } else {
                post.iter_mut().for_each(|x| *x = u);
            }
            std::mem::swap(&mut belief, &mut post);
        }
        ll
    }
}

/// One fitted parameter: the estimate and its 95% profile-likelihood
/// interval, the values `v` where 2·(ℓ_max − max ℓ(v, others)) ≤ 3.84, the
/// other two parameters maximised at each `v` (not held at their
/// estimates, which gives an interval too narrow).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Fitted {
    pub value: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    /// The data identify the parameter only weakly: its profile likelihood
    /// stays within 1.92 of the maximum up to the upper end of the searched
    /// range (so the data do not bound it from above: the interval's end is
    /// the search's, not a finding), or over more than half the range. (An
    /// interval that reaches 0 is a finding: idle may be 0.)
    pub weak: bool,
}

/// The fit of a profile.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fit {
    pub beta: Fitted,
    pub switch: Fitted,
    pub idle: Fitted,
    pub steps: usize,
    pub episodes: usize,
    /// Log-likelihood per step at the estimates and at the unfitted
    /// defaults (β 2, switch 0.1, idle 0).
    pub ll_per_step: f64,
    pub ll_per_step_default: f64,
}

/// The parameters' names, in the order of [`BOUNDS`].
pub const NAMES: [&str; 3] = ["beta", "switch", "idle"];

impl Fit {
    /// The three fitted parameters, in the order of [`NAMES`].
    pub fn all(&self) -> [&Fitted; 3] {
        [&self.beta, &self.switch, &self.idle]
    }

    /// What to say of each weakly identified parameter: its interval is
    /// the data's flat likelihood, not a place they pin it to.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (which, (name, x)) in NAMES.iter().zip(self.all()).enumerate() {
            if !x.weak {
                continue;
            }
            let (lo, hi) = BOUNDS[which];
            let why = match (x.ci_low <= lo, x.ci_high >= hi) {
                (true, true) => format!("the likelihood is flat over the whole range {lo}-{hi}"),
                (false, true) if which == 0 => format!(
                    "beta is bounded only from below (>= {:.2}): these actions hold too few worse-than-best moves to place it; more episodes identify it",
                    x.ci_low
                ),
                (false, true) => format!("the likelihood is flat from {:.4} up to the end of the range, {hi}", x.ci_low),
                (_, false) => {
                    format!("the likelihood is flat over [{:.4}, {:.4}], more than half the range {lo}-{hi}", x.ci_low, x.ci_high)
                }
            };
            out.push(format!("warning: {name} is weakly identified: {why}"));
        }
        out
    }

    /// The profile's parameters.
    pub fn params(&self) -> HumanParams {
        HumanParams { beta: self.beta.value, switch: self.switch.value, idle: self.idle.value, ..HumanParams::default() }
    }
}

/// The largest β searched: a human this rational is as good as optimal.
pub const BETA_MAX: f64 = 30.0;
/// The searched range of β, switch and idle.
pub const BOUNDS: [(f64, f64); 3] = [(0.0, BETA_MAX), (0.0, 1.0), (0.0, 0.999)];

fn with(p: &HumanParams, which: usize, v: f64) -> HumanParams {
    let mut p = p.clone();
    match which {
        0 => p.beta = v,
        1 => p.switch = v,
        _ => p.idle = v,
    }
    p
}

fn get(p: &HumanParams, which: usize) -> f64 {
    [p.beta, p.switch, p.idle][which]
}

/// The maximum of a unimodal `f` on [lo, hi] (golden-section search,
/// `iters` steps: the bracket shrinks to 0.618^iters of its width).
fn golden(mut lo: f64, mut hi: f64, iters: u32, f: impl Fn(f64) -> f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (hi - r * (hi - lo), lo + r * (hi - lo));
    let (mut fa, mut fb) = (f(a), f(b));
    for _ in 0..iters {
        if fa > fb {
            hi = b;
            (b, fb) = (a, fa);
            a = hi - r * (hi - lo);
            fa = f(a);
        } else {
            lo = a;
            (a, fa) = (b, fb);
            b = lo + r * (hi - lo);
            fb = f(b);
        }
    }
    let (m, fm) = if fa > fb { (a, fa) } else { (b, fb) };
    // The ends themselves (an estimate may sit on a bound, e.g. idle 0).
    [(lo, f(lo)), (hi, f(hi)), (m, fm)].into_iter().max_by(|x, y| x.1.total_cmp(&y.1)).map_or(m, |x| x.0)
}

/// Coordinate ascent on the parameters `free`, from `p`: a golden-section
/// search on each in turn until the log-likelihood settles. A search looks
/// near the current value first (a quarter of the range either side, the
/// profile's warm start) and over the whole range when its best lies on
/// that bracket's edge.
fn ascend(data: &Data, mut p: HumanParams, free: &[usize], rounds: u32) -> (HumanParams, f64) {
    let mut ll = data.log_likelihood(&p);
    for _ in 0..rounds {
        let before = ll;
        for &which in free {
            let (lo, hi) = BOUNDS[which];
            let x = get(&p, which);
            let w = (hi - lo) / 4.0;
            let (a, b) = ((x - w).max(lo), (x + w).min(hi));
            let f = |v: f64| data.log_likelihood(&with(&p, which, v));
            let mut v = golden(a, b, 24, f);
            let edge = 1e-3 * (hi - lo);
            if (v - a < edge && a > lo) || (b - v < edge && b < hi) {
                v = golden(lo, hi, 30, f);
            }
            let l = data.log_likelihood(&with(&p, which, v));
            if l >= ll {
                p = with(&p, which, v);
                ll = l;
            }
        }
        if ll - before < 1e-4 {
            break;
        }
    }
    (p, ll)
}

/// The end of parameter `which`'s profile-likelihood interval between the
/// estimate `fit` and `bound`: where the profile (the others maximised)
/// drops 1.92 below `top`, or the bound itself when it never does
/// (`true`). Regula falsi (Illinois) on the profile's drop, each
/// profile point warm-started from the last.
fn profile_end(data: &Data, fit: &HumanParams, which: usize, top: f64, bound: f64) -> (f64, bool) {
    let free: Vec<usize> = (0..3).filter(|w| *w != which).collect();
    let mut warm = fit.clone();
    let mut deficit = |v: f64| {
        let (p, ll) = ascend(data, with(&warm, which, v), &free, 6);
        warm = p;
        top - ll - 1.92
    };
    let x = get(fit, which);
    let fb0 = deficit(bound);
    if fb0 <= 0.0 || (bound - x).abs() < 1e-9 {
        return (bound, true);
    }
    let (mut a, mut fa, mut b, mut fb) = (x, -1.92, bound, fb0);
    let tol = 1e-4 * (BOUNDS[which].1 - BOUNDS[which].0);
    let mut side = 0i8;
    for _ in 0..40 {
        if (b - a).abs() < tol {
            break;
        }
        // The false-position point, kept inside the bracket.
        let c = (b - fb * (b - a) / (fb - fa)).clamp(a.min(b) + 0.01 * (b - a).abs(), a.max(b) - 0.01 * (b - a).abs());
        let fc = deficit(c);
        if fc.abs() < 1e-3 {
            return (c, false);
        }
        if fc < 0.0 {
            (a, fa) = (c, fc);
            if side == -1 {
                fb /= 2.0;
            }
            side = -1;
        } else {
            (b, fb) = (c, fc);
            if side == 1 {
                fa /= 2.0;
            }
            side = 1;
        }
    }
    ((a + b) / 2.0, false)
}

/// Fits β, switch and idle by coordinate ascent (golden-section search on
/// each in turn, until they settle), each with its profile-likelihood
/// interval.
pub fn fit(data: &Data) -> Fit {
    let start = HumanParams { idle: 0.05, ..HumanParams::default() };
    let mut p = start;
    for _ in 0..8 {
        let before = p.clone();
        for (which, (lo, hi)) in BOUNDS.iter().enumerate() {
            let v = golden(*lo, *hi, 40, |v| data.log_likelihood(&with(&p, which, v)));
            p = with(&p, which, v);
        }
        if (0..3).all(|w| (get(&p, w) - get(&before, w)).abs() < 1e-4 * (1.0 + get(&before, w))) {
            break;
        }
    }
    let top = data.log_likelihood(&p);
    let fitted = |which: usize| {
        let v = get(&p, which);
        let (lo, hi) = BOUNDS[which];
        let (ci_low, _) = profile_end(data, &p, which, top, lo);
        let (ci_high, at_hi) = profile_end(data, &p, which, top, hi);
        let weak = (at_hi && v < hi - 1e-6 * (hi - lo)) || ci_high - ci_low > 0.5 * (hi - lo);
        Fitted { value: v, ci_low, ci_high, weak }
    };
    let steps = data.steps().max(1) as f64;
    Fit {
        beta: fitted(0),
        switch: fitted(1),
        idle: fitted(2),
        steps: data.steps(),
        episodes: data.episodes,
        ll_per_step: top / steps,
        ll_per_step_default: data.log_likelihood(&HumanParams::default()) / steps,
    }
}

/// A profile file: top-level `beta`, `switch` and `idle`, with the fit in
/// comments.
pub fn profile_toml(f: &Fit) -> String {
    let line =
        |name: &str, x: &Fitted| format!("# {name}: {:.4}, 95% profile-likelihood CI [{:.4}, {:.4}]\n", x.value, x.ci_low, x.ci_high);
    let warnings: String = f.warnings().iter().map(|w| format!("# {w}\n")).collect();
    format!(
        "# A human profile fitted by `cobot fit` from {} human actions in {} episodes.\n{}{}{}{}# log-likelihood per step {:.4} (unfitted defaults: {:.4})\nbeta = {}\nswitch = {}\nidle = {}\n",
        f.steps,
        f.episodes,
        line("beta", &f.beta),
        line("switch", &f.switch),
        line("idle", &f.idle),
        warnings,
        f.ll_per_step,
        f.ll_per_step_default,
        round(f.beta.value),
        round(f.switch.value),
        round(f.idle.value)
    )
}

fn round(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// The largest profile file read (a profile is three numbers and comments).
pub const MAX_PROFILE_BYTES: u64 = 64 << 10;

/// A profile file's text: a regular file of at most [`MAX_PROFILE_BYTES`].
pub fn read_profile_text(path: &std::path::Path) -> std::io::Result<String> {
    crate::files::read_text_capped(path, MAX_PROFILE_BYTES, "a profile file")
}

/// Reads a profile file (top-level `beta`, `switch`, `idle`; missing keys
/// take the defaults).
pub fn read_profile(text: &str, file: &str) -> Result<HumanParams, String> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Raw {
        beta: Option<f64>,
        switch: Option<f64>,
        idle: Option<f64>,
    }
    let raw: Raw = toml::from_str(text).map_err(|e| {
        let at = e.span().map(|s| {
            let (l, c) = crate::level::line_col(text, s.start);
            format!(":{l}:{c}")
        });
        format!("{file}{}: {}", at.unwrap_or_default(), e.message().trim())
    })?;
    let d = HumanParams::default();
    let p = HumanParams {
        beta: raw.beta.unwrap_or(d.beta),
        switch: raw.switch.unwrap_or(d.switch),
        idle: raw.idle.unwrap_or(d.idle),
        ..d.clone()
    };
    let ok = p.beta >= 0.0 && p.beta.is_finite() && (0.0..=1.0).contains(&p.switch) && (0.0..1.0).contains(&p.idle);
    if !ok {
        return Err(format!("{file}: beta must be >= 0, switch a probability and idle below 1"));
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ai::{ModelKind, ModelParams};
    use crate::human::HumanKind;
    use crate::level::Level;
    use crate::sim::{Sim, untimed};
    use std::sync::Arc;

    /// `episodes` episodes of the profile human with `truth` and the `goal`
    /// robot, seeds `1000 + i`, taking turns on `levels`, fitted.
    fn fit_simulated(levels: &[Level], truth: &HumanParams, episodes: u64) -> (Fit, Data) {
        let solvers: Vec<Arc<Solver>> = levels.iter().map(|l| Arc::new(Solver::new(l))).collect();
        let mut data = Data::default();
        for i in 0..episodes {
            let solver = &solvers[i as usize % solvers.len()];
            let mut sim = Sim::build(solver.clone(), ModelKind::Goal, HumanKind::Profile, &ModelParams::default(), truth, 1000 + i);
            sim.run(&mut untimed);
            let s = sim.session();
            let human: Vec<Action> = s.actions().iter().map(|a| a.human).collect();
            data.add_attempt(solver, s.states(), &human);
            data.episodes += 1;
        }
        let started = std::time::Instant::now();
        let f = fit(&data);
        eprintln!("beta {}: {} steps, fitted in {:.2} s: {f:?}", truth.beta, data.steps(), started.elapsed().as_secs_f64());
        (f, data)
    }

    fn truth(beta: f64) -> HumanParams {
        HumanParams { beta, switch: 0.1, idle: 0.05, ..HumanParams::default() }
    }

    /// The interval is the profile likelihood's: at each end the others,
    /// maximised afresh, still fall 1.92 short of the maximum; holding them
    /// at their estimates (the conditional curve) falls at least as far, so
    /// the conditional interval lies inside.
    fn assert_profile_ends(f: &Fit, data: &Data) {
        let top = f.ll_per_step * f.steps as f64;
        for (which, x) in f.all().into_iter().enumerate() {
            let free: Vec<usize> = (0..3).filter(|w| *w != which).collect();
            for (end, bound) in [(x.ci_low, BOUNDS[which].0), (x.ci_high, BOUNDS[which].1)] {
                let (_, profiled) = ascend(data, with(&f.params(), which, end), &free, 6);
                let conditional = data.log_likelihood(&with(&f.params(), which, end));
                assert!(conditional <= profiled + 1e-6, "{} at {end}: {f:?}", NAMES[which]);
                if end != bound {
                    assert!((top - profiled - 1.92).abs() < 0.05, "{} at {end}: drop {}: {f:?}", NAMES[which], top - profiled);
                } else {
                    assert!(top - profiled <= 1.92 + 0.05, "{} at its bound {end}: {f:?}", NAMES[which]);
                }
            }
        }
    }

    /// The fit's promise: the truth is inside the printed interval, or the
    /// parameter is flagged weakly identified (with the warning in the
    /// profile file).
    fn within_or_warned(f: &Fit, which: usize, truth: f64) -> bool {
        let x = f.all()[which];
        let warned = x.weak && f.warnings().iter().any(|w| w.contains(NAMES[which])) && profile_toml(f).contains("# warning:");
        (x.ci_low <= truth && truth <= x.ci_high) || warned
    }

    /// Shipped kitchens, 40 episodes (about 900 human steps): β 0.5, 2 and
    /// 8 each inside its interval or flagged. A β-8 human there makes a
    /// worse-than-best move other than a Wait (which idling explains too)
    /// rarely, so the likelihood may be flat above it: then the interval
    /// reaches the search bound and the fit says β is bounded only from
    /// below.
    #[test]
    fn on_shipped_kitchens_the_truth_is_inside_the_interval_or_flagged() {
        let levels = ["03-split-the-work", "07-garden-salad"].map(|n| crate::shipped::load(crate::shipped::find(n).unwrap()).unwrap());
        for beta in [0.5, 2.0, 8.0] {
            let (f, data) = fit_simulated(&levels, &truth(beta), 40);
            assert!(within_or_warned(&f, 0, beta), "beta {beta}: {f:?}");
            assert!(within_or_warned(&f, 1, 0.1) && within_or_warned(&f, 2, 0.05), "beta {beta}: {f:?}");
            if beta < 8.0 {
                assert!(!f.beta.weak && f.beta.ci_low <= beta && beta <= f.beta.ci_high, "beta {beta}: {f:?}");
            }
            if f.beta.ci_high >= BETA_MAX {
                assert!(f.beta.weak && f.warnings().iter().any(|w| w.contains("only from below")), "{f:?}");
            }
            assert!(f.ll_per_step >= f.ll_per_step_default, "{f:?}");
            assert_profile_ends(&f, &data);
        }
    }

    /// A kitchen that identifies even β 8: one corridor, one cell wide,
    /// that winds 134 steps from the goal to the vegetables, 250 steps an
    /// episode. In a corridor every step offers three actions worse by one
    /// step than the best (two bumps into its walls, and an Interact that
    /// does nothing). 20 episodes (5000 human steps): β 0.5, 2 and 8 each
    /// inside its interval or flagged, and 0.5 and 2 identified. (The
    /// interval held the other two at their estimates before, and seed
    /// 1000's for β 0.5 ended at 0.498: idle and β both explain the Waits,
    /// so the conditional curve is too narrow; the profile's is not.)
    #[test]
    fn in_a_long_corridor_the_truth_is_inside_the_profile_interval_or_flagged() {
        let level = Level::parse(SERPENT, "serpent.toml").unwrap();
        for beta in [0.5, 2.0, 8.0] {
            let (f, data) = fit_simulated(std::slice::from_ref(&level), &truth(beta), 20);
            assert_eq!(f.steps, 20 * 250, "every step of every episode has a vegetable on the floor");
            assert!(within_or_warned(&f, 0, beta), "beta {beta}: {f:?}");
            assert!(within_or_warned(&f, 1, 0.1) && within_or_warned(&f, 2, 0.05), "beta {beta}: {f:?}");
            if beta < 8.0 {
                assert!(!f.beta.weak && f.beta.ci_low <= beta && beta <= f.beta.ci_high, "beta {beta}: {f:?}");
                assert!((f.beta.value - beta).abs() <= 0.25 * beta, "beta {beta}: {f:?}");
            }
            assert_profile_ends(&f, &data);
        }
    }

    const SERPENT: &str = r#"name = "Serpent"
max_steps = 250
collisions = "none"
map = """
GHR.............
###############.
................
.###############
................
###############.
................
.###############
................
###############.
................
.###############
................
###############.
abcd............
"""
"#;

    #[test]
    fn profiles_read_back() {
        let p = HumanParams { beta: 3.5, switch: 0.2, idle: 0.1, ..HumanParams::default() };
        let f = Fit {
            beta: Fitted { value: 3.5, ci_low: 3.0, ci_high: 4.0, weak: false },
            switch: Fitted { value: 0.2, ci_low: 0.1, ci_high: 1.0, weak: true },
            idle: Fitted { value: 0.1, ci_low: 0.05, ci_high: 0.15, weak: false },
            steps: 10,
            episodes: 1,
            ll_per_step: -1.0,
            ll_per_step_default: -2.0,
        };
        let text = profile_toml(&f);
        assert_eq!(read_profile(&text, "me.toml").unwrap(), p);
        assert!(
            text.contains("# warning: switch is weakly identified: the likelihood is flat from 0.1000 up to the end of the range, 1"),
            "{text}"
        );
        assert!(!text.contains("warning: beta") && !text.contains("warning: idle"), "{text}");
        let e = read_profile("beta = 2\nbeat = 3\n", "me.toml").unwrap_err();
        assert!(e.starts_with("me.toml:2:1: unknown field `beat`"), "{e}");
        assert!(read_profile("idle = 1.5\n", "me.toml").is_err());
    }
}
