//! `lingering`: a person who lingers where they delivered. It fetches the
//! item nearest to it and delivers it to the nearest goal, and then stays
//! on the goal cell for [`SHORTEST_LINGER`] to [`LONGEST_LINGER`] steps
//! (drawn uniformly) before it goes on; after its last delivery it lingers
//! the same and then steps off the goal. When the robot stops its move
//! [`PUSH`] times in a row it takes another way for a step (round the
//! robot, or backing away). Draws come from a ChaCha8 generator seeded from
//! the episode seed.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::agent::Context;
use crate::human::habits::{Choice, PushOn, walk};
use crate::human::{HumanKind, SimHuman};
use crate::world::Action;

/// The shortest stay on the goal after a delivery, in steps.
pub const SHORTEST_LINGER: usize = 2;
/// The longest stay on the goal after a delivery, in steps.
pub const LONGEST_LINGER: usize = 6;
/// Stopped moves in a row before it takes another way.
pub const PUSH: usize = 2;

pub struct Lingering {
    seed: u64,
    rng: ChaCha8Rng,
    linger_left: usize,
    push_on: PushOn,
}

impl Lingering {
    pub fn new(seed: u64) -> Lingering {
        Lingering { seed, rng: ChaCha8Rng::seed_from_u64(seed), linger_left: 0, push_on: PushOn::new(PUSH, 1) }
    }
}

impl SimHuman for Lingering {
    fn kind(&self) -> HumanKind {
        HumanKind::Lingering
    }

    fn act(&mut self, ctx: &Context) -> Action {
        if ctx.t() == 0 {
            *self = Lingering::new(self.seed);
        }
        let state = ctx.state();
        let delivered =
            ctx.t() > 0 && ctx.states[ctx.t() - 1].human.and_then(|h| h.holding).is_some_and(|k| state.delivered & (1 << k) != 0);
        if delivered {
            // This step is the first of the stay.
            self.linger_left = self.rng.random_range(SHORTEST_LINGER..=LONGEST_LINGER);
        }
        if self.linger_left > 0 {
            self.linger_left -= 1;
            return Action::Wait;
        }
        let goal = Choice::Nearest.subgoal(ctx.solver, state);
        let own = walk(ctx.solver, state, goal);
        self.push_on.act(ctx, goal, own)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::habits::testing::*;
    use crate::world::JointState;

    #[test]
    fn it_stays_on_the_goal_after_each_delivery_and_leaves_it_after_the_last() {
        // A robot that is never done: it holds an item (m) it never
        // delivers, so the episode goes on after the human's last delivery.
        let solver = solver("c.H.G.l\n...m..R\n");
        let m = solver.level().items.iter().position(|it| it.pos == crate::world::Pos::new(3, 1)).unwrap() as u8;
        let mut start = JointState::start(solver.level());
        start.robot.as_mut().unwrap().holding = Some(m);
        start.floor &= !(1 << m);
        let (states, actions) = play(&solver, &mut Lingering::new(8), start, 60, |_, _| Action::Wait);
        let goal = solver.level().goals[0];
        let mut stays = Vec::new();
        for t in 1..states.len() {
            let was = states[t - 1].human.unwrap().holding;
            if was.is_some() && states[t].human.unwrap().holding.is_none() {
                let stay = actions[t..].iter().take_while(|a| a.human == Action::Wait).count();
                assert!(states[t..=t + stay].iter().all(|s| s.human.unwrap().pos == goal));
                stays.push(stay);
            }
        }
        assert_eq!(stays.len(), 2, "two deliveries");
        assert!(stays.iter().all(|s| (SHORTEST_LINGER..=LONGEST_LINGER).contains(s)), "{stays:?}");
        assert_ne!(states.last().unwrap().human.unwrap().pos, goal, "after its last stay it left the goal");
    }
}
