//! The admissible lower bound that A* runs, in one place.
//!
//! Two bounds, and the larger of them:
//! - the **relaxation**: the agents ignore each other and split the items
//!   left; each part is costed exactly (the Held-Karp table), and with a
//!   single goal the two last deliveries are at least `gap` steps apart
//!   ([`split_cost_apart`]);
//! - the **serialised deliveries**: with a single goal and collisions, the
//!   deliveries happen one at a time, so the remaining ones take at least
//!   the first delivery plus `gap` (or the shortest round trip to an item
//!   and back) per further item.
//!
//! `gap` is 2L + 2 where L is the length of the one-cell dead end the goal
//! ends (0 for a goal with two or more open sides): after one cook delivers,
//! it must walk the L cells out and leave the corridor's mouth before the
//! other can walk the L cells in and deliver (they cannot pass in it). Every
//! real plan obeys both, so their maximum never overestimates.

use super::packed::{Cook, View};
use super::{INF, Solver};
use crate::level::Level;

/// The relaxed cost of one split with the two solo costs: the later of
/// them, and the two last deliveries at least `apart` steps apart when both
/// agents deliver something.
pub fn split_cost_apart(robot: u32, human: u32, apart: u32) -> u32 {
    let later = robot.max(human);
    if robot == 0 || human == 0 { later } else { later.max(robot.min(human) + apart) }
}

/// The dead end that a goal cell ends: its length L and the depth of each
/// of its cells (the goal at depth L, the corridor's mouth and every other
/// cell at 0). L = 0 unless the goal has exactly one open side.
pub(super) fn dead_end(level: &Level, goal: usize) -> (u32, Vec<u8>) {
    let neighbours = |c: usize| -> Vec<usize> {
        let p = level.pos_of(c);
        crate::world::Action::MOVES.iter().map(|&a| level.index(crate::world::move_target(level, p, a))).filter(|&n| n != c).collect()
    };
    let mut depth = vec![0u8; level.cells()];
    let first = neighbours(goal);
    if first.len() != 1 {
        return (0, depth);
    }
    // The dead end's cells from the goal outwards, up to its mouth.
    let mut path = vec![goal];
    let (mut prev, mut at) = (goal, first[0]);
    loop {
        let next = neighbours(at);
        match next.len() {
            2 => {
                path.push(at);
                (prev, at) = (at, if next[0] == prev { next[1] } else { next[0] });
            }
            // The mouth must lead somewhere else (a level that is one long
            // corridor gets no dead-end bound).
            1 => return (0, depth),
            _ => break,
        }
    }
    let l = path.len();
    for (i, &c) in path.iter().enumerate() {
        depth[c] = (l - i) as u8;
    }
    (l as u32, depth)
}

impl Solver {
    /// The exact solo cost-to-go of one cook with `floor` left.
    fn cost(&self, c: Cook, floor: u16) -> u32 {
        match &self.table {
            Some(t) => t[((c.cell * 2 + c.holding as usize) << self.n) | floor as usize],
            None => self.solo_cost_raw(c.cell, c.holding, floor),
        }
    }

    /// The bound of a state: admissible, and exact for a single agent.
    pub(super) fn bound(&self, v: &View) -> u32 {
        match (v.robot, v.human) {
            (Some(r), Some(h)) => self.relaxed(r, h, v.floor).0.max(self.serialised(r, h, v.floor)),
            (Some(a), None) | (None, Some(a)) => self.cost(a, v.floor),
            (None, None) => 0,
        }
    }

    /// A bound as cheap as a few lookups (no loop over splits), below
    /// [`Solver::bound`]: the serialised deliveries, what each cook holds,
    /// and each floor item fetched by the cook it costs less.
    pub(super) fn quick_bound(&self, v: &View) -> u32 {
        let (Some(r), Some(h)) = (v.robot, v.human) else { return self.bound(v) };
        let held = self.cost(r, 0).max(self.cost(h, 0));
        let fetch = self.items_of(v.floor).map(|k| self.cost(r, 1 << k).min(self.cost(h, 1 << k))).max().unwrap_or(0);
        self.serialised(r, h, v.floor).max(held).max(fetch)
    }

    /// The best split of the floor items (the robot's share) and its cost.
    pub(super) fn relaxed(&self, r: Cook, h: Cook, floor: u16) -> (u32, u16) {
        let mut best = (INF, 0);
        let mut sub = floor;
        loop {
            let c = split_cost_apart(self.cost(r, sub), self.cost(h, floor & !sub), self.gap);
            if c < best.0 || (c == best.0 && sub > best.1) {
                best = (c, sub);
            }
            if sub == 0 {
                return best;
            }
            sub = (sub - 1) & floor;
        }
    }

    /// The deliveries one at a time at the single goal (0 when the rule does
    /// not apply: several goals, or no collisions).
    fn serialised(&self, r: Cook, h: Cook, floor: u16) -> u32 {
        if !self.serialise {
            return 0;
        }
        let left = floor.count_ones() + r.holding as u32 + h.holding as u32;
        if left == 0 {
            return 0;
        }
        let first = self.first_delivery(r, h, floor).min(self.first_delivery(h, r, floor));
        // The same cook delivers twice only with a trip to an item between.
        let round_trip = self.items_of(floor).map(|k| 2 * self.goal_dist[self.item_cell[k]] + 2).min().unwrap_or(INF);
        first + (left - 1) * self.gap.min(round_trip)
    }

    /// The earliest delivery of `x` if it delivers before `y`: alone, and
    /// after `y` has left the dead end when `y` is deeper in it.
    fn first_delivery(&self, x: Cook, y: Cook, floor: u16) -> u32 {
        let alone = if x.holding {
            self.goal_dist[x.cell] + 1
        } else {
            self.items_of(floor)
                .map(|k| self.dist[x.cell * self.cells + self.item_cell[k]] + 1 + self.goal_dist[self.item_cell[k]] + 1)
                .min()
                .unwrap_or(INF)
        };
        let (dx, dy) = (self.depth[x.cell] as u32, self.depth[y.cell] as u32);
        if dy >= 1 && dx < dy { alone.max(dy + self.dead_end + 2) } else { alone }
    }

    fn items_of(&self, set: u16) -> impl Iterator<Item = usize> {
        (0..self.n).filter(move |k| set & (1 << k) != 0)
    }
}
