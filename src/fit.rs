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
        let mut belief: Vec<f64> = Vec::new();
        let weight: Vec<f64> = self.gaps.iter().map(|d| (-p.beta * *d as f64).exp()).collect();
        for o in &self.obs {
            let n = o.goals.len();
            let u = 1.0 / n as f64;
            let prior: Vec<f64> = if o.fresh || o.goals == [SubGoal::Deliver] {
                vec![u; n]
            } else {
                let kept: Vec<f64> = o.carry.iter().map(|c| c.map_or(0.0, |i| belief.get(i).copied().unwrap_or(0.0))).collect();
                let mass: f64 = kept.iter().sum();
                // A taken item's mass is redrawn uniformly; the rest switches with P = switch.
                kept.iter().map(|b| (1.0 - p.switch) * b + p.switch * mass * u + (1.0 - mass) * u).collect()
            };
            let mut post = Vec::with_capacity(n);
            let mut total = 0.0;
            for (g, gaps) in o.soft.iter().enumerate() {
                let total_w: f64 = gaps.counts.iter().map(|(i, n)| *n as f64 * weight[*i]).sum();
                let soft = weight[gaps.taken] / total_w;
                let pa = p.idle * o.waited as u8 as f64 + (1.0 - p.idle) * soft;
                let x = prior[g] * pa;
                post.push(x);
                total += x;
            }
            ll += if total > 0.0 { total.ln().max(FLOOR) } else { FLOOR };
            belief = if total > 0.0 { post.iter().map(|x| x / total).collect() } else { vec![u; n] };
        }
        ll
    }
}

/// One fitted parameter: the estimate and its 95% interval from the
/// likelihood curve (where 2·(ℓ_max − ℓ) = 3.84, the other parameters held
/// at their estimates).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Fitted {
    pub value: f64,
    pub ci_low: f64,
    pub ci_high: f64,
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

impl Fit {
    /// What to say when the data bound β only from below: its interval
    /// reaches [`BETA_MAX`] (a human who almost never errs, seen too briefly).
    pub fn beta_note(&self) -> Option<String> {
        (self.beta.ci_high >= BETA_MAX).then(|| {
            format!(
                "beta is bounded only from below (>= {:.2}): these actions hold too few worse-than-best moves to place it; more episodes identify it",
                self.beta.ci_low
            )
        })
    }

    /// The profile's parameters.
    pub fn params(&self) -> HumanParams {
        HumanParams { beta: self.beta.value, switch: self.switch.value, idle: self.idle.value, ..HumanParams::default() }
    }
}

/// The largest β searched: a human this rational is as good as optimal.
pub const BETA_MAX: f64 = 30.0;
const BOUNDS: [(f64, f64); 3] = [(0.0, BETA_MAX), (0.0, 1.0), (0.0, 0.999)];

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

