//! The lines of an episode file. Every line is one JSON object whose
//! `"kind"` field says what it is; `assets/EPISODES.md` documents each field.

use serde::{Deserialize, Serialize};

use crate::agent::exec::AgentSpec;
use crate::ai::{Explanation, ModelKind, ModelParams};
use crate::human::{HumanKind, HumanParams};
use crate::level::{Level, level_hash};
use crate::session::{Outcome, collaboration_score};
use crate::solver::Par;
use crate::world::{Action, Collisions, JointAction, JointState};

/// The format this cobot writes, and the newest it reads.
pub const FORMAT_VERSION: u32 = 1;

/// Who played the human's part.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum HumanSpec {
    /// A person at the keyboard.
    Person,
    /// A simulated human (`HumanKind::None`: no human on the grid).
    Simulated { model: HumanKind, params: HumanParams },
    /// An outside program (`--human exec:CMD`): its command and the name it
    /// gave. Its actions are taken as given, like a person's.
    Agent(AgentSpec),
}

impl HumanSpec {
    /// Whether the human is on the grid.
    pub fn present(&self) -> bool {
        !matches!(self, HumanSpec::Simulated { model: HumanKind::None, .. })
    }

    /// A short name: `person`, or the simulated human's registry name.
    pub fn name(&self) -> String {
        match self {
            HumanSpec::Person => "person".into(),
            HumanSpec::Simulated { model, .. } => model.name().into(),
            HumanSpec::Agent(_) => HumanKind::Exec.name().into(),
        }
    }
}

/// The first line: everything needed to replay without any other file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`FORMAT_VERSION`] of the writer.
    pub format: u32,
    /// The cobot version that wrote the file.
    pub cobot: String,
    /// When the episode started (RFC 3339), as given by the caller.
    pub start_time: String,
    /// The seed every random choice of the episode derives from.
    pub seed: u64,
    /// The AI model at the start.
    pub model: ModelKind,
    pub model_params: ModelParams,
    pub human: HumanSpec,
    /// The level file the episode was played from, if any.
    pub level_path: Option<String>,
    /// [`level_hash`] of `level`.
    #[serde(with = "hex64")]
    pub level_hash: u64,
    /// The level file's TOML text, whole.
    pub level: String,
    /// The collision rule the episode was played under (the level's, or
    /// `--collisions`); files written before it existed were played under
    /// `block`.
    #[serde(default)]
    pub collisions: Collisions,
    /// A study trial's place (`cobot study run`); `None` outside a study.
    #[serde(flatten)]
    pub study: Option<Box<StudyTag>>,
    /// Who sat in each seat when two people played (model `person`);
    /// absent otherwise, and from older files.
    /// (Boxed: it is rare, and every record is as large as the header.)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seats: Option<Box<Seats>>,
}

/// The two people of a human–human episode, by the names the server gave
/// them (a room code and the order they came in, or study participants).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Seats {
    pub human: String,
    pub robot: String,
}

/// Where an episode belongs in a study: optional header fields, absent from
/// episodes played outside one (and from files older than them).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StudyTag {
    /// The protocol's `name` and `version`.
    pub study: String,
    pub study_version: String,
    /// The pseudonymous id the researcher gave.
    pub participant: String,
    /// The condition's label (what the participant saw), never the model.
    pub condition: String,
    /// 1-based trial number; `None` for a practice episode.
    pub trial: Option<u32>,
}

impl Header {
    /// A header for `level` written by this cobot.
    pub fn new(
        level: &Level,
        level_path: Option<String>,
        model: ModelKind,
        model_params: ModelParams,
        human: HumanSpec,
        seed: u64,
        start_time: String,
    ) -> Header {
        Header {
            format: FORMAT_VERSION,
            cobot: crate::VERSION.to_string(),
            start_time,
            seed,
            model,
            model_params,
            human,
            level_path,
            level_hash: level_hash(&level.source),
            level: level.source.clone(),
            collisions: level.collisions,
            study: None,
            seats: None,
        }
    }
}

/// One timestep: both actions and the state they led to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// The timestep, from 0 in each attempt: this step leads from state `t`
    /// to state `t + 1`.
    pub t: u32,
    pub robot: Action,
    pub human: Action,
    /// The AI model that chose the robot's action.
    pub model: ModelKind,
    #[serde(default)]
    pub explanation: Explanation,
    /// How long the robot's decision took, in microseconds.
    pub decision_us: u64,
    /// [`JointState::hash64`] of `state`.
    #[serde(with = "hex64")]
    pub hash: u64,
    /// The joint state after the step.
    pub state: JointState,
    /// Wall-clock milliseconds from the start of the episode (the header)
    /// to when the step was played; played episodes only (`None` in
    /// simulations and in files written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ms: Option<u64>,
    /// In `--realtime`, the person pressed no key in this tick: the human's
    /// `Wait` was no choice but no input.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub idle: bool,
}

