//! `static`: the Single Agent and Simple Multi-Agent models as the thesis
//! writes them (5.4.1, 5.4.2): at its first decision the agent makes a
//! solo-optimal plan ([`SoloState::greedy_plan`], the cost of
//! [`Solver::solo_plan_from`]) and plays that sequence of actions, one per
//! step, without looking at its partner; when it is played out, it waits.
//! Alone it plays exactly a solo-optimal plan. With a partner a move may be
//! blocked (under `collisions = "block"`) or an item may be gone: the plan
//! goes on regardless, as "two agents acting alone" do.
//!
//! `static-skip` is our variant, kept under its own name ([`SkippingPlan`]):
//! the plan is kept as its legs (pick up item k, deliver it at goal g), each
//! walked along a shortest path; a blocked move is retried (the same state
//! gives the same move); when the item of the next pick-up is no longer on
//! the floor (the partner took it), that pick-up and its delivery are
//! skipped, and with them the moves to the item. When its plan is done it
//! steps off the goal cell if it stands on one and waits.

use crate::agent::solo::{SoloState, clear_goal};
use crate::agent::{Context, SubGoal};
use crate::ai::{AiModel, Decision, Explanation, ModelKind};
use crate::solver::Solver;
use crate::world::{Action, Agent, ItemId, Pos};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Leg {
    Pick(ItemId),
    Deliver(Pos),
}

/// A plan made once, alone, and played action by action.
pub struct StaticPlan {
    me: Agent,
    /// The timestep of the first decision and the plan made then.
    plan: Option<(usize, Vec<Action>)>,
}

impl StaticPlan {
    pub fn new(me: Agent) -> StaticPlan {
        StaticPlan { me, plan: None }
    }

    pub fn decide(&mut self, ctx: &Context) -> Decision {
        let Some(me) = SoloState::of(ctx.state(), self.me) else {
            return Decision { action: Action::Wait, explanation: Explanation::default() };
        };
        let (t0, plan) = self.plan.get_or_insert_with(|| (ctx.t(), me.greedy_plan(ctx.solver)));
        let rest = &plan[(ctx.t() - *t0).min(plan.len())..];
        let action = rest.first().copied().unwrap_or(Action::Wait);
        Decision { action, explanation: Explanation { target: target_of(ctx, me, rest), ..Explanation::default() } }
    }
}

/// The sub-goal of the first Interact of `rest` played from `me`: what the
/// plan is on.
fn target_of(ctx: &Context, me: SoloState, rest: &[Action]) -> Option<SubGoal> {
    let mut s = me;
    for &a in rest {
        if a == Action::Interact {
            return Some(match s.agent.holding {
                Some(_) => SubGoal::Deliver,
                None => SubGoal::Item(ctx.solver.level().item_at(s.agent.pos)?),
            });
        }
        s = s.step(ctx.solver, a);
    }
    None
}

impl AiModel for StaticPlan {
    fn kind(&self) -> ModelKind {
        ModelKind::Static
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        StaticPlan::decide(self, ctx)
    }
}

/// `static-skip`: a plan made once, alone, followed leg by leg, skipping
/// the items the partner took.
pub struct SkippingPlan {
    me: Agent,
    legs: Option<Vec<Leg>>,
    cursor: usize,
}

impl SkippingPlan {
    pub fn new(me: Agent) -> SkippingPlan {
        SkippingPlan { me, legs: None, cursor: 0 }
    }

    /// The legs of a solo-optimal plan from `s`.
    fn plan(solver: &Solver, s: SoloState) -> Vec<Leg> {
        let mut legs = Vec::new();
        let mut cur = s;
        for a in s.greedy_plan(solver) {
            let next = cur.step(solver, a);
            match (cur.agent.holding, next.agent.holding) {
                (None, Some(k)) => legs.push(Leg::Pick(k)),
                // A model built mid-episode may start holding an item: its
                // first leg is then this delivery.
                (Some(_), None) => legs.push(Leg::Deliver(cur.agent.pos)),
                _ => {}
            }
            cur = next;
        }
        legs
    }

    pub fn decide(&mut self, ctx: &Context) -> Decision {
        let solver = ctx.solver;
        let state = ctx.state();
        let Some(me) = SoloState::of(state, self.me) else {
            return Decision { action: Action::Wait, explanation: Explanation::default() };
        };
        let legs = self.legs.get_or_insert_with(|| SkippingPlan::plan(solver, me));
        // Pass the legs that are done or whose item is gone.
        while let Some(&leg) = legs.get(self.cursor) {
            match leg {
                Leg::Pick(k) if me.agent.holding == Some(k) => self.cursor += 1,
                Leg::Pick(k) if state.floor & (1 << k) == 0 => {
                    self.cursor += 1;
                    if matches!(legs.get(self.cursor), Some(Leg::Deliver(_))) {
                        self.cursor += 1;
                    }
                }
                Leg::Deliver(_) if me.agent.holding.is_none() => self.cursor += 1,
                _ => break,
            }
        }
        let (cell, target) = match legs.get(self.cursor) {
            None => return Decision { action: clear_goal(solver, state, self.me), explanation: Explanation::default() },
            Some(&Leg::Pick(k)) => (solver.level().items[k as usize].pos, SubGoal::Item(k)),
            Some(&Leg::Deliver(g)) => (g, SubGoal::Deliver),
        };
        let action = if me.agent.pos == cell {
            Action::Interact
        } else {
            let d = solver.dist(me.agent.pos, cell).unwrap_or(u32::MAX);
            Action::MOVES
                .into_iter()
                .find(|&a| {
                    let p = crate::world::move_target(solver.level(), me.agent.pos, a);
                    solver.dist(p, cell).is_some_and(|e| e + 1 == d)
                })
                .unwrap_or(Action::Wait)
        };
        Decision { action, explanation: Explanation { target: Some(target), ..Explanation::default() } }
    }
}

impl AiModel for SkippingPlan {
    fn kind(&self) -> ModelKind {
        ModelKind::StaticSkip
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        SkippingPlan::decide(self, ctx)
    }
}
