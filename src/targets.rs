//! The targets of issue 24 and the split of their benchmark
//! (`cobot bench --targets`) into a **tuning** part and a **held-out**
//! part.
//!
//! The split was frozen on 2026-12-22 at 11:50 UTC, before any tuning of
//! the conflict planner that replaces the rule cascade, and it does not
//! change: a failure on the held-out part is reported with its cause and
//! fixed at the cause (with a scenario test), never by tuning on it.
//! `assets/TUNING.md` ("The held-out set of issue 24") says the same in
//! words.
//!
//! The split is two-way: the held-out part is every held-out human on every
//! level, and every human on the held-out levels; the tuning part is the
//! tuning humans on the tuning levels.

/// A set of levels of the targets benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LevelSet {
    /// The shipped levels (`levels/`).
    Shipped,
    /// The congested set `bench --style mixed --items 2..8 --per-n N --seed S`
    /// (corridor, doorway and pantry kitchens in turn).
    Mixed { per_n: usize, seed: u64 },
}

impl LevelSet {
    /// The set as `cobot bench` options.
    pub fn describe(self) -> String {
        match self {
            LevelSet::Shipped => "--levels levels".to_string(),
            LevelSet::Mixed { per_n, seed } => format!("--style mixed --items 2..8 --per-n {per_n} --seed {seed}"),
        }
    }
}

/// The levels tuned on: the shipped levels and the congested set that the
/// README's conflict tables report (seed 2026). The congested set of seed 7,
/// once called held out, was tuned on as well (issue 24) and is in neither
/// part.
pub const TUNING_LEVELS: &[LevelSet] = &[LevelSet::Shipped, LevelSet::Mixed { per_n: 20, seed: 2026 }];

/// The held-out levels: a congested set of a seed no run had used before
/// the freeze (the date of the freeze).
pub const HELD_OUT_LEVELS: &[LevelSet] = &[LevelSet::Mixed { per_n: 10, seed: 20_261_222 }];

/// The humans tuned on, as `--human` values. The planning humans (`static`,
/// `greedy`, `goal`, `joint`, `boltzmann`, `fickle`) play with
/// `--human-conflict yield`, as in `bench --matrix`: the "yielding humans"
/// of the targets. `profile:…` is the profile `cobot fit` fitted to a β = 2
/// `boltzmann` player (the profile human the issue measured).
pub const TUNING_HUMANS: &[&str] = &[
    "static",
    "greedy",
    "goal",
    "joint",
    "boltzmann",
    "fickle",
    "random",
    "hesitant",
    "stubborn",
    "lingering",
    "racer",
    "profile:assets/profiles/boltzmann-beta2.toml",
    "exec:python3 assets/agents/reader.py",
];

/// The held-out humans: Overcooked-AI's greedy human (a human model of
/// another project), the farthest-item-first human, and two of the outside
/// programs speaking the agent protocol.
pub const HELD_OUT_HUMANS: &[&str] =
    &["greedy-unstuck", "farthest", "exec:python3 assets/agents/sidestepper.py", "exec:python3 assets/agents/dawdler.py"];

use serde::Serialize;

use crate::ai::ModelKind;
use crate::bench::EpisodeFigures;
use crate::stats::mean;

/// The adaptive models the targets hold.
pub const MODELS: [ModelKind; 5] = [ModelKind::Replan, ModelKind::Goal, ModelKind::Joint, ModelKind::Bayes, ModelKind::Mcts];

/// The yielding humans: held to 100% success and to the baseline's mean C.
pub const YIELDING: &[&str] = &["static", "greedy", "goal", "joint", "boltzmann", "fickle"];

/// The least success rate with every human but `random`.
pub const SUCCESS: f64 = 0.99;
/// The largest collision rate (failed moves caused by the partner, per step).
pub const COLLISION: f64 = 0.05;
/// How far below the baseline the mean C with a yielding human may be.
pub const C_SLACK: f64 = 0.01;

/// Episodes per level with a human that draws on its seed
/// ([`HumanKind::stochastic`]); the others play one (they would play the
/// same episode every time).
pub const STOCHASTIC_EPISODES: usize = 2;

