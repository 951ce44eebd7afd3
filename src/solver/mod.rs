//! The exact optima of assets/RULES.md, and bounded searches for when exact is too
//! slow.
//!
//! The joint optimum T* is found by A* ([`search`]) over packed joint states
//! whose moves are those of [`crate::world::step`] ([`packed`]; a unit test
//! compares both on random states, and the integration tests compare T*
//! with a plain breadth-first search built on `step`). Its heuristic is the
//! admissible bound of [`bound`]: the exact optimum of the relaxation in
//! which the agents ignore each other and split the remaining items, raised
//! where the cooks must take turns at a single goal. The relaxed values come
//! from a Held-Karp table over item subsets, which is also the exact solo
//! cost-to-go of one agent.
//!
//! Every plan a search returns goes through the tie-break of [`heading`]:
//! among plans of its cost, a cook's idle round trips (Left, Right) become
//! Waits, so the plan does not dither.
//!
//! Every search can be given a [`Budget`] (states kept, a time limit on a
//! clock the caller supplies). Past it, [`Solver::par_within`] gives
//! [`Par::Bounds`]: the least f still open (a proved lower bound) and the
//! cost of a plan from a weighted A* (an upper bound).

mod bound;
pub mod cache;
mod heading;
mod packed;
mod search;

use serde::{Deserialize, Serialize};
use std::fmt;

use crate::grid::{Collisions, UNREACHABLE};
use crate::level::Level;
use crate::world::{Action, Agent, AgentState, ItemSet, JointAction, JointState, Pos};
pub use bound::split_cost_apart;
use packed::{Cook, Packer, View};
use search::Weight;
pub use search::{Budget, OutOfBudget};

const INF: u32 = 1 << 20;
/// Above this many entries the per-cell table is not built and costs are
/// computed on the fly (large kitchens with many items).
const TABLE_LIMIT: usize = 1 << 23;
/// The weight of the upper-bound search of [`Solver::par_within`]: plans at
/// most three times the optimum, found quickly.
const UPPER_WEIGHT: f64 = 3.0;

/// A plan: both agents' actions, one entry per timestep.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Plan {
    pub steps: Vec<JointAction>,
}

impl Plan {
    /// The plan's length in timesteps.
    pub fn cost(&self) -> u32 {
        self.steps.len() as u32
    }
    /// One agent's actions.
    pub fn actions(&self, agent: Agent) -> impl Iterator<Item = Action> + '_ {
        self.steps.iter().map(move |ja| ja.of(agent))
    }
}

/// Par of a level: T* when the exact solve fits its budget, else the bounds
/// it proved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Par {
    /// The joint optimum T*.
    Exact(u32),
    /// T* is at least `lower` (the least f left open by the exact search)
    /// and at most `upper` (a plan found by a weighted A*; `None` when that
    /// too ran out of budget).
    Bounds { lower: u32, upper: Option<u32> },
}

impl Par {
    /// T*, when known.
    pub fn exact(self) -> Option<u32> {
        match self {
            Par::Exact(t) => Some(t),
            Par::Bounds { .. } => None,
        }
    }
    /// The best lower bound on T* (T* itself when exact).
    pub fn lower(self) -> u32 {
        match self {
            Par::Exact(t) => t,
            Par::Bounds { lower, .. } => lower,
        }
    }
    /// The best upper bound on T* (T* itself when exact).
    pub fn upper(self) -> Option<u32> {
        match self {
            Par::Exact(t) => Some(t),
            Par::Bounds { upper, .. } => upper,
        }
    }
}

/// `59`, or `≥ 40 ≤ 71` (`≥ 40` without an upper bound).
impl fmt::Display for Par {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Par::Exact(t) => f.pad(&t.to_string()),
            Par::Bounds { lower, upper: Some(u) } => f.pad(&format!("≥ {lower} ≤ {u}")),
            Par::Bounds { lower, upper: None } => f.pad(&format!("≥ {lower}")),
        }
    }
}

/// A known T*.
impl From<u32> for Par {
    fn from(t_star: u32) -> Par {
        Par::Exact(t_star)
    }
}

/// The limits of a par solve, as `--solve-timeout` and `--solve-memory`
/// give them: every solve of a level's par goes through one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveLimits {
    /// The exact search's time limit, in seconds.
    pub seconds: f64,
    /// The cap on the states kept, in bytes.
    pub memory: usize,
}

impl Default for SolveLimits {
    /// The documented defaults: [`Budget::DEFAULT_TIMEOUT_S`], [`Budget::DEFAULT_MEMORY`].
    fn default() -> SolveLimits {
        SolveLimits { seconds: Budget::DEFAULT_TIMEOUT_S, memory: Budget::DEFAULT_MEMORY }
    }
}

