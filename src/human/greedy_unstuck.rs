//! `greedy-unstuck`: Overcooked-AI's greedy human (`GreedyHumanModel` in
//! `overcooked_ai_py/agents/agent.py`, with `auto_unstuck`), in this
//! kitchen. Each step it heads for its cheapest motion goal as if alone:
//! the nearest item while its hands are empty, the nearest goal while it
//! carries one (shortest-path moves in [`Action::ALL`] order). When neither
//! cook changed in the last step (both on the cells they were on, holding
//! what they held: Overcooked's `state.players == prev_state.players`), it
//! plays instead a move drawn uniformly among those that would change its
//! cell if the robot stood still (`Wait` when there is none). Draws come
//! from a ChaCha8 generator seeded from the episode seed.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::agent::Context;
use crate::human::habits::{Choice, random_free_move, walk};
use crate::human::{HumanKind, SimHuman};
use crate::world::Action;

pub struct GreedyUnstuck {
    seed: u64,
    rng: ChaCha8Rng,
}

impl GreedyUnstuck {
    pub fn new(seed: u64) -> GreedyUnstuck {
        GreedyUnstuck { seed, rng: ChaCha8Rng::seed_from_u64(seed) }
    }
}

impl SimHuman for GreedyUnstuck {
    fn kind(&self) -> HumanKind {
        HumanKind::GreedyUnstuck
    }

    fn act(&mut self, ctx: &Context) -> Action {
        if ctx.t() == 0 {
            self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        }
        let state = ctx.state();
        let stuck = ctx.t() > 0 && {
            let before = &ctx.states[ctx.t() - 1];
            (before.robot, before.human) == (state.robot, state.human)
        };
        if stuck {
            return random_free_move(ctx.solver, state, &mut self.rng);
        }
        walk(ctx.solver, state, Choice::Nearest.subgoal(ctx.solver, state))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::habits::testing::*;
    use crate::world::JointState;

    #[test]
    fn alone_it_takes_the_nearest_item_first_and_never_unsticks() {
        // The nearest item (l, 2 steps) first, though c is on the way to G.
        let solver = solver("c...H.l\n.......\nR.....G\n");
        let (states, actions) = play(&solver, &mut GreedyUnstuck::new(0), alone(&solver), 100, |_, _| Action::Wait);
        assert!(states.last().unwrap().is_done(solver.level()));
        let first = states.iter().find_map(|s| s.human.unwrap().holding).unwrap();
        assert_eq!(solver.level().items[first as usize].pos, crate::world::Pos::new(6, 0));
        // Every step but the pick-ups and deliveries changes its cell.
        let interacts = actions.iter().filter(|a| a.human == Action::Interact).count();
        assert_eq!(interacts, 4);
        assert!(actions.iter().all(|a| a.human != Action::Wait));
    }

    #[test]
    fn when_nobody_moved_it_plays_a_random_move_that_changes_its_cell() {
        // A robot that never moves in its way: it pushes once, then, stuck,
        // moves elsewhere at random; the draws depend on the seed only. (As
        // in Overcooked, its plan ignores the robot, so it walks back into
        // a robot that stays: getting round is the robot's part.)
        let solver = solver(".....\nH.R.G\n.....\nc....\n");
        let mut start = JointState::start(solver.level());
        start.floor = 0;
        start.human.as_mut().unwrap().holding = Some(0);
        let run = |seed| play(&solver, &mut GreedyUnstuck::new(seed), start, 40, |_, _| Action::Wait);
        let (states, actions) = run(5);
        for t in 1..actions.len() {
            if (states[t - 1].robot, states[t - 1].human) == (states[t].robot, states[t].human) {
                let (from, to) = (states[t].human.unwrap().pos, states[t + 1].human.unwrap().pos);
                assert_ne!(from, to, "step {t}: stuck, it moves");
                assert_ne!(actions[t].human, Action::Right, "step {t}: not into the robot");
            }
        }
        let unstuck =
            (1..actions.len()).filter(|&t| (states[t - 1].robot, states[t - 1].human) == (states[t].robot, states[t].human)).count();
        assert!(unstuck >= 5, "{unstuck} random moves");
        assert_eq!(run(5).1, actions);
    }
}
