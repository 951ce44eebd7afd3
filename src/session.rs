//! One episode in progress: the states so far, the joint actions, the end.
//! The game, `sim` and the recorder all drive an episode through this.

use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::agent::Context;
use crate::level::Level;
use crate::solver::Solver;
use crate::world::{Events, JointAction, JointState, step_events};

/// How an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, strum::Display)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "lowercase")]
pub enum Outcome {
    /// Every item delivered.
    Success,
    /// `max_steps` reached first.
    #[strum(to_string = "out of steps")]
    OutOfSteps,
    /// The player left before the end.
    Quit,
}

/// C = T*/T of assets/RULES.md, the collaboration score of an episode that
/// ended with `outcome` after `t` steps on a level of par `par` (T\*, or
/// the lower bound of a par past the solve budget, which gives at most the
/// true C): the one place it is computed. Only an episode that delivered
/// every item has a C; one out of steps or quit has none (its T says how
/// long it lasted, not how long the team took). 1 for a success of no
/// steps; never above 1 (a success takes at least T\* steps).
pub fn collaboration_score(outcome: Outcome, t: usize, par: u32) -> Option<f64> {
    (outcome == Outcome::Success).then(|| ratio(par, t))
}

/// The benchmark's C of an episode (table 6.1 of the thesis, whose means
/// are over every episode of a row): its collaboration score, and for an
/// episode that did not finish T\*/T at its last step (`max_steps` for
/// one out of steps), so a failure counts as the slowest team, never as
/// missing. An episode's own C is [`collaboration_score`].
pub fn benchmark_score(outcome: Outcome, t: usize, par: u32) -> f64 {
    collaboration_score(outcome, t, par).unwrap_or_else(|| ratio(par, t))
}

/// T*/T, at most 1 (T < T\* only on a level whose `max_steps` is below T\*,
/// which `sim` refuses, [`crate::level::Level::too_few_steps`]).
fn ratio(par: u32, t: usize) -> f64 {
    if t == 0 { 1.0 } else { (par as f64 / t as f64).min(1.0) }
}

/// An episode: the level's solver, every state, every joint action.
#[derive(Clone)]
pub struct Session {
    solver: Arc<Solver>,
    states: Vec<JointState>,
    actions: Vec<JointAction>,
    events: Vec<Events>,
    quit: bool,
}

impl Session {
    /// A new episode from the level's start; `human_present` false removes
    /// the human from the grid.
    pub fn new(solver: Arc<Solver>, human_present: bool) -> Session {
        let level = solver.level();
        let start = if human_present { JointState::start(level) } else { JointState::start_solo(level, crate::world::Agent::Robot) };
        Session { solver, states: vec![start], actions: Vec::new(), events: Vec::new(), quit: false }
    }

    pub fn solver(&self) -> &Arc<Solver> {
        &self.solver
    }
    pub fn level(&self) -> &Level {
        self.solver.level()
    }
    pub fn state(&self) -> &JointState {
        self.states.last().expect("a session has its start state")
    }
    pub fn states(&self) -> &[JointState] {
        &self.states
    }
    pub fn actions(&self) -> &[JointAction] {
        &self.actions
    }
    /// What each step's interacts did.
    pub fn events(&self) -> &[Events] {
        &self.events
    }
    /// Steps taken so far (T).
    pub fn t(&self) -> usize {
        self.actions.len()
    }
    /// What the agents may look at before the next step.
    pub fn context(&self) -> Context<'_> {
        Context { solver: &self.solver, states: &self.states, actions: &self.actions }
    }

    /// Plays one timestep. Does nothing once the episode is over.
    pub fn step(&mut self, action: JointAction) -> Option<Events> {
        if self.outcome().is_some() {
            return None;
        }
        let (next, ev) = step_events(self.solver.level(), self.state(), action);
        self.states.push(next);
        self.actions.push(action);
        self.events.push(ev);
        Some(ev)
    }

    /// C of the episode ([`collaboration_score`]), its par given (the
    /// solver computes T\* on demand, so callers that know it pass it):
    /// `None` until every item is delivered.
    pub fn score(&self, par: u32) -> Option<f64> {
        self.outcome().and_then(|o| collaboration_score(o, self.t(), par))
    }

    /// Ends the episode early.
    pub fn quit(&mut self) {
        if self.outcome().is_none() {
            self.quit = true;
        }
    }

    /// How the episode ended, or `None` while it goes on.
    pub fn outcome(&self) -> Option<Outcome> {
        if self.state().is_done(self.level()) {
            Some(Outcome::Success)
        } else if self.quit {
            Some(Outcome::Quit)
        } else if self.t() >= self.level().max_steps as usize {
            Some(Outcome::OutOfSteps)
        } else {
            None
        }
    }
}
