//! `bayes`: goal inference by inverse planning (beyond the thesis).
//!
//! The robot keeps a posterior over the human's sub-goal under the
//! Boltzmann-rational human of [`super::human_model`]:
//!
//! - after each observed human action, P_t(g) ∝ P_{t−1}(g) · P(a_t | s_t, g);
//! - then the human may change their mind: P(g) ← (1 − ε)·P(g) + ε·prior(g),
//!   with ε the switch probability (a hidden-Markov goal);
//! - a pick-up by the human resets it to `Deliver`, a delivery resets it to
//!   the prior over the items left, and items the robot takes are dropped.
//!
//! The robot then picks the action minimising the expected team completion
//! time under that posterior. For each robot action a_r (actions with the
//! same effect as `Wait` are skipped) it computes
//! E[a_r] = Σ_g P(g) Σ_{a_h} P(a_h | s, g) · (1 + V_g(step(s, a_r, a_h))),
//! where V_g is the goal-conditioned relaxed joint optimum
//! ([`goal_conditioned_value`]): the human first finishes g, then both agents
//! split the remaining items as well as possible, ignoring collisions after
//! this first (exactly simulated) step. Solo parts are exact (the solver's
//! solo cost-to-go table); the exact joint A* is too slow to run 36 times per
//! goal per step. Ties on team time go to the action with less total work
//! (sum of both agents' costs), so the robot never idles while the human is
//! the bottleneck.
//!
//! Three additions, each for a failure seen in simulation: an *idle*
//! hypothesis (the human pursues nothing and acts at random, prior
//! [`IDLE_PRIOR`]; under it the robot does every item alone), so that it does
//! not wait forever for "the human's" item; after the robot blocked a human
//! move, the human is predicted to repeat it ([`PERSISTENCE`]) and a step
//! that changes nothing costs [`STANDOFF`] more, so that the robot gives way
//! instead of pushing forever; and a human with nothing left to do is an
//! obstacle the robot's last delivery walks around. Two more for collisions
//! (issue 9): once the human has collided with the robot in the episode,
//! they are taken not to plan around it, and a predicted step in which
//! either cook's move fails because of the other costs [`STANDOFF`] too
//! under every sub-goal hypothesis ([`predicted_clash`]); and the robot
//! makes no move into a human who is likely to stay
//! ([`into_a_staying_human`]).
//!
//! **Within a deadline** ([`super::deadline`]) it weighs the hypotheses
//! likeliest first and leaves out those that would end past three quarters
//! of it; the explanation then says so ([`Fallback::Likeliest`]). With time
//! for all the decision is the same as without a clock. The relaxed values
//! keep their splits between calls ([`Splits`]), which made the first
//! decisions of 13-banquet 5 to 10 times faster (19-26 ms before).
//!
//! Defaults (β = 2, ε = 0.1, uniform prior) were chosen on a tuning problem
//! set (`cobot bench --matrix --seed 7 --per-n 4`), not the reported one;
//! the differences between β ∈ {1, 2, 4}, ε ∈ {0.05, 0.1, 0.3} and the two
//! priors were at most 0.03 in mean C.

use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

use super::deadline::{Clock, Deadline, Fallback};
use super::human_model::{DEFAULT_BETA, DEFAULT_SWITCH, action_probs, goal_cost, is_open, sub_goals};
use super::{Decision, Explanation};
use crate::agent::{Context, SubGoal};
use crate::grid::UNREACHABLE;
use crate::solver::{Solver, split_cost};
use crate::world::{Action, Agent, AgentState, ItemSet, JointAction, JointState, Pos, is_collision_step, move_target, solo_step, step};

/// The prior probability that the human acts at random, toward no
/// sub-goal (a partner who wanders, or is not playing). Without it the robot
/// would wait forever for a human who never fetches "their" item.
pub const IDLE_PRIOR: f64 = 0.05;

/// Weight of total work against team time in the robot's choice: small, so
/// it only breaks ties.
pub const WORK_WEIGHT: f64 = 1e-3;
/// Posterior mass below this is treated as zero when planning (not when
/// updating), to keep decisions cheap.
const NEGLIGIBLE: f64 = 1e-6;

/// The prior over the human's sub-goals (after each delivery, and the
/// target of a change of mind).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Prior {
    /// Every item on the floor equally likely (the default: on the tuning
    /// problem set it was as good as `nearest` or slightly better, see
    /// assets/TUNING.md).
    #[default]
    Uniform,
    /// P(k) ∝ exp(−β · cost to reach and pick up k): nearer items are more
    /// likely, as rational as the human model itself.
    Nearest,
}

/// The parameters of the belief (shared by `bayes` and `mcts`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BeliefParams {
    /// Rationality β of the human model.
    pub beta: f64,
    /// Probability ε per step that the human changes sub-goal.
    pub switch: f64,
    pub prior: Prior,
    /// The four hand-set constants (`bayes` uses all four, `mcts` the idle
    /// prior); not recorded, always the defaults outside a tuning sweep
    /// (assets/TUNING.md).
    #[serde(skip)]
    pub tuning: Tuning,
}

impl Default for BeliefParams {
    fn default() -> Self {
        BeliefParams { beta: DEFAULT_BETA, switch: DEFAULT_SWITCH, prior: Prior::Uniform, tuning: Tuning::default() }
    }
}

/// The hand-set constants of `bayes`, as one value so that a sensitivity
/// sweep can vary them (assets/TUNING.md); the defaults are the constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tuning {
    /// [`IDLE_PRIOR`].
    pub idle_prior: f64,
    /// [`PERSISTENCE`].
    pub persistence: f64,
    /// [`STANDOFF`].
    pub standoff: f64,
    /// [`WORK_WEIGHT`].
    pub work_weight: f64,
}

impl Default for Tuning {
    fn default() -> Self {
        Tuning { idle_prior: IDLE_PRIOR, persistence: PERSISTENCE, standoff: STANDOFF, work_weight: WORK_WEIGHT }
    }
}

/// The robot's belief over the human's current sub-goal.
#[derive(Clone, Debug, PartialEq)]
pub struct Belief {
    params: BeliefParams,
    /// The open sub-goals in a fixed order (items in reading order, or
    /// `Deliver`), with probabilities summing to 1 given that the human
    /// pursues one; empty with no human.
    probs: Vec<(SubGoal, f64)>,
    /// P(the human pursues no sub-goal at all and acts at random).
    idle: f64,
}

