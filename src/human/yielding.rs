//! `--human-conflict yield`: a planning simulated human that gives way as
//! people do, instead of pushing until `max_steps`.
//!
//! The rule, the same for every planning human (`static`, `greedy`, `goal`,
//! `joint`, `boltzmann`, `fickle`): after its move has failed because of the
//! robot [`BLOCKED_BEFORE_YIELD`] times within [`BLOCKED_WINDOW`] steps, the
//! human yields for [`YIELD_STEPS`] steps, counted again from each new
//! block. While it yields, the first of these that applies decides:
//!
//! - on the cell of its item or goal, it plays its own policy (the
//!   Interact is in nobody's way);
//! - when the robot has stood still [`ROBOT_WAITS`] steps by choice and is
//!   not on the human's way, the robot waits for it: it goes on;
//! - when the robot stands on its way and a way around the robot's cell
//!   exists, at most [`DETOUR_SLACK`] steps longer than the direct one, it
//!   walks that way (the robot as an obstacle);
//! - otherwise it backs off to the nearest cell off the robot's path (every
//!   cell on a shortest path from the robot to the robot's next sub-goal as
//!   the human guesses it: the robot's greedy solo plan, or with nothing
//!   left to do the way out of its passage): out of a passage that the
//!   robot has to leave first. It waits there; the yield lasts until it has
//!   arrived and waited [`WAIT_AT_REFUGE`] steps.
//!
//! With nothing left to do it leaves the goal cells, the one-cell passages
//! and the robot's path, to the nearest cell that is none of these.
//! Otherwise it plays its own policy, which it keeps up to date every step.
//!
//! The `static` human under `yield` follows its T=0 plan leg by leg, as
//! `static-skip` does ([`crate::human::planning::StaticHuman`]): after
//! stepping aside it goes on with its plan from where it stands, and it
//! skips an item that is gone. Under `push` it plays the literal plan.

use crate::agent::Context;
use crate::agent::solo::{SoloState, step_around, subgoal_cell};
use crate::ai::conflict::{blocked_within, guessed_cell, is_passage, on_path, refuge, stood_still};
use crate::grid::Collisions;
use crate::human::{HumanKind, SimHuman};
use crate::world::{Action, Agent};

/// Failed moves into the robot within [`BLOCKED_WINDOW`] steps before the
/// human gives way.
pub const BLOCKED_BEFORE_YIELD: usize = 2;
/// The steps over which the failed moves are counted (two in a row, or two
/// with a step or two between: a human and a robot who push and step aside
/// in step would never pass).
pub const BLOCKED_WINDOW: usize = 4;
/// How long a yield lasts, in steps after the last block.
pub const YIELD_STEPS: usize = 4;
/// How much longer than the direct way a way around the robot may be.
pub const DETOUR_SLACK: u32 = 4;
/// A robot that has stood still off the human's way this many steps waits
/// for the human: the human goes on.
pub const ROBOT_WAITS: usize = 2;
/// Steps it waits off the robot's path once it has backed off there.
pub const WAIT_AT_REFUGE: usize = 3;

/// A planning human that gives way (see the module docs).
pub struct Yielding {
    inner: Box<dyn SimHuman>,
    /// The yield lasts while `t < until`.
    until: usize,
}

impl Yielding {
    pub fn new(inner: Box<dyn SimHuman>) -> Yielding {
        Yielding { inner, until: 0 }
    }

    fn yield_step(&mut self, ctx: &Context) -> Option<Action> {
        let solver = ctx.solver;
        let state = ctx.state();
        let (h, r) = (state.human?, state.robot?);
        let mine = SoloState::of(state, Agent::Human).and_then(|s| s.next_subgoal(solver)).map(|g| subgoal_cell(solver, h.pos, g));
        if mine == Some(h.pos) {
            // On its item or goal: the Interact is in nobody's way.
            return None;
        }
        if mine.is_some_and(|to| !on_path(solver, h.pos, to, r.pos)) && stood_still(ctx, Agent::Robot, ROBOT_WAITS) {
            // The robot waits off its way: go.
            return None;
        }
        if let Some(to) = mine.filter(|&to| to != r.pos && on_path(solver, h.pos, to, r.pos))
            && let Some(a) = step_around(solver, h.pos, to, r.pos)
            && let Some(direct) = solver.dist(h.pos, to)
            && around_len(ctx, h.pos, to, r.pos).is_some_and(|d| d <= direct + DETOUR_SLACK)
        {
            return Some(a);
        }
        let robot_to = guessed_cell(solver, state, Agent::Robot)?;
        let (cell, a) = refuge(solver, h.pos, r.pos, robot_to)?;
        if cell != h.pos {
            // Backing off: the yield lasts until it has arrived and waited.
            self.until = self.until.max(ctx.t() + 1 + WAIT_AT_REFUGE);
        }
        Some(a)
    }
}

impl Yielding {
    /// With nothing left to do: off the goals, out of the passages and off
    /// the robot's way.
    fn out_of_the_way(&self, ctx: &Context) -> Option<Action> {
        let solver = ctx.solver;
        let state = ctx.state();
        let (h, r) = (state.human?, state.robot?);
        if SoloState::of(state, Agent::Human)?.cost(solver) > 0 {
            return None;
        }
        let robot_to = guessed_cell(solver, state, Agent::Robot)?;
        let in_the_way = solver.level().is_goal(h.pos) || is_passage(solver, h.pos) || on_path(solver, r.pos, robot_to, h.pos);
        in_the_way.then(|| refuge(solver, h.pos, r.pos, robot_to).map(|(_, a)| a)).flatten()
    }
}

/// The length of the shortest way from `from` to `to` around `avoid`.
fn around_len(ctx: &Context, from: crate::world::Pos, to: crate::world::Pos, avoid: crate::world::Pos) -> Option<u32> {
    let level = ctx.solver.level();
    let mut p = from;
    for n in 0..level.cells() as u32 {
        if p == to {
            return Some(n);
        }
        p = crate::world::move_target(level, p, step_around(ctx.solver, p, to, avoid)?);
    }
    None
}

impl SimHuman for Yielding {
    fn kind(&self) -> HumanKind {
        self.inner.kind()
    }
    fn act(&mut self, ctx: &Context) -> Action {
        let own = self.inner.act(ctx);
        if ctx.solver.level().collisions == Collisions::None {
            // Cooks pass through each other: nobody is in anybody's way.
            return own;
        }
        let t = ctx.t();
        if blocked_within(ctx, Agent::Human, BLOCKED_WINDOW) >= BLOCKED_BEFORE_YIELD {
            self.until = t + YIELD_STEPS;
        }
        if t < self.until
            && let Some(a) = self.yield_step(ctx)
        {
            return a;
        }
        self.out_of_the_way(ctx).unwrap_or(own)
    }
}
