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
//! **Within a deadline** (the robot, given a clock: [`super::deadline`]),
//! every exact search it runs has until half the deadline, and once one
//! has run out of it the decision starts no other. Work is kept
//! between steps: each plan found by the start state it was searched from,
//! and the optimal cost-to-go of every state along it (a suffix of an
//! optimal plan is optimal), so a state met again costs no search; and an
//! alternative first action whose admissible bound already exceeds the
//! optimum is not searched at all. Neither changes a decision: with a
//! clock that never runs out it plays as without one. When the exact
//! replan does not finish in time it falls back to a plan at most
//! [`FALLBACK_WEIGHT`] times the optimum ([`Solver::plan_bounded`], until
//! 80% of the deadline), and without even that, to one step toward its own
//! next sub-goal; the explanation's `fallback` says which. While it plays
//! a fallback plan it tries the exact replan again at every step.
//!
//! Every step explains itself: on the plan, the plan's next sub-goals and
//! the partner's planned action; off it, what the step heads for, the
//! partner's action it answers (its last one repeated, or a wait for a
//! partner it walks around) and each cook's next sub-goal on its own (none
//! for a partner whose item it takes over).
//!
//! The same type plays the `joint` simulated human (the ideal partner). It
//! gives way only to a robot that walked into it with the action it played
//! the step before (a plan follower pushing on); an adaptive robot, which
//! changes its action after a collision, gives way first.

use rustc_hash::FxHashMap;

use crate::agent::solo::{Detour, SoloState, appraise, collided_last_step, subgoal_cost, toward};
use crate::agent::{Context, SubGoal};
use crate::ai::deadline::{Clock, Deadline, FALLBACK_WEIGHT, Fallback};
use crate::ai::{AiModel, Decision, Explanation, ModelKind};
use crate::solver::Solver;
use crate::world::{Action, Agent, AgentState, Event, JointAction, JointState, step, step_events};

/// The share of the deadline the exact searches of a decision may use.
const EXACT_SHARE: f64 = 0.5;
/// The share by which the fallback plan must be found; the rest is left
/// for the conflict rules and the answer.
const BOUNDED_SHARE: f64 = 0.8;
/// States a search within a deadline may keep (64 bytes each: 256 MB);
/// its time runs out long before.
const DEADLINE_STATES: usize = 1 << 22;
/// Solved states kept between steps before the table starts afresh.
const SOLVED_CAP: usize = 1 << 16;

/// Exact work kept between steps.
#[derive(Default)]
struct Solved {
    /// [`Solver::plan_from`]'s plan, by the state it was searched from.
    plans: FxHashMap<JointState, Vec<JointAction>>,
    /// The optimal cost-to-go of every state along those plans.
    costs: FxHashMap<JointState, u32>,
}

impl Solved {
    fn insert(&mut self, solver: &Solver, start: &JointState, plan: &[JointAction]) {
        if self.costs.len() > SOLVED_CAP {
            self.plans.clear();
            self.costs.clear();
        }
        let mut s = *start;
        self.costs.insert(s, plan.len() as u32);
        for (i, ja) in plan.iter().enumerate() {
            s = step(solver.level(), &s, *ja);
            self.costs.insert(s, (plan.len() - i - 1) as u32);
        }
        self.plans.insert(*start, plan.to_vec());
    }
}

/// One decision's exact searches: the table of solved states first, then a
/// search until [`EXACT_SHARE`] of the deadline, if there is one.
struct Exact<'a> {
    solver: &'a Solver,
    solved: &'a mut Solved,
    deadline: Option<Deadline<'a>>,
    /// A search of this decision ran out of its time: every later one
    /// would stop at its first look at the clock with the state's bound,
    /// so it is not started (an answer to a stall weighs six states; each
    /// search started past the deadline read the clock twice and evaluated
    /// the bound, and those added up to more than the deadline again).
    out_of_time: bool,
}