impl Belief {
    /// The prior belief in `state`.
    pub fn new(solver: &Solver, state: &JointState, params: BeliefParams) -> Belief {
        let idle = if state.human.is_some() { params.tuning.idle_prior } else { 0.0 };
        Belief { params, probs: prior(solver, state, params), idle }
    }

    /// P(the human acts at random, toward no sub-goal); the sub-goal
    /// probabilities of [`Belief::probs`] are given that they do not.
    pub fn idle(&self) -> f64 {
        self.idle
    }

    pub fn params(&self) -> BeliefParams {
        self.params
    }

    /// The sub-goals with their probabilities.
    pub fn probs(&self) -> &[(SubGoal, f64)] {
        &self.probs
    }

    /// P(goal), 0 for a goal that is not open.
    pub fn p(&self, goal: SubGoal) -> f64 {
        self.probs.iter().find(|(g, _)| *g == goal).map_or(0.0, |(_, p)| *p)
    }

    /// The most likely sub-goal (the first one on a tie).
    pub fn most_likely(&self) -> Option<SubGoal> {
        let mut best: Option<(SubGoal, f64)> = None;
        for &(g, p) in &self.probs {
            if best.is_none_or(|(_, bp)| p > bp) {
                best = Some((g, p));
            }
        }
        best.map(|(g, _)| g)
    }

    /// Bayes' rule for the human's action in `before`, without the change of
    /// mind and resets that [`Belief::observe`] applies afterwards.
    pub fn likelihood_update(&mut self, solver: &Solver, before: &JointState, human_action: Action) {
        let Some(h) = before.human else {
            self.probs.clear();
            self.idle = 0.0;
            return;
        };
        for (g, p) in self.probs.iter_mut() {
            *p = if is_open(&h, before.floor, *g) {
                *p * action_probs(solver, &h, before.floor, *g, self.params.beta)[human_action.index()]
            } else {
                0.0
            };
        }
        let purposeful: f64 = self.probs.iter().map(|(_, p)| *p).sum();
        if !self.probs.is_empty() {
            // A random human takes each of the six actions with P = 1/6.
            let idle = self.idle / 6.0;
            let total = idle + (1.0 - self.idle) * purposeful;
            if total > 0.0 {
                self.idle = idle / total;
            }
        }
        if !normalise(&mut self.probs) {
            // No open goal explains the action at all: start again.
            self.probs = prior(solver, before, self.params);
        }
    }

    /// Updates the belief with the human's action from `before`, which led to
    /// `after`.
    pub fn observe(&mut self, solver: &Solver, before: &JointState, human_action: Action, after: &JointState) {
        self.likelihood_update(solver, before, human_action);
        let (Some(hb), Some(ha)) = (before.human, after.human) else {
            *self = Belief::new(solver, after, self.params);
            return;
        };
        let eps = self.params.switch;
        // Whether the human acts with a purpose is about the person, not
        // the sub-goal: it survives resets, and drifts back to its prior.
        self.idle = (1.0 - eps) * self.idle + eps * self.params.tuning.idle_prior;
        let fresh = prior(solver, after, self.params);
        if hb.holding != ha.holding {
            // A pick-up (now `Deliver`) or a delivery (a new item to choose).
            self.probs = fresh;
            return;
        }
        self.probs.retain(|(g, _)| is_open(&ha, after.floor, *g));
        if !normalise(&mut self.probs) {
            self.probs = fresh;
            return;
        }
        for (g, p) in self.probs.iter_mut() {
            let q = fresh.iter().find(|(f, _)| f == g).map_or(0.0, |(_, q)| *q);
            *p = (1.0 - eps) * *p + eps * q;
        }
        normalise(&mut self.probs);
    }
}

/// Scales to sum 1; false when there is no mass to scale.
fn normalise(probs: &mut [(SubGoal, f64)]) -> bool {
    let total: f64 = probs.iter().map(|(_, p)| *p).sum();
    if !(total > 0.0 && total.is_finite()) {
        return false;
    }
    probs.iter_mut().for_each(|(_, p)| *p /= total);
    true
}

/// The prior over the human's open sub-goals in `state`.
pub fn prior(solver: &Solver, state: &JointState, params: BeliefParams) -> Vec<(SubGoal, f64)> {
    let Some(h) = state.human else { return Vec::new() };
    let goals = sub_goals(&h, state.floor);
    let weights: Vec<f64> = match params.prior {
        Prior::Uniform => vec![1.0; goals.len()],
        Prior::Nearest => {
            let costs: Vec<f64> = goals.iter().map(|g| goal_cost(solver, h.pos, *g) as f64).collect();
            let min = costs.iter().cloned().fold(f64::INFINITY, f64::min);
            costs.iter().map(|c| (-params.beta * (c - min)).exp()).collect()
        }
    };
    let mut probs: Vec<(SubGoal, f64)> = goals.into_iter().zip(weights).collect();
    normalise(&mut probs);
    probs
}

/// A value of a state under the relaxation: team timesteps to finish and the
/// total work of both agents, with the robot's share of the floor items.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RelaxedValue {
    pub team: u32,
    pub work: u32,
    /// The items the robot takes in the best split.
    pub robot_items: ItemSet,
}

impl RelaxedValue {
    /// Team time with work as a tie-break.
    pub fn cost(&self) -> f64 {
        self.cost_with(WORK_WEIGHT)
    }

    /// [`RelaxedValue::cost`] with another weight of work.
    pub fn cost_with(&self, work_weight: f64) -> f64 {
        self.team as f64 + work_weight * self.work as f64
    }
}

