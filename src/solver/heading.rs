//! The plan's tie-break among equal-cost plans: a cook keeps its heading.
//!
//! A* returns one of many optimal plans, and a cook with slack (waiting for
//! its partner, or done) spends it on whatever moves the search happened to
//! expand first: Left, Right, Left. Among plans of the same cost we prefer
//! the one whose idle moves are Waits: a run of a cook's actions without an
//! Interact that brings it back to the cell it started from (Left then
//! Right, a bump into a wall, a loop) becomes Waits, when the whole plan
//! still delivers every item on its last step and not before, replayed
//! through [`crate::world::step`]. A cook that must step aside to let its
//! partner pass keeps that move: without it the replay fails. Moves that go
//! somewhere stay as they are, so what remains of a cook's idle time is
//! Waits or monotone moves. A cook that waits where it will pick up or
//! deliver does that first ([`interact_early`]). The cost never changes, so
//! T* does not either.

use crate::grid::Grid;
use crate::world::{Action, Agent, JointAction, JointState, step};

/// The longest run of one cook's actions that is turned into Waits at once.
const WINDOW: usize = 16;

/// `steps`, a plan from `start` that delivers everything on its last step,
/// with each cook's idle round trips turned into Waits.
pub(super) fn keep_heading(grid: &Grid, start: &JointState, mut steps: Vec<JointAction>) -> Vec<JointAction> {
    let mut states = replay(grid, start, &steps);
    let pos = |s: &JointState, agent: Agent| s.agent(agent).map(|a| a.pos);
    loop {
        let mut changed = false;
        for agent in Agent::BOTH {
            for i in 0..steps.len() {
                if matches!(steps[i].of(agent), Action::Wait | Action::Interact) {
                    continue;
                }
                let end = (i + WINDOW).min(steps.len());
                let run = steps[i..end].iter().take_while(|ja| ja.of(agent) != Action::Interact).count();
                // The longest round trip from i first.
                for j in (i..i + run).rev() {
                    if pos(&states[i], agent) != pos(&states[j + 1], agent) {
                        continue;
                    }
                    let mut trial = steps.clone();
                    for ja in &mut trial[i..=j] {
                        *ja = with_action(*ja, agent, Action::Wait);
                    }
                    if let Some(replayed) = still_delivers(grid, &states, &trial, i, j) {
                        (steps, states) = (trial, replayed);
                        changed = true;
                        break;
                    }
                }
            }
        }
        if !changed {
            return interact_early(grid, start, steps);
        }
    }
}

/// A cook that waits on the cell where it will pick up or deliver does it
/// first and waits after (Interact, Wait, Wait rather than Wait, Wait,
/// Interact), when the plan still delivers everything on its last step: the
/// cost is the same, and a person reads a robot that stands on the broccoli
/// saying "I'll fetch the broccoli" while it waits as stuck.
fn interact_early(grid: &Grid, start: &JointState, mut steps: Vec<JointAction>) -> Vec<JointAction> {
    let mut states = replay(grid, start, &steps);
    for agent in Agent::BOTH {
        for i in 0..steps.len() {
            if steps[i].of(agent) != Action::Interact {
                continue;
            }
            let waits = steps[..i].iter().rev().take_while(|ja| ja.of(agent) == Action::Wait).count();
            let from = i - waits;
            for first in from..i {
                let mut trial = steps.clone();
                trial[first] = with_action(trial[first], agent, Action::Interact);
                for ja in &mut trial[first + 1..=i] {
                    *ja = with_action(*ja, agent, Action::Wait);
                }
                if let Some(replayed) = still_delivers(grid, &states, &trial, first, i) {
                    (steps, states) = (trial, replayed);
                    break;
                }
            }
        }
    }
    steps
}

fn with_action(ja: JointAction, agent: Agent, a: Action) -> JointAction {
    match agent {
        Agent::Robot => JointAction::new(a, ja.human),
        Agent::Human => JointAction::new(ja.robot, a),
    }
}

/// The states of a plan, from `start` to the last.
fn replay(grid: &Grid, start: &JointState, steps: &[JointAction]) -> Vec<JointState> {
    let mut states = Vec::with_capacity(steps.len() + 1);
    states.push(*start);
    for a in steps {
        let next = step(grid, states.last().expect("one state at least"), *a);
        states.push(next);
    }
    states
}

/// The states of `trial`, which differs from the plan of `states` only in
/// steps `from..=to`, if it still delivers everything on its last step and
/// not before.
fn still_delivers(grid: &Grid, states: &[JointState], trial: &[JointAction], from: usize, to: usize) -> Option<Vec<JointState>> {
    let mut out = states[..=from].to_vec();
    for (k, a) in trial.iter().enumerate().skip(from) {
        let s = out.last().expect("one state at least");
        if s.is_done(grid) {
            return None;
        }
        let next = step(grid, s, *a);
        // Back on the plan's own states: the rest is the same plan.
        if k >= to && next == states[k + 1] {
            out.extend_from_slice(&states[k + 1..]);
            return Some(out);
        }
        out.push(next);
    }
    out.last().is_some_and(|s| s.is_done(grid)).then_some(out)
}
