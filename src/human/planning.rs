//! The humans played by the planning models from the human's side:
//! `static` (plans alone at T=0 and plays it), `static-skip` (the same,
//! skipping the items the robot took), `goal` (the collaborating
//! user of thesis 5.4.4: the same sub-goal strategy, never giving way) and
//! `joint` (follows the joint-optimal plan: the ideal partner).

use crate::agent::Context;
use crate::ai::goal::GoalPredicting;
use crate::ai::joint::JointFollower;
use crate::ai::static_plan::{SkippingPlan, StaticPlan};
use crate::human::{HumanKind, SimHuman};
use crate::world::{Action, Agent};

/// `static`: the literal T=0 plan (`push`), or with `--human-conflict
/// yield` the same plan followed leg by leg as `static-skip` does: a person
/// who has stepped aside goes on with the plan from where it stands, not
/// with the moves it would have made meanwhile, and skips an item that is
/// gone.
pub enum StaticHuman {
    Literal(StaticPlan),
    Legs(SkippingPlan),
}
pub struct SkippingHuman(SkippingPlan);
pub struct GoalHuman(GoalPredicting);
pub struct JointHuman(JointFollower);

impl StaticHuman {
    pub fn new() -> StaticHuman {
        StaticHuman::Literal(StaticPlan::new(Agent::Human))
    }
    /// The plan followed leg by leg (the `yield` static human).
    pub fn by_legs() -> StaticHuman {
        StaticHuman::Legs(SkippingPlan::new(Agent::Human))
    }
}
impl SkippingHuman {
    pub fn new() -> SkippingHuman {
        SkippingHuman(SkippingPlan::new(Agent::Human))
    }
}
impl Default for SkippingHuman {
    fn default() -> Self {
        Self::new()
    }
}
impl SimHuman for SkippingHuman {
    fn kind(&self) -> HumanKind {
        HumanKind::StaticSkip
    }
    fn act(&mut self, ctx: &Context) -> Action {
        self.0.decide(ctx).action
    }
}
impl GoalHuman {
    pub fn new() -> GoalHuman {
        GoalHuman(GoalPredicting::new(Agent::Human, false))
    }
}
impl JointHuman {
    pub fn new() -> JointHuman {
        JointHuman(JointFollower::new(Agent::Human))
    }
}

impl Default for StaticHuman {
    fn default() -> Self {
        Self::new()
    }
}
impl Default for GoalHuman {
    fn default() -> Self {
        Self::new()
    }
}
impl Default for JointHuman {
    fn default() -> Self {
        Self::new()
    }
}

impl SimHuman for StaticHuman {
    fn kind(&self) -> HumanKind {
        HumanKind::Static
    }
    fn act(&mut self, ctx: &Context) -> Action {
        match self {
            StaticHuman::Literal(plan) => plan.decide(ctx).action,
            StaticHuman::Legs(plan) => plan.decide(ctx).action,
        }
    }
}
impl SimHuman for GoalHuman {
    fn kind(&self) -> HumanKind {
        HumanKind::Goal
    }
    fn act(&mut self, ctx: &Context) -> Action {
        self.0.decide(ctx).action
    }
}
impl SimHuman for JointHuman {
    fn kind(&self) -> HumanKind {
        HumanKind::Joint
    }
    fn act(&mut self, ctx: &Context) -> Action {
        self.0.decide(ctx).action
    }
}
