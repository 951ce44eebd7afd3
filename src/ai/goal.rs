//! `goal`: the Goal-Predicting Agent (thesis 5.4.4).
//!
//! The sub-goals are the items. One strategy, *longest task first*, assigns
//! them: an item's task length is the walk from its cell to the nearest goal
//! (ties: lower item id first). An agent with empty hands and no sub-goal
//! takes the longest unassigned item; when both are free at once, the
//! longest goes to the agent nearer to it (ties: the robot) and the next to
//! the other. An agent holding an item has the sub-goal Deliver.
//!
//! The agent assumes its partner follows the same strategy. When the
//! partner's last move took it farther (shortest-path distance) from its
//! predicted item, the prediction is redone from that move: the item the
//! move brought it closer to, the nearest first (then longest task first).
//! If that is the agent's own item, the nearer of the two keeps it (ties:
//! the robot) and the other takes the next by the strategy. A move made
//! just after a collision is taken as giving way, not as a change of mind.
//!
//! The same type plays the `goal` simulated human (the collaborating user
//! of 5.4.4): then it walks straight for its sub-goal and never gives way.
//! As the robot it plays its walk against the partner's predicted move;
//! right after a collision it expects the partner to repeat its last action
//! and gives way first (as `replan` does), and it walks around a partner
//! who stands still in its way ([`Detour`]). With no sub-goal left, an
//! agent steps off the goal cell and waits.

use crate::agent::solo::{Detour, appraise, clear_goal, collided_last_step, last_action, subgoal_cost, toward, was_blocked};
use crate::agent::{Context, SubGoal};
use crate::ai::replan::IDLE_ORDER;
use crate::ai::{AiModel, Decision, Explanation, ModelKind};
use crate::solver::Solver;
use crate::world::{Action, Agent, ItemId, ItemSet, JointState};

pub struct GoalPredicting {
    me: Agent,
    /// Plays the partner's predicted move against its own and gives way
    /// after collisions (the robot); the simulated human does not.
    considerate: bool,
    mine: Option<SubGoal>,
    theirs: Option<SubGoal>,
    detour: Option<Detour>,
}

/// Floor items by the strategy: longest task first, then lower id.
fn by_strategy(solver: &Solver, items: ItemSet) -> Vec<ItemId> {
    let level = solver.level();
    let mut v: Vec<ItemId> = (0..level.n_items() as ItemId).filter(|k| items & (1 << k) != 0).collect();
    v.sort_by_key(|&k| (std::cmp::Reverse(solver.goal_dist(level.items[k as usize].pos).unwrap_or(0)), k));
    v
}

fn item_of(g: Option<SubGoal>) -> ItemSet {
    match g {
        Some(SubGoal::Item(k)) => 1 << k,
        _ => 0,
    }
}

impl GoalPredicting {
    pub fn new(me: Agent, considerate: bool) -> GoalPredicting {
        GoalPredicting { me, considerate, mine: None, theirs: None, detour: None }
    }

    /// Keeps a sub-goal that still makes sense for an agent in `state`.
    fn still_valid(state: &JointState, agent: Agent, g: Option<SubGoal>) -> Option<SubGoal> {
        let a = state.agent(agent)?;
        if a.holding.is_some() {
            return Some(SubGoal::Deliver);
        }
        match g {
            Some(SubGoal::Item(k)) if state.floor & (1 << k) != 0 => g,
            _ => None,
        }
    }

    /// The partner's sub-goal re-predicted from its last move.
    fn repredict(&self, ctx: &Context) -> Option<SubGoal> {
        let t = ctx.t();
        let other = self.me.other();
        let solver = ctx.solver;
        let (before, now) = (ctx.states[t - 1].agent(other)?, ctx.state().agent(other)?);
        let level = solver.level();
        let d = |p, k: ItemId| solver.dist(p, level.items[k as usize].pos).unwrap_or(u32::MAX);
        by_strategy(solver, ctx.state().floor)
            .into_iter()
            .filter(|&k| d(now.pos, k) < d(before.pos, k))
            .min_by_key(|&k| d(now.pos, k))
            .map(SubGoal::Item)
    }

    /// Brings both sub-goals up to date with the step just played.
    fn observe(&mut self, ctx: &Context) {
        let state = ctx.state();
        let other = self.me.other();
        let t = ctx.t();
        self.mine = Self::still_valid(state, self.me, self.mine);
        self.theirs = Self::still_valid(state, other, self.theirs);
        if let Some(SubGoal::Item(k)) = self.theirs
            && t > 0
            && !(t >= 2 && (was_blocked(ctx, Agent::Robot, t - 2) || was_blocked(ctx, Agent::Human, t - 2)))
            && let (Some(before), Some(now)) = (ctx.states[t - 1].agent(other), state.agent(other))
        {
            let item = ctx.solver.level().items[k as usize].pos;
            let (d0, d1) = (ctx.solver.dist(before.pos, item), ctx.solver.dist(now.pos, item));
            if d1 > d0 {
                self.theirs = self.repredict(ctx);
            }
        }
        if let Some(SubGoal::Item(k)) = self.mine
            && self.theirs == self.mine
        {
            // Both after one item: the nearer keeps it (ties: the robot).
            let cell = ctx.solver.level().items[k as usize].pos;
            let d = |agent: Agent| state.agent(agent).and_then(|a| ctx.solver.dist(a.pos, cell)).unwrap_or(u32::MAX);
            let (mine, theirs) = (d(self.me), d(other));
            if theirs < mine || (theirs == mine && other == Agent::Robot) {
                self.mine = None;
            } else {
                self.theirs = None;
            }
        }
        self.assign(ctx.solver, state);
    }