/// The upper-bound search's time after an exact search out of budget, at most.
const UPPER_SECONDS: f64 = 0.5;

impl SolveLimits {
    /// Par of the solver's level within these limits on `clock` (monotonic
    /// microseconds: the core has no clock of its own), ending early with
    /// the bounds proved so far once `stop` says so. Past the exact
    /// search's limit, the upper bound's search gets at most half a second
    /// more.
    pub fn solve(&self, solver: &Solver, clock: &dyn Fn() -> u64, stop: &dyn Fn() -> bool) -> Solve {
        if stop() {
            let lower = solver.heuristic(&JointState::start(solver.level()));
            return Solve { par: Par::Bounds { lower, upper: None }, plan: None, expanded: 0 };
        }
        // Once stopped the clock jumps past any limit of a search under way
        // (a search measures from its own first reading).
        let clock = || clock() + if stop() { 1 << 50 } else { 0 };
        let memory = Budget::memory(self.memory);
        let exact = memory.with_time((self.seconds * 1e6) as u64, &clock);
        let upper = memory.with_time((self.seconds.min(UPPER_SECONDS) * 1e6) as u64, &clock);
        // Stopped during the exact search: no upper bound's search after it.
        solver.par_or_bounds(&exact, &|start| if stop() { None } else { solver.plan_bounded(start, UPPER_WEIGHT, &upper) })
    }

    /// Par within the memory cap alone, for callers without a clock (a
    /// library user's [`crate::episode::RecordingSession::finish`], the
    /// picker's best scores): bounded in memory, hence in time.
    pub fn solve_without_clock(&self, solver: &Solver) -> Solve {
        let memory = Budget::memory(self.memory);
        solver.par_within(&memory, &memory)
    }
}

/// What a budgeted solve found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Solve {
    pub par: Par,
    /// An optimal plan when par is exact, else the upper bound's plan.
    pub plan: Option<Plan>,
    /// States the exact search expanded.
    pub expanded: usize,
}

/// Distance tables, the solo cost table and the bounds of one level.
#[derive(Clone, Debug)]
pub struct Solver {
    level: Level,
    cells: usize,
    n: usize,
    /// Shortest path lengths, `dist[a * cells + b]`, INF when unreachable.
    dist: Vec<u32>,
    /// Distance to the nearest goal.
    goal_dist: Vec<u32>,
    item_cell: Vec<usize>,
    /// `via_goal[p * n + k]`: from cell p through some goal to item k.
    via_goal: Vec<u32>,
    /// `after_pick[j << n | S]`: cost to finish after picking item j on its
    /// cell, with the item set S (without j) still to do.
    after_pick: Vec<u32>,
    /// `table[(p * 2 + holding) << n | S]`: exact solo cost from cell p with
    /// empty hands (0) or holding an item (1), item set S left on the floor.
    table: Option<Vec<u32>>,
    /// The fewest steps between two cooks' deliveries (see [`bound`]).
    gap: u32,
    /// Deliveries are serialised: a single goal, with collisions.
    serialise: bool,
    /// The length of the dead end the single goal ends, and each cell's depth in it.
    dead_end: u32,
    depth: Vec<u8>,
    packer: Packer,
}

impl Solver {
    pub fn new(level: &Level) -> Solver {
        let cells = level.cells();
        let n = level.n_items();
        let dist: Vec<u32> =
            (0..cells).flat_map(|from| level.distances(level.pos_of(from), None)).map(|d| if d == UNREACHABLE { INF } else { d }).collect();
        let goal_dist: Vec<u32> =
            (0..cells).map(|c| level.goals.iter().map(|g| dist[c * cells + level.index(*g)]).min().unwrap_or(INF)).collect();
        let item_cell: Vec<usize> = level.items.iter().map(|it| level.index(it.pos)).collect();
        let mut via_goal = vec![INF; cells * n];
        for p in 0..cells {
            for (k, &kc) in item_cell.iter().enumerate() {
                via_goal[p * n + k] = level
                    .goals
                    .iter()
                    .map(|g| {
                        let gi = level.index(*g);
                        dist[p * cells + gi] + dist[gi * cells + kc]
                    })
                    .min()
                    .unwrap_or(INF);
            }
        }
        let after_pick = after_pick_table(n, &item_cell, &goal_dist, &via_goal);
        // Under `collisions = "none"` the cooks never block each other: no
        // turns at the goal, no dead-end bound.
        let blocking = level.collisions == Collisions::Block;
        let single_goal = level.goals.len() == 1;
        let (dead_end, depth) =
            if single_goal && blocking { bound::dead_end(level, level.index(level.goals[0])) } else { (0, vec![0; cells]) };
        let gap = if single_goal && blocking { 2 * dead_end + 2 } else { 0 };
        let packer = Packer::new(level, blocking);
        let mut solver = Solver {
            level: level.clone(),
            cells,
            n,
            dist,
            goal_dist,
            item_cell,
            via_goal,
            after_pick,
            table: None,
            gap,
            serialise: single_goal && blocking,
            dead_end,
            depth,
            packer,
        };
        let full = 1usize << n;
        if cells * 2 * full <= TABLE_LIMIT {
            let mut table = vec![INF; cells * 2 * full];
            for p in 0..cells {
                for holding in [false, true] {
                    for s in 0..full {
                        table[((p * 2 + holding as usize) << n) | s] = solver.solo_cost_raw(p, holding, s as ItemSet);
                    }
                }
            }
            solver.table = Some(table);
        }
        solver
    }

