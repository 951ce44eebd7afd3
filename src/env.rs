//! `cobot env`: the world as an environment that a trainer drives, the
//! Gymnasium pattern with both seats outside (or one played by a built-in
//! model or simulated human). One JSON request line in, one JSON answer
//! line out; the observations are the agent protocol's `step` messages
//! ([`crate::agent::protocol`]). Pure: the process, the level files and the
//! clocks are the caller's.
//!
//! Requests (`assets/AGENTS.md`, "cobot env"):
//! - `{"reset":{"level":"06-narrow-corridor","seed":3}}` (a level the
//!   caller resolves, or `{"gen":{"items":5,"style":"corridor","seed":9}}`);
//! - `{"step":{"robot":"left","human":"wait"}}`, leaving out a seat that
//!   cobot plays.

use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::agent::protocol::{LevelInfo, Observation, action_word, parse_action, seat_word};
use crate::ai::AiModel;
use crate::generate::{Style, generate_style};
use crate::human::SimHuman;
use crate::level::Level;
use crate::session::{Session, collaboration_score};
use crate::solver::{Par, Solver};
use crate::world::{Action, Agent, Event, JointAction, move_failed};

/// The reward of one step: −1, so that an episode's return is −T.
pub const STEP_REWARD: i32 = -1;

/// Builds the built-in player of a seat for a new episode on a level's
/// solver, from the reset's seed.
pub type RobotFactory = Box<dyn FnMut(&Arc<Solver>, u64) -> Box<dyn AiModel>>;
pub type HumanFactory = Box<dyn FnMut(&Arc<Solver>, u64) -> Box<dyn SimHuman>>;
/// Resolves a level named in a reset (a shipped level's name or a file).
pub type LevelResolver = Box<dyn FnMut(&str) -> Result<Level, String>>;
/// T* of a level, within the caller's budget.
pub type ParSolver = Box<dyn FnMut(&Solver) -> Par>;

/// What the caller gives the environment.
pub struct EnvConfig {
    pub resolve: LevelResolver,
    pub par: ParSolver,
    /// cobot plays the robot's seat (`cobot env --model`).
    pub robot: Option<(String, RobotFactory)>,
    /// cobot plays the human's seat (`cobot env --human`).
    pub human: Option<(String, HumanFactory)>,
}

/// A request line.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
enum Request {
    Reset(Reset),
    Step(StepRequest),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Reset {
    level: LevelSpec,
    #[serde(default)]
    seed: u64,
    /// `block` or `none`, over the level's own rule.
    #[serde(default)]
    collisions: Option<String>,
    /// Solve T* (the answer and the last step then carry T* and C).
    #[serde(default)]
    solve: bool,
}

#[derive(Deserialize, Clone, PartialEq)]
#[serde(untagged)]
enum LevelSpec {
    Named(String),
    Gen {
        #[serde(rename = "gen")]
        generate: GenSpec,
    },
}

#[derive(Deserialize, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
struct GenSpec {
    items: usize,
    #[serde(default)]
    style: Option<String>,
    #[serde(default)]
    seed: u64,
    /// `WxH`.
    #[serde(default)]
    size: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StepRequest {
    #[serde(default)]
    robot: Option<String>,
    #[serde(default)]
    human: Option<String>,
}

/// Both seats' observations.
#[derive(Serialize)]
struct Observations {
    robot: Observation,
    human: Observation,
}

#[derive(Serialize)]
struct ResetAnswer<'a> {
    level: &'a LevelInfo,
    seed: u64,
    /// Who plays each seat: `"you"` or the built-in player's name.
    seats: Seats<'a>,
    observations: Observations,
    #[serde(rename = "T*", skip_serializing_if = "Option::is_none")]
    t_star: Option<Option<u32>>,
}

#[derive(Serialize)]
struct Seats<'a> {
    robot: &'a str,
    human: &'a str,
}

/// What happened in a step, for the trainer's shaping and logs.
#[derive(Serialize, Debug, PartialEq)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum StepEvent {
    PickedUp {
        agent: &'static str,
        item: char,
        x: u8,
        y: u8,
    },
    Delivered {
        agent: &'static str,
        item: char,
        x: u8,
        y: u8,
    },
    /// A move into a free cell that failed because of the partner
    /// (assets/RULES.md's collisions); a move into a wall is no event.
    FailedMove {
        agent: &'static str,
        action: &'static str,
    },
}

#[derive(Serialize)]
struct StepAnswer {
    t: usize,
    /// Both actions played (the built-in seat's as it chose).
    actions: ActionsPlayed,
    observations: Observations,
    reward: i32,
    done: bool,
    /// `success` or `out_of_steps` once done, else `null`.
    outcome: Option<&'static str>,
    events: Vec<StepEvent>,
    #[serde(rename = "C", skip_serializing_if = "Option::is_none")]
    c: Option<f64>,
}

