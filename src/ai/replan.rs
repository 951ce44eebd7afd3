//! `replan`: the Replanning Agent (thesis 5.4.3).
//!
//! Each step it predicts the partner's next action as the first action of
//! the partner's solo-optimal plan from the current state (greedy descent on
//! the exact solo cost table), plays that prediction against each of its own
//! actions, and takes the action that leaves its own solo cost-to-go
//! lowest. Among equally good actions it takes the one on the most
//! solo-optimal paths over the next steps ([`PathCounter`]: the
//! least-commitment fix of 5.4.3.B), then one that does not stop the
//! partner's predicted move, then the first in [`Action::ALL`] order.
//!
//! Right after a collision (either agent walked into the other) it expects
//! the partner to repeat its last action, and gives way: first not stopping
//! that move, then actually moving, then its cost. Without this, a partner
//! who never gives way (the `greedy` human) and this agent could bump into
//! each other until `max_steps`. Going straight back to the cell it just
//! left ranks below other equally good actions, so that giving way does
//! not oscillate. A partner who stands still in its way is walked around
//! ([`Detour`]).

use crate::agent::Context;
use crate::agent::solo::{Detour, PathCounter, SoloState, appraise, collided_last_step, greedy, heading, last_action};
use crate::ai::{AiModel, Decision, Explanation, ModelKind};
use crate::world::{Action, Agent};

/// Actions in the order an agent with nothing to do prefers them.
pub const IDLE_ORDER: [Action; 6] = [Action::Wait, Action::Up, Action::Down, Action::Left, Action::Right, Action::Interact];

pub struct Replanning {
    me: Agent,
    counter: PathCounter,
    detour: Option<Detour>,
}

impl Replanning {
    pub fn new(me: Agent) -> Replanning {
        Replanning { me, counter: PathCounter::default(), detour: None }
    }

    pub fn decide(&mut self, ctx: &Context) -> Decision {
        let solver = ctx.solver;
        let state = ctx.state();
        if state.agent(self.me).is_none() {
            return Decision { action: Action::Wait, explanation: Explanation::default() };
        }
        let partner = SoloState::of(state, self.me.other());
        let heading_for = SoloState::of(state, self.me).and_then(|m| m.next_subgoal(solver));
        if let Some(action) = Detour::follow(&mut self.detour, ctx, self.me, heading_for) {
            let explanation = Explanation { target: heading_for, ..Explanation::default() };
            return Decision { action, explanation };
        }
        let stuck = collided_last_step(ctx);
        let predicted = partner.map(|_| {
            let repeat = last_action(ctx, self.me.other()).filter(|_| stuck);
            repeat.unwrap_or_else(|| greedy(solver, state, self.me.other()))
        });
        let other = predicted.unwrap_or(Action::Wait);
        let done = SoloState::of(state, self.me).is_some_and(|m| m.cost(solver) == 0);
        // With nothing left to do, standing still is the first choice.
        let order = if done { IDLE_ORDER } else { Action::ALL };
        let mut best: Option<([f64; 5], Action, bool)> = None;
        for a in order {
            let ap = appraise(ctx, self.me, a, other);
            let mine = SoloState::of(&ap.next, self.me).expect("present agents stay");
            let cost = mine.cost(solver) as f64;
            let paths = self.counter.count(solver, mine);
            let (stops, unchanged, back) = (ap.stops as u8 as f64, ap.unchanged as u8 as f64, ap.back as u8 as f64);
            // Lower is better; paths negated so that more paths rank first.
            let key = if stuck { [stops, unchanged, cost, back, -paths] } else { [cost, -paths, back, stops, 0.0] };
            if best.as_ref().is_none_or(|(k, _, _)| key < *k) {
                best = Some((key, a, ap.unchanged));
            }
        }
        let mut action = best.map_or(Action::Wait, |(_, a, _)| a);
        if !done && best.is_some_and(|(_, _, unchanged)| unchanged) {
            // Nothing it can do changes anything: the partner stands in its way.
            if let Some((d, a)) = Detour::around(ctx, self.me, other, heading_for) {
                self.detour = Some(d);
                action = a;
            }
        }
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
