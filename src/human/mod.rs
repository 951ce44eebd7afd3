//! Simulated humans: who plays with the AI when no person is at the keyboard.

use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::ai::Context;
use crate::solver::Solver;
use crate::world::Action;

/// A simulated human. Like the robot, it does not see the other agent's
/// action of the current step.
pub trait SimHuman: Send {
    fn kind(&self) -> HumanKind;
    fn act(&mut self, ctx: &Context) -> Action;
}

/// Parameters of the simulated humans that have them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HumanParams {
    /// Rationality of `boltzmann`: P(a) ∝ exp(−β · cost-to-go).
    pub beta: f64,
}

impl Default for HumanParams {
    fn default() -> Self {
        HumanParams { beta: 2.0 }
    }
}

/// The registry of simulated humans.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum HumanKind {
    /// Not on the grid (the thesis's Single Agent column).
    None,
    Static,
    Greedy,
    Goal,
    Joint,
    Boltzmann,
    Random,
}