/// The relaxed joint optimum of `state` when the human first completes
/// `goal` (if it is open) and both then split the rest optimally, ignoring
/// collisions. Without a goal, or for `Deliver`, it is the solver's relaxed
/// joint optimum; with one agent it is that agent's exact solo cost.
/// `splits` keeps the splits worth comparing between calls.
pub fn goal_conditioned_value(solver: &Solver, splits: &mut Splits, state: &JointState, goal: Option<SubGoal>) -> RelaxedValue {
    let floor = state.floor;
    match (&state.robot, &state.human) {
        (Some(r), Some(h)) if floor == 0 && h.holding.is_none() => {
            // The human has nothing left to do and stays put: the robot's
            // last delivery must go around them.
            let c = match r.holding {
                Some(_) => delivery_around(solver, r.pos, h.pos).unwrap_or_else(|| solver.solo_cost(r, 0)),
                None => 0,
            };
            RelaxedValue { team: c, work: c, robot_items: 0 }
        }
        (Some(r), Some(h)) => {
            let level = solver.level();
            let committed = match goal {
                Some(SubGoal::Item(k)) if is_open(h, floor, SubGoal::Item(k)) => Some(k),
                _ => None,
            };
            let (rest, human_first, human_after) = match committed {
                Some(k) => {
                    let pos = level.items[k as usize].pos;
                    let first = solver.dist(h.pos, pos).map_or(u32::MAX / 4, |d| d + 1);
                    (floor & !(1 << k), first, AgentState { pos, holding: Some(k) })
                }
                None => (floor, 0, *h),
            };
            let single_goal = level.goals.len() == 1;
            let mut best = RelaxedValue { team: u32::MAX, work: u32::MAX, robot_items: 0 };
            for s in splits.frontier(solver, r, &human_after, rest) {
                let (a, b) = (s.robot, human_first + s.human);
                let team = split_cost(a, b, single_goal);
                let cand = RelaxedValue { team, work: a + b, robot_items: s.items };
                if (cand.team, cand.work) < (best.team, best.work) {
                    best = cand;
                }
            }
            best
        }
        (Some(r), None) => {
            let c = solver.solo_cost(r, floor);
            RelaxedValue { team: c, work: c, robot_items: floor }
        }
        (None, Some(h)) => {
            let c = solver.solo_cost(h, floor);
            RelaxedValue { team: c, work: c, robot_items: 0 }
        }
        (None, None) => RelaxedValue { team: 0, work: 0, robot_items: 0 },
    }
}

/// One split of the floor items between the cooks: the robot's exact solo
/// cost for its share, the human's for the rest, and the robot's share.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Split {
    pub robot: u32,
    pub human: u32,
    pub items: ItemSet,
}

/// Frontiers kept before the table starts afresh (a frontier holds tens of
/// splits: a few MB at most).
const SPLITS_CAP: usize = 1 << 12;

/// The splits of [`goal_conditioned_value`] worth comparing, by the two
/// cooks and the items they split, kept between calls. Team time and work
/// both grow with either cook's cost, so a best split is one that no other
/// beats on both costs (a Pareto frontier): of the 2048 splits of 13-banquet's
/// eleven items 44 to 51 are left, and a state met again (every robot
/// action under every hypothesis meets the same few) costs no enumeration.
/// The value is the same as over every split, the tie-break included.
#[derive(Clone, Debug, Default)]
pub struct Splits {
    frontiers: FxHashMap<(AgentState, AgentState, ItemSet), Vec<Split>>,
}

impl Splits {
    /// The splits of `rest` between `robot` and `human` that no other split
    /// beats on both costs, in the order a full enumeration meets them (the
    /// robot's share from `rest` down: the order of the tie-break), each the
    /// first met with its pair of costs.
    pub fn frontier(&mut self, solver: &Solver, robot: &AgentState, human: &AgentState, rest: ItemSet) -> &[Split] {
        let key = (*robot, *human, rest);
        if self.frontiers.len() >= SPLITS_CAP && !self.frontiers.contains_key(&key) {
            self.frontiers.clear();
        }
        self.frontiers.entry(key).or_insert_with(|| pareto_splits(solver, robot, human, rest))
    }
}

/// [`Splits::frontier`], computed.
fn pareto_splits(solver: &Solver, robot: &AgentState, human: &AgentState, rest: ItemSet) -> Vec<Split> {
    // Ascending robot cost and strictly descending human cost.
    let mut front: Vec<Split> = Vec::new();
    let mut sub = rest;
    loop {
        let s = Split { robot: solver.solo_cost(robot, sub), human: solver.solo_cost(human, rest & !sub), items: sub };
        // The last kept split with a robot cost at most s's has the lowest
        // human cost of those: s is beaten (or met earlier) if it is not above.
        let at = front.partition_point(|f| f.robot <= s.robot);
        if at == 0 || front[at - 1].human > s.human {
            let beaten = front[at..].iter().take_while(|f| f.human >= s.human).count();
            front.splice(at..at + beaten, [s]);
        }
        if sub == 0 {
            break;
        }
        sub = (sub - 1) & rest;
    }
    front.sort_unstable_by_key(|s| std::cmp::Reverse(s.items));
    front
}

/// Steps to reach a goal cell from `from` and deliver, with `blocked` a
/// wall (breadth-first search); `None` when no goal is reachable so.
fn delivery_around(solver: &Solver, from: Pos, blocked: Pos) -> Option<u32> {
    let level = solver.level();
    let dist = level.distances(from, Some(blocked));
    level.goals.iter().map(|g| dist[level.index(*g)]).filter(|&d| d != UNREACHABLE).min().map(|d| d + 1)
}

/// What the robot heads for when it takes `items` (exact solo order): the
/// delivery while it carries, else the first item of its best order.
pub fn robot_target(solver: &Solver, robot: &AgentState, items: ItemSet) -> Option<SubGoal> {
    if robot.holding.is_some() {
        return Some(SubGoal::Deliver);
    }
    let level = solver.level();
    (0..16u8)
        .filter(|k| items & (1 << k) != 0)
        .filter_map(|k| {
            let pos = level.items[k as usize].pos;
            let first = solver.dist(robot.pos, pos)? + 1;
            Some((first + solver.solo_cost(&AgentState { pos, holding: Some(k) }, items & !(1 << k)), k))
        })
        .min()
        .map(|(_, k)| SubGoal::Item(k))
}

/// The robot's actions with distinct effects, `Wait` standing for every
/// action that does nothing (a move into a wall, a useless Interact).
pub fn distinct_robot_actions(solver: &Solver, state: &JointState) -> Vec<Action> {
    let Some(r) = state.robot else { return vec![Action::Wait] };
    Action::ALL.into_iter().filter(|&a| a == Action::Wait || solo_step(solver.level(), Agent::Robot, r, state.floor, a).0 != r).collect()
}

/// Weight of "the human repeats its last move" in the predicted human action
/// right after the robot blocked that move: the human model ignores the
/// robot, and without this a human who insists and a robot that expects
/// them to give way would block each other forever.
pub const PERSISTENCE: f64 = 0.9;

/// The human's last action when the robot blocked it (a move into a free
/// cell that did not happen), which the human is then likely to repeat.
pub fn blocked_human_move(ctx: &Context) -> Option<Action> {
    blocked_at(ctx, ctx.t())
}

