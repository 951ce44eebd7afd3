//! `mcts`: Monte Carlo tree search over the robot's actions (the future work
//! of thesis 7.1), written here: its simulations sample the Bayesian human
//! model of this kitchen and value leaves with the solver, which a generic
//! MCTS crate would leave to us anyway.
//!
//! Each simulation draws the human's sub-goal from the `bayes` posterior
//! ([`super::bayes::Belief`]), then walks down a tree of joint states: the
//! robot's action by UCT (mean cost minus an exploration bonus), the
//! human's action sampled from the Boltzmann human model toward the drawn
//! goal, which changes as in the belief (a pick-up makes it `Deliver`, a
//! delivery or a lost item draws a new one from the prior, and it switches
//! with the switch probability). A new node is valued by its [`Leaf`]: the
//! goal-conditioned relaxed joint optimum, or a short rollout followed by it.
//! The robot plays the most visited action.
//!
//! Budget: `rollouts: Some(N)` runs exactly N simulations and is
//! deterministic for a seed (the deadline does not cut it: that is what it
//! is for). Otherwise the search runs for `budget_ms`, and never past
//! `deadline_ms` ([`super::deadline`]), less what the explanation after it
//! took the decision before, as measured by an injected [`Clock`] (the core
//! has no clock: the binary passes one built on `Instant`), and stops
//! sooner once the most visited action can no longer be overtaken
//! ([`SETTLED`]); without a clock it runs
//! [`SIMULATIONS_WITHOUT_CLOCK`] simulations. Every random draw comes from a
//! `ChaCha8Rng` seeded by the model's seed, the timestep and the state, so a
//! decision depends only on its inputs (and, with a clock, on how many
//! simulations fit in the budget).
//!
//! The `solver` leaf is the default: on the tuning problem set (seed 7, 300
//! simulations per decision) it beat rollouts by 0.10 to 0.24 in mean C for
//! every simulated human, because a rollout's sampled human is much noisier
//! than the relaxed value is wrong. The depth (12) and the exploration
//! constant (1 timestep) were tried at 2, 4, 12 and 0.3, 1: differences
//! within 0.05 and not consistent across humans.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

use super::bayes::{
    Belief, BeliefParams, BeliefTracker, Hypothesis, Splits, blocked_human_move, distinct_robot_actions, explain, hypotheses,
    hypothesis_actions, hypothesis_value, prior, robot_target, standoff_with,
};
pub use super::deadline::Clock;
use super::human_model::is_open;
use super::{ActionValue, Decision};
use crate::agent::{Context, SubGoal};
use crate::solver::Solver;
use crate::world::{Action, JointAction, JointState, move_target, step};

/// Simulations per decision when neither `rollouts` nor a clock is given.
pub const SIMULATIONS_WITHOUT_CLOCK: u32 = 1000;
/// A bound on the tree's size whatever the budget (about 400 bytes a node).
const MAX_SIMULATIONS: u32 = 200_000;
/// How far ahead the most visited action must be, in simulations left at
/// the mean pace, for a timed search to stop before its budget. A search's
/// last simulations ran up to 1.75 times faster than its mean pace so far,
/// so the action would have changed by the end of the budget in 5 of 3623
/// decisions on the shipped levels at 1, and at 1.5 in 0 of 3593 there and
/// 12 of 38405 on the mixed set (`--budget-ms 2`); at 2 in none of 3593 and
/// 38294, which stopped at 8.0 and 1.70 ms at the median (`bench --times
/// --clock cpu`, each decision searched on to its budget to compare).
const SETTLED: f64 = 2.0;
/// Steps of a rollout before the relaxed value takes over.
const ROLLOUT_STEPS: u32 = 8;

/// How a new node of the tree is valued.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Leaf {
    /// The goal-conditioned relaxed joint optimum of the solver.
    #[default]
    Solver,
    /// A rollout of a few steps (robot toward its relaxed target, human
    /// sampled), then the relaxed value.
    Rollout,
}

