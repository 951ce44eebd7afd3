//! What the humans of issue 24 (`hesitant`, `stubborn`, `greedy-unstuck`,
//! `lingering`, `racer`, `farthest`) are made of: how each picks its item,
//! walks to it, and what it does when the robot is in its way. None of them
//! uses the yielding human's rule (`--human-conflict` does not apply to
//! them): each has a habit of its own, as a person not written for this
//! robot would.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::agent::solo::{blocked_last_step, clear_goal, step_around, subgoal_cell, toward};
use crate::agent::{Context, SubGoal};
use crate::human::{HumanKind, SimHuman};
use crate::solver::Solver;
use crate::world::{Action, Agent, ItemId, JointState, Pos, move_target};

/// Which item a human fetches next while its hands are empty.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Choice {
    /// The item nearest to it (walking distance; ties to the lower item).
    Nearest,
    /// The item farthest from it (ties to the lower item).
    Farthest,
    /// The item nearest to the robot: it races the robot for it, and
    /// switches whenever the robot comes nearer to another.
    NearestToRobot,
}

impl Choice {
    /// The item chosen in `state`, `None` with nothing on the floor.
    pub fn item(self, solver: &Solver, state: &JointState) -> Option<ItemId> {
        let h = state.human?;
        let from = match self {
            Choice::NearestToRobot => state.robot.map_or(h.pos, |r| r.pos),
            _ => h.pos,
        };
        let items = solver.level().items.iter().enumerate().filter(|(k, _)| state.floor & (1 << k) != 0);
        let dist = |p: Pos| solver.dist(from, p).unwrap_or(u32::MAX);
        let reachable = items.filter(|(_, it)| solver.dist(h.pos, it.pos).is_some());
        let k = match self {
            Choice::Farthest => reachable.max_by_key(|(k, it)| (dist(it.pos), std::cmp::Reverse(*k))),
            _ => reachable.min_by_key(|(k, it)| (dist(it.pos), *k)),
        };
        k.map(|(k, _)| k as ItemId)
    }

    /// Its sub-goal: deliver what it holds, else the chosen item; `None`
    /// with nothing left to fetch.
    pub fn subgoal(self, solver: &Solver, state: &JointState) -> Option<SubGoal> {
        match state.human?.holding {
            Some(_) => Some(SubGoal::Deliver),
            None => self.item(solver, state).map(SubGoal::Item),
        }
    }
}

/// The human's own next action for its sub-goal, the robot ignored (a
/// shortest-path move in [`Action::ALL`] order, or Interact on the cell);
/// with nothing left to do it steps off the goal and waits.
pub fn walk(solver: &Solver, state: &JointState, goal: Option<SubGoal>) -> Action {
    match (state.human, goal) {
        (Some(h), Some(g)) => toward(solver, &h, state.floor, g),
        _ => clear_goal(solver, state, Agent::Human),
    }
}

/// The human's moves that change its cell if the robot stays where it is.
pub fn free_moves(solver: &Solver, state: &JointState) -> Vec<Action> {
    let Some(h) = state.human else { return Vec::new() };
    let robot = state.robot.map(|r| r.pos);
    Action::MOVES
        .into_iter()
        .filter(|&a| {
            let p = move_target(solver.level(), h.pos, a);
            p != h.pos && Some(p) != robot
        })
        .collect()
}

/// One of [`free_moves`] uniformly, `Wait` when there is none.
pub fn random_free_move(solver: &Solver, state: &JointState, rng: &mut ChaCha8Rng) -> Action {
    let moves = free_moves(solver, state);
    if moves.is_empty() { Action::Wait } else { moves[rng.random_range(0..moves.len())] }
}

/// Another way than straight on: the first move of a shortest way to its
/// sub-goal's cell around the robot's cell, or, when there is none, the
/// free move that takes it farthest from the robot (backing away).
pub fn another_way(solver: &Solver, state: &JointState, goal: Option<SubGoal>) -> Action {
    let (Some(h), Some(r)) = (state.human, state.robot) else { return Action::Wait };
    if let Some(g) = goal {
        let to = subgoal_cell(solver, h.pos, g);
        if to != r.pos
            && let Some(a) = step_around(solver, h.pos, to, r.pos)
        {
            return a;
        }
    }
    let level = solver.level();
    let away = |a: &Action| solver.dist(move_target(level, h.pos, *a), r.pos).unwrap_or(0);
    free_moves(solver, state).into_iter().rev().max_by_key(away).unwrap_or(Action::Wait)
}

/// "Pushing on, then another way": the human repeats a move that the robot
/// stops up to `push` times in a row, then goes [`another_way`] for `away`
/// steps, then pushes on again.
#[derive(Clone, Debug)]
pub struct PushOn {
    push: usize,
    away: usize,
    pushed: usize,
    away_left: usize,
}

impl PushOn {
    pub fn new(push: usize, away: usize) -> PushOn {
        PushOn { push: push.max(1), away: away.max(1), pushed: 0, away_left: 0 }
    }

