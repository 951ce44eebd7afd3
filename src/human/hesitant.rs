//! `hesitant`: a person who hesitates. It fetches the item nearest to it
//! and delivers it to the nearest goal, and pauses at random: each step,
//! with probability [`PAUSE`], it stands still for 1 to [`LONGEST_PAUSE`]
//! steps. When the robot stops its move it hesitates again (a pause of the
//! same length) and then tries the same move; after [`TRIES`] stopped moves
//! in a row it steps to a free neighbouring cell at random and goes on.
//! Every draw comes from a ChaCha8 generator seeded from the episode seed.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::agent::Context;
use crate::agent::solo::blocked_last_step;
use crate::human::habits::{Choice, random_free_move, walk};
use crate::human::{HumanKind, SimHuman};
use crate::world::{Action, Agent};

/// Probability per step that it starts a pause.
pub const PAUSE: f64 = 0.1;
/// The longest pause, in steps.
pub const LONGEST_PAUSE: usize = 4;
/// Stopped moves in a row before it steps aside.
pub const TRIES: usize = 3;

pub struct Hesitant {
    seed: u64,
    rng: ChaCha8Rng,
    /// Steps of the current pause still to stand still.
    pause_left: usize,
    /// Moves the robot stopped in a row.
    tries: usize,
}

impl Hesitant {
    pub fn new(seed: u64) -> Hesitant {
        Hesitant { seed, rng: ChaCha8Rng::seed_from_u64(seed), pause_left: 0, tries: 0 }
    }

    fn pause(&mut self) -> Action {
        self.pause_left = self.rng.random_range(1..=LONGEST_PAUSE) - 1;
        Action::Wait
    }
}

impl SimHuman for Hesitant {
    fn kind(&self) -> HumanKind {
        HumanKind::Hesitant
    }

    fn act(&mut self, ctx: &Context) -> Action {
        if ctx.t() == 0 {
            *self = Hesitant::new(self.seed);
        }
        let state = ctx.state();
        if blocked_last_step(ctx, Agent::Human) {
            self.tries += 1;
            if self.tries >= TRIES {
                self.tries = 0;
                return random_free_move(ctx.solver, state, &mut self.rng);
            }
            return self.pause();
        }
        if ctx.actions.last().is_some_and(|a| Action::MOVES.contains(&a.human)) {
            self.tries = 0;
        }
        if self.pause_left > 0 {
            self.pause_left -= 1;
            return Action::Wait;
        }
        if self.rng.random::<f64>() < PAUSE {
            return self.pause();
        }
        walk(ctx.solver, state, Choice::Nearest.subgoal(ctx.solver, state))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::habits::testing::*;
    use crate::world::JointState;

    const MAP: &str = "c...l\n.....\n..H..\n.....\nm..RG\n";

    #[test]
    fn it_pauses_at_random_and_still_delivers_everything_reproducibly() {
        let solver = solver(MAP);
        let run = |seed| play(&solver, &mut Hesitant::new(seed), alone(&solver), 200, |_, _| Action::Wait);
        let (states, actions) = run(3);
        assert!(states.last().unwrap().is_done(solver.level()));
        let waits = actions.iter().filter(|a| a.human == Action::Wait).count();
        // Alone it needs no Wait at all: every one is a pause.
        assert!(waits >= 2, "{waits} waits in {} steps", actions.len());
        assert!(waits * 2 < actions.len(), "{waits} waits in {} steps", actions.len());
        assert_eq!(run(3).1, actions, "same seed, same episode");
        assert_ne!(run(4).1, actions, "the seed decides the pauses");
    }

    #[test]
    fn stopped_by_the_robot_it_hesitates_then_steps_aside() {
        // The robot stands in the corridor between its item and the goal.
        let solver = solver("cH....G\n######R\n");
        let mut start = JointState::start(solver.level());
        start.robot.as_mut().unwrap().pos = crate::world::Pos::new(3, 0);
        let (states, actions) = play(&solver, &mut Hesitant::new(1), start, 60, |_, _| Action::Wait);
        let (mut tries, mut checked) = (0, 0);
        for t in 0..actions.len() - 1 {
            if crate::world::move_failed(solver.level(), &states[t], actions[t], &states[t + 1], Agent::Human) {
                tries += 1;
                let next = actions[t + 1].human;
                if tries == TRIES {
                    assert_eq!(next, Action::Left, "step {t}: after {TRIES} stopped moves it steps aside");
                    tries = 0;
                } else {
                    assert_eq!(next, Action::Wait, "step {t}: it hesitates");
                }
                checked += 1;
            } else if Action::MOVES.contains(&actions[t].human) {
                tries = 0;
            }
        }
        assert!(checked >= 2 * TRIES, "{checked} stopped moves");
    }
}
