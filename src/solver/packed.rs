//! Joint states packed in a `u64` and their successors, for the searches.
//!
//! The moves are those of [`crate::world::step`]: a unit test plays every
//! joint action from random states both ways and compares.

use crate::level::Level;
use crate::world::{Action, AgentState, JointAction, JointState};

/// The order in which plans try actions: an agent with nothing useful to do
/// waits rather than walks into a wall.
pub(super) const PLAN_ORDER: [Action; 6] = [Action::Wait, Action::Interact, Action::Up, Action::Down, Action::Left, Action::Right];

// Packed layout: bits 0..16 floor set; per agent (robot at 16, human at 32):
// bit 0 present, bits 1..6 holding (0 none, item + 1), bits 8..16 cell.
const ROBOT_SHIFT: u32 = 16;
const HUMAN_SHIFT: u32 = 32;
const HOLD_MASK: u64 = 0x1f << 1;

/// One agent as the bounds see it: where it is and whether it holds an item.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Cook {
    pub cell: usize,
    pub holding: bool,
}

/// A packed state read back for the bounds.
#[derive(Clone, Copy, Debug)]
pub(super) struct View {
    pub robot: Option<Cook>,
    pub human: Option<Cook>,
    pub floor: u16,
}

impl View {
    pub fn of(key: u64) -> View {
        let cook = |bits: u64| (bits & 1 == 1).then_some(Cook { cell: ((bits >> 8) & 0xff) as usize, holding: bits & HOLD_MASK != 0 });
        View { robot: cook(key >> ROBOT_SHIFT), human: cook(key >> HUMAN_SHIFT), floor: key as u16 }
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

const ABSENT: Half = Half { bits: 0, picked: 0, target: 0 };

/// The level's cells as the packed search needs them.
#[derive(Clone, Debug)]
pub(super) struct Packer {
    /// `moves[cell * 4 + d]`: the cell after a move in direction d.
    moves: Vec<u8>,
    item_at: Vec<Option<u8>>,
    goal_cell: Vec<bool>,
    /// The collision rule: a shared target or a swap means both stay.
    blocking: bool,
}

impl Packer {
    pub fn new(level: &Level, blocking: bool) -> Packer {
        let cells = level.cells();
        let mut moves = vec![0u8; cells * 4];
        for c in 0..cells {
            for (d, a) in Action::MOVES.iter().enumerate() {
                moves[c * 4 + d] = level.index(crate::world::move_target(level, level.pos_of(c), *a)) as u8;
            }
        }
        let item_at = (0..cells).map(|c| level.item_at(level.pos_of(c))).collect();
        let goal_cell = (0..cells).map(|c| level.is_goal(level.pos_of(c))).collect();
        Packer { moves, item_at, goal_cell, blocking }
    }

    pub fn pack(level: &Level, s: &JointState) -> u64 {
        let agent = |a: &Option<AgentState>| match a {
            None => 0,
            Some(a) => 1 | ((a.holding.map_or(0, |i| i as u64 + 1)) << 1) | ((level.index(a.pos) as u64) << 8),
        };
        s.floor as u64 | agent(&s.robot) << ROBOT_SHIFT | agent(&s.human) << HUMAN_SHIFT
    }

    #[cfg(test)]
    /// The state of a key; items neither on the floor nor held count as
    /// delivered.
    pub fn unpack(level: &Level, key: u64) -> JointState {
        let agent = |bits: u64| {
            (bits & 1 == 1).then(|| AgentState {
                pos: level.pos_of(((bits >> 8) & 0xff) as usize),
                holding: ((bits & HOLD_MASK) >> 1).checked_sub(1).map(|i| i as u8),
            })
        };
        let mut s = JointState { robot: agent(key >> ROBOT_SHIFT), human: agent(key >> HUMAN_SHIFT), floor: key as u16, delivered: 0 };
        s.delivered = level.all_items() & !s.floor & !s.held();
        s
    }

    /// Nothing on the floor, nothing held.
    pub fn finished(key: u64) -> bool {
        key & 0xffff == 0 && (key >> ROBOT_SHIFT) & HOLD_MASK == 0 && (key >> HUMAN_SHIFT) & HOLD_MASK == 0
    }

    /// The six outcomes of one agent, in `PLAN_ORDER`.
    fn halves(&self, bits: u64, floor: u16) -> [Half; 6] {
        if bits & 1 == 0 {
            return [ABSENT; 6];
        }
        let cell = ((bits >> 8) & 0xff) as usize;
        let mut interact = Half { bits, picked: 0, target: cell as u8 };
        if bits & HOLD_MASK == 0 {
            if let Some(item) = self.item_at[cell].filter(|i| floor & (1 << i) != 0) {
                interact.bits = (bits & !HOLD_MASK) | ((item as u64 + 1) << 1);
                interact.picked = 1 << item;
            }
        } else if self.goal_cell[cell] {
            interact.bits = bits & !HOLD_MASK;
        }
        let stay = Half { bits, picked: 0, target: cell as u8 };
        let mv = |d: usize| Half { bits, picked: 0, target: self.moves[cell * 4 + d] };
        // PLAN_ORDER: Wait, Interact, Up, Down, Left, Right (MOVES order).
        [stay, interact, mv(0), mv(1), mv(2), mv(3)]
    }

    /// The state after both halves, as [`crate::world::step`] has it.
    fn child(&self, key: u64, r: &Half, h: &Half) -> u64 {
        let (rbits, hbits) = ((key >> ROBOT_SHIFT) & 0xffff, (key >> HUMAN_SHIFT) & 0xffff);
        let (rcell, hcell) = (((rbits >> 8) & 0xff) as u8, ((hbits >> 8) & 0xff) as u8);
        let both = rbits & 1 == 1 && hbits & 1 == 1;
        // Both on one item (possible only without collisions): the robot's
        // interact comes first, so the human finds the floor empty.
        let h_bits = if r.picked & h.picked != 0 { hbits } else { h.bits };
        let conflict = both && self.blocking && (r.target == h.target || (r.target == hcell && h.target == rcell));
        let (rt, ht) = if conflict { (rcell, hcell) } else { (r.target, h.target) };
        let nr = if rbits & 1 == 1 { (r.bits & 0xff) | (rt as u64) << 8 } else { 0 };
        let nh = if hbits & 1 == 1 { (h_bits & 0xff) | (ht as u64) << 8 } else { 0 };
        let nfloor = (key as u16) & !r.picked & !h.picked;
        nfloor as u64 | nr << ROBOT_SHIFT | nh << HUMAN_SHIFT
    }

    /// The distinct successors of a state with the first joint action (in
    /// `PLAN_ORDER`, as robot index * 6 + human index) that reaches each.
    pub fn successors(&self, key: u64, out: &mut Vec<(u64, u8)>) {
        out.clear();
        let floor = key as u16;
        let rh = self.halves((key >> ROBOT_SHIFT) & 0xffff, floor);
        let hh = self.halves((key >> HUMAN_SHIFT) & 0xffff, floor);
        let ra = if (key >> ROBOT_SHIFT) & 1 == 1 { 6 } else { 1 };
        let ha = if (key >> HUMAN_SHIFT) & 1 == 1 { 6 } else { 1 };
        for (i, r) in rh.iter().take(ra).enumerate() {
            for (j, h) in hh.iter().take(ha).enumerate() {
                let next = self.child(key, r, h);
                if !out.iter().any(|&(k, _)| k == next) {
                    out.push((next, (i * 6 + j) as u8));
                }
            }
        }
    }

    /// The joint action of a successor's action code, as the plan plays it
    /// (an absent agent waits).
    pub fn action(code: u8, key: u64) -> JointAction {
        let (ri, hi) = (code as usize / 6, code as usize % 6);
        let robot = if (key >> ROBOT_SHIFT) & 1 == 1 { PLAN_ORDER[ri] } else { Action::Wait };
        let human = if (key >> HUMAN_SHIFT) & 1 == 1 { PLAN_ORDER[hi] } else { Action::Wait };
        JointAction::new(robot, human)
    }

    /// One joint action on a packed state (what [`Packer::successors`] does
    /// for each action).
    #[cfg(test)]
    fn step(&self, key: u64, a: JointAction) -> u64 {
        let floor = key as u16;
        let at = |action: Action| PLAN_ORDER.iter().position(|&p| p == action).expect("every action is in PLAN_ORDER");
        let r = self.halves((key >> ROBOT_SHIFT) & 0xffff, floor)[at(a.robot)];
        let h = self.halves((key >> HUMAN_SHIFT) & 0xffff, floor)[at(a.human)];
        self.child(key, &r, &h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{GenParams, Style, generate, generate_style};
    use crate::grid::Collisions;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every joint action from states reached by random play (under the
    /// level's collision rule), packed and unpacked: the packed step equals
    /// `world::step`.
    fn check_level(level: &Level, rng: &mut ChaCha8Rng) {
        let packer = Packer::new(level, level.collisions == Collisions::Block);
        let mut s = JointState::start(level);
        for t in 0..60 {
            let key = Packer::pack(level, &s);
            assert_eq!(Packer::unpack(level, key), s, "unpack(pack(s)) at t={t}");
            for r in Action::ALL {
                for h in Action::ALL {
                    let a = JointAction::new(r, h);
                    let want = Packer::pack(level, &crate::world::step(level, &s, a));
                    assert_eq!(packer.step(key, a), want, "{a:?} from {s:?} in\n{}", level.map_string());
                }
            }
            let mut succ = Vec::new();
            packer.successors(key, &mut succ);
            for &(next, code) in &succ {
                assert_eq!(Packer::pack(level, &crate::world::step(level, &s, Packer::action(code, key))), next);
            }
            let a = JointAction::new(Action::ALL[rng.random_range(0..6)], Action::ALL[rng.random_range(0..6)]);
            s = crate::world::step(level, &s, a);
            if s.is_done(level) {
                s = JointState::start(level);
            }
        }
    }

    #[test]
    fn the_packed_moves_equal_step() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for seed in 0..40 {
            let open = generate(GenParams { width: 4, height: 4, items: 1 + seed as usize % 4, walls: seed as usize % 3, seed }).unwrap();
            let style = Style::CONGESTED[seed as usize % 3];
            let congested = generate_style(style, 2 + seed as usize % 3, None, seed).unwrap();
            for level in [open, congested] {
                check_level(&level.clone().with_collisions(Collisions::None, "<test>").unwrap(), &mut rng);
                check_level(&level, &mut rng);
            }
        }
    }
}
