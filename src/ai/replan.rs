//! `replan`: the Replanning Agent (thesis 5.4.3).
//!
//! Each step it predicts the partner's next action as the first action of
//! the partner's solo-optimal plan from the current state (greedy descent on
//! the exact solo cost table), plays that prediction against each of its own
//! actions, and takes the action that leaves its own solo cost-to-go
//! lowest. Among equally good actions it takes the one on the most
//! solo-optimal paths (the least-commitment fix of 5.4.3.B), then one that
//! does not stop the partner's predicted move, then the first in
//! [`Action::ALL`] order.
//!
//! Right after a collision it gives way first: not stopping the partner's
//! predicted move ranks above its own cost. Without this, a partner who
//! never gives way (the `greedy` human) and this agent could bump into each
//! other until `max_steps`.

use crate::ai::solo::{PathCounter, SoloState, blocks, collided_last_step, heading, joint};
use crate::ai::{AiModel, Context, Decision, Explanation, ModelKind};
use crate::world::{Action, Agent, step};

/// Actions in the order an agent with nothing to do prefers them.
pub const IDLE_ORDER: [Action; 6] = [Action::Wait, Action::Up, Action::Down, Action::Left, Action::Right, Action::Interact];

pub struct Replanning {
    me: Agent,
    counter: PathCounter,
}

impl Replanning {
    pub fn new(me: Agent) -> Replanning {
        Replanning { me, counter: PathCounter::default() }
    }

    pub fn decide(&mut self, ctx: &Context) -> Decision {
        let solver = ctx.solver;
        let state = ctx.state();
        if state.agent(self.me).is_none() {
            return Decision { action: Action::Wait, explanation: Explanation::default() };
        }
        let partner = SoloState::of(state, self.me.other());
        let predicted = partner.map(|p| p.greedy_action(solver));
        let other = predicted.unwrap_or(Action::Wait);
        let give_way = collided_last_step(ctx);
        let done = SoloState::of(state, self.me).is_some_and(|m| m.cost(solver) == 0);
        // With nothing left to do, standing still is the first choice.
        let order = if done { IDLE_ORDER } else { Action::ALL };
        let mut best: Option<((u32, u32, f64, bool), Action)> = None;
        for a in order {
            let next = step(solver.level(), state, joint(self.me, a, other));
            let mine = SoloState::of(&next, self.me).expect("present agents stay");
            let cost = mine.cost(solver);
            let stops = blocks(solver, state, self.me, a, other);
            let paths = self.counter.count(solver, mine);
            // Lower is better; paths negated so that more paths rank first.
            let key = if give_way { (stops as u32, cost, -paths, false) } else { (cost, 0, -paths, stops) };
            if best.as_ref().is_none_or(|(k, _)| key.partial_cmp(k) == Some(std::cmp::Ordering::Less)) {
                best = Some((key, a));
            }
        }
        let action = best.map_or(Action::Wait, |(_, a)| a);
        let explanation = Explanation {
            predicted_action: predicted,
            predicted_goal: partner.and_then(|p| p.next_subgoal(solver)),
            target: heading(solver, state, self.me, action, other),
            ..Explanation::default()
        };
        Decision { action, explanation }
    }
}

impl AiModel for Replanning {
    fn kind(&self) -> ModelKind {
        ModelKind::Replan
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        Replanning::decide(self, ctx)
    }
}
