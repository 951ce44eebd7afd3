//! Headless episodes: an AI model and a simulated human play over a
//! [`Session`], each deciding from the same context (the history, never the
//! other's action of the current step).
//!
//! The core has no clock, so the caller times the model: [`Sim::step`]
//! takes a [`Timer`] that runs the decision and returns how long it took in
//! nanoseconds ([`untimed`] when nobody cares).

use serde::{Deserialize, Serialize};
use std::io;
use std::sync::Arc;

use crate::agent::exec::AgentFailure;
use crate::ai::{AiModel, Decision, ModelKind, ModelParams};
use crate::episode::RecordingSession;
use crate::human::{HumanKind, HumanParams, SimHuman};
use crate::session::{Outcome, Session, benchmark_score, collaboration_score};
use crate::solver::Solver;
use crate::world::{Action, Events, JointAction};

/// Runs a decision and returns its duration in nanoseconds.
pub type Timer<'a> = &'a mut dyn FnMut(&mut dyn FnMut()) -> u64;

/// A [`Timer`] that measures nothing (0 ns).
pub fn untimed(f: &mut dyn FnMut()) -> u64 {
    f();
    0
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
    /// The benchmark's C ([`benchmark_score`]; the episode's own C is
    /// [`Summary::c`]).
    pub score: f64,
    pub success: bool,
    pub outcome: Outcome,
}

impl Summary {
    /// The episode's C ([`collaboration_score`]): none unless it succeeded.
    pub fn c(&self) -> Option<f64> {
        collaboration_score(self.outcome, self.steps, self.joint_optimum)
    }
}

/// The episode a [`Sim`] plays on: a plain [`Session`], or a
/// [`RecordingSession`] that writes every step to its file as it is played.
/// Both read as a session; only [`Stepper::play`] takes a step, so a
/// recorded sim cannot play a step its file misses.
pub trait Stepper {
    fn session(&self) -> &Session;
    /// Plays one timestep with the model's decision and its time (which a
    /// recording writes down); `None` once the episode is over.
    fn play(&mut self, action: JointAction, decision: &Decision, decide_ns: u64) -> io::Result<Option<Events>>;
}

impl Stepper for Session {
    fn session(&self) -> &Session {
        self
    }
    fn play(&mut self, action: JointAction, _: &Decision, _: u64) -> io::Result<Option<Events>> {
        Ok(self.step(action))
    }
}

impl Stepper for RecordingSession {
    fn session(&self) -> &Session {
        self
    }
    fn play(&mut self, action: JointAction, decision: &Decision, decide_ns: u64) -> io::Result<Option<Events>> {
        self.step(action, &decision.explanation, decide_ns / 1000)
    }
}

/// An episode between a model and a simulated human (or nobody), on a
/// [`Session`] or a [`RecordingSession`].
pub struct Sim<S: Stepper = Session> {
    session: S,
    model: Box<dyn AiModel>,
    human: Option<Box<dyn SimHuman>>,
    decisions: Vec<Decision>,
    decide_ns: Vec<u64>,
}

/// Why a step could not be played: a recording's failed write (the step
/// was played), or an outside agent that failed (it was not).
#[derive(Debug, thiserror::Error)]
pub enum StepError {
    #[error("{0}")]
    Record(io::Error),
    #[error("{0}")]
    Agent(AgentFailure),
}

/// The seed of the human's stream, from the episode's seed (the model
/// draws from the seed itself).
pub fn human_seed(seed: u64) -> u64 {
    seed ^ 0x5eed_0f4b_0b5e_ed00
}

/// Both players from the registries. Model and human draw from different
/// streams of the same seed.
pub fn players(
    solver: &Arc<Solver>,
    ai: ModelKind,
    human: HumanKind,
    model_params: &ModelParams,
    human_params: &HumanParams,
    seed: u64,
) -> (Box<dyn AiModel>, Option<Box<dyn SimHuman>>) {
    (ai.build(solver.clone(), model_params, seed), human.build(solver.clone(), human_params, human_seed(seed)))
}

impl Sim {
    /// An episode from the level's start; without a human the human is off
    /// the grid.
    pub fn new(solver: Arc<Solver>, model: Box<dyn AiModel>, human: Option<Box<dyn SimHuman>>) -> Sim {
        Sim::on(Session::new(solver, human.is_some()), model, human)
    }

