//! The robot's seat played by a person (the human–human condition): each
//! decision is the action the other person chose. Where the action comes
//! from (a second browser, a second terminal) is the caller's: the model
//! only waits for it.

use crate::agent::Context;
use crate::agent::exec::AgentFailure;
use crate::world::{Action, Agent};

use super::{AiModel, Decision, Explanation, ModelKind};

/// The other person's action for the coming step, waited for; `None` once
/// they have left.
pub type PersonSource = Box<dyn FnMut(&Context) -> Option<Action> + Send>;

/// A person in the robot's seat.
pub struct Person {
    source: Option<PersonSource>,
}

impl Person {
    pub fn new(source: PersonSource) -> Person {
        Person { source: Some(source) }
    }

    /// A person's seat with nobody to play it (the registry's: only a
    /// server that seats two people gives one a source).
    pub fn absent() -> Person {
        Person { source: None }
    }
}

impl AiModel for Person {
    fn kind(&self) -> ModelKind {
        ModelKind::Person
    }

    /// Without a source there is no choice to give: it panics, as a failed
    /// model does (the game's robot thread reports it).
    fn decide(&mut self, ctx: &Context) -> Decision {
        match self.try_decide(ctx) {
            Ok(d) => d,
            Err(f) => panic!("{}", f.summary()),
        }
    }

    fn try_decide(&mut self, ctx: &Context) -> Result<Decision, AgentFailure> {
        let failure = |what: &str| AgentFailure {
            seat: Agent::Robot,
            agent: "person".into(),
            t: Some(ctx.actions.len()),
            what: what.into(),
            stderr: Vec::new(),
        };
        let source = self.source.as_mut().ok_or_else(|| failure("no person is seated here (only cobot serve --pair seats one)"))?;
        let action = source(ctx).ok_or_else(|| failure("your partner left the game"))?;
        Ok(Decision { action, explanation: Explanation::default() })
    }
}