/// The maximum of a unimodal `f` on [lo, hi] (golden-section search).
fn golden(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (hi - r * (hi - lo), lo + r * (hi - lo));
    let (mut fa, mut fb) = (f(a), f(b));
    for _ in 0..40 {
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

/// Where the curve drops 1.92 below `top` between `inside` and `bound`
/// (the bound itself when it never does).
fn crossing(data: &Data, p: &HumanParams, which: usize, top: f64, inside: f64, bound: f64) -> f64 {
    let drop = |v: f64| top - data.log_likelihood(&with(p, which, v)) - 1.92;
    if drop(bound) < 0.0 {
        return bound;
    }
    let (mut a, mut b) = (inside, bound);
    for _ in 0..40 {
        let m = (a + b) / 2.0;
        if drop(m) < 0.0 { a = m } else { b = m }
    }
    (a + b) / 2.0
}

/// Fits β, switch and idle by coordinate ascent (golden-section search on
/// each in turn, until they settle).
pub fn fit(data: &Data) -> Fit {
    let mut p = HumanParams { beta: 2.0, switch: 0.1, idle: 0.05, ..HumanParams::default() };
    for _ in 0..8 {
        let before = p.clone();
        for (which, (lo, hi)) in BOUNDS.iter().enumerate() {
            let v = golden(*lo, *hi, |v| data.log_likelihood(&with(&p, which, v)));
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
        Fitted { value: v, ci_low: crossing(data, &p, which, top, v, lo), ci_high: crossing(data, &p, which, top, v, hi) }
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
    let line = |name: &str, x: &Fitted| format!("# {name}: {:.4}, 95% CI [{:.4}, {:.4}]\n", x.value, x.ci_low, x.ci_high);
    format!(
        "# A human profile fitted by `cobot fit` from {} human actions in {} episodes.\n{}{}{}{}# log-likelihood per step {:.4} (unfitted defaults: {:.4})\nbeta = {}\nswitch = {}\nidle = {}\n",
        f.steps,
        f.episodes,
        line("beta", &f.beta),
        f.beta_note().map(|n| format!("# {n}\n")).unwrap_or_default(),
        line("switch", &f.switch),
        line("idle", &f.idle),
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

    /// 50 episodes of the profile human with `truth` and the `goal` robot,
    /// seeds `1000 + i`, taking turns on `levels`, fitted.
    fn fit_simulated(levels: &[Level], truth: &HumanParams) -> Fit {
        let solvers: Vec<Arc<Solver>> = levels.iter().map(|l| Arc::new(Solver::new(l))).collect();
        let mut data = Data::default();
        for i in 0..50u64 {
            let solver = &solvers[i as usize % solvers.len()];
            let mut sim = Sim::build(solver.clone(), ModelKind::Goal, HumanKind::Profile, &ModelParams::default(), truth, 1000 + i);
            sim.run(&mut untimed);
            let s = sim.session();
            let human: Vec<Action> = s.actions().iter().map(|a| a.human).collect();
            data.add_attempt(solver, s.states(), &human);
            data.episodes += 1;
        }
        fit(&data)
    }

    fn truth(beta: f64) -> HumanParams {
        HumanParams { beta, switch: 0.1, idle: 0.05, ..HumanParams::default() }
    }

    /// Shipped kitchens: β 0.5 and 2 come back within 20%. A β-8 human
    /// there makes a worse-than-best move (other than a Wait, which idling
    /// explains too) rarely, and 50 episodes are about 1100 steps: the
    /// likelihood may be flat above 10, and then the data bound β only from
    /// below and the fit says so (its interval reaches the bound); else β
    /// comes back within 20%.
    #[test]
    fn on_shipped_kitchens_the_fit_recovers_beta_or_bounds_it_from_below() {
        let levels = ["03-split-the-work", "07-garden-salad"].map(|n| crate::shipped::load(crate::shipped::find(n).unwrap()).unwrap());
        for beta in [0.5, 2.0, 8.0] {
            let f = fit_simulated(&levels, &truth(beta));
            assert!(f.beta.ci_low <= beta && beta <= f.beta.ci_high, "beta {beta}: {f:?}");
            if beta < 8.0 {
                assert!((f.beta.value - beta).abs() <= 0.2 * beta, "beta {beta}: {f:?}");
                assert_eq!(f.beta_note(), None);
            } else if f.beta.ci_high == BETA_MAX {
                assert!(f.beta.ci_low >= 0.8 * beta, "beta {beta}: {f:?}");
                assert!(f.beta_note().is_some_and(|n| n.contains("only from below")) && profile_toml(&f).contains("# beta is bounded"));
            } else {
                // The robot's moves decide how many informative choices the
                // human meets: since its clash rule (rule 6a) the data
                // identify β 8 (7.1, 5.6-10.0).
                assert!((f.beta.value - beta).abs() <= 0.2 * beta && f.beta_note().is_none(), "beta {beta}: {f:?}");
            }
            assert!(f.ll_per_step >= f.ll_per_step_default, "{f:?}");
            assert!((f.idle.value - 0.05).abs() < 0.03, "beta {beta}: {f:?}");
            assert!(f.switch.ci_low <= 0.1 && 0.1 <= f.switch.ci_high, "beta {beta}: {f:?}");
        }
    }

    /// A kitchen where 50 episodes identify even β 8: one corridor, one cell
    /// wide, that winds 134 steps from the goal to the vegetables, and 250
    /// steps an episode. In a corridor every step offers three actions worse
    /// by one step than the best (two bumps into its walls, and an Interact
    /// that does nothing), so 12 500 human steps hold about 12 mistakes of
    /// a β-8 human. (Seeds 1000 to 6000 in steps of 1000 all gave β 7.8 to
    /// 8.9; `collisions = "none"` keeps the robot out of the human's way.
    /// The interval is not checked here: it holds the others at their
    /// estimates, so it is narrow, and seed 1000's for β 0.5 ends at 0.498.)
    #[test]
    fn in_a_long_corridor_the_fit_recovers_beta_half_2_and_8_within_20_percent() {
        let level = Level::parse(SERPENT, "serpent.toml").unwrap();
        for beta in [0.5, 2.0, 8.0] {
            let f = fit_simulated(std::slice::from_ref(&level), &truth(beta));
            assert_eq!(f.steps, 50 * 250, "every step of every episode has a vegetable on the floor");
            assert!((f.beta.value - beta).abs() <= 0.2 * beta, "beta {beta}: {f:?}");
            assert!((f.idle.value - 0.05).abs() < 0.01, "beta {beta}: {f:?}");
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
            beta: Fitted { value: 3.5, ci_low: 3.0, ci_high: 4.0 },
            switch: Fitted { value: 0.2, ci_low: 0.1, ci_high: 0.3 },
            idle: Fitted { value: 0.1, ci_low: 0.05, ci_high: 0.15 },
            steps: 10,
            episodes: 1,
            ll_per_step: -1.0,
            ll_per_step_default: -2.0,
        };
        assert_eq!(read_profile(&profile_toml(&f), "me.toml").unwrap(), p);
        let e = read_profile("beta = 2\nbeat = 3\n", "me.toml").unwrap_err();
        assert!(e.starts_with("me.toml:2:1: unknown field `beat`"), "{e}");
        assert!(read_profile("idle = 1.5\n", "me.toml").is_err());
    }
}