    pub fn level(&self) -> &Level {
        &self.level
    }

    fn packer(&self) -> &Packer {
        &self.packer
    }

    /// Shortest path length between two cells (walls only; agents do not
    /// block), `None` when unreachable.
    pub fn dist(&self, a: Pos, b: Pos) -> Option<u32> {
        let d = self.dist[self.level.index(a) * self.cells + self.level.index(b)];
        (d < INF).then_some(d)
    }

    /// Distance from a cell to the nearest goal.
    pub fn goal_dist(&self, p: Pos) -> Option<u32> {
        let d = self.goal_dist[self.level.index(p)];
        (d < INF).then_some(d)
    }

    fn solo_cost_raw(&self, p: usize, holding: bool, s: ItemSet) -> u32 {
        let n = self.n;
        let s = s as usize;
        let rest = |first: &dyn Fn(usize) -> u32| {
            let mut best = INF;
            let mut left = s;
            while left != 0 {
                let k = left.trailing_zeros() as usize;
                left &= left - 1;
                best = best.min(first(k) + self.after_pick[(k << n) | (s & !(1 << k))]);
            }
            best
        };
        match (holding, s) {
            (true, 0) => self.goal_dist[p] + 1,
            (false, 0) => 0,
            (true, _) => rest(&|k| self.via_goal[p * n + k] + 2),
            (false, _) => rest(&|k| self.dist[p * self.cells + self.item_cell[k]] + 1),
        }
    }

    /// Exact cost for one agent alone to deliver what it holds and every item
    /// of `floor`, from its state (the other agent removed).
    pub fn solo_cost(&self, agent: &AgentState, floor: ItemSet) -> u32 {
        self.bound(&View { robot: Some(self.cook(agent)), human: None, floor })
    }

    fn cook(&self, a: &AgentState) -> Cook {
        Cook { cell: self.level.index(a.pos), holding: a.holding.is_some() }
    }

    /// The best split of the floor items between the agents present (the
    /// set the robot takes) and its relaxed cost ([`split_cost_apart`]).
    pub fn relaxed_split(&self, s: &JointState) -> (u32, ItemSet) {
        match (&s.robot, &s.human) {
            (Some(r), Some(h)) => self.relaxed(self.cook(r), self.cook(h), s.floor),
            (Some(r), None) => (self.solo_cost(r, s.floor), s.floor),
            (None, Some(h)) => (self.solo_cost(h, s.floor), 0),
            (None, None) => (0, 0),
        }
    }

    /// The admissible lower bound on the remaining timesteps that A* runs.
    pub fn heuristic(&self, s: &JointState) -> u32 {
        self.bound(&View::of(Packer::pack(&self.level, s)))
    }

    /// An optimal plan for the agents present in `start` (A*). With both
    /// present this is the joint optimum from that state.
    pub fn plan_from(&self, start: &JointState) -> Plan {
        self.search(start).0
    }

    /// The plan of [`Solver::plan_from`] and the number of states A* expanded.
    pub fn search(&self, start: &JointState) -> (Plan, usize) {
        search::astar(self, start, Weight::EXACT, &Budget::unlimited()).expect("an unlimited search ends with a plan")
    }

    /// An optimal plan from `start` and the states expanded, or the lower
    /// bound proved when the budget runs out first.
    pub fn plan_within(&self, start: &JointState, budget: &Budget) -> Result<(Plan, usize), OutOfBudget> {
        search::astar(self, start, Weight::EXACT, budget)
    }

