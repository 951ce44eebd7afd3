//! Headless episodes: an AI model and a simulated human play over a
//! [`Session`], each deciding from the same context (the history, never the
//! other's action of the current step).
//!
//! The core has no clock, so the caller times the model: [`Sim::step`]
//! takes a [`Timer`] that runs the decision and returns how long it took in
//! nanoseconds ([`untimed`] when nobody cares).

use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::ai::{AiModel, Decision, ModelKind, ModelParams};
use crate::human::{HumanKind, HumanParams, SimHuman};
use crate::session::{Outcome, Session};
use crate::solver::Solver;
use crate::world::{Action, Events, JointAction};

/// Runs a decision and returns its duration in nanoseconds.
pub type Timer<'a> = &'a mut dyn FnMut(&mut dyn FnMut()) -> u64;

/// A [`Timer`] that measures nothing (0 ns).
pub fn untimed(f: &mut dyn FnMut()) -> u64 {
    f();
    0
}

/// C = T* / T of RULES.md (1 for an episode of no steps), never above 1:
/// T < T* only on a level whose `max_steps` is below T\*, which `sim`
/// refuses ([`crate::level::Level::too_few_steps`]).
pub fn score(joint_optimum: u32, steps: usize) -> f64 {
    if steps == 0 { 1.0 } else { (joint_optimum as f64 / steps as f64).min(1.0) }
}

/// One step as played.
#[derive(Clone, Debug, PartialEq)]
pub struct Played {
    /// The timestep the action was decided at (0 for the first).
    pub t: usize,
    pub action: JointAction,
    pub decision: Decision,
    pub events: Events,
    /// The model's decision time as the caller's timer measured it.
    pub decide_ns: u64,
}

/// How an episode went, for `sim --json` and the benchmark.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub steps: usize,
    pub joint_optimum: u32,
    pub score: f64,
    pub success: bool,
    pub outcome: Outcome,
}

/// An episode between a model and a simulated human (or nobody).
pub struct Sim {
    session: Session,
    model: Box<dyn AiModel>,
    human: Option<Box<dyn SimHuman>>,
    decisions: Vec<Decision>,
    decide_ns: Vec<u64>,
}

impl Sim {
    /// An episode from the level's start; without a human the human is off
    /// the grid.
    pub fn new(solver: Arc<Solver>, model: Box<dyn AiModel>, human: Option<Box<dyn SimHuman>>) -> Sim {
        let session = Session::new(solver, human.is_some());
        Sim { session, model, human, decisions: Vec::new(), decide_ns: Vec::new() }
    }

    /// Builds both players from the registries. Model and human draw from
    /// different streams of the same seed.
    pub fn build(
        solver: Arc<Solver>,
        ai: ModelKind,
        human: HumanKind,
        model_params: &ModelParams,
        human_params: &HumanParams,
        seed: u64,
    ) -> Sim {
        let model = ai.build(solver.clone(), model_params, seed);
        let human = human.build(solver.clone(), human_params, seed ^ 0x5eed_0f4b_0b5e_ed00);
        Sim::new(solver, model, human)
    }

    pub fn session(&self) -> &Session {
        &self.session
    }
    /// The model's decisions, one per step played.
    pub fn decisions(&self) -> &[Decision] {
        &self.decisions
    }
    /// The model's decision times, one per step played.
    pub fn decide_ns(&self) -> &[u64] {
        &self.decide_ns
    }

    /// Decides and plays one timestep; `None` once the episode is over.
    pub fn step(&mut self, time: Timer) -> Option<Played> {
        self.session.outcome().is_none().then_some(())?;
        let ctx = self.session.context();
        let mut decision = None;
        let model = &mut self.model;
        let decide_ns = time(&mut || decision = Some(model.decide(&ctx)));
        let decision = decision.expect("the timer runs the decision");
        let human = self.human.as_mut().map_or(Action::Wait, |h| h.act(&ctx));
        let action = JointAction::new(decision.action, human);
        let t = self.session.t();
        let events = self.session.step(action).expect("the episode is not over");
        self.decisions.push(decision.clone());
        self.decide_ns.push(decide_ns);
        Some(Played { t, action, decision, events, decide_ns })
    }

    /// Plays to the end.
    pub fn run(&mut self, time: Timer) {
        while self.step(time).is_some() {}
    }

    /// T, T*, C and the outcome so far; `joint_optimum` is the level's T*,
    /// computed once by the caller.
    pub fn summary(&self, joint_optimum: u32) -> Summary {
        let steps = self.session.t();
        let outcome = self.session.outcome().unwrap_or(Outcome::Quit);
        Summary { steps, joint_optimum, score: score(joint_optimum, steps), success: outcome == Outcome::Success, outcome }
    }
}
