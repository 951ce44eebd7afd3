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
}
