//! AI partners: the thesis's models (chapter 5.4) and those beyond it, behind
//! one trait and one registry.
//!
//! A model sees the current joint state and the history of past joint
//! actions, never the human's action of the current step; given the same
//! inputs and seed it returns the same action.

use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::agent::exec::{AgentFailure, AgentSpec, ExecAgent};
use crate::agent::{Context, SubGoal};
use crate::solver::Solver;
use crate::world::{Action, Agent};

pub mod bayes;
pub mod conflict;
pub mod deadline;
pub mod goal;
pub mod human_model;
pub mod joint;
pub mod mcts;
pub mod person;
pub mod replan;
pub mod static_plan;

/// The value of one of the robot's actions, for models that search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionValue {
    pub action: Action,
    pub visits: u32,
    /// Expected remaining team timesteps (lower is better).
    pub value: f64,
}

/// Why the model chose its action: data for the game screen and episodes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Explanation {
    /// The human's next action as the model predicts it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted_action: Option<Action>,
    /// The human's sub-goal as the model predicts it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted_goal: Option<SubGoal>,
    /// What the robot is heading for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<SubGoal>,
    /// A belief over the human's sub-goals (probabilities summing to 1), for
    /// models that have one.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub belief: Vec<(SubGoal, f64)>,
    /// Visit counts / values of the robot's actions, for search models.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub action_values: Vec<ActionValue>,
    /// Why the robot gives way, when a rule of [`conflict`] changed the
    /// model's action.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub giving_way: Option<String>,
    /// The model's exact computation did not fit the deadline, and how it
    /// fell back ([`deadline::Fallback`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback: Option<deadline::Fallback>,
}

/// A model's choice for one step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    pub action: Action,
    pub explanation: Explanation,
}

/// An AI partner.
pub trait AiModel: Send {
    fn kind(&self) -> ModelKind;
    /// The robot's action for the coming step.
    fn decide(&mut self, ctx: &Context) -> Decision;
    /// [`AiModel::decide`] for a player that can fail: an outside agent
    /// ([`crate::agent::exec`]); the built-in models never do.
    fn try_decide(&mut self, ctx: &Context) -> Result<Decision, AgentFailure> {
        Ok(self.decide(ctx))
    }
    /// The outside agent playing the seat (`--model exec:CMD`), to start
    /// it, name it and tell it the end.
    fn exec(&mut self) -> Option<&mut ExecAgent> {
        None
    }
}

/// The most `mcts` simulations per decision a command or a protocol accepts:
/// beyond it one decision takes minutes.
pub const MAX_ROLLOUTS: u32 = 10_000_000;

/// Parameters of the models that have them (documented defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ModelParams {
    /// Rationality of the human model of `bayes` and `mcts`.
    pub beta: f64,
    /// `bayes`/`mcts`: probability per step that the human changes sub-goal.
    pub switch: f64,
    /// `bayes`/`mcts`: the prior over the human's sub-goals.
    pub prior: bayes::Prior,
    /// `mcts`: search time per decision, measured by `clock`, inside
    /// `deadline_ms`.
    pub budget_ms: f64,
    /// Every model: the time one decision may take, in milliseconds,
    /// measured by `clock` ([`deadline`]; default one frame, 16 ms).
    /// Episode files written before it load with the default.
    pub deadline_ms: f64,
    /// `mcts`: exactly this many simulations per decision (deterministic),
    /// 1 to [`MAX_ROLLOUTS`].
    pub rollouts: Option<u32>,
    /// `mcts`: how a new node of the tree is valued.
    pub leaf: mcts::Leaf,
    /// `replan`: how it predicts the human's next action.
    pub replan_prediction: replan::ReplanPrediction,
    /// The adaptive models resolve conflicts with their partner by the rules
    /// of [`conflict`] (the default); off, they play as the thesis
    /// specifies them (`cobot bench`'s thesis tables).
    pub resolve_conflicts: bool,
    /// The clock for `deadline_ms` and `budget_ms`, set by the binary (the
    /// core has none); not saved. Without it no model looks at the time.
    #[serde(skip)]
    pub clock: Option<deadline::Clock>,
    /// `exec`: the outside agent in the robot's seat (`--model exec:CMD`),
    /// with the name it gave; episode headers record it here.
    #[serde(skip_serializing_if = "Option::is_none")]
    /// (Boxed: it is rare, and the header holds these parameters.)
    pub agent: Option<Box<AgentSpec>>,
}

