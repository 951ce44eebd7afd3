//! `greedy`: the thesis's "optimal individual strategy". Each step it plays
//! the first action of its own solo-optimal plan from the current state
//! (greedy descent on the exact solo cost table, ties in [`Action::ALL`]
//! order), as if the robot were not there. It never gives way; with
//! nothing left to do it steps off the goal cell and waits.

use crate::agent::Context;
use crate::agent::solo::greedy;
use crate::human::{HumanKind, SimHuman};
use crate::world::{Action, Agent};

#[derive(Clone, Copy, Debug, Default)]
pub struct Greedy;

impl SimHuman for Greedy {
    fn kind(&self) -> HumanKind {
        HumanKind::Greedy
    }
    fn act(&mut self, ctx: &Context) -> Action {
        greedy(ctx.solver, ctx.state(), Agent::Human)
    }
}