    /// A plan from `start` that costs at most `weight` times the optimum
    /// (weighted A*, f = g + weight·h, with this admissible h and closed
    /// states reopened), or `None` past the budget. Much faster than the
    /// exact search where collisions make the bound loose: the fallback of
    /// a model whose exact replan does not fit its deadline.
    pub fn plan_bounded(&self, start: &JointState, weight: f64, budget: &Budget) -> Option<Plan> {
        let weight = Weight { num: (weight.max(1.0) * 16.0).round() as u32, den: 16 };
        search::astar(self, start, weight, budget).ok().map(|(plan, _)| plan)
    }

    /// Par from the level's start within `budget`, the best plan found and
    /// the states the exact search expanded: T* with an optimal plan, or,
    /// past the budget, the proved lower bound and, as the upper bound, a
    /// weighted A* plan (at most 3 T*) found within `upper_budget`.
    pub fn par_within(&self, budget: &Budget, upper_budget: &Budget) -> Solve {
        self.par_or_bounds(budget, &|start| self.plan_bounded(start, UPPER_WEIGHT, upper_budget))
    }

    /// [`Solver::par_within`] with the upper bound's plan from `upper`.
    fn par_or_bounds(&self, budget: &Budget, upper: &dyn Fn(&JointState) -> Option<Plan>) -> Solve {
        let start = JointState::start(&self.level);
        match self.plan_within(&start, budget) {
            Ok((plan, expanded)) => Solve { par: Par::Exact(plan.cost()), plan: Some(plan), expanded },
            Err(out) => {
                let plan = upper(&start);
                Solve { par: Par::Bounds { lower: out.lower, upper: plan.as_ref().map(Plan::cost) }, plan, expanded: out.expanded }
            }
        }
    }

    /// The exact optimum through `pathfinding::astar` with the same
    /// successors and bound: kept only to measure the hand-written search
    /// against it (`cobot solver-bench --compare-pathfinding`).
    pub fn optimum_by_pathfinding(&self, start: &JointState) -> u32 {
        let mut succ = Vec::with_capacity(36);
        pathfinding::prelude::astar(
            &Packer::pack(&self.level, start),
            |&key| {
                self.packer.successors(key, &mut succ);
                succ.iter().map(|&(next, _)| (next, 1u32)).collect::<Vec<_>>()
            },
            |&key| self.bound(&View::of(key)),
            |&key| Packer::finished(key),
        )
        .expect("valid levels have a plan")
        .1
    }

    /// The joint optimum from the level's start.
    pub fn joint_optimum(&self) -> Plan {
        self.plan_from(&JointState::start(&self.level))
    }

    /// One agent's optimum alone from `state` (the other removed).
    pub fn solo_plan_from(&self, state: &JointState, agent: Agent) -> Plan {
        let mut s = *state;
        match agent {
            Agent::Robot => s.human = None,
            Agent::Human => s.robot = None,
        }
        self.plan_from(&s)
    }
}

/// `after_pick[j << n | S]`: the cost to finish after picking item j on its
/// cell with the set S (without j) still on the floor (Held-Karp).
fn after_pick_table(n: usize, item_cell: &[usize], goal_dist: &[u32], via_goal: &[u32]) -> Vec<u32> {
    let full = 1usize << n;
    let mut after_pick = vec![INF; n * full];
    for s in 0..full {
        for j in 0..n {
            if s & (1 << j) != 0 {
                continue;
            }
            let v = if s == 0 {
                goal_dist[item_cell[j]] + 1
            } else {
                let mut best = INF;
                let mut rest = s;
                while rest != 0 {
                    let k = rest.trailing_zeros() as usize;
                    rest &= rest - 1;
                    best = best.min(via_goal[item_cell[j] * n + k] + 2 + after_pick[(k << n) | (s & !(1 << k))]);
                }
                best
            };
            after_pick[(j << n) | s] = v;
        }
    }
    after_pick
}

/// The relaxed cost of one split with the single-goal rule of the blocking
/// world: two last deliveries at one goal are at least two steps apart (an
/// agent delivering at step t stands on it after steps t-1 and t).
pub fn split_cost(robot: u32, human: u32, single_goal: bool) -> u32 {
    split_cost_apart(robot, human, if single_goal { 2 } else { 0 })
}

/// T* and one optimal joint plan of a level.
pub fn joint_optimum(level: &Level) -> Plan {
    Solver::new(level).joint_optimum()
}

/// One agent's optimum alone (the other removed from the grid), with its plan.
pub fn solo_optimum(level: &Level, agent: Agent) -> Plan {
    Solver::new(level).solo_plan_from(&JointState::start(level), agent)
}
