//! The agent protocol, version 1 (`assets/AGENTS.md`): the JSON Lines
//! messages cobot and an outside program exchange. Pure: building a
//! message from the world and reading a reply; the process around it is
//! [`super::exec`], and `cobot env` speaks the same observations.

use serde::{Deserialize, Serialize};

use crate::grid::Grid;
use crate::level::Level;
use crate::session::Outcome;
use crate::world::{Action, Agent, AgentState, JointAction, JointState};

/// The protocol version this cobot speaks.
pub const PROTOCOL_VERSION: u32 = 1;

/// The action words of the protocol, in the order of [`Action::ALL`].
pub const ACTION_WORDS: [&str; 6] = ["up", "down", "left", "right", "wait", "interact"];

/// An action as the protocol writes it: `up`, `down`, `left`, `right`, `wait`, `interact`.
pub fn action_word(a: Action) -> &'static str {
    ACTION_WORDS[a.index()]
}

/// The action of a protocol word (exactly one of [`ACTION_WORDS`]).
pub fn parse_action(word: &str) -> Option<Action> {
    ACTION_WORDS.iter().position(|w| *w == word).map(|i| Action::ALL[i])
}

/// A seat as the protocol writes it.
pub fn seat_word(seat: Agent) -> &'static str {
    match seat {
        Agent::Robot => "robot",
        Agent::Human => "human",
    }
}

/// The outcome word of the episode file (`success`, `out_of_steps`, `quit`).
pub fn outcome_word(o: Outcome) -> &'static str {
    match o {
        Outcome::Success => "success",
        Outcome::OutOfSteps => "out_of_steps",
        Outcome::Quit => "quit",
    }
}

/// A cook in a `step` message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cook {
    pub x: u8,
    pub y: u8,
    /// The letter of the item held, or `null`.
    pub holding: Option<char>,
}

/// An item lying on the floor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FloorItem {
    pub x: u8,
    pub y: u8,
    pub item: char,
}

/// A cell (a goal).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cell {
    pub x: u8,
    pub y: u8,
}

/// The actions both cooks chose in the step before.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Last {
    pub me: &'static str,
    pub partner: &'static str,
}

/// What one seat sees before it acts: the `step` message (and `cobot
/// env`'s observation).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Observation {
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub t: usize,
    pub me: Option<Cook>,
    /// `null` when the partner is not on the grid (`--human none`).
    pub partner: Option<Cook>,
    pub items: Vec<FloorItem>,
    pub goals: Vec<Cell>,
    pub delivered: u32,
    pub total: u32,
    pub last: Option<Last>,
}

fn cook(grid: &Grid, a: &Option<AgentState>) -> Option<Cook> {
    a.map(|a| Cook { x: a.pos.x, y: a.pos.y, holding: a.holding.map(|i| grid.items[i as usize].letter) })
}

impl Observation {
    /// What `seat` sees at timestep `t` in `state`, `last` the joint action
    /// that led there (`None` at t = 0).
    pub fn of(grid: &Grid, seat: Agent, t: usize, state: &JointState, last: Option<JointAction>) -> Observation {
        let (me, partner) = match seat {
            Agent::Robot => (&state.robot, &state.human),
            Agent::Human => (&state.human, &state.robot),
        };
        let items = (0..grid.n_items())
            .filter(|&i| state.floor & (1 << i) != 0)
            .map(|i| {
                let it = &grid.items[i];
                FloorItem { x: it.pos.x, y: it.pos.y, item: it.letter }
            })
            .collect();
        Observation {
            kind: "step",
            t,
            me: cook(grid, me),
            partner: cook(grid, partner),
            items,
            goals: grid.goals.iter().map(|g| Cell { x: g.x, y: g.y }).collect(),
            delivered: state.delivered.count_ones(),
            total: grid.n_items() as u32,
            last: last.map(|a| Last { me: action_word(a.of(seat)), partner: action_word(a.of(seat.other())) }),
        }
    }
}

/// The level as the `start` message gives it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LevelInfo {
    pub name: String,
    /// The map rows of the start state, no spaces; without `H` when the
    /// human is not on the grid.
    pub map: Vec<String>,
    pub collisions: &'static str,
    pub max_steps: u32,
    /// The name of each item letter of the level (an addition to v1's
    /// fields: agents may ignore it).
    pub legend: std::collections::BTreeMap<char, String>,
}

impl LevelInfo {
    pub fn of(level: &Level, human_present: bool) -> LevelInfo {
        let map = level.map_string().lines().map(|row| if human_present { row.to_string() } else { row.replace('H', ".") }).collect();
        let legend = level.items.iter().map(|it| (it.letter, it.name.clone())).collect();
        LevelInfo { name: level.name.clone(), map, collisions: level.collisions.name(), max_steps: level.max_steps, legend }
    }
}

