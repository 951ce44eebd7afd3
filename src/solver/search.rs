//! A* over packed joint states, exact or weighted, within a budget.
//!
//! Hand-written rather than `pathfinding::astar` because it is the measured
//! hot path: with the same successors and heuristic, `pathfinding::astar`
//! (which keeps full states in its tables and clones a successor `Vec` per
//! expansion) took the time given in the README's solver section, measured
//! by `cobot solver-bench --compare-pathfinding`.

use std::collections::BinaryHeap;

use super::packed::{Packer, View};
use super::{Plan, Solver};
use crate::world::JointState;

/// How far a search may go: a cap on the states it keeps (its memory) and,
/// optionally, a time limit on a clock the caller supplies (the core has no
/// clock of its own).
#[derive(Clone, Copy)]
pub struct Budget<'a> {
    /// At most this many states in memory (about [`Budget::BYTES_PER_STATE`] each).
    pub states: usize,
    /// A time limit in microseconds and a monotonic clock in microseconds.
    pub time: Option<(u64, &'a dyn Fn() -> u64)>,
}

impl<'a> Budget<'a> {
    /// What one kept state costs at most, in bytes (node, index entry, heap
    /// entries), measured by the peak memory of large solves.
    pub const BYTES_PER_STATE: usize = 64;
    /// The default memory cap of the binary's exact solves: 1 GB.
    pub const DEFAULT_MEMORY: usize = 1 << 30;
    /// The default time limit of the binary's exact solves: 10 s.
    pub const DEFAULT_TIMEOUT_S: f64 = 10.0;

    /// No limit (the search ends because valid levels always have a plan).
    pub const fn unlimited() -> Budget<'static> {
        Budget { states: usize::MAX, time: None }
    }
    /// At most `states` states, no clock.
    pub const fn states(states: usize) -> Budget<'static> {
        Budget { states, time: None }
    }
    /// As many states as fit in `bytes` of memory.
    pub const fn memory(bytes: usize) -> Budget<'static> {
        Budget { states: bytes / Self::BYTES_PER_STATE, time: None }
    }
    /// The same budget with a time limit of `micros` on `clock`.
    pub fn with_time(self, micros: u64, clock: &'a dyn Fn() -> u64) -> Budget<'a> {
        Budget { states: self.states, time: Some((micros, clock)) }
    }
}

/// A search that ran out of its budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OutOfBudget {
    /// A lower bound on the optimum proved so far (the least f still open).
    pub lower: u32,
    /// States expanded before stopping.
    pub expanded: usize,
}

/// The weight of a weighted A*: f = g + h * num / den.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Weight {
    pub num: u32,
    pub den: u32,
}

impl Weight {
    pub const EXACT: Weight = Weight { num: 1, den: 1 };
}

#[derive(Clone, Copy)]
struct Node {
    key: u64,
    parent: u32,
    g: u16,
    /// Robot action index * 6 + human action index (in `PLAN_ORDER`).
    action: u8,
}

/// How often (in expansions) the clock is read.
const CLOCK_EVERY: usize = 256;

/// Max-heap key: smallest f, then largest g (deeper first), then the newest node.
fn heap_key(f: u32, g: u32, idx: u32) -> u64 {
    ((0xf_ffff - f.min(0xf_ffff) as u64) << 44) | ((g.min(0xfff) as u64) << 32) | idx as u64
}

fn heap_f(top: u64) -> u32 {
    0xf_ffff - (top >> 44) as u32
}

/// A* from `start` with the solver's bound. With [`Weight::EXACT`] the plan
/// is optimal (the bound is admissible and closed states are reopened when
/// reached cheaper); with weight w it costs at most w times the optimum.
pub(super) fn astar(solver: &Solver, start: &JointState, weight: Weight, budget: &Budget) -> Result<(Plan, usize), OutOfBudget> {
    let level = solver.level();
    let packer = solver.packer();
    let started = budget.time.map(|(_, clock)| clock());
    let start_key = Packer::pack(level, start);
    let h = |key: u64| solver.bound(&View::of(key));
    let f = |g: u32, key: u64| g * weight.den + h(key) * weight.num;
    let mut nodes = vec![Node { key: start_key, parent: u32::MAX, g: 0, action: 0 }];
    let mut index: rustc_hash::FxHashMap<u64, u32> = Default::default();
    index.insert(start_key, 0);
    let mut heap = BinaryHeap::from([heap_key(f(0, start_key), 0, 0)]);
    let mut succ = Vec::with_capacity(36);
    let mut expanded = 0;
    let out_of_budget = |heap: &BinaryHeap<u64>, expanded| {
        let least_open = heap.peek().map_or(0, |&top| heap_f(top).div_ceil(weight.den));
        OutOfBudget { lower: if weight == Weight::EXACT { least_open.max(h(start_key)) } else { h(start_key) }, expanded }
    };
    let goal = loop {
        // Level validation guarantees a plan from every reachable state.
        let top = heap.pop().expect("no plan: the state is not reachable in a valid level");
        let idx = (top & 0xffff_ffff) as u32;
        let node = nodes[idx as usize];
        if u64::from(node.g.min(0xfff)) != (top >> 32) & 0xfff {
            continue; // reached cheaper since this entry was pushed
        }
        if Packer::finished(node.key) {
            break idx;
        }
        if nodes.len() >= budget.states {
            heap.push(top);
            return Err(out_of_budget(&heap, expanded));
        }
        if let (Some((limit, clock)), Some(t0)) = (budget.time, started)
            && expanded % CLOCK_EVERY == 0
            && clock().saturating_sub(t0) >= limit
        {
            heap.push(top);
            return Err(out_of_budget(&heap, expanded));
        }
        expanded += 1;
        let ng = node.g as u32 + 1;
        packer.successors(node.key, &mut succ);
        for &(key, action) in &succ {
            let child = match index.get(&key) {
                Some(&c) => {
                    let cn = &mut nodes[c as usize];
                    if cn.g as u32 <= ng {
                        continue;
                    }
                    *cn = Node { key, parent: idx, g: ng as u16, action };
                    c
                }
                None => {
                    let c = nodes.len() as u32;
                    nodes.push(Node { key, parent: idx, g: ng as u16, action });
                    index.insert(key, c);
                    c
                }
            };
            heap.push(heap_key(f(ng, key), ng, child));
        }
    };
    let mut steps = Vec::new();
    let mut at = goal;
    while nodes[at as usize].parent != u32::MAX {
        let node = nodes[at as usize];
        steps.push(Packer::action(node.action, start_key));
        at = node.parent;
    }
    steps.reverse();
    Ok((Plan { steps }, expanded))
}