impl Default for ModelParams {
    fn default() -> Self {
        let b = bayes::BeliefParams::default();
        let m = mcts::MctsParams::default();
        ModelParams {
            beta: b.beta,
            switch: b.switch,
            prior: b.prior,
            budget_ms: m.budget_ms,
            deadline_ms: deadline::DEFAULT_DEADLINE_MS,
            rollouts: m.rollouts,
            leaf: m.leaf,
            replan_prediction: replan::ReplanPrediction::default(),
            resolve_conflicts: true,
            clock: None,
            agent: None,
        }
    }
}

impl ModelParams {
    /// The belief parameters of `bayes` and `mcts`.
    pub fn belief(&self) -> bayes::BeliefParams {
        bayes::BeliefParams { beta: self.beta, switch: self.switch, prior: self.prior, ..Default::default() }
    }
    /// The parameters of `mcts`.
    pub fn mcts(&self) -> mcts::MctsParams {
        mcts::MctsParams {
            belief: self.belief(),
            budget_ms: self.budget_ms,
            deadline_ms: self.deadline_ms,
            rollouts: self.rollouts,
            leaf: self.leaf,
            ..Default::default()
        }
    }
}

/// The registry of AI models: serves `--model`, the hotkeys (by place), the
/// benchmark and the episode files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::VariantArray)]
#[strum(serialize_all = "kebab-case")]
pub enum ModelKind {
    /// Single Agent / Simple Multi-Agent (thesis 5.4.1, 5.4.2): plans alone at T=0.
    Static,
    /// Replanning Agent (5.4.3): predicts the human's next action each step.
    Replan,
    /// Goal-Predicting Agent (5.4.4): predicts the human's sub-goal.
    Goal,
    /// Best Shared-Reward Agent (5.4.5): the exact joint-optimal plan.
    Joint,
    /// Bayesian goal inference (beyond the thesis): a posterior over the human's sub-goals.
    Bayes,
    /// Monte Carlo tree search (thesis 7.1): UCT with a Bayesian human model.
    Mcts,
    /// Our variant of Simple Multi-Agent: plans alone at T=0 and skips the
    /// items its partner took.
    #[serde(rename = "static-skip")]
    StaticSkip,
    /// An outside program in the robot's seat (`--model exec:CMD`, the
    /// agent protocol of `assets/AGENTS.md`); its command is in
    /// [`ModelParams::agent`].
    #[value(skip)]
    Exec,
    /// A person in the robot's seat: the human–human condition of `cobot
    /// serve --pair`, two people in one kitchen ([`person`]).
    #[value(skip)]
    Person,
}