/// The human's move of step t − 1 when the robot blocked it.
fn blocked_at(ctx: &Context, t: usize) -> Option<Action> {
    if t == 0 {
        return None;
    }
    let (before, after) = (ctx.states[t - 1].human?, ctx.states[t].human?);
    let a = ctx.actions[t - 1].human;
    let blocked = Action::MOVES.contains(&a) && move_target(ctx.solver.level(), before.pos, a) != before.pos && after.pos == before.pos;
    blocked.then_some(a)
}

/// The extra cost of a step that changes nothing while the human insists on
/// a blocked move: the relaxed value ignores collisions and would rate the
/// standoff as free, so it is charged what giving way costs one agent (a
/// step aside and a step back).
pub const STANDOFF: f64 = 2.0;

/// `charge` ([`Tuning::standoff`], by default [`STANDOFF`]) when `next`
/// repeats `state` during a standoff, else 0.
pub fn standoff_with(state: &JointState, next: &JointState, persist: Option<Action>, charge: f64) -> f64 {
    if persist.is_some() && next == state { charge } else { 0.0 }
}

/// The predicted human action distribution toward `goal`: the Boltzmann
/// model, mixed with repeating a blocked move.
pub fn predicted_human_actions(solver: &Solver, state: &JointState, goal: SubGoal, beta: f64, persist: Option<Action>) -> [f64; 6] {
    predicted_with(solver, state, goal, beta, persist, PERSISTENCE)
}

/// [`predicted_human_actions`] with another weight of persistence.
fn predicted_with(solver: &Solver, state: &JointState, goal: SubGoal, beta: f64, persist: Option<Action>, persistence: f64) -> [f64; 6] {
    let Some(h) = state.human else {
        let mut wait = [0.0; 6];
        wait[Action::Wait.index()] = 1.0;
        return wait;
    };
    let mut p = action_probs(solver, &h, state.floor, goal, beta);
    if let Some(a) = persist {
        p.iter_mut().for_each(|x| *x *= 1.0 - persistence);
        p[a.index()] += persistence;
    }
    p
}

/// The Bayesian goal-inference partner.
pub struct Bayes {
    solver: Arc<Solver>,
    tracker: BeliefTracker,
    splits: Splits,
    /// The clock and the deadline of a decision in milliseconds; without
    /// them every hypothesis is weighed, however long it takes.
    deadline: Option<(Clock, f64)>,
}

/// Keeps a belief up to date with an episode's history, restarting when
/// given another episode, so that a decision depends only on its context.
#[derive(Clone, Debug)]
pub struct BeliefTracker {
    params: BeliefParams,
    start: Option<JointState>,
    seen: usize,
    belief: Option<Belief>,
}

impl BeliefTracker {
    pub fn new(params: BeliefParams) -> BeliefTracker {
        BeliefTracker { params, start: None, seen: 0, belief: None }
    }

    /// The belief after every human action of `ctx`.
    pub fn update(&mut self, ctx: &Context) -> &Belief {
        let same_episode = self.start == Some(ctx.states[0]) && self.seen <= ctx.t();
        if !same_episode || self.belief.is_none() {
            self.start = Some(ctx.states[0]);
            self.seen = 0;
            self.belief = Some(Belief::new(ctx.solver, &ctx.states[0], self.params));
        }
        let belief = self.belief.as_mut().expect("set above");
        for i in self.seen..ctx.t() {
            belief.observe(ctx.solver, &ctx.states[i], ctx.actions[i].human, &ctx.states[i + 1]);
        }
        self.seen = ctx.t();
        belief
    }
}

impl Bayes {
    pub fn new(solver: Arc<Solver>, params: BeliefParams) -> Bayes {
        Bayes { solver, tracker: BeliefTracker::new(params), splits: Splits::default(), deadline: None }
    }

    /// The same partner deciding within `deadline_ms` on `clock`.
    pub fn with_deadline(self, clock: Clock, deadline_ms: f64) -> Bayes {
        Bayes { deadline: Some((clock, deadline_ms)), ..self }
    }

    /// The robot's action for the coming step, with the posterior and the
    /// expected team time of each robot action in the explanation.
    pub fn decide_with(&mut self, ctx: &Context) -> Decision {
        let deadline = self.deadline.as_ref().map(|(clock, ms)| Deadline::start(clock, *ms));
        let belief = self.tracker.update(ctx).clone();
        let collided = (0..ctx.t()).any(|i| is_collision_step(ctx.solver.level(), ctx.states, ctx.actions, i));
        decide_by_expectation(&self.solver, &mut self.splits, ctx.state(), &belief, blocked_human_move(ctx), collided, deadline)
    }
}

impl super::AiModel for Bayes {
    fn kind(&self) -> super::ModelKind {
        super::ModelKind::Bayes
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        self.decide_with(ctx)
    }
}

/// What the human may be doing: pursuing a sub-goal, or nothing at all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hypothesis {
    Goal(SubGoal),
    Idle,
}

/// Every hypothesis of `belief` with its probability (summing to 1; empty
/// when the human is absent or has nothing left to do).
pub fn hypotheses(belief: &Belief) -> Vec<(Hypothesis, f64)> {
    let idle = belief.idle();
    let mut out: Vec<(Hypothesis, f64)> = belief.probs().iter().map(|&(g, p)| (Hypothesis::Goal(g), (1.0 - idle) * p)).collect();
    if !out.is_empty() && idle > 0.0 {
        out.push((Hypothesis::Idle, idle));
    }
    out
}

/// The predicted human action distribution under a hypothesis.
pub fn hypothesis_actions(solver: &Solver, state: &JointState, h: Hypothesis, beta: f64, persist: Option<Action>) -> [f64; 6] {
    hypothesis_actions_with(solver, state, h, beta, persist, PERSISTENCE)
}

fn hypothesis_actions_with(
    solver: &Solver,
    state: &JointState,
    h: Hypothesis,
    beta: f64,
    persist: Option<Action>,
    persistence: f64,
) -> [f64; 6] {
    match h {
        Hypothesis::Goal(g) => predicted_with(solver, state, g, beta, persist, persistence),
        // β = 0: every action alike.
        Hypothesis::Idle => predicted_with(solver, state, SubGoal::Deliver, 0.0, persist, persistence),
    }
}