    /// Gives free agents their sub-goals by the strategy.
    fn assign(&mut self, solver: &Solver, state: &JointState) {
        let free = |agent: Agent, g: Option<SubGoal>| state.agent(agent).is_some_and(|a| a.holding.is_none()) && g.is_none();
        let me_free = free(self.me, self.mine);
        let other_free = free(self.me.other(), self.theirs);
        let open = by_strategy(solver, state.floor & !item_of(self.mine) & !item_of(self.theirs));
        match (me_free, other_free) {
            (true, true) => {
                let Some(&first) = open.first() else { return };
                let cell = solver.level().items[first as usize].pos;
                let d = |agent: Agent| state.agent(agent).and_then(|a| solver.dist(a.pos, cell)).unwrap_or(u32::MAX);
                let nearer = if d(Agent::Robot) <= d(Agent::Human) { Agent::Robot } else { Agent::Human };
                let second = open.get(1).map(|&k| SubGoal::Item(k));
                if nearer == self.me {
                    (self.mine, self.theirs) = (Some(SubGoal::Item(first)), second);
                } else {
                    (self.mine, self.theirs) = (second, Some(SubGoal::Item(first)));
                }
            }
            (true, false) => self.mine = open.first().map(|&k| SubGoal::Item(k)),
            (false, true) => self.theirs = open.first().map(|&k| SubGoal::Item(k)),
            (false, false) => {}
        }
    }

    pub fn decide(&mut self, ctx: &Context) -> Decision {
        let solver = ctx.solver;
        let state = ctx.state();
        let Some(me) = state.agent(self.me).copied() else {
            return Decision { action: Action::Wait, explanation: Explanation::default() };
        };
        self.observe(ctx);
        let partner = state.agent(self.me.other()).copied();
        let stuck = collided_last_step(ctx);
        let predicted = partner.map(|o| match last_action(ctx, self.me.other()).filter(|_| stuck && self.considerate) {
            Some(repeat) => repeat,
            None => self.theirs.map_or_else(|| clear_goal(solver, state, self.me.other()), |g| toward(solver, &o, state.floor, g)),
        });
        let detour = if self.considerate { Detour::follow(&mut self.detour, ctx, self.me, self.mine) } else { None };
        let action = if let Some(a) = detour {
            a
        } else if !self.considerate {
            self.mine.map_or_else(|| clear_goal(solver, state, self.me), |g| toward(solver, &me, state.floor, g))
        } else {
            let other = predicted.unwrap_or(Action::Wait);
            let order: &[Action] = if self.mine.is_none() { &IDLE_ORDER[..5] } else { &Action::ALL };
            let mut best: Option<([u32; 4], Action, bool)> = None;
            for &a in order {
                let ap = appraise(ctx, self.me, a, other);
                let mine = ap.next.agent(self.me).expect("present agents stay");
                let cost = self.mine.map_or(0, |g| subgoal_cost(solver, mine, g));
                let (stops, unchanged, back) = (ap.stops as u32, ap.unchanged as u32, ap.back as u32);
                let key = if stuck { [stops, unchanged, cost, back] } else { [cost, back, stops, 0] };
                if best.is_none_or(|(k, _, _)| key < k) {
                    best = Some((key, a, ap.unchanged));
                }
            }
            match best {
                // Nothing it can do changes anything: the partner stands in its way.
                Some((_, _, true)) if self.mine.is_some_and(|g| subgoal_cost(solver, &me, g) > 0) => {
                    match Detour::around(ctx, self.me, other, self.mine) {
                        Some((d, a)) => {
                            self.detour = Some(d);
                            a
                        }
                        None => best.map_or(Action::Wait, |(_, a, _)| a),
                    }
                }
                _ => best.map_or(Action::Wait, |(_, a, _)| a),
            }
        };
        let explanation =
            Explanation { predicted_action: predicted, predicted_goal: self.theirs, target: self.mine, ..Explanation::default() };
        Decision { action, explanation }
    }
}

impl AiModel for GoalPredicting {
    fn kind(&self) -> ModelKind {
        ModelKind::Goal
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        GoalPredicting::decide(self, ctx)
    }
}
