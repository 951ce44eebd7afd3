//! `replan`: the Replanning Agent (thesis 5.4.3).
//!
//! Each step it predicts the partner's next action by least commitment
//! (5.4.3.B): a distribution over the first actions of all the partner's
//! solo-optimal plans from the current state, each weighted by the number of
//! optimal paths it starts ([`PathCounter`]). It plays each of its own
//! actions against that distribution and takes the one that leaves its own
//! expected solo cost-to-go lowest. With `--replan-prediction first-plan`
//! the prediction is, as before, the first action of the first solo-optimal
//! plan (greedy descent on the exact solo cost table), with probability 1. Among equally good actions it takes the one on the most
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
use serde::{Deserialize, Serialize};

use crate::agent::solo::{Detour, PathCounter, SoloState, appraise, clear_goal, collided_last_step, greedy, heading, last_action};
use crate::ai::{AiModel, Decision, Explanation, ModelKind};
use crate::world::{Action, Agent};

/// How `replan` predicts its partner's next action.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ReplanPrediction {
    /// The first actions of all the partner's solo-optimal plans, weighted
    /// by the optimal paths each starts (thesis 5.4.3.B).
    #[default]
    LeastCommitment,
    /// The first action of the first solo-optimal plan found (5.4.3.A).
    FirstPlan,
}

/// Actions in the order an agent with nothing to do prefers them.
pub const IDLE_ORDER: [Action; 6] = [Action::Wait, Action::Up, Action::Down, Action::Left, Action::Right, Action::Interact];

pub struct Replanning {
    me: Agent,
    prediction: ReplanPrediction,
    counter: PathCounter,
    detour: Option<Detour>,
}

impl Replanning {
    pub fn new(me: Agent, prediction: ReplanPrediction) -> Replanning {
        Replanning { me, prediction, counter: PathCounter::default(), detour: None }
    }

    /// The partner's next action as a distribution (probabilities summing
    /// to 1, in [`Action::ALL`] order).
    pub fn predict(&mut self, ctx: &Context, stuck: bool) -> Vec<(Action, f64)> {
        let (solver, state, other) = (ctx.solver, ctx.state(), self.me.other());
        if let Some(repeat) = last_action(ctx, other).filter(|_| stuck) {
            return vec![(repeat, 1.0)];
        }
        let partner = SoloState::of(state, other).filter(|p| p.cost(solver) > 0);
        match (self.prediction, partner) {
            (ReplanPrediction::LeastCommitment, Some(p)) => {
                let weighted: Vec<(Action, f64)> =
                    p.optimal_actions(solver).map(|a| (a, self.counter.count(solver, p.step(solver, a)))).collect();
                let total: f64 = weighted.iter().map(|(_, w)| w).sum();
                weighted.into_iter().map(|(a, w)| (a, w / total)).collect()
            }
            (ReplanPrediction::LeastCommitment, None) => vec![(clear_goal(solver, state, other), 1.0)],
            (ReplanPrediction::FirstPlan, _) => vec![(greedy(solver, state, other), 1.0)],
        }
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
        let distribution = if partner.is_some() { self.predict(ctx, stuck) } else { vec![(Action::Wait, 1.0)] };
        // The most likely action, the first of equals: what the step records.
        let (other, _) = distribution.iter().fold((Action::Wait, 0.0), |best, &(a, p)| if p > best.1 { (a, p) } else { best });
        let predicted = partner.map(|_| other);
        let done = SoloState::of(state, self.me).is_some_and(|m| m.cost(solver) == 0);
        // With nothing left to do, standing still is the first choice.
        let order = if done { IDLE_ORDER } else { Action::ALL };
        let mut best: Option<([f64; 5], Action, bool)> = None;
        for a in order {
            // Each figure is its expectation over the predicted actions.
            let (mut cost, mut paths, mut stops, mut back, mut unchanged) = (0.0, 0.0, 0.0, 0.0, true);
            for &(h, p) in &distribution {
                let ap = appraise(ctx, self.me, a, h);
                let mine = SoloState::of(&ap.next, self.me).expect("present agents stay");
                cost += p * mine.cost(solver) as f64;
                paths += p * self.counter.count(solver, mine);
                stops += p * ap.stops as u8 as f64;
                back += p * ap.back as u8 as f64;
                unchanged &= ap.unchanged;
            }
            let unchanged_f = unchanged as u8 as f64;
            // Lower is better; paths negated so that more paths rank first.
            let key = if stuck { [stops, unchanged_f, cost, back, -paths] } else { [cost, -paths, back, stops, 0.0] };
            if best.as_ref().is_none_or(|(k, _, _)| key < *k) {
                best = Some((key, a, unchanged));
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