/// The relaxed value of `state` under a hypothesis: [`goal_conditioned_value`]
/// for a sub-goal (or none: the human helps optimally), and the robot doing
/// every floor item alone for an idle human.
pub fn hypothesis_value(solver: &Solver, splits: &mut Splits, state: &JointState, h: Option<Hypothesis>) -> RelaxedValue {
    match (h, &state.robot, &state.human) {
        (Some(Hypothesis::Idle), Some(r), Some(hu)) if hu.holding.is_none() => {
            let c = solver.solo_cost(r, state.floor);
            RelaxedValue { team: c, work: c, robot_items: state.floor }
        }
        (Some(Hypothesis::Goal(g)), _, _) => goal_conditioned_value(solver, splits, state, Some(g)),
        _ => goal_conditioned_value(solver, splits, state, None),
    }
}

/// The share of the deadline that weighing hypotheses may take; the rest
/// is left for the explanation and the conflict rules.
const WEIGH_SHARE: f64 = 0.75;

/// A hypothesis to weigh, its probability and its human action distribution.
type Weighted = (Hypothesis, f64, [f64; 6]);

/// One hypothesis weighed: per robot action, the weight and the weighted
/// value of each human action worth counting, in [`Action::ALL`] order.
type Weighed = Vec<Vec<(f64, f64)>>;

/// One-step expected team time under `belief` (see the module docs).
/// `persist` is a blocked human move ([`blocked_human_move`]); `collided`
/// whether the two have collided in this episode ([`predicted_clash`]). Within a
/// `deadline`, the hypotheses are weighed likeliest first, and those that
/// would end past [`WEIGH_SHARE`] of it are left out (at least one is
/// weighed); the explanation then says so ([`Fallback::Likeliest`]). With
/// time for all, the values are those without a deadline, to the last bit.
pub fn decide_by_expectation(
    solver: &Solver,
    splits: &mut Splits,
    state: &JointState,
    belief: &Belief,
    persist: Option<Action>,
    collided: bool,
    deadline: Option<Deadline>,
) -> Decision {
    let level = solver.level();
    let (beta, tuning) = (belief.params().beta, belief.params().tuning);
    let robot_actions = distinct_robot_actions(solver, state);
    // The hypotheses worth planning for, each with its human action distribution.
    let goals: Vec<Weighted> = hypotheses(belief)
        .into_iter()
        .filter(|(_, p)| *p > NEGLIGIBLE)
        .map(|(g, p)| (g, p, hypothesis_actions_with(solver, state, g, beta, persist, tuning.persistence)))
        .collect();
    let scale = Scale { solver, state, robot_actions: &robot_actions, persist, collided, tuning };
    let (weighed, cut) = scale.weigh_likeliest(splits, &goals, deadline);
    let mut values = Vec::with_capacity(robot_actions.len());
    for (j, &ar) in robot_actions.iter().enumerate() {
        let expected = if goals.is_empty() {
            1.0 + goal_conditioned_value(solver, splits, &step(level, state, JointAction::new(ar, Action::Wait)), None)
                .cost_with(tuning.work_weight)
        } else {
            // One sum in the hypotheses' own order, whatever order they
            // were weighed in: the same value to the last bit.
            let (mut sum, mut mass) = (0.0, 0.0);
            for &(w, term) in weighed.iter().flatten().flat_map(|row| &row[j]) {
                sum += term;
                mass += w;
            }
            sum / mass
        };
        values.push(super::ActionValue { action: ar, visits: 0, value: expected });
    }
    // The first of the best in `Action::ALL` order: deterministic; never a
    // move into a human who is likely to stay ([`into_a_staying_human`]).
    let best = values.iter().filter(|v| into_a_staying_human(level, state, &goals, &weighed, v.action) <= 0.5).fold(
        None::<&super::ActionValue>,
        |b, v| match b {
            Some(b) if b.value <= v.value + 1e-12 => Some(b),
            _ => Some(v),
        },
    );
    let action = best.map_or(Action::Wait, |v| v.action);
    let mut explanation = explain(solver, splits, state, belief, persist, values);
    explanation.target = served_target(solver, splits, state, belief, action).or(explanation.target);
    explanation.fallback = cut.then_some(Fallback::Likeliest);
    Decision { action, explanation }
}

/// The probability, over the hypotheses weighed, that the robot's action
/// `ar` moves into the human's cell while the human stays there (Interact,
/// Wait, or a move that leads nowhere). Such a move succeeds only if the
/// human leaves after all; when they stay it fails against them, which the
/// relaxed value rates as free (the state is the one `Wait` gives) but is
/// not: it is a collision, the conflict rules count it as pushing, and a
/// yielding partner steps aside for it. `bayes` does not make a move that
/// is more likely than not such a bump (`Wait` gives the same state then):
/// in the open 5x5 set they were 41% of its collisions, nearly all into a
/// human predicted to Interact on a goal or an item.
fn into_a_staying_human(
    level: &crate::level::Level,
    state: &JointState,
    goals: &[Weighted],
    weighed: &[Option<Weighed>],
    ar: Action,
) -> f64 {
    let (Some(r), Some(h)) = (state.robot, state.human) else { return 0.0 };
    if move_target(level, r.pos, ar) != h.pos || h.pos == r.pos {
        return 0.0;
    }
    let (mut stay, mut mass) = (0.0, 0.0);
    for ((_, pg, pa), _) in goals.iter().zip(weighed).filter(|(_, w)| w.is_some()) {
        for ah in Action::ALL {
            let w = pg * pa[ah.index()];
            if move_target(level, h.pos, ah) == h.pos {
                stay += w;
            }
            mass += w;
        }
    }
    if mass > 0.0 { stay / mass } else { 0.0 }
}

/// What weighing a hypothesis looks at.
struct Scale<'a> {
    solver: &'a Solver,
    state: &'a JointState,
    robot_actions: &'a [Action],
    persist: Option<Action>,
    collided: bool,
    tuning: Tuning,
}

