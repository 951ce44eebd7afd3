//! Simulated humans: who plays with the AI when no person is at the keyboard.

use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::agent::Context;
use crate::agent::exec::{AgentFailure, AgentSpec, ExecAgent};
use crate::ai::human_model::{DEFAULT_BETA, DEFAULT_SWITCH};
use crate::solver::Solver;
use crate::world::Action;

pub mod boltzmann;
pub mod farthest;
pub mod fickle;
pub mod greedy;
pub mod greedy_unstuck;
pub mod habits;
pub mod hesitant;
pub mod lingering;
pub mod planning;
pub mod profile;
pub mod racer;
pub mod random;
pub mod stubborn;
pub mod yielding;

/// A simulated human. Like the robot, it does not see the other agent's
/// action of the current step.
pub trait SimHuman: Send {
    fn kind(&self) -> HumanKind;
    fn act(&mut self, ctx: &Context) -> Action;
    /// [`SimHuman::act`] for a player that can fail: an outside agent
    /// ([`crate::agent::exec`]); the simulated humans never do.
    fn try_act(&mut self, ctx: &Context) -> Result<Action, AgentFailure> {
        Ok(self.act(ctx))
    }
    /// The outside agent playing the seat (`--human exec:CMD`), to start
    /// it, name it and tell it the end.
    fn exec(&mut self) -> Option<&mut ExecAgent> {
        None
    }
}

/// Parameters of the simulated humans that have them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HumanParams {
    /// Rationality of `boltzmann`: P(a) ∝ exp(−β · cost-to-go).
    pub beta: f64,
    /// Probability per step that `fickle` turns to another item (`profile`:
    /// redraws its item).
    pub switch: f64,
    /// What a planning human does when the robot is in its way. Files
    /// written before the field existed load as `push`, which is what they
    /// played.
    pub conflict: HumanConflict,
    /// `profile`: probability per step that it idles (waits).
    pub idle: f64,
    /// `exec`: the outside agent in the human's seat (`--human exec:CMD`).
    /// Episode headers record it in [`crate::episode::HumanSpec::Agent`].
    #[serde(skip)]
    pub agent: Option<AgentSpec>,
}

impl Default for HumanParams {
    fn default() -> Self {
        HumanParams { beta: DEFAULT_BETA, switch: DEFAULT_SWITCH, conflict: HumanConflict::Push, idle: 0.0, agent: None }
    }
}

/// How a planning simulated human behaves in a conflict with the robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum HumanConflict {
    /// Never gives way (the thesis's humans, and the thesis tables).
    #[default]
    Push,
    /// Gives way after being blocked twice in a row ([`yielding`]).
    Yield,
}

impl HumanConflict {
    pub fn name(self) -> &'static str {
        match self {
            HumanConflict::Push => "push",
            HumanConflict::Yield => "yield",
        }
    }
}

/// The registry of simulated humans.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::VariantArray)]
#[strum(serialize_all = "kebab-case")]
pub enum HumanKind {
    /// Not on the grid (the thesis's Single Agent column).
    None,
    /// Plans alone at T=0 (a solo-optimal plan) and follows it.
    Static,
    /// Each step, the first action of its own solo-optimal plan (the thesis's optimal individual strategy).
    Greedy,
    /// The collaborating user of thesis 5.4.4: longest task first, adapting to the robot.
    Goal,
    /// Follows the joint-optimal plan: the ideal partner.
    Joint,
    /// Noisy-rational: P(a) ∝ exp(−β · cost-to-go), β from `--beta`.
    Boltzmann,
    /// A uniformly random action each step.
    Random,
    /// Heads for one item and switches with probability `switch` per step.
    Fickle,
    /// Plans alone at T=0 and skips the items the robot took (`static-skip`).
    #[serde(rename = "static-skip")]
    StaticSkip,
    /// Fitted from people's play (`cobot fit`, `--human profile:FILE`): the human model of bayes/mcts with an idle probability.
    Profile,
    /// Nearest item first, pausing at random and hesitating when the robot stops it.
    Hesitant,
    /// Nearest item first, pushing on 5 steps against the robot before it tries another way.
    Stubborn,
    /// Overcooked-AI's greedy human: nearest item first, a random move when neither cook moved.
    #[serde(rename = "greedy-unstuck")]
    GreedyUnstuck,
    /// Nearest item first, lingering on the goal for a few steps after each delivery.
    Lingering,
    /// Races the robot for the item nearest to the robot, switching as the robot turns.
    Racer,
    /// The item farthest from it first.
    Farthest,
    /// An outside program in the human's seat (`--human exec:CMD`, the
    /// agent protocol of `assets/AGENTS.md`); its command is in
    /// [`HumanParams::agent`].
    #[value(skip)]
    Exec,
}

