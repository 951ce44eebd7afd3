//! `joint`: the Best Shared-Reward Agent (thesis 5.4.5), with the exact joint
//! value in place of the thesis's hard-coded one.
//!
//! It computes an exact joint-optimal plan ([`Solver::plan_from`]) and plays
//! its own side of it. It keeps following the plan while the state is the
//! one the plan expects, i.e. while the partner's actions match the plan (a
//! different action with the same effect, such as walking into a wall
//! instead of waiting, counts as matching); otherwise it replans from the
//! actual state. So a partner who plays the plan of `cobot solve` gets
//! C = 1.
//!
//! A partner who leaves the plan by walking into this agent would meet the
//! same replan, and the same collision, forever. So right after such a
//! collision it answers the partner repeating its last action instead: the
//! action with the lowest 1 + T*(next state), ties to the one that does not
//! stop the partner, then [`Action::ALL`] order. It replans the step after.
//!
//! The same type plays the `joint` simulated human (the ideal partner).

use crate::ai::solo::{blocks, collided_last_step, joint};
use crate::ai::{AiModel, Context, Decision, Explanation, ModelKind, SubGoal};
use crate::solver::Solver;
use crate::world::{Action, Agent, Event, JointAction, JointState, step, step_events};

pub struct JointFollower {
    me: Agent,
    plan: Vec<JointAction>,
    /// `states[i]` is the state the plan expects before `plan[i]`; one more
    /// than the plan's steps.
    states: Vec<JointState>,
    /// Each agent's next sub-goal along the plan, per step.
    next_goal: [Vec<Option<SubGoal>>; 2],
    cursor: usize,
}

impl JointFollower {
    pub fn new(me: Agent) -> JointFollower {
        JointFollower { me, plan: Vec::new(), states: Vec::new(), next_goal: [Vec::new(), Vec::new()], cursor: 0 }
    }

    fn replan(&mut self, solver: &Solver, state: &JointState) {
        self.plan = solver.plan_from(state).steps;
        self.states = vec![*state];
        let mut events = Vec::with_capacity(self.plan.len());
        for ja in &self.plan {
            let (next, ev) = step_events(solver.level(), self.states.last().expect("non-empty"), *ja);
            self.states.push(next);
            events.push(ev);
        }
        for agent in Agent::BOTH {
            let mut goals = vec![None; self.plan.len() + 1];
            for i in (0..self.plan.len()).rev() {
                goals[i] = events[i]
                    .iter()
                    .find_map(|e| match *e {
                        Event::PickedUp { agent: a, item } if a == agent => Some(SubGoal::Item(item)),
                        Event::Delivered { agent: a, .. } if a == agent => Some(SubGoal::Deliver),
                        _ => None,
                    })
                    .or(goals[i + 1]);
            }
            self.next_goal[agent.index()] = goals;
        }
        self.cursor = 0;
    }

    /// After a collision off the plan: the best reply to the partner
    /// repeating its last action.
    fn answer_stall(&self, ctx: &Context) -> Action {
        let solver = ctx.solver;
        let state = ctx.state();
        let other = ctx.actions[ctx.t() - 1].of(self.me.other());
        let mut best: Option<((u32, bool), Action)> = None;
        for a in Action::ALL {
            let next = step(solver.level(), state, joint(self.me, a, other));
            let key = (1 + solver.plan_from(&next).cost(), blocks(solver, state, self.me, a, other));
            if best.is_none_or(|(k, _)| key < k) {
                best = Some((key, a));
            }
        }
        best.map_or(Action::Wait, |(_, a)| a)
    }

    pub fn decide(&mut self, ctx: &Context) -> Decision {
        let solver = ctx.solver;
        let state = ctx.state();
        if state.agent(self.me).is_none() {
            return Decision { action: Action::Wait, explanation: Explanation::default() };
        }
        let on_plan = self.states.get(self.cursor) == Some(state);
        if !on_plan {
            let stalled = !self.states.is_empty() && state.agent(self.me.other()).is_some() && collided_last_step(ctx);
            if stalled {
                let action = self.answer_stall(ctx);
                // Replan at the next step, whatever the partner does.
                self.states.clear();
                self.plan.clear();
                return Decision { action, explanation: Explanation::default() };
            }
            self.replan(solver, state);
        }
        let i = self.cursor;
        let Some(ja) = self.plan.get(i).copied() else {
            return Decision { action: Action::Wait, explanation: Explanation::default() };
        };
        self.cursor += 1;
        let other = self.me.other();
        let explanation = Explanation {
            predicted_action: state.agent(other).map(|_| ja.of(other)),
            predicted_goal: state.agent(other).and_then(|_| self.next_goal[other.index()][i]),
            target: self.next_goal[self.me.index()][i],
            ..Explanation::default()
        };
        Decision { action: ja.of(self.me), explanation }
    }
}

impl AiModel for JointFollower {
    fn kind(&self) -> ModelKind {
        ModelKind::Joint
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        JointFollower::decide(self, ctx)
    }
}