/// A part of the split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Part {
    Tuning,
    HeldOut,
}

impl Part {
    pub fn name(self) -> &'static str {
        match self {
            Part::Tuning => "tuning",
            Part::HeldOut => "held-out",
        }
    }

    /// What the part plays: each entry some humans on some level sets.
    pub fn plays(self) -> Vec<(Vec<LevelSet>, &'static [&'static str])> {
        match self {
            Part::Tuning => vec![(TUNING_LEVELS.to_vec(), TUNING_HUMANS)],
            Part::HeldOut => vec![([TUNING_LEVELS, HELD_OUT_LEVELS].concat(), HELD_OUT_HUMANS), (HELD_OUT_LEVELS.to_vec(), TUNING_HUMANS)],
        }
    }
}

/// What one pairing (a model with a human) gave over a part's episodes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Figures {
    pub episodes: usize,
    pub success_rate: f64,
    /// The mean over the episodes of each one's share of collision steps.
    pub collision_rate: f64,
    pub mean_c: f64,
}

impl Figures {
    pub fn of(episodes: &[&EpisodeFigures]) -> Figures {
        let k = episodes.len().max(1) as f64;
        Figures {
            episodes: episodes.len(),
            success_rate: episodes.iter().filter(|e| e.success).count() as f64 / k,
            collision_rate: mean(&episodes.iter().map(|e| e.collisions.rate()).collect::<Vec<_>>()),
            mean_c: mean(&episodes.iter().map(|e| e.c).collect::<Vec<_>>()),
        }
    }
}

/// The targets a pairing with `human` (a `--human` value) misses, in
/// words; empty when it meets them all. `baseline_c` is the mean C the
/// same pairing had in the baseline, if recorded.
pub fn misses(human: &str, f: &Figures, baseline_c: Option<f64>) -> Vec<String> {
    let mut out = Vec::new();
    let yielding = YIELDING.contains(&human);
    let least = if yielding { 1.0 } else { SUCCESS };
    if human != "random" && f.success_rate < least {
        out.push(format!("success {:.1}% < {:.0}%", 100.0 * f.success_rate, 100.0 * least));
    }
    if f.collision_rate > COLLISION {
        out.push(format!("collisions {:.1}% > {:.0}%", 100.0 * f.collision_rate, 100.0 * COLLISION));
    }
    if let Some(b) = baseline_c.filter(|_| yielding)
        && f.mean_c < b - C_SLACK
    {
        out.push(format!("C {:.3} < baseline {b:.3} - {C_SLACK}", f.mean_c));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parts_do_not_overlap_and_seed_7_is_in_neither() {
        for h in HELD_OUT_HUMANS {
            assert!(!TUNING_HUMANS.contains(h), "{h} is in both parts");
        }
        for l in HELD_OUT_LEVELS {
            assert!(!TUNING_LEVELS.contains(l), "{l:?} is in both parts");
        }
        let seven = |l: &LevelSet| matches!(l, LevelSet::Mixed { seed: 7, .. });
        assert!(!TUNING_LEVELS.iter().chain(HELD_OUT_LEVELS).any(seven));
    }

    #[test]
    fn the_targets_in_words() {
        let f = |success_rate, collision_rate, mean_c| Figures { episodes: 100, success_rate, collision_rate, mean_c };
        assert!(misses("greedy", &f(1.0, 0.05, 0.80), Some(0.81)).is_empty());
        assert_eq!(misses("greedy", &f(0.995, 0.01, 0.80), None), ["success 99.5% < 100%"]);
        assert!(misses("stubborn", &f(0.995, 0.01, 0.80), None).is_empty());
        assert!(misses("random", &f(0.2, 0.04, 0.3), None).is_empty());
        assert_eq!(misses("random", &f(0.2, 0.06, 0.3), None), ["collisions 6.0% > 5%"]);
        assert_eq!(misses("joint", &f(1.0, 0.0, 0.85), Some(0.9)), ["C 0.850 < baseline 0.900 - 0.01"]);
        assert!(misses("stubborn", &f(1.0, 0.0, 0.5), Some(0.9)).is_empty(), "C is held only with the yielding humans");
    }
}
