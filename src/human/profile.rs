//! `profile`: the human fitted from people's play (`cobot fit`). It is the
//! human that `bayes` and `mcts` assume, made to act: it heads for a
//! sub-goal (an item on the floor, drawn uniformly; `Deliver` while it
//! carries one), redraws it uniformly among the items on the floor with
//! probability `switch` per step (or when its item is taken), idles
//! (`Wait`) with probability `idle`, and otherwise draws its action with
//! P(a | s, g) ∝ exp(−β · Q_g(s, a)) of [`crate::ai::human_model`].
//!
//! [`crate::fit`] computes the exact likelihood of this process, so its
//! maximum-likelihood fit recovers the parameters it was run with.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::agent::solo::clear_goal;
use crate::agent::{Context, SubGoal};
use crate::ai::human_model::action_probs;
use crate::human::boltzmann::draw_action;
use crate::human::{HumanKind, HumanParams, SimHuman};
use crate::world::{Action, Agent, ItemSet};

pub struct Profile {
    params: HumanParams,
    rng: ChaCha8Rng,
    /// The item it heads for while its hands are empty.
    target: Option<u8>,
}

impl Profile {
    pub fn new(params: &HumanParams, seed: u64) -> Profile {
        Profile { params: params.clone(), rng: ChaCha8Rng::seed_from_u64(seed), target: None }
    }
}

/// A uniform draw from a non-empty item set.
fn draw(items: ItemSet, rng: &mut ChaCha8Rng) -> u8 {
    let open: Vec<u8> = (0..16u8).filter(|k| items & (1 << k) != 0).collect();
    open[rng.random_range(0..open.len())]
}

impl SimHuman for Profile {
    fn kind(&self) -> HumanKind {
        HumanKind::Profile
    }

    fn act(&mut self, ctx: &Context) -> Action {
        let state = ctx.state();
        let Some(h) = state.human else { return Action::Wait };
        if ctx.t() == 0 {
            self.target = None;
        }
        let goal = if h.holding.is_some() {
            self.target = None;
            SubGoal::Deliver
        } else if state.floor == 0 {
            // Nothing left to fetch: it makes room on the goal for the
            // partner's last delivery (it waited there for good).
            return clear_goal(ctx.solver, state, Agent::Human);
        } else {
            let keep = self.target.filter(|k| state.floor & (1 << k) != 0);
            let k = match keep {
                Some(k) if self.rng.random::<f64>() >= self.params.switch => k,
                Some(_) => draw(state.floor, &mut self.rng),
                None => draw(state.floor, &mut self.rng),
            };
            self.target = Some(k);
            SubGoal::Item(k)
        };
        if self.rng.random::<f64>() < self.params.idle {
            return Action::Wait;
        }
        draw_action(&action_probs(ctx.solver, &h, state.floor, goal, self.params.beta), &mut self.rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::habits::testing::*;
    use crate::world::JointState;

    #[test]
    fn with_nothing_left_to_deliver_it_leaves_the_goal() {
        // The robot carries the last item to the only goal, where the human
        // stands with empty hands: it must make room, not wait there.
        let solver = solver("c.G.H\nR....\n");
        let mut start = JointState::start(solver.level());
        start.floor = 0;
        start.robot.as_mut().unwrap().holding = Some(0);
        start.human.as_mut().unwrap().pos = solver.level().goals[0];
        let params = HumanParams { idle: 0.0, ..HumanParams::default() };
        let robot = |_: usize, _: &JointState| Action::Wait;
        let (states, _) = play(&solver, &mut Profile::new(&params, 1), start, 3, robot);
        let h = states.last().unwrap().human.unwrap();
        assert!(!solver.level().is_goal(h.pos), "the human still stands on the goal at {}", h.pos);
    }
}