impl ModelKind {
    /// Every built-in model: `--model`, the benchmark's matrix, episode
    /// files (`exec` is given with its command).
    pub const ALL: &'static [ModelKind] = &[
        ModelKind::Static,
        ModelKind::Replan,
        ModelKind::Goal,
        ModelKind::Joint,
        ModelKind::Bayes,
        ModelKind::Mcts,
        ModelKind::StaticSkip,
    ];
    /// The partners the game offers a person (its hotkeys 1-6, in this
    /// order): every model but our research variant `static-skip`.
    pub const PARTNERS: &'static [ModelKind] =
        &[ModelKind::Static, ModelKind::Replan, ModelKind::Goal, ModelKind::Joint, ModelKind::Bayes, ModelKind::Mcts];

    pub fn name(self) -> &'static str {
        self.into()
    }

    /// What the model does, in a player's words (the game says this first,
    /// the thesis name second).
    pub fn behaviour(self) -> &'static str {
        match self {
            ModelKind::Static => "follows a fixed plan made at the start, never adapts",
            ModelKind::StaticSkip => "follows a fixed plan made at the start, skipping items already taken",
            ModelKind::Replan => "guesses your next step and replans every step",
            ModelKind::Goal => "guesses which item you go for and takes another",
            ModelKind::Joint => "plans the best route for you both and expects you to follow it",
            ModelKind::Bayes => "weighs which item you go for as you move, and takes another",
            ModelKind::Mcts => "tries many possible futures each step and keeps the best",
            ModelKind::Exec => "an outside program plays the robot",
            ModelKind::Person => "another person plays the second cook",
        }
    }

    /// The thesis's name for the model.
    pub fn thesis_name(self) -> &'static str {
        match self {
            ModelKind::Static => "Single Agent / Simple Multi-Agent",
            ModelKind::Replan => "Replanning Agent",
            ModelKind::Goal => "Goal-Predicting Agent",
            ModelKind::Joint => "Best Shared-Reward Agent",
            ModelKind::Bayes => "Bayesian goal inference (beyond the thesis)",
            ModelKind::Mcts => "Monte Carlo tree search (thesis 7.1)",
            ModelKind::StaticSkip => "Simple Multi-Agent, skipping (ours)",
            ModelKind::Exec => "outside agent (agent protocol v1)",
            ModelKind::Person => "a person (human–human)",
        }
    }

    /// A new model for a level. `seed` feeds every random choice it makes
    /// (the thesis's models make none: they are deterministic).
    pub fn build(self, solver: Arc<Solver>, params: &ModelParams, seed: u64) -> Box<dyn AiModel> {
        let model: Box<dyn AiModel> = match self {
            ModelKind::Static => return Box::new(static_plan::StaticPlan::new(Agent::Robot)),
            ModelKind::Replan => Box::new(replan::Replanning::new(Agent::Robot, params.replan_prediction)),
            ModelKind::Goal => Box::new(goal::GoalPredicting::new(Agent::Robot, true)),
            ModelKind::Joint => {
                let joint = joint::JointFollower::new(Agent::Robot);
                Box::new(match &params.clock {
                    Some(clock) => joint.with_deadline(clock.clone(), params.deadline_ms),
                    None => joint,
                })
            }
            ModelKind::Bayes => {
                let bayes = bayes::Bayes::new(solver, params.belief());
                Box::new(match &params.clock {
                    Some(clock) => bayes.with_deadline(clock.clone(), params.deadline_ms),
                    None => bayes,
                })
            }
            ModelKind::Mcts => Box::new(mcts::Mcts::new(solver, params.mcts(), params.clock.clone(), seed)),
            ModelKind::StaticSkip => return Box::new(static_plan::SkippingPlan::new(Agent::Robot)),
            ModelKind::Exec => {
                let spec = *params.agent.clone().expect("the exec model is built with its command (ModelParams::agent)");
                return Box::new(ExecAgent::new(spec, Agent::Robot, seed));
            }
            // The person's actions come from whoever seats them (a factory of `cobot serve`).
            ModelKind::Person => return Box::new(person::Person::absent()),
        };
        // Every adaptive model resolves conflicts by the same rules.
        if params.resolve_conflicts { Box::new(conflict::Resolving::new(model)) } else { model }
    }
}

#[cfg(test)]
mod spelling {
    use super::ModelKind;

    #[test]
    fn one_spelling_for_the_flag_the_files_and_the_tables() {
        for &k in ModelKind::ALL {
            assert_eq!(serde_json::to_string(&k).unwrap(), format!("\"{}\"", k.name()));
            assert_eq!(<ModelKind as clap::ValueEnum>::from_str(k.name(), false), Ok(k));
        }
    }
}
