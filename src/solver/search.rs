//! A* over packed joint states, exact or weighted, within a budget.
//!
//! Hand-written rather than `pathfinding::astar`, measured with the same
//! successors and the same bound (`cobot solver-bench --compare-pathfinding
//! --style mixed --items 2..5 --per-n 40`, one run, search time without the
//! tables): `pathfinding::astar` took a median 1.0 to 1.2 times as long on
//! the congested set, 2.1 times on 12-big-kitchen and 0.8 times on
//! 13-banquet. So speed alone would not justify it; what `pathfinding` does
//! not offer is the budget: a cap on the states kept, a time limit read on
//! the caller's clock, the least open f as a proved lower bound when either
//! runs out, weighted f, and the lazy bound evaluation below.

use std::collections::BinaryHeap;

use super::packed::{Packer, View};
use super::{Plan, Solver};
use crate::world::{JointAction, JointState};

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
    /// The bound known for the state: the quick one (and the parent's
    /// bound less one) until the full bound is evaluated.
    h: u16,
    /// Robot action index * 6 + human action index (in `PLAN_ORDER`).
    action: u8,
    /// `h` is the full bound.
    evaluated: bool,
}

/// How often (in states taken from the queue) the clock is read.
const CLOCK_EVERY: usize = 16;
/// Bounds are kept below this (an unreachable state's INF as well: any
/// value bounds an infinite cost from below).
const H_MAX: u32 = 0x3fff;

/// Max-heap key: smallest f, then largest g (deeper first), then the oldest node.
fn heap_key(f: u32, g: u32, idx: u32) -> u64 {
    ((0xf_ffff - f.min(0xf_ffff) as u64) << 44) | ((g.min(0xfff) as u64) << 32) | (u32::MAX - idx) as u64
}

fn heap_f(top: u64) -> u32 {
    0xf_ffff - (top >> 44) as u32
}

/// A* from `start` with the solver's bound. With [`Weight::EXACT`] the plan
/// is optimal: the bound is admissible and closed states are reopened when
/// reached cheaper. With weight w it costs at most w times the optimum.
///
/// The full bound (a loop over item splits) is evaluated lazily: a new
/// state is queued with the quick bound, raised to its parent's bound less
/// one (pathmax: still admissible), and gets the full bound only when it
/// comes out of the queue. Most generated states never do.
///
/// The clock is read by the states taken from the queue, not only the
/// expanded ones: evaluating a full bound costs as much as an expansion, and
/// many states are evaluated and queued again.
pub(super) fn astar(solver: &Solver, start: &JointState, weight: Weight, budget: &Budget) -> Result<(Plan, usize), OutOfBudget> {
    let level = solver.level();
    let packer = solver.packer();
    let started = budget.time.map(|(_, clock)| clock());
    let start_key = Packer::pack(level, start);
    let full = |key: u64| solver.bound(&View::of(key)).min(H_MAX);
    let quick = |key: u64| solver.quick_bound(&View::of(key)).min(H_MAX);
    let f = |n: &Node| n.g as u32 * weight.den + n.h as u32 * weight.num;
    let start_node = Node { key: start_key, parent: u32::MAX, g: 0, h: full(start_key) as u16, action: 0, evaluated: true };
    let mut nodes = vec![start_node];
    let mut index: rustc_hash::FxHashMap<u64, u32> = Default::default();
    index.insert(start_key, 0);
    let mut heap = BinaryHeap::from([heap_key(f(&start_node), 0, 0)]);
    let mut succ = Vec::with_capacity(36);
    let (mut expanded, mut popped) = (0, 0usize);
    let out_of_budget = |heap: &BinaryHeap<u64>, expanded| {
        let least_open = heap.peek().map_or(0, |&top| heap_f(top).div_ceil(weight.den));
        OutOfBudget { lower: if weight == Weight::EXACT { least_open.max(start_node.h as u32) } else { start_node.h as u32 }, expanded }
    };
    let goal = loop {
        // Level validation guarantees a plan from every reachable state.
        let top = heap.pop().expect("no plan: the state is not reachable in a valid level");
        let idx = u32::MAX - (top & 0xffff_ffff) as u32;
        let node = nodes[idx as usize];
        if heap_key(f(&node), node.g as u32, idx) != top {
            continue; // reached cheaper, or its bound raised, since this entry was pushed
        }
        let over_time = || budget.time.zip(started).is_some_and(|((limit, clock), t0)| clock().saturating_sub(t0) >= limit);
        if popped.is_multiple_of(CLOCK_EVERY) && over_time() {
            heap.push(top);
            return Err(out_of_budget(&heap, expanded));
        }
        popped += 1;
        if !node.evaluated {
            let n = &mut nodes[idx as usize];
            n.evaluated = true;
            let h = full(node.key).max(node.h as u32) as u16;
            if h > node.h {
                n.h = h;
                heap.push(heap_key(f(n), n.g as u32, idx));
                continue;
            }
        }
        if Packer::finished(node.key) {
            break idx;
        }
        if nodes.len() >= budget.states {
            heap.push(top);
            return Err(out_of_budget(&heap, expanded));
        }
        expanded += 1;
        let ng = node.g + 1;
        packer.successors(node.key, &mut succ);
        for &(key, action) in &succ {
            let inherited = (node.h as u32).saturating_sub(1);
            let child = match index.get(&key) {
                Some(&c) => {
                    let cn = &mut nodes[c as usize];
                    if cn.g <= ng {
                        continue;
                    }
                    // A state's bounds hold whatever the path to it.
                    *cn = Node { parent: idx, g: ng, h: cn.h.max(inherited as u16), action, ..*cn };
                    c
                }
                None => {
                    let c = nodes.len() as u32;
                    let h = quick(key).max(inherited) as u16;
                    nodes.push(Node { key, parent: idx, g: ng, h, action, evaluated: false });
                    index.insert(key, c);
                    c
                }
            };
            let cn = &nodes[child as usize];
            heap.push(heap_key(f(cn), ng as u32, child));
        }
    };
    // The tie-break among plans of this cost: idle round trips become Waits.
    Ok((Plan { steps: super::heading::keep_heading(level, start, unwind(&nodes, goal, start_key)) }, expanded))
}

/// The joint actions from the start to node `goal`, by its parent links.
fn unwind(nodes: &[Node], goal: u32, start_key: u64) -> Vec<JointAction> {
    let mut steps = Vec::new();
    let mut at = goal;
    while nodes[at as usize].parent != u32::MAX {
        let node = nodes[at as usize];
        steps.push(Packer::action(node.action, start_key));
        at = node.parent;
    }
    steps.reverse();
    steps
}