impl HumanKind {
    /// The simulated humans of the benchmark's matrix and the tests: every
    /// one but `profile`, which is given with its file (`--human profile:FILE`).
    pub const ALL: &'static [HumanKind] = &[
        HumanKind::None,
        HumanKind::Static,
        HumanKind::Greedy,
        HumanKind::Goal,
        HumanKind::Joint,
        HumanKind::Boltzmann,
        HumanKind::Random,
        HumanKind::Fickle,
        HumanKind::StaticSkip,
        HumanKind::Hesitant,
        HumanKind::Stubborn,
        HumanKind::GreedyUnstuck,
        HumanKind::Lingering,
        HumanKind::Racer,
        HumanKind::Farthest,
    ];

    pub fn name(self) -> &'static str {
        self.into()
    }

    /// Whether this human plans its way and gives way by `--human-conflict`:
    /// the planning humans. `random` and `profile` do not plan, and the
    /// humans of [`habits`] keep their own ways in a conflict.
    pub fn plans(self) -> bool {
        matches!(
            self,
            HumanKind::Static
                | HumanKind::Greedy
                | HumanKind::Goal
                | HumanKind::Joint
                | HumanKind::Boltzmann
                | HumanKind::Fickle
                | HumanKind::StaticSkip
        )
    }

    /// Whether this human draws on its seed (so one episode per level
    /// mixes the level with its luck, and `bench --episodes-per-level`
    /// plays several). Every human is listed: a new one must say.
    pub fn stochastic(self) -> bool {
        match self {
            HumanKind::Boltzmann
            | HumanKind::Random
            | HumanKind::Fickle
            | HumanKind::Profile
            | HumanKind::Hesitant
            | HumanKind::GreedyUnstuck
            | HumanKind::Lingering
            // An outside agent may draw on its seed: it is given it.
            | HumanKind::Exec => true,
            HumanKind::None
            | HumanKind::Static
            | HumanKind::Greedy
            | HumanKind::Goal
            | HumanKind::Joint
            | HumanKind::StaticSkip
            | HumanKind::Stubborn
            | HumanKind::Racer
            | HumanKind::Farthest => false,
        }
    }

    /// Whether this human is on the grid.
    pub fn present(self) -> bool {
        self != HumanKind::None
    }

    /// A new simulated human for a level; `None` for [`HumanKind::None`],
    /// who is not on the grid. `seed` feeds every random choice it makes.
    pub fn build(self, solver: Arc<Solver>, params: &HumanParams, seed: u64) -> Option<Box<dyn SimHuman>> {
        let human: Box<dyn SimHuman> = match self {
            HumanKind::None => return None,
            HumanKind::Static if params.conflict == HumanConflict::Yield => Box::new(planning::StaticHuman::by_legs()),
            HumanKind::Static => Box::new(planning::StaticHuman::new()),
            HumanKind::Greedy => Box::new(greedy::Greedy),
            HumanKind::Goal => Box::new(planning::GoalHuman::new()),
            HumanKind::Joint => Box::new(planning::JointHuman::new()),
            HumanKind::Boltzmann => Box::new(boltzmann::Boltzmann::new(params.beta, seed)),
            HumanKind::Random => Box::new(random::Random::new(seed)),
            HumanKind::Fickle => Box::new(fickle::Fickle::new(solver, params.switch, seed)),
            HumanKind::StaticSkip => Box::new(planning::SkippingHuman::new()),
            HumanKind::Profile => Box::new(profile::Profile::new(params, seed)),
            HumanKind::Hesitant => Box::new(hesitant::Hesitant::new(seed)),
            HumanKind::Stubborn => Box::new(stubborn::new()),
            HumanKind::GreedyUnstuck => Box::new(greedy_unstuck::GreedyUnstuck::new(seed)),
            HumanKind::Lingering => Box::new(lingering::Lingering::new(seed)),
            HumanKind::Racer => Box::new(racer::new()),
            HumanKind::Farthest => Box::new(farthest::new()),
            HumanKind::Exec => {
                let spec = params.agent.clone().expect("the exec human is built with its command (HumanParams::agent)");
                return Some(Box::new(ExecAgent::new(spec, crate::world::Agent::Human, seed)));
            }
        };
        Some(match params.conflict {
            HumanConflict::Yield if self.plans() => Box::new(yielding::Yielding::new(human)),
            _ => human,
        })
    }
}

#[cfg(test)]
mod spelling {
    use super::HumanKind;

    #[test]
    fn one_spelling_for_the_flag_the_files_and_the_tables() {
        for &k in HumanKind::ALL {
            assert_eq!(serde_json::to_string(&k).unwrap(), format!("\"{}\"", k.name()));
            assert_eq!(<HumanKind as clap::ValueEnum>::from_str(k.name(), false), Ok(k));
        }
    }
}
