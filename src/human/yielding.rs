//! `--human-conflict yield`: a planning simulated human that gives way as
//! people do, instead of pushing until `max_steps`.
//!
//! The rule, the same for every planning human (`static`, `greedy`, `goal`,
//! `joint`, `boltzmann`, `fickle`): after its move has failed because of the
//! robot [`BLOCKED_BEFORE_YIELD`] times within [`BLOCKED_WINDOW`] steps (or
//! the robot's move has failed because of it as often: it stands in the
//! robot's way), the human yields for [`YIELD_STEPS`] steps, counted again
//! from each new block. While it yields, the first of these that applies
//! decides:
//!
//! - on the cell of its item or goal, about to Interact, it plays its own
//!   policy (the Interact is in nobody's way);
//! - when the robot has stood still [`ROBOT_WAITS`] steps by choice and is
//!   not on the human's way, the robot waits for it: it goes on (unless its
//!   own policy would walk into the robot);
//! - once at the cell it backed off to (below), it waits there;
//! - when the robot stands on its way and a way around the robot's cell
//!   exists, at most [`DETOUR_SLACK`] steps longer than the direct one, it
//!   walks that way (the robot as an obstacle);
//! - otherwise it backs off to the nearest cell off the robot's path (every
//!   cell on a shortest path from the robot to the robot's next sub-goal as
//!   the human guesses it: the robot's greedy solo plan, or with nothing
//!   left to do the way out of its passage): out of a passage that the
//!   robot has to leave first. When every cell near lies on one of the
//!   robot's shortest paths (a room it crosses diagonally), it backs off
//!   to the nearest cell the robot can pass by on a shortest way
//!   ([`refuge_beside`]); without that it pushed at a robot in a dead end
//!   for good. It waits there; the yield lasts until it has arrived and
//!   waited [`WAIT_AT_REFUGE`] steps. Already off the robot's
//!   path, with the robot moving along its own way, it waits until the
//!   robot has passed, up to [`MAX_YIELD`] steps from the start of the
//!   yield.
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
use crate::ai::conflict::{blocked_within, guessed_cell, is_passage, on_path, refuge, refuge_beside, stood_still};
use crate::grid::Collisions;
use crate::human::{HumanKind, SimHuman};
use crate::world::{Action, Agent, Pos, move_target};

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
/// The longest it keeps waiting off the robot's way for a robot that comes
/// along it, in steps from the start of the yield.
pub const MAX_YIELD: usize = 10;

/// A planning human that gives way (see the module docs).
pub struct Yielding {
    inner: Box<dyn SimHuman>,
    /// The yield lasts while `t < until`.
    until: usize,
    /// The cell it backs off to in this yield: once there, it waits there.
    refuge: Option<Pos>,
    /// When this yield began.
    started: usize,
}

impl Yielding {
    pub fn new(inner: Box<dyn SimHuman>) -> Yielding {
        Yielding { inner, until: 0, refuge: None, started: 0 }
    }

    fn yield_step(&mut self, ctx: &Context, own: Action) -> Option<Action> {
        let solver = ctx.solver;
        let state = ctx.state();
        let (h, r) = (state.human?, state.robot?);
        // Its own policy may head elsewhere than its greedy sub-goal: it
        // never "goes on" into the robot.
        let into_robot = move_target(solver.level(), h.pos, own) == r.pos;
        let mine = SoloState::of(state, Agent::Human).and_then(|s| s.next_subgoal(solver)).map(|g| subgoal_cell(solver, h.pos, g));
        if mine == Some(h.pos) && own == Action::Interact {
            // On its item or goal: the Interact is in nobody's way.
            return None;
        }
        if !into_robot && mine.is_some_and(|to| !on_path(solver, h.pos, to, r.pos)) && stood_still(ctx, Agent::Robot, ROBOT_WAITS) {
            // The robot waits off its way: go.
            return None;
        }
        if self.refuge == Some(h.pos) {
            // Backed off: it waits there, rather than take a way around
            // that leads back past the robot it made room for (the two
            // stepped aside and back in step for 180 steps).
            return Some(Action::Wait);
        }
        if let Some(to) = mine.filter(|&to| to != r.pos && on_path(solver, h.pos, to, r.pos))
            && let Some(a) = step_around(solver, h.pos, to, r.pos)
            && let Some(direct) = solver.dist(h.pos, to)
            && around_len(ctx, h.pos, to, r.pos).is_some_and(|d| d <= direct + DETOUR_SLACK)
        {
            return Some(a);
        }
        let robot_to = guessed_cell(solver, state, Agent::Robot)?;
        let (cell, a) = refuge(solver, h.pos, r.pos, robot_to).or_else(|| refuge_beside(solver, h.pos, r.pos, robot_to))?;
        let t = ctx.t();
        if cell != h.pos {
            // Backing off: the yield lasts until it has arrived and waited.
            self.until = self.until.max(t + 1 + WAIT_AT_REFUGE);
            self.refuge = Some(cell);
        } else if mine.is_some_and(|to| on_path(solver, h.pos, to, r.pos)) && !stood_still(ctx, Agent::Robot, 1) {
            // Off the robot's way, with the robot coming along its own: it
            // waits until the robot has passed (a robot that took its
            // waiting as "after you" met it in the passage when its yield
            // ran out), for at most MAX_YIELD steps.
            self.until = self.until.max((t + 2).min(self.started + MAX_YIELD));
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
fn around_len(ctx: &Context, from: Pos, to: Pos, avoid: Pos) -> Option<u32> {
    let level = ctx.solver.level();
    let mut p = from;
    for n in 0..level.cells() as u32 {
        if p == to {
            return Some(n);
        }
        p = move_target(level, p, step_around(ctx.solver, p, to, avoid)?);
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
        if t >= self.until {
            self.refuge = None;
        }
        // Blocked by the robot, or bumped into by it while standing about
        // (a person in the robot's way who waits for it to fetch an item
        // steps aside when it bumps into them).
        let blocks = blocked_within(ctx, Agent::Human, BLOCKED_WINDOW).max(blocked_within(ctx, Agent::Robot, BLOCKED_WINDOW));
        if blocks >= BLOCKED_BEFORE_YIELD {
            if t >= self.until {
                self.started = t;
            }
            self.until = t + YIELD_STEPS;
        }
        if t < self.until
            && let Some(a) = self.yield_step(ctx, own)
        {
            return a;
        }
        self.out_of_the_way(ctx).unwrap_or(own)
    }
}