#[derive(Serialize)]
struct ActionsPlayed {
    robot: &'static str,
    human: &'static str,
}

#[derive(Serialize)]
struct ErrorAnswer<'a> {
    error: &'a str,
}

/// The level of the last reset, kept so that resetting the same level
/// again (a trainer's every episode) builds nothing.
struct Loaded {
    spec: LevelSpec,
    collisions: Option<String>,
    solver: Arc<Solver>,
    info: LevelInfo,
    par: Option<Par>,
}

struct Episode {
    session: Session,
    robot: Option<Box<dyn AiModel>>,
    human: Option<Box<dyn SimHuman>>,
    t_star: Option<u32>,
}

/// The environment: the last level loaded and the episode under way.
pub struct Env {
    config: EnvConfig,
    loaded: Option<Loaded>,
    episode: Option<Episode>,
}

impl Env {
    pub fn new(config: EnvConfig) -> Env {
        Env { config, loaded: None, episode: None }
    }

    /// Answers one request line: the answer line, without its newline.
    /// A bad request gets `{"error":"…"}` and changes nothing.
    pub fn answer(&mut self, line: &str) -> String {
        let result = serde_json::from_str::<Request>(line)
            .map_err(|e| format!("not a request ({e}): expected {{\"reset\":{{…}}}} or {{\"step\":{{…}}}}"));
        let answer = result.and_then(|r| match r {
            Request::Reset(r) => self.reset(r),
            Request::Step(s) => self.step(s),
        });
        answer.unwrap_or_else(|e| serde_json::to_string(&ErrorAnswer { error: &e }).expect("serializes"))
    }

    /// The built-in player of a seat (`"robot"` or `"human"`), if cobot
    /// plays it.
    pub fn seat_player(&self, seat: &str) -> Option<&str> {
        match seat {
            "robot" => self.config.robot.as_ref().map(|(n, _)| n.as_str()),
            _ => self.config.human.as_ref().map(|(n, _)| n.as_str()),
        }
    }

    /// Whether an episode is under way (and not over).
    pub fn in_episode(&self) -> bool {
        self.episode.as_ref().is_some_and(|e| e.session.outcome().is_none())
    }

    fn load(&mut self, spec: &LevelSpec, collisions: &Option<String>) -> Result<(), String> {
        if self.loaded.as_ref().is_some_and(|l| &l.spec == spec && &l.collisions == collisions) {
            return Ok(());
        }
        let level = match spec {
            LevelSpec::Named(name) => (self.config.resolve)(name)?,
            LevelSpec::Gen { generate } => generated(generate)?,
        };
        let level = match collisions.as_deref() {
            None => level,
            Some(word) => {
                let rule: crate::world::Collisions = word.parse()?;
                let name = level.name.clone();
                level.with_collisions(rule, &name).map_err(|e| e.to_string())?
            }
        };
        let info = LevelInfo::of(&level, true);
        self.loaded =
            Some(Loaded { spec: spec.clone(), collisions: collisions.clone(), solver: Arc::new(Solver::new(&level)), info, par: None });
        Ok(())
    }

    fn reset(&mut self, r: Reset) -> Result<String, String> {
        self.load(&r.level, &r.collisions)?;
        let loaded = self.loaded.as_mut().expect("just loaded");
        if r.solve && loaded.par.is_none() {
            loaded.par = Some((self.config.par)(&loaded.solver));
        }
        let t_star = if r.solve { loaded.par.and_then(Par::exact) } else { None };
        if let Some(why) = t_star.and_then(|t| loaded.info_level_too_short(t)) {
            return Err(why);
        }
        let solver = loaded.solver.clone();
        // The seats draw from different streams of the reset's seed, as in `sim`.
        let robot = self.config.robot.as_mut().map(|(_, f)| f(&solver, r.seed));
        let human = self.config.human.as_mut().map(|(_, f)| f(&solver, crate::sim::human_seed(r.seed)));
        let session = Session::new(solver, true);
        let observations = observations(&session, None);
        let loaded = self.loaded.as_ref().expect("loaded");
        let answer = ResetAnswer {
            level: &loaded.info,
            seed: r.seed,
            seats: Seats {
                robot: self.config.robot.as_ref().map_or("you", |(n, _)| n),
                human: self.config.human.as_ref().map_or("you", |(n, _)| n),
            },
            observations,
            t_star: r.solve.then_some(t_star),
        };
        let text = serde_json::to_string(&answer).expect("serializes");
        self.episode = Some(Episode { session, robot, human, t_star });
        Ok(text)
    }

