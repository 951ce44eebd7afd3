//! The exact optima of RULES.md.
//!
//! The joint optimum T* is found by A* over joint states with the step
//! function of [`crate::world`]. Its heuristic is the exact optimum of a
//! relaxation: the two agents ignore each other (no collisions) and split
//! the remaining items between them. Every real joint plan is also a plan
//! of the relaxation, so the heuristic never overestimates and is consistent;
//! A* with it is exact. The relaxed values come from a Held-Karp table over
//! item subsets, which is also the exact solo cost-to-go of one agent.

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

use crate::level::Level;
use crate::world::{Action, Agent, AgentState, ItemSet, JointAction, JointState, Pos, step};

const INF: u32 = 1 << 20;
/// Above this many entries the per-cell table is not built and costs are
/// computed on the fly (large kitchens with many items).
const TABLE_LIMIT: usize = 1 << 23;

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

/// Distance tables and the solo cost table of one level.
#[derive(Clone, Debug)]
pub struct Solver {
    level: Level,
    cells: usize,
    n: usize,
    /// Shortest path lengths, `dist[a * cells + b]`, INF when unreachable.
    dist: Vec<u32>,
    /// Distance to the nearest goal.
    goal_dist: Vec<u32>,
    /// `via_goal[p * n + k]`: from cell p through some goal to item k.
    via_goal: Vec<u32>,
    /// `after_pick[j << n | S]`: cost to finish after picking item j on its
    /// cell, with the item set S (without j) still to do.
    after_pick: Vec<u32>,
    /// `table[(p * 2 + holding) << n | S]`: exact solo cost from cell p with
    /// empty hands (0) or holding an item (1), item set S left on the floor.
    table: Option<Vec<u32>>,
}

impl Solver {
    pub fn new(level: &Level) -> Solver {
        let cells = level.cells();
        let n = level.n_items();
        let mut dist = vec![INF; cells * cells];
        for from in 0..cells {
            let p = level.pos_of(from);
            if level.is_wall(p) {
                continue;
            }
            let d = &mut dist[from * cells..(from + 1) * cells];
            d[from] = 0;
            let mut queue = VecDeque::from([p]);
            while let Some(q) = queue.pop_front() {
                let dq = d[level.index(q)];
                for a in Action::MOVES {
                    let t = crate::world::move_target(level, q, a);
                    let ti = level.index(t);
                    if d[ti] == INF {
                        d[ti] = dq + 1;
                        queue.push_back(t);
                    }
                }
            }
        }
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
                        let c = via_goal[item_cell[j] * n + k] + 2 + after_pick[(k << n) | (s & !(1 << k))];
                        best = best.min(c);
                    }
                    best
                };
                after_pick[(j << n) | s] = v;
            }
        }
        let mut solver = Solver { level: level.clone(), cells, n, dist, goal_dist, via_goal, after_pick, table: None };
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
        if holding {
            if s == 0 {
                return self.goal_dist[p] + 1;
            }
            let mut best = INF;
            let mut rest = s;
            while rest != 0 {
                let k = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                best = best.min(self.via_goal[p * n + k] + 2 + self.after_pick[(k << n) | (s & !(1 << k))]);
            }
            best
        } else {
            if s == 0 {
                return 0;
            }
            let mut best = INF;
            let mut rest = s;
            while rest != 0 {
                let k = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                let kc = self.level.index(self.level.items[k].pos);
                best = best.min(self.dist[p * self.cells + kc] + 1 + self.after_pick[(k << n) | (s & !(1 << k))]);
            }
            best
        }
    }

    /// Exact cost for one agent alone to deliver what it holds and every item
    /// of `floor`, from its state (the other agent removed).
    pub fn solo_cost(&self, agent: &AgentState, floor: ItemSet) -> u32 {
        let p = self.level.index(agent.pos);
        let holding = agent.holding.is_some();
        match &self.table {
            Some(t) => t[((p * 2 + holding as usize) << self.n) | floor as usize],
            None => self.solo_cost_raw(p, holding, floor),
        }
    }

    /// The optimum of the relaxation without collisions: the best split of
    /// the floor items between the agents present, and its cost. The split is
    /// the set of items the robot takes. Exact for a single agent.
    pub fn relaxed_split(&self, s: &JointState) -> (u32, ItemSet) {
        match (&s.robot, &s.human) {
            (Some(r), Some(h)) => {
                let f = s.floor;
                let single_goal = self.level.goals.len() == 1;
                let mut best = (INF, 0);
                let mut sub = f;
                loop {
                    let (a, b) = (self.solo_cost(r, sub), self.solo_cost(h, f & !sub));
                    // Both finishing at once means both on the goal for the
                    // last Interact: impossible with a single goal cell.
                    let c = if a == b && a > 0 && single_goal { a + 1 } else { a.max(b) };
                    if c < best.0 || (c == best.0 && sub > best.1) {
                        best = (c, sub);
                    }
                    if sub == 0 {
                        break;
                    }
                    sub = (sub - 1) & f;
                }
                best
            }
            (Some(r), None) => (self.solo_cost(r, s.floor), s.floor),
            (None, Some(h)) => (self.solo_cost(h, s.floor), 0),
            (None, None) => (if s.floor == 0 { 0 } else { INF }, 0),
        }
    }

    /// An admissible, consistent lower bound on the remaining timesteps.
    pub fn heuristic(&self, s: &JointState) -> u32 {
        self.relaxed_split(s).0
    }

    /// No work left: nothing on the floor and empty hands. (An absent agent's
    /// item counts as its own business.)
    pub fn is_finished(s: &JointState) -> bool {
        s.floor == 0 && s.held() == 0
    }

    /// The distinct successor states of `s` with one joint action reaching
    /// each, in a fixed order.
    pub fn successors(&self, s: &JointState) -> Vec<(JointState, JointAction)> {
        let robot_actions: &[Action] = if s.robot.is_some() { &Action::ALL } else { &[Action::Wait] };
        let human_actions: &[Action] = if s.human.is_some() { &Action::ALL } else { &[Action::Wait] };
        let mut out: Vec<(JointState, JointAction)> = Vec::with_capacity(36);
        for &ra in robot_actions {
            for &ha in human_actions {
                let ja = JointAction::new(ra, ha);
                let next = step(&self.level, s, ja);
                if !out.iter().any(|(o, _)| *o == next) {
                    out.push((next, ja));
                }
            }
        }
        out
    }

    /// An optimal plan for the agents present in `start` (A*). With both
    /// present this is the joint optimum from that state.
    pub fn plan_from(&self, start: &JointState) -> Plan {
        let path = pathfinding::directed::astar::astar(
            start,
            |s| self.successors(s).into_iter().map(|(n, _)| (n, 1u32)),
            |s| self.heuristic(s),
            Solver::is_finished,
        );
        let (states, _) = path.expect("validated levels are always solvable");
        let steps = states
            .windows(2)
            .map(|w| {
                self.successors(&w[0])
                    .into_iter()
                    .find(|(n, _)| *n == w[1])
                    .map(|(_, ja)| ja)
                    .expect("consecutive states of a path are one step apart")
            })
            .collect();
        Plan { steps }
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

/// T* and one optimal joint plan of a level.
pub fn joint_optimum(level: &Level) -> Plan {
    Solver::new(level).joint_optimum()
}

/// One agent's optimum alone (the other removed from the grid), with its plan.
pub fn solo_optimum(level: &Level, agent: Agent) -> Plan {
    Solver::new(level).solo_plan_from(&JointState::start(level), agent)
}
