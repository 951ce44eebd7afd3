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
//! collision it answers the partner repeating its last action instead, and
//! gives way as `replan` does: first an action that does not stop that
//! move, then one that changes its own state, then the lowest
//! 1 + T*(next state), then [`Action::ALL`] order. It replans the step
//! after. A partner who stands still in its way (a finished human waits)
//! is walked around ([`Detour`]), then it replans. Back in a state it has
//! already seen off the plan (it and an adapting partner keep swapping
//! sub-goals), it walks on toward its own sub-goal for a step.
//!
//! The same type plays the `joint` simulated human (the ideal partner). It
//! gives way only to a robot that walked into it with the action it played
//! the step before (a plan follower pushing on); an adaptive robot, which
//! changes its action after a collision, gives way first.

use crate::agent::solo::{Detour, SoloState, appraise, collided_last_step, subgoal_cost, toward};
use crate::agent::{Context, SubGoal};
use crate::ai::{AiModel, Decision, Explanation, ModelKind};
use crate::solver::Solver;
use crate::world::{Action, Agent, AgentState, Event, JointAction, JointState, step, step_events};

pub struct JointFollower {
    me: Agent,
    plan: Vec<JointAction>,
    /// `states[i]` is the state the plan expects before `plan[i]`; one more
    /// than the plan's steps.
    states: Vec<JointState>,
    /// Each agent's next sub-goal along the plan, per step.
    next_goal: [Vec<Option<SubGoal>>; 2],
    cursor: usize,
    detour: Option<Detour>,
    /// The item the plan gave a partner who waits instead (see
    /// [`JointFollower::stalled_partners_item`]): walked to until someone
    /// picks it up.
    takeover: Option<SubGoal>,
}

impl JointFollower {
    pub fn new(me: Agent) -> JointFollower {
        JointFollower {
            me,
            plan: Vec::new(),
            states: Vec::new(),
            next_goal: [Vec::new(), Vec::new()],
            cursor: 0,
            detour: None,
            takeover: None,
        }
    }

    /// The plan both sides of a joint team compute from `state` and the
    /// robot's sub-goal in the previous plan (`keep`), so that two joint
    /// agents agree: an optimal plan from [`Solver::plan_from`] whose first
    /// robot action is, among the team-optimal replies to the plan's first
    /// human action, one that goes on with `keep`, then the one that leaves
    /// the robot's own solo cost-to-go lowest. Without this the robot spends
    /// its slack on whatever moves the search happens to return: it dithers
    /// when its partner keeps leaving the plan, and swaps items back and
    /// forth with a partner who adapts to it.
    fn canonical_plan(solver: &Solver, state: &JointState, keep: Option<SubGoal>) -> Vec<JointAction> {
        let base = solver.plan_from(state).steps;
        let Some(&first) = base.first() else { return base };
        let Some(robot) = state.robot else { return base };
        let keep = keep.filter(|g| match g {
            SubGoal::Item(k) => state.floor & (1 << k) != 0 || robot.holding == Some(*k),
            SubGoal::Deliver => robot.holding.is_some(),
        });
        let after = |a: Action| step(solver.level(), state, JointAction::new(a, first.human));
        let score = |s: &JointState| {
            let r = s.robot.expect("the robot stays");
            let lapse = keep.is_some_and(|g| subgoal_cost(solver, &r, g) >= subgoal_cost(solver, &robot, g));
            (lapse, solver.solo_cost(&r, s.floor))
        };
        let c0 = score(&after(first.robot));
        let mut better: Vec<((bool, u32), Action)> =
            Action::ALL.into_iter().map(|a| (score(&after(a)), a)).filter(|&(c, a)| a != first.robot && c < c0).collect();
        better.sort_by_key(|&(c, a)| (c, a.index()));
        for (_, a) in better {
            let next = after(a);
            let rest = solver.plan_from(&next).steps;
            if rest.len() + 1 == base.len() {
                let mut plan = vec![JointAction::new(a, first.human)];
                plan.extend(rest);
                return plan;
            }
        }
        base
    }

    fn replan(&mut self, solver: &Solver, state: &JointState) {
        let keep = self.cursor.checked_sub(1).and_then(|i| self.next_goal[Agent::Robot.index()].get(i).copied().flatten());
        self.plan = Self::canonical_plan(solver, state, keep);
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
        let other = ctx.actions[ctx.t() - 1].of(self.me.other());
        let mut best: Option<((bool, bool, u32), Action)> = None;
        for a in Action::ALL {
            let ap = appraise(ctx, self.me, a, other);
            let key = (ap.stops, ap.unchanged, 1 + solver.plan_from(&ap.next).cost());
            if best.is_none_or(|(k, _)| key < k) {
                best = Some((key, a));
            }
        }
        best.map_or(Action::Wait, |(_, a)| a)
    }