/// When a played step happened and whether the person gave any input:
/// what [`crate::episode::RecordingSession::step_timed`] adds to a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepTiming {
    /// [`StepRecord::ms`].
    pub ms: Option<u64>,
    /// [`StepRecord::idle`].
    pub idle: bool,
}

impl StepRecord {
    pub fn action(&self) -> JointAction {
        JointAction::new(self.robot, self.human)
    }
}

/// Something that happened between steps; `t` is the number of steps taken
/// in the current attempt when it happened.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum EventRecord {
    /// The AI model was switched (the game's hotkeys).
    ModelChange {
        t: u32,
        from: ModelKind,
        to: ModelKind,
    },
    /// The episode was started again from the level's start: the steps that
    /// follow are a new attempt, from t = 0.
    Restart {
        t: u32,
    },
    Pause {
        t: u32,
    },
    Resume {
        t: u32,
    },
    /// The episode stopped before its end because a player failed (an
    /// outside agent: late, gone, garbled); nothing follows, and the file
    /// is a valid incomplete episode that says why.
    Stopped {
        t: u32,
        reason: String,
    },
    /// An outside agent (`exec:`) started in `seat` and gave its name. The
    /// game starts the robot's agent after the header is written, so the
    /// name comes here; `sim` and `bench` put it in the header.
    AgentStarted {
        t: u32,
        seat: crate::world::Agent,
        name: String,
    },
}

impl EventRecord {
    pub fn t(&self) -> u32 {
        match *self {
            EventRecord::ModelChange { t, .. }
            | EventRecord::Restart { t }
            | EventRecord::Pause { t }
            | EventRecord::Resume { t }
            | EventRecord::Stopped { t, .. }
            | EventRecord::AgentStarted { t, .. } => t,
        }
    }
}

/// The last line: how the (last attempt of the) episode ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Footer {
    pub outcome: Outcome,
    /// The episode's length in timesteps.
    #[serde(rename = "T")]
    pub t: u32,
    /// The joint optimum of the level.
    #[serde(rename = "T*")]
    pub t_star: u32,
    /// The collaboration score T\* / T, to six decimals
    /// ([`collaboration_score`]): none for an episode out of steps or quit.
    /// Files before this rule have a C for an episode out of steps (T\* /
    /// `max_steps`); [`crate::episode::check`] accepts it.
    #[serde(rename = "C")]
    pub c: Option<f64>,
    /// Present when par was not known exactly as the episode ended (its
    /// solve ran out of budget): `T*` is then these bounds' `lower`, and C
    /// is scored against it, so it is at most the true C. Absent (and in
    /// files older than it) `T*` is the joint optimum itself.
    #[serde(rename = "T*_bounds", default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<ParBounds>,
}

/// A par that is not exact, as a footer holds it: T\* is at least `lower`
/// and, when an upper bound was found, at most `upper`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ParBounds {
    pub lower: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<u32>,
}

impl Footer {
    /// The footer of an episode of `t` steps that ended with `outcome`, on
    /// a level whose joint optimum is `t_star`.
    pub fn new(outcome: Outcome, t: u32, t_star: u32) -> Footer {
        Footer::with_par(outcome, t, Par::Exact(t_star))
    }

    /// The footer of an episode on a level whose par is `par`: bounds are
    /// scored against the lower bound.
    pub fn with_par(outcome: Outcome, t: u32, par: Par) -> Footer {
        let t_star = par.lower();
        // Six decimals: they read back exactly (serde_json's float parsing is
        // exact only for short numbers), so a footer compares equal on reload.
        let c = collaboration_score(outcome, t as usize, t_star).map(|c| (c * 1e6).round() / 1e6);
        let bounds = match par {
            Par::Exact(_) => None,
            Par::Bounds { lower, upper } => Some(ParBounds { lower, upper }),
        };
        Footer { outcome, t, t_star, c, bounds }
    }

    /// The par the footer was scored against: T\* itself, or its bounds.
    pub fn par(&self) -> Par {
        match self.bounds {
            None => Par::Exact(self.t_star),
            Some(b) => Par::Bounds { lower: b.lower, upper: b.upper },
        }
    }
}

/// One line of an episode file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Record {
    Header(Header),
    Step(StepRecord),
    Event(EventRecord),
    Footer(Footer),
}

/// Hashes as 16 hex digits: JSON readers that hold numbers in doubles
/// would lose the low bits of a `u64`.
pub(super) mod hex64 {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<S: Serializer>(v: &u64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{v:016x}"))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        let s = String::deserialize(d)?;
        if s.len() != 16 {
            return Err(D::Error::custom(format!("hash \"{s}\" is not 16 hex digits")));
        }
        u64::from_str_radix(&s, 16).map_err(|_| D::Error::custom(format!("hash \"{s}\" is not 16 hex digits")))
    }
}
