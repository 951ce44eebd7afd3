//! The exact optima of RULES.md.
//!
//! The joint optimum T* is found by A* over packed joint states whose moves
//! follow the rules of [`crate::world::step`] (the tests check both against a
//! plain breadth-first search built on `step`). Its heuristic is the exact
//! optimum of a relaxation: the two agents ignore each other (no collisions)
//! and split the remaining items between them, with one admissible
//! correction for a single goal cell ([`split_cost`]). Every real joint plan
//! is also a plan of the relaxation, so the heuristic never overestimates and
//! A* with it is exact. The relaxed values come from a Held-Karp table over
//! item subsets, which is also the exact solo cost-to-go of one agent.

use serde::{Deserialize, Serialize};

use crate::grid::UNREACHABLE;
use crate::level::Level;
use crate::world::{Action, Agent, AgentState, ItemSet, JointAction, JointState, Pos};

const INF: u32 = 1 << 20;
/// The order in which plans try actions: an agent with nothing useful to do
/// waits rather than walks into a wall.
const PLAN_ORDER: [Action; 6] = [Action::Wait, Action::Interact, Action::Up, Action::Down, Action::Left, Action::Right];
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
                    let c = split_cost(self.solo_cost(r, sub), self.solo_cost(h, f & !sub), single_goal);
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

    /// An optimal plan for the agents present in `start` (A*). With both
    /// present this is the joint optimum from that state.
    pub fn plan_from(&self, start: &JointState) -> Plan {
        self.search(start).0
    }

    /// The plan of [`Solver::plan_from`] and the number of states A* expanded.
    pub fn search(&self, start: &JointState) -> (Plan, usize) {
        Search::new(self).run(start)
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

/// The relaxed cost of one split: the later of the two solo costs, with
/// one correction. With a single goal cell, an agent delivering at step t
/// stands on it after steps t-1 and t, so the other agent's deliveries come
/// at t+2 or later: two last deliveries are at least two steps apart.
pub fn split_cost(robot: u32, human: u32, single_goal: bool) -> u32 {
    let later = robot.max(human);
    if !single_goal || robot == 0 || human == 0 {
        return later;
    }
    match robot.abs_diff(human) {
        0 => later + 2,
        1 => later + 1,
        _ => later,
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

/// A* specialised for joint states: states packed in a `u64`, a table of
/// nodes, a binary heap ordered by f, then larger g (deeper first), then the
/// newest node. Same rules as [`step`]: the tests check both against a plain
/// breadth-first search.
struct Search<'a> {
    solver: &'a Solver,
    /// `moves[cell * 4 + d]`: the cell after a move in direction d.
    moves: Vec<u8>,
    item_at: Vec<Option<u8>>,
    goal_cell: Vec<bool>,
    nodes: Vec<Node>,
    index: rustc_hash::FxHashMap<u64, u32>,
}

#[derive(Clone, Copy)]
struct Node {
    key: u64,
    parent: u32,
    g: u32,
    /// Robot action index * 6 + human action index (in `PLAN_ORDER`).
    action: u8,
    closed: bool,
}

// Packed layout: bits 0..16 floor set; per agent (robot at 16, human at 32):
// bit 0 present, bits 1..6 holding (0 none, item + 1), bits 8..16 cell.
const ROBOT_SHIFT: u32 = 16;
const HUMAN_SHIFT: u32 = 32;

fn pack_agent(level: &Level, a: &Option<AgentState>) -> u64 {
    match a {
        None => 0,
        Some(a) => 1 | ((a.holding.map_or(0, |i| i as u64 + 1)) << 1) | ((level.index(a.pos) as u64) << 8),
    }
}

/// One agent's part of a step: its interact's effect and its move target.
#[derive(Clone, Copy)]
struct Half {
    /// Agent bits after the interact (cell unchanged).
    bits: u64,
    /// Items this agent removes from the floor.
    picked: u16,
    target: u8,
}

impl<'a> Search<'a> {
    fn new(solver: &'a Solver) -> Search<'a> {
        let level = &solver.level;
        let mut moves = vec![0u8; solver.cells * 4];
        for c in 0..solver.cells {
            for (d, a) in Action::MOVES.iter().enumerate() {
                moves[c * 4 + d] = level.index(crate::world::move_target(level, level.pos_of(c), *a)) as u8;
            }
        }
        let item_at = (0..solver.cells).map(|c| level.item_at(level.pos_of(c))).collect();
        let goal_cell = (0..solver.cells).map(|c| level.is_goal(level.pos_of(c))).collect();
        Search { solver, moves, item_at, goal_cell, nodes: Vec::new(), index: Default::default() }
    }

    fn pack(&self, s: &JointState) -> u64 {
        let level = &self.solver.level;
        s.floor as u64 | pack_agent(level, &s.robot) << ROBOT_SHIFT | pack_agent(level, &s.human) << HUMAN_SHIFT
    }

    /// The six outcomes of one agent, in `PLAN_ORDER`.
    fn halves(&self, bits: u64, floor: u16) -> [Half; 6] {
        let cell = ((bits >> 8) & 0xff) as usize;
        let hold = (bits >> 1) & 0x1f;
        let mut interact = Half { bits, picked: 0, target: cell as u8 };
        if hold == 0 {
            if let Some(item) = self.item_at[cell].filter(|i| floor & (1 << i) != 0) {
                interact.bits = (bits & !(0x1f << 1)) | ((item as u64 + 1) << 1);
                interact.picked = 1 << item;
            }
        } else if self.goal_cell[cell] {
            interact.bits = bits & !(0x1f << 1);
        }
        let stay = Half { bits, picked: 0, target: cell as u8 };
        let mv = |d: usize| Half { bits, picked: 0, target: self.moves[cell * 4 + d] };
        // PLAN_ORDER: Wait, Interact, Up, Down, Left, Right (MOVES order).
        [stay, interact, mv(0), mv(1), mv(2), mv(3)]
    }

    /// The relaxed bound of a packed state (see [`Solver::relaxed_split`]).
    fn heuristic(&self, key: u64) -> u32 {
        let s = self.solver;
        let n = s.n;
        let floor = key as u16;
        let row =
            |bits: u64| -> Option<(usize, bool)> { (bits & 1 == 1).then_some((((bits >> 8) & 0xff) as usize, (bits >> 1) & 0x1f != 0)) };
        let r = row((key >> ROBOT_SHIFT) & 0xffff);
        let h = row((key >> HUMAN_SHIFT) & 0xffff);
        let cost = |(c, hold): (usize, bool), set: u16| -> u32 {
            match &s.table {
                Some(t) => t[((c * 2 + hold as usize) << n) | set as usize],
                None => s.solo_cost_raw(c, hold, set),
            }
        };
        match (r, h) {
            (Some(r), Some(h)) => {
                let single_goal = s.level.goals.len() == 1;
                let mut best = INF;
                let mut sub = floor;
                loop {
                    best = best.min(split_cost(cost(r, sub), cost(h, floor & !sub), single_goal));
                    if sub == 0 {
                        break;
                    }
                    sub = (sub - 1) & floor;
                }
                best
            }
            (Some(a), None) | (None, Some(a)) => cost(a, floor),
            (None, None) => 0,
        }
    }

    fn finished(key: u64) -> bool {
        // Nothing on the floor, nothing held.
        key & 0xffff == 0 && (key >> ROBOT_SHIFT) & (0x1f << 1) == 0 && (key >> HUMAN_SHIFT) & (0x1f << 1) == 0
    }

    fn run(mut self, start: &JointState) -> (Plan, usize) {
        use std::collections::BinaryHeap;
        let start_key = self.pack(start);
        let mut heap: BinaryHeap<u64> = BinaryHeap::new();
        // Max-heap key: smallest f, then largest g, then newest node.
        let heap_key = |f: u32, g: u32, idx: u32| ((0xffff - f as u64) << 48) | ((g as u64) << 32) | idx as u64;
        self.nodes.push(Node { key: start_key, parent: u32::MAX, g: 0, action: 0, closed: false });
        self.index.insert(start_key, 0);
        heap.push(heap_key(self.heuristic(start_key), 0, 0));
        let mut expanded = 0;
        let goal_idx = loop {
            // Level validation guarantees a plan from every reachable state
            // (each agent can reach a goal, someone can reach each item).
            let top = heap.pop().expect("no plan: the state is not reachable in a valid level");
            let idx = (top & 0xffff_ffff) as u32;
            let g = ((top >> 32) & 0xffff) as u32;
            let node = self.nodes[idx as usize];
            if node.closed || node.g != g {
                continue;
            }
            if Self::finished(node.key) {
                break idx;
            }
            self.nodes[idx as usize].closed = true;
            expanded += 1;
            let floor = node.key as u16;
            let rbits = (node.key >> ROBOT_SHIFT) & 0xffff;
            let hbits = (node.key >> HUMAN_SHIFT) & 0xffff;
            let rh = if rbits & 1 == 1 { self.halves(rbits, floor) } else { [Half { bits: 0, picked: 0, target: 0 }; 6] };
            let hh = if hbits & 1 == 1 { self.halves(hbits, floor) } else { [Half { bits: 0, picked: 0, target: 0 }; 6] };
            let ra = if rbits & 1 == 1 { 6 } else { 1 };
            let ha = if hbits & 1 == 1 { 6 } else { 1 };
            let (rcell, hcell) = (((rbits >> 8) & 0xff) as u8, ((hbits >> 8) & 0xff) as u8);
            let mut seen = [0u64; 36];
            let mut nseen = 0;
            for (i, r) in rh.iter().take(ra).enumerate() {
                for (j, h) in hh.iter().take(ha).enumerate() {
                    let (rt, ht) = if rbits & 1 == 1 && hbits & 1 == 1 {
                        let conflict = r.target == h.target || (r.target == hcell && h.target == rcell);
                        if conflict { (rcell, hcell) } else { (r.target, h.target) }
                    } else {
                        (r.target, h.target)
                    };
                    let nr = if rbits & 1 == 1 { (r.bits & 0xff) | (rt as u64) << 8 } else { 0 };
                    let nh = if hbits & 1 == 1 { (h.bits & 0xff) | (ht as u64) << 8 } else { 0 };
                    let nfloor = floor & !r.picked & !h.picked;
                    let key = nfloor as u64 | nr << ROBOT_SHIFT | nh << HUMAN_SHIFT;
                    if seen[..nseen].contains(&key) {
                        continue;
                    }
                    seen[nseen] = key;
                    nseen += 1;
                    let ng = g + 1;
                    let action = (i * 6 + j) as u8;
                    let child = match self.index.get(&key) {
                        Some(&c) => {
                            let cn = &mut self.nodes[c as usize];
                            if cn.g <= ng {
                                continue;
                            }
                            cn.g = ng;
                            cn.parent = idx;
                            cn.action = action;
                            cn.closed = false;
                            c
                        }
                        None => {
                            let c = self.nodes.len() as u32;
                            self.nodes.push(Node { key, parent: idx, g: ng, action, closed: false });
                            self.index.insert(key, c);
                            c
                        }
                    };
                    heap.push(heap_key(ng + self.heuristic(key), ng, child));
                }
            }
        };
        let mut steps = Vec::new();
        let mut at = goal_idx;
        while self.nodes[at as usize].parent != u32::MAX {
            let node = self.nodes[at as usize];
            let (ri, hi) = (node.action as usize / 6, node.action as usize % 6);
            let robot = if start.robot.is_some() { PLAN_ORDER[ri] } else { Action::Wait };
            let human = if start.human.is_some() { PLAN_ORDER[hi] } else { Action::Wait };
            steps.push(JointAction::new(robot, human));
            at = node.parent;
        }
        steps.reverse();
        (Plan { steps }, expanded)
    }
}