impl Scale<'_> {
    /// Every hypothesis of `goals` weighed for every robot action (`None`
    /// for one left out), likeliest first; true when the deadline left any
    /// out. The next one is weighed only if it would end, at the pace of
    /// the slowest one so far, within [`WEIGH_SHARE`] of the deadline.
    fn weigh_likeliest(&self, splits: &mut Splits, goals: &[Weighted], deadline: Option<Deadline>) -> (Vec<Option<Weighed>>, bool) {
        let mut order: Vec<usize> = (0..goals.len()).collect();
        // Stable: equally likely hypotheses in their own order.
        order.sort_by(|&i, &j| goals[j].1.total_cmp(&goals[i].1));
        let mut weighed = vec![None; goals.len()];
        let mut slowest = 0;
        for (n, &i) in order.iter().enumerate() {
            let Some(d) = deadline else {
                weighed[i] = Some(self.weigh(splits, &goals[i]));
                continue;
            };
            let at = d.elapsed_us();
            if n > 0 && at + slowest >= (d.limit_us() as f64 * WEIGH_SHARE) as u64 {
                return (weighed, true);
            }
            weighed[i] = Some(self.weigh(splits, &goals[i]));
            slowest = slowest.max(d.elapsed_us().saturating_sub(at));
        }
        (weighed, false)
    }

    /// One hypothesis weighed for every robot action.
    fn weigh(&self, splits: &mut Splits, goal: &Weighted) -> Weighed {
        let (state, tuning) = (self.state, self.tuning);
        let &(g, pg, ref pa) = goal;
        let weigh_action = |splits: &mut Splits, ar: Action| {
            let mut terms = Vec::with_capacity(Action::ALL.len());
            for ah in Action::ALL {
                let w = pg * pa[ah.index()];
                if w <= NEGLIGIBLE * NEGLIGIBLE {
                    continue;
                }
                let ja = JointAction::new(ar, ah);
                let next = step(self.solver.level(), state, ja);
                let value = hypothesis_value(self.solver, splits, &next, Some(g)).cost_with(tuning.work_weight);
                let standoff = standoff_with(state, &next, self.persist, tuning.standoff);
                let clash = predicted_clash(self.solver, g, self.collided, state, ja, &next, tuning.standoff);
                terms.push((w, w * (1.0 + value + standoff.max(clash))));
            }
            terms
        };
        self.robot_actions.iter().map(|&ar| weigh_action(splits, ar)).collect()
    }
}

/// `charge` ([`Tuning::standoff`], by default [`STANDOFF`]) for a predicted
/// step from `state` by `action` to `next` in which either cook's move fails
/// because of the other (a collision step, [`is_collision_step`]), once the
/// two have `collided` in this episode and under a sub-goal hypothesis;
/// else 0. The human model ignores the robot, and the relaxed value after
/// the step ignores collisions, so a head-on meeting looked as cheap as one
/// lost step. But a human who has collided with the robot does not plan
/// around it: they push on, as after a block, and the meeting is a standoff
/// that costs what giving way does. A human acting at random (the idle
/// hypothesis) does not insist, and one who has never collided with the
/// robot (e.g. the `joint` human, which plans around it) is not charged:
/// charged from the first step, `bayes` lost 0.014 in mean C with the
/// `joint` human on the open 5x5 set. On the mixed congested set it made
/// its collision rate 3.2-3.3% instead of 3.6-4.1% (measured when it landed, on the congested set of assets/RESULTS.md).
pub fn predicted_clash(
    solver: &Solver,
    hypothesis: Hypothesis,
    collided: bool,
    state: &JointState,
    action: JointAction,
    next: &JointState,
    charge: f64,
) -> f64 {
    let purposeful = matches!(hypothesis, Hypothesis::Goal(_));
    let clash = collided && purposeful && is_collision_step(solver.level(), &[*state, *next], &[action], 0);
    if clash { charge } else { 0.0 }
}

/// The target the chosen action serves: the action is an expectation over
/// every hypothesis, so the most likely one's target can lie behind it (at
/// T=0 on 02 it named the carrot and stepped away from it). This names the
/// target of the likeliest hypothesis the action goes toward; `None` when
/// it goes toward none.
fn served_target(solver: &Solver, splits: &mut Splits, state: &JointState, belief: &Belief, action: Action) -> Option<SubGoal> {
    let r = state.robot?;
    let level = solver.level();
    let next = step(level, state, JointAction::new(action, Action::Wait)).robot?;
    let toward = |cells: &[Pos]| {
        let d = |p: Pos| cells.iter().filter_map(|c| solver.dist(p, *c)).min();
        (action == Action::Interact && cells.contains(&r.pos)) || matches!((d(r.pos), d(next.pos)), (Some(a), Some(b)) if b < a)
    };
    let mut hs = hypotheses(belief);
    hs.sort_by(|a, b| b.1.total_cmp(&a.1));
    hs.into_iter().filter_map(|(g, _)| robot_target(solver, &r, hypothesis_value(solver, splits, state, Some(g)).robot_items)).find(|t| {
        match t {
            SubGoal::Item(k) => toward(&[level.items[*k as usize].pos]),
            SubGoal::Deliver => toward(&level.goals),
        }
    })
}