    /// Its action, given the one its own policy chose (`own`).
    pub fn act(&mut self, ctx: &Context, goal: Option<SubGoal>, own: Action) -> Action {
        if ctx.t() == 0 {
            (self.pushed, self.away_left) = (0, 0);
        }
        self.pushed = if blocked_last_step(ctx, Agent::Human) { self.pushed + 1 } else { 0 };
        if self.pushed >= self.push {
            self.pushed = 0;
            self.away_left = self.away;
        }
        if self.away_left > 0 {
            self.away_left -= 1;
            return another_way(ctx.solver, ctx.state(), goal);
        }
        own
    }
}

/// A human that walks to its [`Choice`] of item and pushes on
/// ([`PushOn`]): `stubborn`, `racer` and `farthest` are this with their
/// own choice and counts.
pub struct Walker {
    kind: HumanKind,
    choice: Choice,
    /// Keeps its item until it holds it or the item is gone (else it
    /// chooses again every step).
    keep: bool,
    target: Option<ItemId>,
    push_on: PushOn,
}

impl Walker {
    pub fn new(kind: HumanKind, choice: Choice, keep: bool, push_on: PushOn) -> Walker {
        Walker { kind, choice, keep, target: None, push_on }
    }
}

impl SimHuman for Walker {
    fn kind(&self) -> HumanKind {
        self.kind
    }

    fn act(&mut self, ctx: &Context) -> Action {
        let state = ctx.state();
        let kept = self.target.filter(|k| self.keep && ctx.t() > 0 && state.floor & (1 << k) != 0);
        let goal = match state.human.and_then(|h| h.holding) {
            Some(_) => {
                self.target = None;
                Some(SubGoal::Deliver)
            }
            None => {
                self.target = kept.or_else(|| self.choice.item(ctx.solver, state));
                self.target.map(SubGoal::Item)
            }
        };
        let own = walk(ctx.solver, state, goal);
        self.push_on.act(ctx, goal, own)
    }
}

#[cfg(test)]
pub mod testing {
    //! Playing a simulated human against a scripted robot, for the
    //! behaviour tests of the humans.

    use std::collections::BTreeMap;
    use std::sync::Arc;

    use crate::agent::Context;
    use crate::human::SimHuman;
    use crate::level::Level;
    use crate::solver::Solver;
    use crate::world::{Action, JointAction, JointState, step};

    pub fn solver(map: &str) -> Arc<Solver> {
        Arc::new(Solver::new(&Level::from_map("t", "", 200, map, BTreeMap::new()).unwrap()))
    }

    /// The states and actions of `steps` steps (fewer once every item is
    /// delivered), the robot playing `robot(t, state)`.
    pub fn play(
        solver: &Solver,
        human: &mut dyn SimHuman,
        start: JointState,
        steps: usize,
        robot: impl Fn(usize, &JointState) -> Action,
    ) -> (Vec<JointState>, Vec<JointAction>) {
        let level = solver.level();
        let (mut states, mut actions) = (vec![start], Vec::new());
        while actions.len() < steps && !states.last().unwrap().is_done(level) {
            let ctx = Context { solver, states: &states, actions: &actions };
            let h = human.act(&ctx);
            let s = *states.last().unwrap();
            let ja = JointAction::new(robot(actions.len(), &s), h);
            states.push(step(level, &s, ja));
            actions.push(ja);
        }
        (states, actions)
    }

    /// The start state of the level without the robot.
    pub fn alone(solver: &Solver) -> JointState {
        let mut s = JointState::start(solver.level());
        s.robot = None;
        s
    }
}

#[cfg(test)]
mod tests {
    use super::testing::*;
    use super::*;

    #[test]
    fn the_choices_pick_the_nearest_the_farthest_and_the_robots_nearest() {
        // c at distance 4 from H, l at 2, m at 6; the robot stands by m.
        let solver = solver("c...H.l\n.......\nm.R...G\n");
        let s = JointState::start(solver.level());
        let name = |k: Option<ItemId>| k.map(|k| solver.level().items[k as usize].pos);
        let at = |x, y| Some(Pos::new(x, y));
        assert_eq!(name(Choice::Nearest.item(&solver, &s)), at(6, 0));
        assert_eq!(name(Choice::Farthest.item(&solver, &s)), at(0, 2));
        assert_eq!(name(Choice::NearestToRobot.item(&solver, &s)), at(0, 2));
    }

    #[test]
    fn another_way_goes_round_the_robot_or_backs_away_in_a_corridor() {
        let room = solver("c....\n.....\n..H..\n..R..\nG....\n");
        let mut s = JointState::start(room.level());
        s.human.as_mut().unwrap().holding = Some(0);
        s.floor = 0;
        let a = another_way(&room, &s, Some(SubGoal::Deliver));
        let to = move_target(room.level(), s.human.unwrap().pos, a);
        assert!(Action::MOVES.contains(&a) && to != s.robot.unwrap().pos, "{a:?}");
        // The goal lies past the robot in a corridor: no way round, it
        // backs away.
        let corridor = solver("c.H...G\n######R\n");
        let mut s = JointState::start(corridor.level());
        s.robot.as_mut().unwrap().pos = Pos::new(3, 0);
        s.human.as_mut().unwrap().holding = Some(0);
        s.floor = 0;
        assert_eq!(another_way(&corridor, &s, Some(SubGoal::Deliver)), Action::Left);
    }
}
