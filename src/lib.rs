//! cobot: a kitchen shared by a human and an AI partner (see `assets/RULES.md`).
//!
//! This library is the pure core: the world and its step function, level
//! files, the exact solver, the AI models, simulated humans and episodes. It
//! has no terminal code, no clock and no global randomness; the terminal game
//! lives behind the `tui` feature.

pub mod agent;
pub mod ai;
pub mod bench;
pub mod env;
pub mod episode;
pub mod files;
pub mod fit;
pub mod generate;
pub mod grid;
pub mod hash;
pub mod human;
pub mod level;
pub mod metrics;
pub mod printable;
#[cfg(feature = "serve")]
pub mod serve;
pub mod session;
pub mod shipped;
pub mod sim;
pub mod solver;
pub mod stats;
pub mod study;
pub mod targets;
#[cfg(feature = "tui")]
pub mod tui;
pub mod world;

pub use level::{Level, LevelError};

/// The code version every episode and study row records: the package
/// version and, when the build knew it, the git commit (`0.1.0+g1a2b3c4d5e6f`;
/// see `build.rs`).
pub const VERSION: &str = env!("COBOT_VERSION");
pub use solver::{Plan, Solver, joint_optimum, solo_optimum};
pub use world::{Action, Agent, AgentState, JointAction, JointState, Pos, step};
