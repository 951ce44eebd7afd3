//! The AI partner on a worker thread, so that no key press waits on a model.
//!
//! The model lives on the worker: the game sends it the episode so far and
//! gets back a decision and how long it took. A model that panics (one not
//! built yet, a bug) is reported as a failure instead of taking the game down.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread;
use std::time::{Duration, Instant};

use crate::agent::Context;
use crate::ai::{AiModel, Decision, ModelKind, ModelParams};
use crate::session::Outcome;
use crate::solver::Solver;
use crate::world::{JointAction, JointState};

/// Builds a model: the registry in the game, a test model in tests.
pub type ModelFactory = Arc<dyn Fn(ModelKind, Arc<Solver>, u64) -> Box<dyn AiModel> + Send + Sync>;

/// The registry's models with their documented default parameters, and the
/// wall clock for their deadline and `mcts`'s time budget (the core has
/// none of its own).
pub fn registry_factory() -> ModelFactory {
    registry_factory_with(ModelParams::default())
}

/// [`registry_factory`] with these parameters (e.g. `play --deadline-ms`).
pub fn registry_factory_with(params: ModelParams) -> ModelFactory {
    let origin = Instant::now();
    let params = ModelParams { clock: Some(crate::ai::deadline::Clock::new(move || origin.elapsed().as_micros() as u64)), ..params };
    Arc::new(move |kind: ModelKind, solver: Arc<Solver>, seed: u64| kind.build(solver, &params, seed))
}

/// The name of the worker thread; the game's panic hook knows it.
pub const THREAD_NAME: &str = "cobot-robot";

enum Job {
    /// Build a new model (it takes effect for the next `Decide`).
    Use {
        kind: ModelKind,
        seed: u64,
    },
    Decide {
        id: u64,
        states: Vec<JointState>,
        actions: Vec<JointAction>,
    },
    /// The episode ended: an outside agent is told so and stops.
    End {
        outcome: Outcome,
        t: usize,
    },
}

/// What the worker says about one `Decide`.
#[derive(Debug)]
pub struct Answer {
    pub id: u64,
    pub kind: ModelKind,
    pub result: Result<Decision, String>,
    /// Time the model took, in microseconds.
    pub micros: u64,
    /// The name an outside agent (`exec:`) gave when it started.
    pub agent_name: Option<String>,
}

/// Called after each answer, to wake the game's event loop.
pub type Waker = Box<dyn Fn() + Send>;

/// The handle of the worker thread.
pub struct Robot {
    jobs: Sender<Job>,
    answers: Receiver<Answer>,
    next_id: u64,
}

impl Robot {
    pub fn spawn(solver: Arc<Solver>, factory: ModelFactory, waker: Option<Waker>) -> Robot {
        let (jobs, job_rx) = channel::<Job>();
        let (answer_tx, answers) = channel::<Answer>();
        thread::Builder::new()
            .name(THREAD_NAME.into())
            .spawn(move || worker(solver, factory, job_rx, answer_tx, waker))
            .expect("the robot's thread starts");
        Robot { jobs, answers, next_id: 0 }
    }

    /// Switches to a new model for the decisions that follow.
    pub fn use_model(&self, kind: ModelKind, seed: u64) {
        let _ = self.jobs.send(Job::Use { kind, seed });
    }

    /// Asks for the robot's action after `states`/`actions`; returns the job's id.
    pub fn decide(&mut self, states: &[JointState], actions: &[JointAction]) -> u64 {
        self.next_id += 1;
        let _ = self.jobs.send(Job::Decide { id: self.next_id, states: states.to_vec(), actions: actions.to_vec() });
        self.next_id
    }

    /// Tells an outside agent the episode's end (the built-in models need
    /// no telling).
    pub fn end(&self, outcome: Outcome, t: usize) {
        let _ = self.jobs.send(Job::End { outcome, t });
    }

    /// An answer, if one is there.
    pub fn try_answer(&self) -> Option<Answer> {
        self.answers.try_recv().ok()
    }

    /// Waits up to `timeout` for an answer.
    pub fn wait_answer(&self, timeout: Duration) -> Option<Answer> {
        self.answers.recv_timeout(timeout).ok()
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "the model panicked".into()
    }
}

/// A built model, or why it could not be built or has failed.
type Built = Result<Box<dyn AiModel>, String>;

fn worker(solver: Arc<Solver>, factory: ModelFactory, jobs: Receiver<Job>, answers: Sender<Answer>, waker: Option<Waker>) {
    let mut model: Option<(ModelKind, Built)> = None;
    for job in jobs {
        match job {
            Job::Use { kind, seed } => {
                let built = catch_unwind(AssertUnwindSafe(|| factory(kind, solver.clone(), seed))).map_err(|p| panic_message(&*p));
                if let Err(e) = &built {
                    tracing::error!(model = kind.name(), "cannot build the model: {e}");
                }
                model = Some((kind, built));
            }
            Job::End { outcome, t } => {
                if let Some(agent) = model.as_mut().and_then(|(_, b)| b.as_mut().ok()).and_then(|m| m.exec()) {
                    agent.end(outcome, t);
                }
            }
            Job::Decide { id, states, actions } => {
                let Some((kind, built)) = model.as_mut() else {
                    continue;
                };
                let started = Instant::now();
                let result = match built {
                    Ok(m) => {
                        let ctx = Context { solver: &solver, states: &states, actions: &actions };
                        // An outside agent (`exec:`) can fail: its failure stops the robot like a panic.
                        catch_unwind(AssertUnwindSafe(|| m.try_decide(&ctx).map_err(|f| f.to_string())))
                            .map_err(|p| panic_message(&*p))
                            .and_then(|r| r)
                    }
                    Err(e) => Err(e.clone()),
                };
                let micros = started.elapsed().as_micros() as u64;
                let agent_name = built.as_mut().ok().and_then(|m| m.exec()).and_then(|a| a.spec().name.clone());
                if let Err(e) = &result {
                    tracing::error!(model = kind.name(), t = actions.len(), "the model failed: {e}");
                    // A model that panicked may be half-updated: it decides no more (each later
                    // request gets this error) until a `Use` job builds one anew.
                    *built = Err(e.clone());
                }
                if answers.send(Answer { id, kind: *kind, result, micros, agent_name }).is_err() {
                    return;
                }
                if let Some(w) = &waker {
                    w();
                }
            }
        }
    }
}