    fn step(&mut self, s: StepRequest) -> Result<String, String> {
        let (robot_seat, human_seat) =
            (self.config.robot.as_ref().map(|(n, _)| n.clone()), self.config.human.as_ref().map(|(n, _)| n.clone()));
        let Some(ep) = self.episode.as_mut() else { return Err("no episode: send {\"reset\":{…}} first".into()) };
        if let Some(o) = ep.session.outcome() {
            return Err(format!(
                "the episode is over ({}, T={}): send {{\"reset\":{{…}}}} for the next",
                crate::agent::protocol::outcome_word(o),
                ep.session.t()
            ));
        }
        let robot = seat_action(Agent::Robot, s.robot.as_deref(), robot_seat.as_deref())?;
        let human = seat_action(Agent::Human, s.human.as_deref(), human_seat.as_deref())?;
        let ctx = ep.session.context();
        let robot = robot.unwrap_or_else(|| ep.robot.as_mut().expect("cobot plays the robot").decide(&ctx).action);
        let human = human.unwrap_or_else(|| ep.human.as_mut().expect("cobot plays the human").act(&ctx));
        let action = JointAction::new(robot, human);
        let before = *ep.session.state();
        let events = ep.session.step(action).expect("the episode is not over");
        let after = *ep.session.state();
        let level = ep.session.level();
        let mut list = Vec::new();
        for e in events.iter() {
            let (agent, item, delivered) = match *e {
                Event::PickedUp { agent, item } => (agent, item, false),
                Event::Delivered { agent, item } => (agent, item, true),
            };
            let at = before.agent(agent).expect("on the grid").pos;
            let (item, x, y, agent) = (level.items[item as usize].letter, at.x, at.y, seat_word(agent));
            list.push(if delivered { StepEvent::Delivered { agent, item, x, y } } else { StepEvent::PickedUp { agent, item, x, y } });
        }
        for agent in Agent::BOTH {
            if move_failed(level, &before, action, &after, agent) {
                list.push(StepEvent::FailedMove { agent: seat_word(agent), action: action_word(action.of(agent)) });
            }
        }
        let outcome = ep.session.outcome();
        let answer = StepAnswer {
            t: ep.session.t(),
            actions: ActionsPlayed { robot: action_word(robot), human: action_word(human) },
            observations: observations(&ep.session, Some(action)),
            reward: STEP_REWARD,
            done: outcome.is_some(),
            outcome: outcome.map(crate::agent::protocol::outcome_word),
            events: list,
            c: match (outcome, ep.t_star) {
                // A trainer's episode that did not finish scores 0 (it has no C).
                (Some(o), Some(t)) => Some(collaboration_score(o, ep.session.t(), t).unwrap_or(0.0)),
                _ => None,
            },
        };
        Ok(serde_json::to_string(&answer).expect("serializes"))
    }
}

impl Loaded {
    fn info_level_too_short(&self, t_star: u32) -> Option<String> {
        self.solver.level().too_few_steps(t_star).map(|why| format!("{}: {why}", self.info.name))
    }
}

/// The action a step request gives a seat, or `None` when cobot plays it.
fn seat_action(seat: Agent, word: Option<&str>, builtin: Option<&str>) -> Result<Option<Action>, String> {
    let name = seat_word(seat);
    match (word, builtin) {
        (Some(_), Some(player)) => Err(format!("the {name}'s seat is played by cobot ({player}): leave \"{name}\" out of the step")),
        (None, Some(_)) => Ok(None),
        (None, None) => Err(format!("the step gives no action for the {name}")),
        (Some(w), None) => parse_action(w).map(Some).ok_or_else(|| {
            format!("unknown action {w:?} for the {name}: expected one of {}", crate::agent::protocol::ACTION_WORDS.join(", "))
        }),
    }
}

fn observations(session: &Session, last: Option<JointAction>) -> Observations {
    let (level, state, t) = (session.level(), session.state(), session.t());
    Observations {
        robot: Observation::of(level, Agent::Robot, t, state, last),
        human: Observation::of(level, Agent::Human, t, state, last),
    }
}

fn generated(g: &GenSpec) -> Result<Level, String> {
    let style = match g.style.as_deref() {
        None => Style::Open,
        Some(word) => Style::ALL.into_iter().find(|s| s.name() == word).ok_or_else(|| {
            let names: Vec<&str> = Style::ALL.iter().map(|s| s.name()).collect();
            format!("unknown style {word:?}: one of {}", names.join(", "))
        })?,
    };
    let size = match &g.size {
        None => None,
        Some(s) => {
            let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("size {s:?} is not WxH (e.g. \"5x5\")"))?;
            let dim =
                |d: &str| d.trim().parse::<u8>().ok().filter(|&n| n > 0).ok_or_else(|| format!("size {s:?} is not WxH (e.g. \"5x5\")"));
            Some((dim(w)?, dim(h)?))
        }
    };
    if !(1..=16).contains(&g.items) {
        return Err(format!("gen: items must be 1 to 16, not {}", g.items));
    }
    generate_style(style, g.items, size, g.seed).map_err(|e| e.message)
}