    /// [`Sim::new`] with both players from the registries.
    pub fn build(
        solver: Arc<Solver>,
        ai: ModelKind,
        human: HumanKind,
        model_params: &ModelParams,
        human_params: &HumanParams,
        seed: u64,
    ) -> Sim {
        let (model, human) = players(&solver, ai, human, model_params, human_params, seed);
        Sim::new(solver, model, human)
    }

    /// Decides and plays one timestep; `None` once the episode is over.
    /// Only for built-in players: an outside agent that fails panics here
    /// ([`Sim::try_step`] returns its failure).
    pub fn step(&mut self, time: Timer) -> Option<Played> {
        self.try_step(time).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Plays to the end.
    pub fn run(&mut self, time: Timer) {
        while self.step(time).is_some() {}
    }
}

impl<S: Stepper> Sim<S> {
    /// An episode on `session` (at its start), which must have the human on
    /// the grid exactly when there is one.
    pub fn on(session: S, model: Box<dyn AiModel>, human: Option<Box<dyn SimHuman>>) -> Sim<S> {
        Sim { session, model, human, decisions: Vec::new(), decide_ns: Vec::new() }
    }

    /// [`Sim::on`] with both players from the registries.
    pub fn build_on(
        session: S,
        ai: ModelKind,
        human: HumanKind,
        model_params: &ModelParams,
        human_params: &HumanParams,
        seed: u64,
    ) -> Sim<S> {
        let solver = session.session().solver().clone();
        let (model, human) = players(&solver, ai, human, model_params, human_params, seed);
        Sim::on(session, model, human)
    }

    pub fn session(&self) -> &Session {
        self.session.session()
    }
    /// The recording (or plain session) the sim plays on, e.g. to finish it.
    pub fn into_inner(self) -> S {
        self.session
    }
    /// The model's decisions, one per step played.
    pub fn decisions(&self) -> &[Decision] {
        &self.decisions
    }
    /// The model's decision times, one per step played.
    pub fn decide_ns(&self) -> &[u64] {
        &self.decide_ns
    }

    /// Plays to the end, or to the failure of an outside agent.
    pub fn try_run(&mut self, time: Timer) -> Result<(), StepError> {
        while self.try_step(time)?.is_some() {}
        Ok(())
    }

    /// Decides and plays one timestep; `None` once the episode is over. An
    /// error is a recording's failed write (the step was played) or an
    /// outside agent's failure (it was not, and the episode stops there:
    /// every outside agent is stopped).
    pub fn try_step(&mut self, time: Timer) -> Result<Option<Played>, StepError> {
        let session = self.session.session();
        if session.outcome().is_some() {
            return Ok(None);
        }
        let ctx = session.context();
        let mut decision = None;
        let model = &mut self.model;
        let decide_ns = time(&mut || decision = Some(model.try_decide(&ctx)));
        let chosen = decision.expect("the timer runs the decision").and_then(|d| match self.human.as_mut() {
            Some(h) => h.try_act(&ctx).map(|a| (d, a)),
            None => Ok((d, Action::Wait)),
        });
        let (decision, human) = match chosen {
            Ok(c) => c,
            Err(f) => {
                self.end_agents(Outcome::Quit);
                return Err(StepError::Agent(f));
            }
        };
        let action = JointAction::new(decision.action, human);
        let t = session.t();
        let played = self.session.play(action, &decision, decide_ns);
        self.decisions.push(decision.clone());
        self.decide_ns.push(decide_ns);
        if let Some(o) = self.session.session().outcome() {
            self.end_agents(o);
        }
        let events = played.map_err(StepError::Record)?.expect("the episode is not over");
        Ok(Some(Played { t, action, decision, events, decide_ns }))
    }

    /// Tells the outside agents the end and stops them.
    fn end_agents(&mut self, outcome: Outcome) {
        let t = self.session.session().t();
        let human = self.human.as_mut().and_then(|h| h.exec());
        for agent in [self.model.exec(), human].into_iter().flatten() {
            agent.end(outcome, t);
        }
    }

    /// T, T*, C and the outcome so far; `joint_optimum` is the level's T*,
    /// computed once by the caller.
    pub fn summary(&self, joint_optimum: u32) -> Summary {
        let session = self.session();
        let (steps, outcome) = (session.t(), session.outcome().unwrap_or(Outcome::Quit));
        Summary {
            steps,
            joint_optimum,
            score: benchmark_score(outcome, steps, joint_optimum),
            success: outcome == Outcome::Success,
            outcome,
        }
    }
}
