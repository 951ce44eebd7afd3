//! `boltzmann`: a noisy-rational human. Each step it draws its action with
//! P(a) ∝ exp(−β · c(a)), where c(a) is its own exact solo cost-to-go after
//! playing `a` alone (the robot removed): rational at large β, uniform at
//! β = 0. Draws come from a ChaCha8 generator seeded from the episode seed.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::agent::Context;
use crate::agent::solo::SoloState;
use crate::human::{HumanKind, SimHuman};
use crate::world::{Action, Agent};

pub struct Boltzmann {
    beta: f64,
    rng: ChaCha8Rng,
}

impl Boltzmann {
    pub fn new(beta: f64, seed: u64) -> Boltzmann {
        Boltzmann { beta, rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    /// The action probabilities in [`Action::ALL`] order.
    pub fn probabilities(&self, ctx: &Context) -> [f64; 6] {
        let Some(s) = SoloState::of(ctx.state(), Agent::Human) else {
            return [0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        };
        let costs = Action::ALL.map(|a| s.step(ctx.solver, a).cost(ctx.solver) as f64);
        let min = costs.iter().copied().fold(f64::INFINITY, f64::min);
        // Shifted by the minimum so that exp never underflows to all zeros.
        let w = costs.map(|c| (-self.beta * (c - min)).exp());
        let total: f64 = w.iter().sum();
        w.map(|x| x / total)
    }
}

/// An action drawn from probabilities in [`Action::ALL`] order.
pub fn draw_action(p: &[f64; 6], rng: &mut ChaCha8Rng) -> Action {
    let mut u: f64 = rng.random::<f64>();
    for (a, pa) in Action::ALL.into_iter().zip(*p) {
        if u < pa {
            return a;
        }
        u -= pa;
    }
    // Rounding left a sliver above the last bucket.
    Action::ALL.into_iter().zip(*p).rev().find(|(_, pa)| *pa > 0.0).map_or(Action::Wait, |(a, _)| a)
}

impl SimHuman for Boltzmann {
    fn kind(&self) -> HumanKind {
        HumanKind::Boltzmann
    }
    fn act(&mut self, ctx: &Context) -> Action {
        let p = self.probabilities(ctx);
        draw_action(&p, &mut self.rng)
    }
}