/// The parameters of `mcts`.
#[derive(Clone, Debug, PartialEq)]
pub struct MctsParams {
    pub belief: BeliefParams,
    /// Time per decision, with a clock.
    pub budget_ms: f64,
    /// The decision's deadline ([`super::deadline`]): the search budget
    /// counts inside it.
    pub deadline_ms: f64,
    /// Exactly this many simulations per decision (no clock needed).
    pub rollouts: Option<u32>,
    pub leaf: Leaf,
    /// UCT exploration constant, in timesteps.
    pub exploration: f64,
    /// Steps below the root after which a simulation stops at its leaf value.
    pub depth: u32,
}

impl Default for MctsParams {
    fn default() -> Self {
        MctsParams {
            belief: BeliefParams::default(),
            budget_ms: 10.0,
            deadline_ms: super::deadline::DEFAULT_DEADLINE_MS,
            rollouts: None,
            leaf: Leaf::Solver,
            exploration: 1.0,
            depth: 12,
        }
    }
}

/// No child yet.
const NONE: u32 = u32::MAX;

/// One robot action of a node.
#[derive(Clone, Copy)]
struct Edge {
    action: Action,
    visits: u32,
    total: f64,
    /// First of this edge's children in `Tree::links`, or `NONE`.
    first_child: u32,
}

/// A child state of an edge (a list through `next`).
#[derive(Clone, Copy)]
struct Link {
    state: JointState,
    node: u32,
    next: u32,
}

#[derive(Clone, Copy)]
struct Node {
    state: JointState,
    visits: u32,
    /// This node's edges are `Tree::edges[first_edge..first_edge + n_edges]`.
    first_edge: u32,
    n_edges: u8,
}

/// The search tree in three flat arenas of plain values, kept between
/// decisions: nothing to allocate or free per node, which would otherwise
/// cost a millisecond or two per decision.
#[derive(Default)]
struct Tree {
    nodes: Vec<Node>,
    edges: Vec<Edge>,
    links: Vec<Link>,
}

/// The Monte Carlo tree search partner.
pub struct Mcts {
    solver: Arc<Solver>,
    params: MctsParams,
    clock: Option<Clock>,
    seed: u64,
    tracker: BeliefTracker,
    tree: Tree,
    /// The leaves' relaxed values reuse their splits across simulations and
    /// decisions.
    splits: Splits,
    /// What the last decision took after its search (the explanation), in
    /// microseconds: kept free in the budget of the next one.
    tail_us: u64,
}

impl Mcts {
    pub fn new(solver: Arc<Solver>, params: MctsParams, clock: Option<Clock>, seed: u64) -> Mcts {
        let tracker = BeliefTracker::new(params.belief);
        Mcts { solver, params, clock, seed, tracker, tree: Tree::default(), splits: Splits::default(), tail_us: 0 }
    }

    /// The robot's action for the coming step, with visit counts and mean
    /// costs per action and the belief simulations drew from.
    pub fn decide_with(&mut self, ctx: &Context) -> Decision {
        let started = self.clock.as_ref().map(Clock::micros);
        let belief = self.tracker.update(ctx).clone();
        let state = *ctx.state();
        let seed = self.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ state.hash64() ^ (ctx.t() as u64).rotate_left(32);
        let persist = blocked_human_move(ctx);
        let rng = ChaCha8Rng::seed_from_u64(seed);
        let mut search = Search::new(&self.solver, &self.params, &belief, state, persist, rng, (&mut self.tree, &mut self.splits));
        match (self.params.rollouts, &self.clock, started) {
            (Some(n), _, _) => (0..n.min(MAX_SIMULATIONS)).for_each(|_| search.simulate()),
            (None, Some(clock), Some(t0)) => {
                let budget_us = (self.params.budget_ms.min(self.params.deadline_ms) * 1000.0) as u64;
                search.run_until(clock, t0, budget_us.saturating_sub(self.tail_us));
            }
            _ => (0..SIMULATIONS_WITHOUT_CLOCK).for_each(|_| search.simulate()),
        }
        let searched = self.clock.as_ref().map(Clock::micros);
        let values = search.root_values();
        // Most visits; among equals the lower mean cost, then `Action::ALL` order.
        let best = values.iter().fold(None::<&ActionValue>, |b, v| match b {
            Some(b) if (b.visits, -b.value) >= (v.visits, -v.value) => Some(b),
            _ => Some(v),
        });
        let action = best.map_or(Action::Wait, |v| v.action);
        // An action the search never tried has no value: listed with one
        // (files store NaN as 0), it would read as the best.
        let visited = values.into_iter().filter(|v| v.visits > 0).collect();
        let explanation = explain(&self.solver, &mut self.splits, &state, &belief, persist, visited);
        if let (Some(clock), Some(t)) = (&self.clock, searched) {
            self.tail_us = clock.micros().saturating_sub(t);
        }
        Decision { action, explanation }
    }
}