impl Exact<'_> {
    /// An optimal plan from `s` ([`Solver::plan_from`]'s), or `None` when the
    /// search does not finish in time.
    fn plan(&mut self, s: &JointState) -> Option<Vec<JointAction>> {
        if let Some(p) = self.solved.plans.get(s) {
            return Some(p.clone());
        }
        let plan = match self.deadline {
            None => self.solver.plan_from(s).steps,
            Some(_) => self.within_time(s).ok()?.steps,
        };
        self.solved.insert(self.solver, s, &plan);
        Some(plan)
    }

    /// The exact search from `s` until [`EXACT_SHARE`] of the deadline, or
    /// `Err` with a proved lower bound on the cost past it (the admissible
    /// bound of `s` itself once the time is out).
    fn within_time(&mut self, s: &JointState) -> Result<crate::solver::Plan, u32> {
        let d = self.deadline.expect("a deadline");
        if self.out_of_time {
            return Err(self.solver.heuristic(s));
        }
        self.solver.plan_within(s, &d.budget(DEADLINE_STATES, EXACT_SHARE)).map(|(plan, _)| plan).map_err(|out| {
            // Out of states (never within a frame) leaves the time to the next.
            self.out_of_time = d.spent(EXACT_SHARE);
            out.lower
        })
    }

    /// The optimal cost from `s`, or `Err` with a proved lower bound on it
    /// when the search does not finish in time.
    fn cost(&mut self, s: &JointState) -> Result<u32, u32> {
        if let Some(&c) = self.solved.costs.get(s) {
            return Ok(c);
        }
        if self.deadline.is_none() {
            return Ok(self.plan(s).expect("no deadline, no time out").len() as u32);
        }
        let plan = self.within_time(s)?;
        self.solved.insert(self.solver, s, &plan.steps);
        Ok(plan.cost())
    }
}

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
    /// The clock and the deadline of a decision in milliseconds; without
    /// them every replan is exact, however long it takes.
    deadline: Option<(Clock, f64)>,
    solved: Solved,
    /// Why the plan being followed is not an exact one.
    fallback: Option<Fallback>,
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
            deadline: None,
            solved: Solved::default(),
            fallback: None,
        }
    }

    /// The same agent deciding within `deadline_ms` on `clock`.
    pub fn with_deadline(self, clock: Clock, deadline_ms: f64) -> JointFollower {
        JointFollower { deadline: Some((clock, deadline_ms)), ..self }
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
    ///
    /// `None` when the search for the plan does not finish in time; the
    /// alternatives that do not are left out.
    fn canonical_plan(exact: &mut Exact, state: &JointState, keep: Option<SubGoal>) -> Option<Vec<JointAction>> {
        let solver = exact.solver;
        let base = exact.plan(state)?;
        let Some(&first) = base.first() else { return Some(base) };
        let Some(robot) = state.robot else { return Some(base) };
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
            // The alternative is optimal only if its cost is one less than
            // the plan's: the admissible bound rules most out unsearched.
            let optimal = solver.heuristic(&next) < base.len() as u32
                && match exact.cost(&next) {
                    Ok(c) => c + 1 == base.len() as u32,
                    Err(_) => break,
                };
            if let Some(rest) = optimal.then(|| exact.plan(&next)).flatten() {
                let mut plan = vec![JointAction::new(a, first.human)];
                plan.extend(rest);
                return Some(plan);
            }
        }
        Some(base)
    }

    /// The exact searches of a decision that started at `deadline`.
    fn exact<'a>(solver: &'a Solver, solved: &'a mut Solved, deadline: Option<Deadline<'a>>) -> Exact<'a> {
        Exact { solver, solved, deadline, out_of_time: false }
    }

    /// A new plan from `state`: the canonical exact plan, or, past its time,
    /// a bounded-suboptimal one; `false` when neither was found in time.
    fn replan(&mut self, solver: &Solver, state: &JointState, deadline: Option<Deadline>) -> bool {
        let keep = self.planned_subgoal(Agent::Robot);
        let exact = Self::canonical_plan(&mut Self::exact(solver, &mut self.solved, deadline), state, keep);
        let plan = match (exact, deadline) {
            (Some(plan), _) => {
                self.fallback = None;
                plan
            }
            (None, Some(d)) => match solver.plan_bounded(state, FALLBACK_WEIGHT, &d.budget(DEADLINE_STATES, BOUNDED_SHARE)) {
                Some(plan) => {
                    self.fallback = Some(Fallback::Bounded);
                    plan.steps
                }
                None => return false,
            },
            (None, None) => unreachable!("without a deadline the exact search always ends"),
        };
        self.set_plan(solver, state, plan);
        true
    }

    fn set_plan(&mut self, solver: &Solver, state: &JointState, plan: Vec<JointAction>) {
        self.plan = plan;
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
    /// Past the deadline's exact share a cost is the search's lower bound.
    fn answer_stall(&mut self, ctx: &Context, deadline: Option<Deadline>) -> Action {
        let mut exact = Self::exact(ctx.solver, &mut self.solved, deadline);
        let other = ctx.actions[ctx.t() - 1].of(self.me.other());
        let mut best: Option<((bool, bool, u32), Action)> = None;
        for a in Action::ALL {
            let ap = appraise(ctx, self.me, a, other);
            let key = (ap.stops, ap.unchanged, 1 + exact.cost(&ap.next).unwrap_or_else(|lower| lower));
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

    /// What this agent says off the plan (a detour, an answer to a stall, a
    /// step of its own): its `target`, the partner's `predicted` action,
    /// and where no plan in force says more, each cook's next sub-goal on
    /// its own. Those are the guesses the conflict rules make for a model
    /// that names none, so saying them changes no decision (the last
    /// plan's sub-goals, tried instead, misled the rules: 16-two-doors with
    /// the goal human failed). Before, these steps said nothing, and the
    /// panel went from the plan to "I follow my plan" and back at every
    /// collision.
    fn off_plan_explanation(&self, ctx: &Context, target: Option<SubGoal>, predicted: Option<Action>) -> Explanation {
        let state = ctx.state();
        let other = self.me.other();
        let alone = |agent: Agent| SoloState::of(state, agent).and_then(|s| s.next_subgoal(ctx.solver));
        Explanation {
            predicted_action: state.agent(other).and(predicted),
            predicted_goal: alone(other),
            target: target.or_else(|| alone(self.me)),
            fallback: self.fallback,
            ..Explanation::default()
        }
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
        // The partner is not doing its item (it waits for this agent):
        // nothing is predicted of it but that.
        let explanation = Explanation { predicted_goal: None, ..self.off_plan_explanation(ctx, Some(g), None) };
        Some(Decision { action, explanation })
    }

    fn detour_step(&self, ctx: &Context) -> Option<Decision> {
        let d = self.detour?;
        let action = d.step(ctx, self.me)?;
        // A detour goes around a partner who stands still.
        Some(Decision { action, explanation: self.off_plan_explanation(ctx, Some(d.target), Some(Action::Wait)) })
    }

    pub fn decide(&mut self, ctx: &Context) -> Decision {
        let state = ctx.state();
        if state.agent(self.me).is_none() {
            return Decision { action: Action::Wait, explanation: Explanation::default() };
        }
        // The clock outside `self`, so that the deadline can be lent along.
        let timing = self.deadline.clone();
        let deadline = timing.as_ref().map(|(clock, ms)| Deadline::start(clock, *ms));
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
            if let Some(d) = self.off_plan(ctx, deadline) {
                return d;
            }
        } else if self.fallback.is_some() {
            // On a fallback plan: the exact one may fit in time now.
            let keep = self.planned_subgoal(Agent::Robot);
            if let Some(plan) = Self::canonical_plan(&mut Self::exact(ctx.solver, &mut self.solved, deadline), state, keep) {
                self.fallback = None;
                self.set_plan(ctx.solver, state, plan);
            }
        }
        self.follow(state)
    }

    /// Off the plan: a detour, a step of its own, an answer to a stall, or
    /// a new plan (`None`: follow it).
    fn off_plan(&mut self, ctx: &Context, deadline: Option<Deadline>) -> Option<Decision> {
        let solver = ctx.solver;
        let state = ctx.state();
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
        let mine = self.planned_subgoal(self.me);
        if stalled && let Some(d) = Detour::start(ctx, self.me, mine) {
            self.detour = Some(d);
            self.states.clear();
            self.plan.clear();
            if let Some(d) = self.detour_step(ctx) {
                return Some(d);
            }
            self.detour = None;
        }
        let me = state.agent(self.me).expect("present");
        if !collided
            && ctx.states[..ctx.t()].contains(state)
            && let Some(g) = mine.or_else(|| self.stalled_partners_item())
        {
            // Back in a state already seen: the two of us are swapping
            // sub-goals back and forth (go on with its own for a step), or
            // waiting for each other (take the partner's item over).
            self.states.clear();
            self.plan.clear();
            if mine.is_none() {
                self.takeover = Some(g);
                if let Some(d) = self.takeover_step(ctx) {
                    return Some(d);
                }
            }
            let action = toward(solver, me, state.floor, g);
            return Some(Decision { action, explanation: self.off_plan_explanation(ctx, Some(g), None) });
        }
        if stalled {
            let action = self.answer_stall(ctx, deadline);
            // Replan at the next step, whatever the partner does.
            self.states.clear();
            self.plan.clear();
            // The answer is to the partner repeating its last action.
            let repeated = ctx.actions[t - 1].of(self.me.other());
            return Some(Decision { action, explanation: self.off_plan_explanation(ctx, None, Some(repeated)) });
        }
        if self.replan(solver, state, deadline) {
            return None;
        }
        // No plan in time: a step toward its own next sub-goal.
        self.states.clear();
        self.plan.clear();
        self.fallback = Some(Fallback::Solo);
        let target = mine.or_else(|| SoloState::of(state, self.me).and_then(|s| s.next_subgoal(solver)));
        let action = target.map_or(Action::Wait, |g| toward(solver, me, state.floor, g));
        Some(Decision { action, explanation: self.off_plan_explanation(ctx, target, None) })
    }

    /// The next step of the plan.
    fn follow(&mut self, state: &JointState) -> Decision {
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
            fallback: self.fallback,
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
