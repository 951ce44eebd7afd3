//! `random`: each step one of the six actions, uniformly, from a ChaCha8
//! generator seeded from the episode seed.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::agent::Context;
use crate::human::{HumanKind, SimHuman};
use crate::world::Action;

pub struct Random {
    rng: ChaCha8Rng,
}

impl Random {
    pub fn new(seed: u64) -> Random {
        Random { rng: ChaCha8Rng::seed_from_u64(seed) }
    }
}

impl SimHuman for Random {
    fn kind(&self) -> HumanKind {
        HumanKind::Random
    }
    fn act(&mut self, _ctx: &Context) -> Action {
        Action::ALL[self.rng.random_range(0..Action::ALL.len())]
    }
}