/// The first message: who the agent is and where.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Start {
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub protocol: u32,
    pub seat: &'static str,
    pub seed: u64,
    pub level: LevelInfo,
}

impl Start {
    pub fn new(seat: Agent, seed: u64, level: &Level, human_present: bool) -> Start {
        Start { kind: "start", protocol: PROTOCOL_VERSION, seat: seat_word(seat), seed, level: LevelInfo::of(level, human_present) }
    }
}

/// The last message: how the episode ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct End {
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub outcome: &'static str,
    #[serde(rename = "T")]
    pub t: usize,
}

impl End {
    pub fn new(outcome: Outcome, t: usize) -> End {
        End { kind: "end", outcome: outcome_word(outcome), t }
    }
}

/// A message as one line of JSON, with its newline.
pub fn line(message: &impl Serialize) -> String {
    let mut s = serde_json::to_string(message).expect("protocol messages serialize");
    s.push('\n');
    s
}

/// What is wrong with a reply line, in words for the failure message.
fn reply_object(line: &str) -> Result<serde_json::Map<String, serde_json::Value>, String> {
    match serde_json::from_str::<serde_json::Value>(line) {
        Ok(serde_json::Value::Object(m)) => Ok(m),
        Ok(_) => Err(format!("the reply is not a JSON object: {}", quote(line))),
        Err(e) => Err(format!("the reply is not JSON ({e}): {}", quote(line))),
    }
}

/// A reply quoted for a message, cut to 120 characters.
pub fn quote(line: &str) -> String {
    let cut: String = line.chars().take(120).collect();
    let more = if cut.len() < line.len() { "…" } else { "" };
    format!("{cut:?}{more}")
}

/// The agent's name from its reply to `start`: `{"name":"my-agent 0.3"}`.
pub fn parse_name(line: &str) -> Result<String, String> {
    let m = reply_object(line)?;
    match m.get("name") {
        Some(serde_json::Value::String(s)) if !s.trim().is_empty() => Ok(s.chars().take(200).collect()),
        Some(_) => Err(format!("the reply to start has a \"name\" that is not a non-empty string: {}", quote(line))),
        None => Err(format!("the reply to start has no \"name\": {}", quote(line))),
    }
}

/// The action of a reply to `step`: `{"action":"up"}`.
pub fn parse_action_reply(line: &str) -> Result<Action, String> {
    let m = reply_object(line)?;
    match m.get("action") {
        Some(serde_json::Value::String(w)) => {
            parse_action(w).ok_or_else(|| format!("unknown action {}: expected one of {}", quote(w), ACTION_WORDS.join(", ")))
        }
        Some(v) => Err(format!("the \"action\" is not a string: {v}")),
        None => Err(format!("the reply has no \"action\": {}", quote(line))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_issue_s_example_reads_as_documented() {
        let level =
            Level::parse("name = \"Narrow corridor\"\nmap = \"\"\"\nb.o.#####\nR.......G\nc.p.#####\nt..H#####\n\"\"\"\n", "t").unwrap();
        let start = serde_json::to_value(Start::new(Agent::Human, 7, &level, true)).unwrap();
        assert_eq!(start["level"]["map"][1], "R.......G");
        assert_eq!(start["seat"], "human");
        let obs = serde_json::to_string(&Observation::of(&level, Agent::Human, 0, &JointState::start(&level), None)).unwrap();
        assert_eq!(
            obs,
            r#"{"type":"step","t":0,"me":{"x":3,"y":3,"holding":null},"partner":{"x":0,"y":1,"holding":null},"items":[{"x":0,"y":0,"item":"b"},{"x":2,"y":0,"item":"o"},{"x":0,"y":2,"item":"c"},{"x":2,"y":2,"item":"p"},{"x":0,"y":3,"item":"t"}],"goals":[{"x":8,"y":1}],"delivered":0,"total":5,"last":null}"#
        );
        assert_eq!(line(&End::new(Outcome::Success, 59)), "{\"type\":\"end\",\"outcome\":\"success\",\"T\":59}\n");
    }

    #[test]
    fn replies_are_read_strictly() {
        assert_eq!(parse_action_reply(r#"{"action":"up"}"#), Ok(Action::Up));
        assert_eq!(parse_action_reply(r#"{"action":"interact","note":1}"#), Ok(Action::Interact));
        assert!(parse_action_reply(r#"{"action":"Up"}"#).unwrap_err().starts_with("unknown action \"Up\""));
        assert!(parse_action_reply("up").unwrap_err().starts_with("the reply is not JSON"));
        assert!(parse_action_reply("{}").unwrap_err().starts_with("the reply has no \"action\""));
        assert_eq!(parse_name(r#"{"name":"a 1"}"#), Ok("a 1".into()));
        assert!(parse_name(r#"{"name":""}"#).is_err());
    }
}