impl super::AiModel for Mcts {
    fn kind(&self) -> super::ModelKind {
        super::ModelKind::Mcts
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        self.decide_with(ctx)
    }
}

struct Search<'a> {
    solver: &'a Solver,
    params: &'a MctsParams,
    /// A blocked human move the human is likely to repeat at the root.
    persist: Option<Action>,
    hypotheses: Vec<(Hypothesis, f64)>,
    tree: &'a mut Tree,
    splits: &'a mut Splits,
    rng: ChaCha8Rng,
}

impl<'a> Search<'a> {
    fn new(
        solver: &'a Solver,
        params: &'a MctsParams,
        belief: &'a Belief,
        root: JointState,
        persist: Option<Action>,
        rng: ChaCha8Rng,
        (tree, splits): (&'a mut Tree, &'a mut Splits),
    ) -> Search<'a> {
        tree.nodes.clear();
        tree.edges.clear();
        tree.links.clear();
        let mut s = Search { solver, params, persist, hypotheses: hypotheses(belief), tree, splits, rng };
        s.add_node(root);
        s
    }

    fn add_node(&mut self, state: JointState) -> u32 {
        let first_edge = self.tree.edges.len() as u32;
        let actions = distinct_robot_actions(self.solver, &state);
        for &action in &actions {
            self.tree.edges.push(Edge { action, visits: 0, total: 0.0, first_child: NONE });
        }
        self.tree.nodes.push(Node { state, visits: 0, first_edge, n_edges: actions.len() as u8 });
        (self.tree.nodes.len() - 1) as u32
    }

    fn edges(&self, node: u32) -> &[Edge] {
        let n = &self.tree.nodes[node as usize];
        &self.tree.edges[n.first_edge as usize..n.first_edge as usize + n.n_edges as usize]
    }

    /// Simulations until the clock reads `end_us`, or until the answer is
    /// settled. At least one, so that every decision has values; no new one
    /// that would, at the mean pace, end past `end_us`; none once the most
    /// visited action leads every other by more than [`SETTLED`] times the
    /// simulations left at that pace, so that no other can become the most
    /// visited: the player waits no longer than the answer needs.
    fn run_until(&mut self, clock: &Clock, t0: u64, end_us: u64) {
        let searching = clock.micros();
        let mut n: u64 = 0;
        loop {
            let now = clock.micros();
            let spent = now.saturating_sub(searching);
            let pace = spent / n.max(1);
            let left = end_us.saturating_sub(now.saturating_sub(t0));
            // lead > SETTLED × left / (spent / n), without dividing by zero
            let settled = || self.root_lead() as f64 * spent as f64 > SETTLED * left as f64 * n as f64;
            if n >= MAX_SIMULATIONS as u64 || (n > 0 && (left <= pace || settled())) {
                break;
            }
            self.simulate();
            n += 1;
        }
    }

    /// How many more visits the root's most visited action has than the
    /// next (all of them with a single action).
    fn root_lead(&self) -> u32 {
        let (mut first, mut second) = (0, 0);
        for e in self.edges(0) {
            if e.visits > first {
                (first, second) = (e.visits, first);
            } else if e.visits > second {
                second = e.visits;
            }
        }
        first - second
    }

    fn root_values(&self) -> Vec<ActionValue> {
        self.edges(0)
            .iter()
            .map(|e| ActionValue {
                action: e.action,
                visits: e.visits,
                value: if e.visits == 0 { f64::NAN } else { e.total / e.visits as f64 },
            })
            .collect()
    }

    /// Draws from a discrete distribution; `None` when it is empty.
    fn draw<T: Copy>(&mut self, probs: &[(T, f64)]) -> Option<T> {
        let mut u: f64 = self.rng.random::<f64>();
        for &(g, p) in probs {
            if u < p {
                return Some(g);
            }
            u -= p;
        }
        probs.last().map(|(g, _)| *g)
    }

    fn draw_goal(&mut self, state: &JointState) -> Option<Hypothesis> {
        self.draw(&prior(self.solver, state, self.params.belief)).map(Hypothesis::Goal)
    }

    fn human_action(&mut self, state: &JointState, goal: Option<Hypothesis>, at_root: bool) -> Action {
        let (Some(_), Some(g)) = (state.human, goal) else { return Action::Wait };
        let persist = if at_root { self.persist } else { None };
        let p = hypothesis_actions(self.solver, state, g, self.params.belief.beta, persist);
        let mut u: f64 = self.rng.random::<f64>();
        for a in Action::ALL {
            if u < p[a.index()] {
                return a;
            }
            u -= p[a.index()];
        }
        Action::Wait
    }

    /// The human's sub-goal after a step, as the belief models it.
    fn next_goal(&mut self, before: &JointState, after: &JointState, goal: Option<Hypothesis>) -> Option<Hypothesis> {
        let (Some(hb), Some(ha)) = (before.human, after.human) else { return None };
        let open = match goal {
            Some(Hypothesis::Idle) => return goal,
            Some(Hypothesis::Goal(g)) => is_open(&ha, after.floor, g),
            None => false,
        };
        if hb.holding != ha.holding || !open || self.rng.random::<f64>() < self.params.belief.switch {
            return self.draw_goal(after);
        }
        goal
    }

    /// The index in `Tree::edges` of the edge UCT picks.
    fn select(&self, node: u32) -> usize {
        let n = &self.tree.nodes[node as usize];
        let first = n.first_edge as usize;
        let edges = self.edges(node);
        if let Some(i) = edges.iter().position(|e| e.visits == 0) {
            return first + i;
        }
        let ln = (n.visits.max(1) as f64).ln();
        let mut best = (f64::INFINITY, first);
        for (i, e) in edges.iter().enumerate().map(|(i, e)| (first + i, e)) {
            let score = e.total / e.visits as f64 - self.params.exploration * (ln / e.visits as f64).sqrt();
            if score < best.0 {
                best = (score, i);
            }
        }
        best.1
    }

    fn leaf_value(&mut self, state: &JointState, goal: Option<Hypothesis>) -> f64 {
        match self.params.leaf {
            Leaf::Solver => hypothesis_value(self.solver, self.splits, state, goal).cost(),
            Leaf::Rollout => self.rollout(*state, goal),
        }
    }

    /// A few steps of the robot heading for its relaxed target with the human
    /// sampled, then the relaxed value.
    fn rollout(&mut self, mut state: JointState, mut goal: Option<Hypothesis>) -> f64 {
        let level = self.solver.level();
        let mut steps = 0.0;
        for _ in 0..ROLLOUT_STEPS {
            if state.is_done(level) {
                return steps;
            }
            let ar = self.greedy_robot_action(&state, goal);
            let ah = self.human_action(&state, goal, false);
            let next = step(level, &state, JointAction::new(ar, ah));
            goal = self.next_goal(&state, &next, goal);
            state = next;
            steps += 1.0;
        }
        steps + hypothesis_value(self.solver, self.splits, &state, goal).cost()
    }

    fn greedy_robot_action(&mut self, state: &JointState, goal: Option<Hypothesis>) -> Action {
        let Some(r) = state.robot else { return Action::Wait };
        let solver = self.solver;
        let level = solver.level();
        let items = hypothesis_value(solver, self.splits, state, goal).robot_items;
        let cost_from = |p| match robot_target(solver, &r, items) {
            Some(SubGoal::Deliver) => solver.goal_dist(p),
            Some(SubGoal::Item(k)) => solver.dist(p, level.items[k as usize].pos),
            None => None,
        };
        match cost_from(r.pos) {
            None => Action::Wait,
            Some(0) => Action::Interact,
            Some(d) => Action::MOVES.into_iter().find(|&a| cost_from(move_target(level, r.pos, a)) == Some(d - 1)).unwrap_or(Action::Wait),
        }
    }

    fn simulate(&mut self) {
        let level = self.solver.level();
        let hypotheses = std::mem::take(&mut self.hypotheses);
        let mut goal = self.draw(&hypotheses);
        self.hypotheses = hypotheses;
        let mut node = 0u32;
        // (node, edge, cost of the step)
        let mut path: Vec<(u32, usize, f64)> = Vec::with_capacity(self.params.depth as usize);
        let leaf = loop {
            let state = self.tree.nodes[node as usize].state;
            if state.is_done(level) {
                break 0.0;
            }
            if path.len() as u32 >= self.params.depth {
                break self.leaf_value(&state, goal);
            }
            let e = self.select(node);
            let ar = self.tree.edges[e].action;
            let at_root = path.is_empty();
            let ah = self.human_action(&state, goal, at_root);
            let next = step(level, &state, JointAction::new(ar, ah));
            goal = self.next_goal(&state, &next, goal);
            let cost = 1.0 + if at_root { standoff_with(&state, &next, self.persist, self.params.belief.tuning.standoff) } else { 0.0 };
            path.push((node, e, cost));
            let mut link = self.tree.edges[e].first_child;
            while link != NONE && self.tree.links[link as usize].state != next {
                link = self.tree.links[link as usize].next;
            }
            if link != NONE {
                node = self.tree.links[link as usize].node;
            } else {
                let child = self.add_node(next);
                let first = self.tree.edges[e].first_child;
                self.tree.links.push(Link { state: next, node: child, next: first });
                self.tree.edges[e].first_child = (self.tree.links.len() - 1) as u32;
                break if next.is_done(level) { 0.0 } else { self.leaf_value(&next, goal) };
            }
        };
        let mut value = leaf;
        for &(n, e, cost) in path.iter().rev() {
            value += cost;
            self.tree.nodes[n as usize].visits += 1;
            let edge = &mut self.tree.edges[e];
            edge.visits += 1;
            edge.total += value;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::level::Level;
    use std::collections::BTreeMap;

    fn solver(map: &str) -> Arc<Solver> {
        Arc::new(Solver::new(&Level::from_map("t", "", 200, map, BTreeMap::new()).unwrap()))
    }

    fn params(n: u32, leaf: Leaf) -> MctsParams {
        MctsParams { rollouts: Some(n), leaf, ..Default::default() }
    }

    #[test]
    fn actions_the_search_never_tried_are_not_listed_with_a_value() {
        // Two simulations cannot try all five actions that change something.
        let s = solver("c...l\n.....\n.RH..\n.....\nm...G\n");
        let states = [JointState::start(s.level())];
        let ctx = Context { solver: &s, states: &states, actions: &[] };
        let d = Mcts::new(s.clone(), params(2, Leaf::Solver), None, 7).decide_with(&ctx);
        let values = &d.explanation.action_values;
        assert!(!values.is_empty() && values.len() < 5, "{values:?}");
        assert!(values.iter().all(|v| v.visits > 0 && v.value.is_finite()), "{values:?}");
    }

    #[test]
    fn rollouts_are_deterministic_for_a_seed() {
        let s = solver("c...l\n.....\n.RH..\n.....\nm...G\n");
        let states = [JointState::start(s.level())];
        let ctx = Context { solver: &s, states: &states, actions: &[] };
        for leaf in [Leaf::Solver, Leaf::Rollout] {
            let a = Mcts::new(s.clone(), params(300, leaf), None, 7).decide_with(&ctx);
            let b = Mcts::new(s.clone(), params(300, leaf), None, 7).decide_with(&ctx);
            assert_eq!(a, b);
            let visits: u32 = a.explanation.action_values.iter().map(|v| v.visits).sum();
            assert_eq!(visits, 300);
        }
    }

    #[test]
    fn a_lone_robot_walks_to_its_item() {
        // No human: the search is over the robot alone; Left reaches the carrot.
        let s = solver(".cR..\n.....\n..H..\n.....\n....G\n");
        let mut st = JointState::start(s.level());
        st.human = None;
        let states = [st];
        let ctx = Context { solver: &s, states: &states, actions: &[] };
        let d = Mcts::new(s.clone(), params(200, Leaf::Solver), None, 1).decide_with(&ctx);
        assert_eq!(d.action, Action::Left, "{:?}", d.explanation.action_values);
        assert!(d.explanation.belief.is_empty());
    }

    /// Simulations of one decision on a fake clock that advances 100 µs
    /// per reading.
    fn simulations_on_a_fake_clock(p: MctsParams) -> u32 {
        use std::sync::atomic::{AtomicU64, Ordering};
        let ticks = Arc::new(AtomicU64::new(0));
        let clock = Clock::new(move || ticks.fetch_add(100, Ordering::Relaxed));
        let s = solver("c...l\n.....\n.RH..\n.....\nm...G\n");
        let states = [JointState::start(s.level())];
        let ctx = Context { solver: &s, states: &states, actions: &[] };
        let d = Mcts::new(s.clone(), p, Some(clock), 3).decide_with(&ctx);
        d.explanation.action_values.iter().map(|v| v.visits).sum()
    }

    #[test]
    fn the_budget_stops_the_search_by_the_clock() {
        // A 1 ms budget stops after about ten simulations.
        let visits = simulations_on_a_fake_clock(MctsParams { budget_ms: 1.0, ..Default::default() });
        assert!((5..=12).contains(&visits), "{visits}");
    }

    #[test]
    fn a_settled_search_stops_before_its_budget() {
        // A lone robot beside its carrot: Left leads from the start. On a
        // clock of 1 µs a reading, a 10 ms budget is room for about 10000
        // simulations; the search stops once Left cannot be overtaken.
        use std::sync::atomic::{AtomicU64, Ordering};
        let ticks = Arc::new(AtomicU64::new(0));
        let clock = Clock::new(move || ticks.fetch_add(1, Ordering::Relaxed));
        let s = solver(".cR..\n.....\n..H..\n.....\n....G\n");
        let mut st = JointState::start(s.level());
        st.human = None;
        let states = [st];
        let ctx = Context { solver: &s, states: &states, actions: &[] };
        let d = Mcts::new(s.clone(), MctsParams::default(), Some(clock), 1).decide_with(&ctx);
        let all: u32 = d.explanation.action_values.iter().map(|v| v.visits).sum();
        assert_eq!(d.action, Action::Left, "{:?}", d.explanation.action_values);
        assert!((100..9000).contains(&all), "{all}");
    }

    #[test]
    fn the_budget_counts_inside_the_deadline() {
        // A 10 ms budget inside a 1 ms deadline stops as a 1 ms budget does.
        let visits = simulations_on_a_fake_clock(MctsParams { budget_ms: 10.0, deadline_ms: 1.0, ..Default::default() });
        assert!((5..=12).contains(&visits), "{visits}");
    }
}
