//! cobot: a kitchen shared by a human and an AI partner (see `RULES.md`).
//!
//! This library is the pure core: the world and its step function, level
//! files, the exact solver, the AI models, simulated humans and episodes. It
//! has no terminal code, no clock and no global randomness; the terminal game
//! lives behind the `tui` feature.

pub mod agent;
pub mod ai;
pub mod bench;
pub mod episode;
pub mod files;
pub mod fit;
pub mod generate;
pub mod grid;
pub mod human;
pub mod level;
pub mod metrics;
pub mod printable;
pub mod session;
pub mod shipped;
pub mod sim;
pub mod solver;
pub mod stats;
pub mod study;
#[cfg(feature = "tui")]
pub mod tui;
pub mod world;

pub use level::{Level, LevelError};
pub use solver::{Plan, Solver, joint_optimum, solo_optimum};
pub use world::{Action, Agent, AgentState, JointAction, JointState, Pos, step};
