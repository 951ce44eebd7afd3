//! Per-episode measures computed from an episode's states and actions (no
//! clock, no terminal): how often the two cooks got in each other's way.
//!
//! A *collision step* is a step in which a cook's move toward a free,
//! in-grid, non-wall cell failed because of the partner: the move had a
//! target other than its own cell, and the cook ended where it started
//! (under the rules a move into a free cell fails only because of the
//! other cook). A *standoff* is a run of [`STANDOFF_RUN`] or more
//! consecutive collision steps.

use serde::{Deserialize, Serialize};

use crate::level::Level;
use crate::world::{Agent, JointAction, JointState, move_target};

/// The number of consecutive collision steps that make a standoff.
pub const STANDOFF_RUN: usize = 3;

/// Whether `agent`'s move from `before` to `after` with `action` failed
/// because of its partner (the one collision-step definition).
pub fn move_failed(level: &Level, before: &JointState, action: JointAction, after: &JointState, agent: Agent) -> bool {
    let (Some(b), Some(a)) = (before.agent(agent), after.agent(agent)) else { return false };
    let target = move_target(level, b.pos, action.of(agent));
    target != b.pos && a.pos == b.pos
}

/// Whether step `i` (from `states[i]` by `actions[i]`) was a collision step:
/// either cook's move failed because of the other.
pub fn is_collision_step(level: &Level, states: &[JointState], actions: &[JointAction], i: usize) -> bool {
    Agent::BOTH.into_iter().any(|agent| move_failed(level, &states[i], actions[i], &states[i + 1], agent))
}

/// Collision measures of one episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Collisions {
    /// Steps played.
    pub steps: usize,
    /// Collision steps among them.
    pub collision_steps: usize,
    /// Runs of [`STANDOFF_RUN`] or more consecutive collision steps.
    pub standoffs: usize,
}

impl Collisions {
    /// The measures of an episode: `states[i + 1]` follows `states[i]` by
    /// `actions[i]`.
    pub fn of(level: &Level, states: &[JointState], actions: &[JointAction]) -> Collisions {
        let mut out = Collisions { steps: actions.len(), ..Collisions::default() };
        let mut run = 0;
        for i in 0..actions.len().min(states.len().saturating_sub(1)) {
            if is_collision_step(level, states, actions, i) {
                out.collision_steps += 1;
                run += 1;
                if run == STANDOFF_RUN {
                    out.standoffs += 1;
                }
            } else {
                run = 0;
            }
        }
        out
    }

    /// The share of steps that were collision steps (0 for no steps).
    pub fn rate(&self) -> f64 {
        if self.steps == 0 { 0.0 } else { self.collision_steps as f64 / self.steps as f64 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Action, step};
    use std::collections::BTreeMap;

    #[test]
    fn head_on_pushes_are_collisions_and_three_make_a_standoff() {
        let level = Level::from_map("t", "", 50, "R.H\nb.G\n", BTreeMap::new()).unwrap();
        let mut states = vec![JointState::start(&level)];
        let mut actions = Vec::new();
        let mut play = |ja: JointAction| {
            let next = step(&level, states.last().unwrap(), ja);
            states.push(next);
            actions.push(ja);
        };
        // Both step into the middle cell: both stay, four times; then a wall
        // bump (not a collision) and one more collision.
        for _ in 0..4 {
            play(JointAction::new(Action::Right, Action::Left));
        }
        play(JointAction::new(Action::Up, Action::Wait));
        play(JointAction::new(Action::Right, Action::Left));
        let c = Collisions::of(&level, &states, &actions);
        assert_eq!(c, Collisions { steps: 6, collision_steps: 5, standoffs: 1 });
        assert!((c.rate() - 5.0 / 6.0).abs() < 1e-12);
        assert_eq!(Collisions::of(&level, &states[..1], &[]).rate(), 0.0);
    }
}
