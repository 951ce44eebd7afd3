//! `fickle`: a human who changes their mind. It heads for one item (drawn
//! uniformly from those on the floor) along a shortest path, and each step,
//! with probability `switch`, turns to another item still on the floor
//! (uniformly). Once it holds an item it delivers it to the nearest goal;
//! after a delivery, or when its item is taken, it draws a new one. With
//! nothing left to fetch it steps off the goal cells and waits.
//!
//! Every draw comes from a `ChaCha8Rng` seeded by the seed and the timestep,
//! so an episode is the same for the same seed.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

use crate::agent::{Context, SubGoal};
use crate::solver::Solver;
use crate::world::{Action, ItemId, ItemSet, Pos, move_target};

pub struct Fickle {
    solver: Arc<Solver>,
    switch: f64,
    seed: u64,
    /// The item it is heading for while its hands are empty.
    target: Option<ItemId>,
}

impl Fickle {
    pub fn new(solver: Arc<Solver>, switch: f64, seed: u64) -> Fickle {
        Fickle { solver, switch: switch.clamp(0.0, 1.0), seed, target: None }
    }

    /// The sub-goal it followed on its last action (`Deliver` while carrying).
    pub fn target(&self) -> Option<SubGoal> {
        self.target.map(SubGoal::Item)
    }

    /// The human's action for the coming step.
    pub fn act_with(&mut self, ctx: &Context) -> Action {
        let state = ctx.state();
        let Some(h) = state.human else { return Action::Wait };
        if ctx.t() == 0 {
            // A new episode.
            self.target = None;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ ctx.t() as u64);
        let level = self.solver.level();
        if h.holding.is_some() {
            self.target = None;
            if level.is_goal(h.pos) {
                return Action::Interact;
            }
            return self.step_toward(h.pos, |p| self.solver.goal_dist(p), &mut rng);
        }
        let floor = state.floor;
        if floor == 0 {
            // Nothing left to fetch: keep the goal cells free for the robot.
            return if level.is_goal(h.pos) { self.step_toward(h.pos, |p| Some(level.is_goal(p) as u32), &mut rng) } else { Action::Wait };
        }
        match self.target {
            Some(k) if floor & (1 << k) != 0 => {
                if rng.random::<f64>() < self.switch {
                    let others = floor & !(1 << k);
                    if others != 0 {
                        self.target = Some(draw(others, &mut rng));
                    }
                }
            }
            _ => self.target = Some(draw(floor, &mut rng)),
        }
        let k = self.target.expect("set above");
        let pos = level.items[k as usize].pos;
        if h.pos == pos {
            return Action::Interact;
        }
        self.step_toward(h.pos, |p| self.solver.dist(p, pos), &mut rng)
    }

    /// A move along a shortest path, drawn among the equally short ones.
    fn step_toward(&self, from: Pos, cost: impl Fn(Pos) -> Option<u32>, rng: &mut ChaCha8Rng) -> Action {
        let level = self.solver.level();
        let Some(d) = cost(from) else { return Action::Wait };
        let best: Vec<Action> = Action::MOVES.into_iter().filter(|&a| d > 0 && cost(move_target(level, from, a)) == Some(d - 1)).collect();
        if best.is_empty() { Action::Wait } else { best[rng.random_range(0..best.len())] }
    }
}

impl super::SimHuman for Fickle {
    fn kind(&self) -> super::HumanKind {
        super::HumanKind::Fickle
    }
    fn act(&mut self, ctx: &Context) -> Action {
        self.act_with(ctx)
    }
}

/// A uniform draw from a non-empty item set.
fn draw(items: ItemSet, rng: &mut ChaCha8Rng) -> ItemId {
    let n = items.count_ones() as usize;
    let mut i = rng.random_range(0..n);
    let mut rest = items;
    loop {
        let k = rest.trailing_zeros() as ItemId;
        if i == 0 {
            return k;
        }
        i -= 1;
        rest &= rest - 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::level::Level;
    use crate::world::{JointAction, JointState, step};
    use std::collections::BTreeMap;

    fn play(map: &str, switch: f64, seed: u64) -> (Vec<Option<SubGoal>>, JointState, usize) {
        let solver = Arc::new(Solver::new(&Level::from_map("t", "", 200, map, BTreeMap::new()).unwrap()));
        let level = solver.level().clone();
        let mut start = JointState::start(&level);
        start.robot = None;
        let mut states = vec![start];
        let mut actions = Vec::new();
        let mut human = Fickle::new(solver.clone(), switch, seed);
        let mut targets = Vec::new();
        while !states.last().unwrap().is_done(&level) && actions.len() < 200 {
            let ctx = Context { solver: &solver, states: &states, actions: &actions };
            let a = human.act_with(&ctx);
            targets.push(human.target());
            let ja = JointAction::new(Action::Wait, a);
            states.push(step(&level, states.last().unwrap(), ja));
            actions.push(ja);
        }
        (targets, *states.last().unwrap(), actions.len())
    }

    const MAP: &str = "c...l\n.....\n..H..\n.....\nm..RG\n";

    #[test]
    fn without_switching_it_keeps_its_item_and_delivers_everything() {
        let (targets, end, steps) = play(MAP, 0.0, 5);
        assert_eq!(end.delivered, 0b111);
        assert!(steps < 60, "{steps}");
        // The target only changes after a pick-up (None while carrying).
        for w in targets.windows(2) {
            if let (Some(a), Some(b)) = (w[0], w[1]) {
                assert_eq!(a, b);
            }
        }
    }

    #[test]
    fn it_switches_and_is_reproducible() {
        let a = play(MAP, 0.5, 9);
        assert_eq!(a, play(MAP, 0.5, 9));
        assert_eq!(a.1.delivered, 0b111);
        let switched = a.0.windows(2).any(|w| matches!((w[0], w[1]), (Some(x), Some(y)) if x != y));
        assert!(switched, "{:?}", a.0);
    }
}