    /// `agent`'s next sub-goal along the last plan.
    fn planned_subgoal(&self, agent: Agent) -> Option<SubGoal> {
        self.cursor.checked_sub(1).and_then(|i| self.next_goal[agent.index()].get(i).copied().flatten())
    }

    /// With nothing left for itself in the plan, the item the plan gave the
    /// partner. Back in a state already seen, the partner is not doing it
    /// (a `goal` human who waits for this agent to take it), and every
    /// replan would have the two wait for each other until `max_steps`.
    fn stalled_partners_item(&self) -> Option<SubGoal> {
        let theirs = self.planned_subgoal(self.me.other());
        if self.planned_subgoal(self.me).is_some() { None } else { theirs.filter(|g| matches!(g, SubGoal::Item(_))) }
    }

    /// The next step toward the item taken over, until it leaves the floor
    /// (or a collision says the partner is moving after all).
    fn takeover_step(&mut self, ctx: &Context) -> Option<Decision> {
        let g = self.takeover.take()?;
        let state = ctx.state();
        let open = matches!(g, SubGoal::Item(k) if state.floor & (1 << k) != 0);
        if !open || collided_last_step(ctx) {
            return None;
        }
        let me = state.agent(self.me)?;
        let on_it =
            matches!(g, SubGoal::Item(k) if state.agent(self.me.other()).map(|o| o.pos) == Some(ctx.solver.level().items[k as usize].pos));
        let action = if on_it {
            // The partner stands on it, so only the partner can take it: a
            // step away from it shows this agent is not coming for it.
            let cost = |a: &AgentState| subgoal_cost(ctx.solver, a, g);
            let solo = SoloState { agent: *me, floor: state.floor };
            Action::ALL.into_iter().find(|&a| cost(&solo.step(ctx.solver, a).agent) > cost(me)).unwrap_or(Action::Wait)
        } else {
            self.takeover = Some(g);
            toward(ctx.solver, me, state.floor, g)
        };
        Some(Decision { action, explanation: Explanation { target: Some(g), ..Explanation::default() } })
    }

    fn detour_step(&self, ctx: &Context) -> Option<Decision> {
        let d = self.detour?;
        let action = d.step(ctx, self.me)?;
        Some(Decision { action, explanation: Explanation { target: Some(d.target), ..Explanation::default() } })
    }

    pub fn decide(&mut self, ctx: &Context) -> Decision {
        let solver = ctx.solver;
        let state = ctx.state();
        if state.agent(self.me).is_none() {
            return Decision { action: Action::Wait, explanation: Explanation::default() };
        }
        if self.detour.is_some() {
            // A collision on the way ends a detour: the partner is moving after all.
            if !collided_last_step(ctx)
                && let Some(d) = self.detour_step(ctx)
            {
                return d;
            }
            self.detour = None;
        }
        if let Some(d) = self.takeover_step(ctx) {
            return d;
        }
        let on_plan = self.states.get(self.cursor) == Some(state);
        if !on_plan {
            // The robot gives way at once; the human only to a robot that
            // pushes on with the action it played before (two partners who
            // always gave way at once would dodge into each other in step).
            let t = ctx.t();
            let yields = match self.me {
                Agent::Robot => true,
                Agent::Human => t >= 2 && ctx.actions[t - 1].robot == ctx.actions[t - 2].robot,
            };
            let collided = collided_last_step(ctx);
            let stalled = yields && state.agent(self.me.other()).is_some() && collided;
            let target = self.planned_subgoal(self.me);
            if stalled && let Some(d) = Detour::start(ctx, self.me, target) {
                self.detour = Some(d);
                self.states.clear();
                self.plan.clear();
                if let Some(d) = self.detour_step(ctx) {
                    return d;
                }
                self.detour = None;
            }
            if !collided
                && ctx.states[..ctx.t()].contains(state)
                && let Some(g) = self.planned_subgoal(self.me).or_else(|| self.stalled_partners_item())
            {
                // Back in a state already seen: the two of us are swapping
                // sub-goals back and forth (go on with its own for a step), or
                // waiting for each other (take the partner's item over).
                self.states.clear();
                self.plan.clear();
                if self.planned_subgoal(self.me).is_none() {
                    self.takeover = Some(g);
                    if let Some(d) = self.takeover_step(ctx) {
                        return d;
                    }
                }
                let me = state.agent(self.me).expect("present");
                let action = toward(solver, me, state.floor, g);
                return Decision { action, explanation: Explanation { target: Some(g), ..Explanation::default() } };
            }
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