/// The explanation shared by `bayes` and `mcts`: the posterior, the
/// predicted goal and action, and the robot's target under that goal.
pub fn explain(
    solver: &Solver,
    splits: &mut Splits,
    state: &JointState,
    belief: &Belief,
    persist: Option<Action>,
    action_values: Vec<super::ActionValue>,
) -> Explanation {
    let predicted_goal = belief.most_likely();
    let predicted_action = state.human.map(|_| {
        let mut marginal = [0.0; 6];
        for (g, p) in hypotheses(belief) {
            let pa = hypothesis_actions(solver, state, g, belief.params().beta, persist);
            for a in Action::ALL {
                marginal[a.index()] += p * pa[a.index()];
            }
        }
        Action::ALL.into_iter().fold(Action::Wait, |b, a| if marginal[a.index()] > marginal[b.index()] + 1e-12 { a } else { b })
    });
    let hypothesis = if belief.idle() > 0.5 { Some(Hypothesis::Idle) } else { predicted_goal.map(Hypothesis::Goal) };
    let target = state.robot.and_then(|r| robot_target(solver, &r, hypothesis_value(solver, splits, state, hypothesis).robot_items));
    Explanation {
        predicted_action,
        predicted_goal,
        target,
        belief: belief.probs().to_vec(),
        action_values,
        giving_way: None,
        fallback: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::level::Level;
    use std::collections::BTreeMap;

    fn solver(map: &str) -> Solver {
        Solver::new(&Level::from_map("t", "", 200, map, BTreeMap::new()).unwrap())
    }

    fn sum(b: &Belief) -> f64 {
        b.probs().iter().map(|(_, p)| p).sum()
    }

    #[test]
    fn uniform_prior_and_update_toward_the_goal() {
        // Carrot (0,0) = item 0 on the left, lettuce (4,0) = item 1 on the right.
        let s = solver("c...l\n.....\n..H..\n.....\nR...G\n");
        let params = BeliefParams { prior: Prior::Uniform, switch: 0.0, ..Default::default() };
        let start = JointState::start(s.level());
        let mut b = Belief::new(&s, &start, params);
        assert_eq!(b.p(SubGoal::Item(0)), 0.5);
        let next = step(s.level(), &start, JointAction::new(Action::Wait, Action::Right));
        b.observe(&s, &start, Action::Right, &next);
        assert!(b.p(SubGoal::Item(1)) > 0.9, "{:?}", b.probs());
        assert!((sum(&b) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn switch_keeps_every_goal_possible() {
        let s = solver("c...l\n.....\n..H..\n.....\nR...G\n");
        let params = BeliefParams { prior: Prior::Uniform, switch: 0.1, ..Default::default() };
        let mut state = JointState::start(s.level());
        let mut b = Belief::new(&s, &state, params);
        for a in [Action::Right, Action::Up, Action::Right] {
            let next = step(s.level(), &state, JointAction::new(Action::Wait, a));
            b.observe(&s, &state, a, &next);
            state = next;
        }
        // At least ε·prior survives on the goal the human walks away from.
        assert!(b.p(SubGoal::Item(0)) >= 0.1 * 0.5 - 1e-12);
        assert_eq!(b.most_likely(), Some(SubGoal::Item(1)));
    }

    #[test]
    fn pick_up_resets_to_deliver_and_robot_pick_up_drops_the_goal() {
        let s = solver("cH..l\n.....\n.....\n.....\nR...G\n");
        let params = BeliefParams::default();
        let start = JointState::start(s.level());
        let mut b = Belief::new(&s, &start, params);
        let after_left = step(s.level(), &start, JointAction::new(Action::Wait, Action::Left));
        b.observe(&s, &start, Action::Left, &after_left);
        let picked = step(s.level(), &after_left, JointAction::new(Action::Wait, Action::Interact));
        b.observe(&s, &after_left, Action::Interact, &picked);
        assert_eq!(b.probs(), &[(SubGoal::Deliver, 1.0)]);

        // The robot takes the carrot from under the human's nose.
        let s = solver("Rc..l\n.....\n.....\n..H..\n....G\n");
        let start = JointState::start(s.level());
        let mut b = Belief::new(&s, &start, params);
        let moved = step(s.level(), &start, JointAction::new(Action::Right, Action::Up));
        b.observe(&s, &start, Action::Up, &moved);
        let taken = step(s.level(), &moved, JointAction::new(Action::Interact, Action::Up));
        b.observe(&s, &moved, Action::Up, &taken);
        assert_eq!(b.probs().len(), 1);
        assert_eq!(b.most_likely(), Some(SubGoal::Item(1)));
    }

    #[test]
    fn goal_conditioned_value_leaves_the_humans_item_to_the_human() {
        // Robot and human equally far from the carrot; the human heads for it.
        let s = solver("..c..\n.....\nR...H\n.....\n..l.G\n");
        let start = JointState::start(s.level());
        let v = goal_conditioned_value(&s, &mut Splits::default(), &start, Some(SubGoal::Item(0)));
        assert_eq!(v.robot_items & 1, 0);
        let free = goal_conditioned_value(&s, &mut Splits::default(), &start, None);
        assert!(free.team <= v.team);
        assert_eq!(goal_conditioned_value(&s, &mut Splits::default(), &start, Some(SubGoal::Deliver)), free);
    }

    #[test]
    fn the_robot_goes_for_the_item_the_human_is_not_heading_for() {
        // Two items, both agents in the middle row; the human has stepped
        // toward the lettuce (right), so the robot should head for the carrot.
        let s = solver("c...l\n.....\n.RH..\n.....\n....G\n");
        let start = JointState::start(s.level());
        let next = step(s.level(), &start, JointAction::new(Action::Wait, Action::Right));
        let states = [start, next];
        let actions = [JointAction::new(Action::Wait, Action::Right)];
        let ctx = Context { solver: &s, states: &states, actions: &actions };
        let mut m = Bayes::new(Arc::new(s.clone()), BeliefParams::default());
        let d = m.decide_with(&ctx);
        assert_eq!(d.explanation.predicted_goal, Some(SubGoal::Item(1)));
        assert_eq!(d.explanation.target, Some(SubGoal::Item(0)));
        assert!(matches!(d.action, Action::Left | Action::Up), "{d:?}");
        assert!((d.explanation.belief.iter().map(|(_, p)| p).sum::<f64>() - 1.0).abs() < 1e-9);
        // Same context, same decision (the tracker restarts cleanly).
        let mut again = Bayes::new(Arc::new(s.clone()), BeliefParams::default());
        assert_eq!(again.decide_with(&ctx), d);
        assert_eq!(m.decide_with(&ctx), d);
    }

    /// A robot carrying the carrot beside the goal the human stands on, the
    /// human holding the lettuce (about to deliver it), or with nothing in
    /// hand and the lettuce still on the floor (about to leave).
    fn beside_the_human_on_the_goal(human_holds: bool) -> (Solver, JointState) {
        let s = solver("c.RG.\n..H..\n....l\n");
        let mut state = JointState::start(s.level());
        state.robot = Some(AgentState { pos: Pos { x: 2, y: 0 }, holding: Some(0) });
        state.human = Some(AgentState { pos: Pos { x: 3, y: 0 }, holding: human_holds.then_some(1) });
        state.floor = if human_holds { 0 } else { 1 << 1 };
        (s, state)
    }

    #[test]
    fn the_robot_does_not_bump_into_a_human_who_is_likely_to_stay() {
        // About to deliver, the human stays: Right would only bump into them
        // (it gains only if they leave after all, which is unlikely).
        let (s, state) = beside_the_human_on_the_goal(true);
        let states = [state];
        let ctx = Context { solver: &s, states: &states, actions: &[] };
        let d = Bayes::new(Arc::new(s.clone()), BeliefParams::default()).decide_with(&ctx);
        assert_eq!(d.explanation.predicted_action, Some(Action::Interact));
        assert_eq!(d.action, Action::Wait, "{d:?}");
        // About to leave for the lettuce, the human frees the goal: the robot
        // steps onto it behind them.
        let (s, state) = beside_the_human_on_the_goal(false);
        let states = [state];
        let ctx = Context { solver: &s, states: &states, actions: &[] };
        let d = Bayes::new(Arc::new(s.clone()), BeliefParams::default()).decide_with(&ctx);
        assert_eq!(d.action, Action::Right, "{d:?}");
    }

    #[test]
    fn after_a_collision_the_robot_steps_off_a_head_on_meeting() {
        // The human carries the carrot to the goal on the left, through the
        // robot's cell; the robot heads for the lettuce on the right,
        // through the human's. Going around costs the robot two steps.
        let s = solver("...c..\nG.RH.l\n......\n");
        let mut state = JointState::start(s.level());
        state.human = Some(AgentState { pos: Pos { x: 3, y: 1 }, holding: Some(0) });
        state.floor = 1 << 1;
        let belief = Belief::new(&s, &state, BeliefParams::default());
        let decide = |collided| decide_by_expectation(&s, &mut Splits::default(), &state, &belief, None, collided, None);
        // Never collided: the human may plan around the robot, and the
        // relaxed value rates the meeting as one lost step: it presses on.
        let first = decide(false);
        assert_eq!(first.explanation.predicted_action, Some(Action::Left));
        assert!(!matches!(first.action, Action::Up | Action::Down), "{first:?}");
        // Once they have collided, a head-on meeting costs what giving way
        // does: the robot steps off the human's way.
        let after = decide(true);
        assert!(matches!(after.action, Action::Up | Action::Down), "{after:?}");
    }

    /// The value over every split, as it was computed before the frontier.
    fn over_every_split(s: &Solver, state: &JointState, goal: Option<SubGoal>) -> RelaxedValue {
        let (r, h) = (state.robot.unwrap(), state.human.unwrap());
        let (rest, first, after) = match goal {
            Some(SubGoal::Item(k)) if is_open(&h, state.floor, SubGoal::Item(k)) => {
                let pos = s.level().items[k as usize].pos;
                (state.floor & !(1 << k), s.dist(h.pos, pos).map_or(u32::MAX / 4, |d| d + 1), AgentState { pos, holding: Some(k) })
            }
            _ => (state.floor, 0, h),
        };
        let mut best = RelaxedValue { team: u32::MAX, work: u32::MAX, robot_items: 0 };
        let mut sub = rest;
        loop {
            let (a, b) = (s.solo_cost(&r, sub), first + s.solo_cost(&after, rest & !sub));
            let cand = RelaxedValue { team: split_cost(a, b, s.level().goals.len() == 1), work: a + b, robot_items: sub };
            if (cand.team, cand.work) < (best.team, best.work) {
                best = cand;
            }
            if sub == 0 {
                return best;
            }
            sub = (sub - 1) & rest;
        }
    }

    #[test]
    fn the_frontier_of_splits_gives_the_value_over_every_split_tie_break_included() {
        for map in ["c.l.m\n.#.#.\nR.t.H\n.#.#.\nG.o.p\n", "c.l.m\n.#.#G\nR.t.H\n.#.#.\nG.o.p\n"] {
            let s = solver(map);
            let level = s.level();
            let mut splits = Splits::default();
            let cells: Vec<Pos> = (0..level.cells()).map(|c| level.pos_of(c)).filter(|p| s.goal_dist(*p).is_some()).collect();
            let start = JointState::start(level);
            for (i, &rp) in cells.iter().enumerate() {
                for floor in 1..=level.all_items() {
                    for holding in [None, Some(0)] {
                        let mut state = start;
                        // Item 0 is held or taken; with no item left the split is moot.
                        state.floor = floor & !(1 << 0);
                        if state.floor == 0 {
                            continue;
                        }
                        state.robot = Some(AgentState { pos: rp, holding });
                        state.human = Some(AgentState { pos: cells[(i * 7 + floor as usize) % cells.len()], holding: None });
                        let goals = (0..level.items.len() as u8).map(|k| Some(SubGoal::Item(k))).chain([None, Some(SubGoal::Deliver)]);
                        for goal in goals {
                            let value = goal_conditioned_value(&s, &mut splits, &state, goal);
                            assert_eq!(value, over_every_split(&s, &state, goal), "{map} {state:?} {goal:?}");
                        }
                    }
                }
            }
        }
    }

    /// A clock on which every reading advances the time by `step` µs.
    fn ticking(step: u64) -> Clock {
        use std::sync::atomic::{AtomicU64, Ordering};
        let now = Arc::new(AtomicU64::new(0));
        Clock::new(move || now.fetch_add(step, Ordering::Relaxed))
    }

    #[test]
    fn past_the_deadline_only_the_likeliest_hypothesis_is_weighed_and_the_explanation_says_so() {
        // The human has stepped toward the lettuce: it is the likeliest of three.
        let s = solver("c...l\n.....\n.RH..\n.....\nm...G\n");
        let start = JointState::start(s.level());
        let ja = JointAction::new(Action::Wait, Action::Right);
        let states = [start, step(s.level(), &start, ja)];
        let ctx = Context { solver: &s, states: &states, actions: &[ja] };
        let belief = BeliefTracker::new(BeliefParams::default()).update(&ctx).clone();
        let decide = |belief: &Belief, deadline: Option<Deadline>| {
            decide_by_expectation(&s, &mut Splits::default(), ctx.state(), belief, None, false, deadline)
        };
        let clock = ticking(1_000_000);
        let cut = decide(&belief, Some(Deadline::start(&clock, 16.0)));
        assert_eq!(cut.explanation.fallback, Some(Fallback::Likeliest));
        let likeliest = Belief { probs: vec![(SubGoal::Item(1), 1.0)], idle: 0.0, ..belief.clone() };
        assert_eq!(belief.most_likely(), Some(SubGoal::Item(1)));
        let alone = decide(&likeliest, None);
        assert_eq!(cut.action, alone.action);
        for (a, b) in cut.explanation.action_values.iter().zip(&alone.explanation.action_values) {
            assert!((a.value - b.value).abs() < 1e-9, "{a:?} {b:?}");
        }
        // A clock that never runs out weighs every hypothesis, as without one.
        let clock = ticking(0);
        assert_eq!(decide(&belief, Some(Deadline::start(&clock, 16.0))), decide(&belief, None));
        assert_ne!(decide(&belief, None).explanation.action_values, alone.explanation.action_values);
    }
}
