//! Loading: an episode file back into every state it went through.
//!
//! The loader re-simulates the episode from the embedded level and the
//! recorded actions and compares every recorded state, so a loaded
//! [`Episode`] is one whose states are the rules' own. A file cut short (no
//! footer, or a torn last line) loads up to its last whole step and is
//! marked incomplete; anything else that is wrong is an [`EpisodeError`].

use std::fmt;
use std::path::Path;

use crate::ai::ModelKind;
use crate::level::Level;
use crate::printable::printable;
use crate::session::Outcome;
use crate::world::{Agent, AgentState, ItemSet, JointState, step};

use super::format::{EventRecord, FORMAT_VERSION, Footer, Header, Record, StepRecord, level_hash};

/// Why an episode file cannot be used: the file, the line where that
/// applies, and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EpisodeError {
    pub file: String,
    /// 1-based line of the file.
    pub line: Option<usize>,
    pub message: String,
}

impl fmt::Display for EpisodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (file, message) = (printable(&self.file), printable(&self.message));
        match self.line {
            Some(line) => write!(f, "{file}:{line}: {message}"),
            None => write!(f, "{file}: {message}"),
        }
    }
}

impl std::error::Error for EpisodeError {}

/// Whether the file was finished.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Completeness {
    Complete,
    /// Cut short (the process was killed, the disk filled…): why.
    Incomplete(String),
}

/// The steps from one start of the level: the whole episode, or the part
/// before or after a restart.
#[derive(Clone, Debug, PartialEq)]
pub struct Attempt {
    /// `states[0]` is the level's start, `states[t + 1]` the state after step `t`.
    pub states: Vec<JointState>,
    /// The recorded steps: actions, model in use, explanation, decision time.
    pub steps: Vec<StepRecord>,
    /// The events of this attempt in file order (a restart event ends it).
    pub events: Vec<EventRecord>,
}

impl Attempt {
    fn new(start: JointState) -> Attempt {
        Attempt { states: vec![start], steps: Vec::new(), events: Vec::new() }
    }

    /// Steps taken (T).
    pub fn t(&self) -> u32 {
        self.steps.len() as u32
    }

    pub fn last_state(&self) -> &JointState {
        self.states.last().expect("an attempt has its start state")
    }

    /// Events that happened when `t` steps had been taken.
    pub fn events_at(&self, t: u32) -> impl Iterator<Item = &EventRecord> {
        self.events.iter().filter(move |e| e.t() == t)
    }

    /// How the rules end this attempt, if they do: every item delivered, or
    /// `max_steps` reached.
    pub fn rules_outcome(&self, level: &Level) -> Option<Outcome> {
        if self.last_state().is_done(level) {
            Some(Outcome::Success)
        } else if self.t() >= level.max_steps {
            Some(Outcome::OutOfSteps)
        } else {
            None
        }
    }
}

/// A loaded, re-simulated episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    /// The file it was read from, as given.
    pub file: String,
    pub header: Header,
    /// The embedded level, parsed.
    pub level: Level,
    /// At least one; more after restarts. The footer is about the last.
    pub attempts: Vec<Attempt>,
    pub footer: Option<Footer>,
    /// The footer's line in the file.
    pub footer_line: Option<usize>,
    pub completeness: Completeness,
}

impl Episode {
    pub fn is_complete(&self) -> bool {
        self.completeness == Completeness::Complete
    }

    /// The attempt the footer is about.
    pub fn last(&self) -> &Attempt {
        self.attempts.last().expect("an episode has an attempt")
    }

    /// The recorded outcome (`None` for an incomplete file).
    pub fn outcome(&self) -> Option<Outcome> {
        self.footer.as_ref().map(|f| f.outcome)
    }

    /// Every AI model used, in order of first use.
    pub fn models(&self) -> Vec<ModelKind> {
        let mut out = vec![self.header.model];
        for e in self.attempts.iter().flat_map(|a| &a.events) {
            if let EventRecord::ModelChange { to, .. } = e
                && !out.contains(to)
            {
                out.push(*to);
            }
        }
        out
    }

    /// Steps recorded over all attempts.
    pub fn total_steps(&self) -> usize {
        self.attempts.iter().map(|a| a.steps.len()).sum()
    }
}

/// Reads and re-simulates an episode file.
pub fn load(path: &Path) -> Result<Episode, EpisodeError> {
    let file = path.display().to_string();
    let err = |message: String| EpisodeError { file: file.clone(), line: None, message };
    if path.is_dir() {
        return Err(err("is a directory, not an episode file".into()));
    }
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => err("no such episode file".into()),
        _ => err(format!("cannot read: {e}")),
    })?;
    parse(&bytes, &file)
}

/// One line of the file, without its newline.
struct Line<'a> {
    number: usize,
    bytes: &'a [u8],
    /// Its newline was written: the line is whole.
    terminated: bool,
}

fn split_lines(bytes: &[u8]) -> Vec<Line<'_>> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\n' {
            out.push(Line { number: out.len() + 1, bytes: &bytes[start..i], terminated: true });
            start = i + 1;
        }
    }
    if start < bytes.len() {
        out.push(Line { number: out.len() + 1, bytes: &bytes[start..], terminated: false });
    }
    out
}

/// What went wrong with one line's JSON.
enum LineError {
    /// The line stops short of a whole JSON value: it was torn.
    Torn,
    Bad(String),
}

fn parse_json(line: &Line) -> Result<serde_json::Value, LineError> {
    let text = match std::str::from_utf8(line.bytes) {
        Ok(t) => t,
        // A write cut inside a multi-byte character.
        Err(e) if e.error_len().is_none() && !line.terminated => return Err(LineError::Torn),
        Err(_) => return Err(LineError::Bad("is not UTF-8 text".into())),
    };
    if text.trim().is_empty() {
        return Err(LineError::Bad("is empty".into()));
    }
    serde_json::from_str(text).map_err(|e| {
        if e.classify() == serde_json::error::Category::Eof { LineError::Torn } else { LineError::Bad(format!("is not JSON ({e})")) }
    })
}

/// The `"kind"` of a line, for messages.
fn kind_of(v: &serde_json::Value) -> Option<&str> {
    v.get("kind").and_then(|k| k.as_str())
}

/// Parses and re-simulates episode bytes; `file` names them in errors.
pub fn parse(bytes: &[u8], file: &str) -> Result<Episode, EpisodeError> {
    let at = |line: usize, message: String| EpisodeError { file: file.to_string(), line: Some(line), message };
    if bytes.is_empty() {
        return Err(EpisodeError { file: file.into(), line: None, message: "is empty, not an episode file".into() });
    }
    let lines = split_lines(bytes);
    let n_lines = lines.len();
    let mut torn = false;
    let mut values = Vec::with_capacity(n_lines);
    for line in &lines {
        let is_last = line.number == n_lines;
        match parse_json(line) {
            Ok(v) => values.push((line.number, v)),
            // A last line without its newline was never finished: whatever
            // it holds (a prefix, or the zeros a power cut can leave), it is torn.
            Err(_) if is_last && !line.terminated && line.number > 1 => torn = true,
            Err(LineError::Torn) if line.number == 1 => {
                return Err(at(1, "the header line is cut off: nothing to replay".into()));
            }
            Err(LineError::Torn) => {
                return Err(at(line.number, "this line is cut off (torn), but more lines follow: the file was damaged".into()));
            }
            Err(LineError::Bad(why)) if line.number == 1 => {
                return Err(at(1, format!("not an episode file: the first line {why}")));
            }
            Err(LineError::Bad(why)) => return Err(at(line.number, format!("the line {why}"))),
        }
    }

    let mut values = values.into_iter();
    let (_, first) = values.next().expect("line 1 parsed or returned an error");
    let mut header = parse_header(first).map_err(|m| at(1, m))?;
    // The header's free text reaches terminals and tables: escaped here, once.
    for text in [&mut header.cobot, &mut header.start_time] {
        *text = printable(text).into_owned();
    }
    if let Some(p) = &mut header.level_path {
        *p = printable(p).into_owned();
    }
    let level = embedded_level(&header).map_err(|m| at(1, m))?;
    let start = if header.human.present() { JointState::start(&level) } else { JointState::start_solo(&level, Agent::Robot) };
    let mut attempts = vec![Attempt::new(start)];
    let mut model = header.model;
    let mut footer: Option<Footer> = None;
    let mut footer_line = None;

    for (number, value) in values {
        if footer.is_some() {
            return Err(at(number, "more lines after the footer".into()));
        }
        let kind = kind_of(&value).map(str::to_string);
        let record: Record = serde_json::from_value(value).map_err(|e| match &kind {
            Some(k) => at(number, format!("not a valid \"{k}\" line: {e}")),
            None => at(number, format!("not an episode line: {e}")),
        })?;
        let attempt = attempts.last_mut().expect("an episode has an attempt");
        match record {
            Record::Header(_) => return Err(at(number, "a second header".into())),
            Record::Step(s) => {
                let t = attempt.t();
                if s.t != t {
                    return Err(at(number, format!("step t={} where step t={t} was expected", s.t)));
                }
                if let Some(o) = attempt.rules_outcome(&level) {
                    return Err(at(number, format!("step t={t} after the episode ended ({})", o)));
                }
                if s.model != model {
                    return Err(at(
                        number,
                        format!("step t={t} was played by model {} but the model in use is {}", s.model.name(), model.name()),
                    ));
                }
                let next = step(&level, attempt.last_state(), s.action());
                if next != s.state {
                    return Err(at(
                        number,
                        format!("step t={t}: the recorded state is not the rules' ({})", state_diff(&level, &s.state, &next)),
                    ));
                }
                if s.hash != next.hash64() {
                    return Err(at(
                        number,
                        format!("step t={t}: state hash {:016x} recorded, {:016x} re-simulated", s.hash, next.hash64()),
                    ));
                }
                attempt.states.push(next);
                attempt.steps.push(s);
            }
            Record::Event(e) => {
                let t = attempt.t();
                if e.t() != t {
                    return Err(at(number, format!("event at t={} where t={t} was expected", e.t())));
                }
                if let EventRecord::ModelChange { from, to, .. } = e {
                    if from != model {
                        return Err(at(number, format!("model change from {} but the model in use is {}", from.name(), model.name())));
                    }
                    model = to;
                }
                let restart = matches!(e, EventRecord::Restart { .. });
                attempt.events.push(e);
                if restart {
                    attempts.push(Attempt::new(start));
                }
            }
            Record::Footer(f) => {
                let t = attempt.t();
                if f.t != t {
                    return Err(at(number, format!("footer says T={} but the episode has {t} steps", f.t)));
                }
                let replayed = attempt.rules_outcome(&level).unwrap_or(Outcome::Quit);
                if f.outcome != replayed {
                    return Err(at(number, format!("footer says {} but the steps end in {}", f.outcome, replayed)));
                }
                footer = Some(f);
                footer_line = Some(number);
            }
        }
    }
    let completeness = match (&footer, torn) {
        (_, true) => Completeness::Incomplete(format!("the last line (line {n_lines}) is cut off")),
        (None, false) => Completeness::Incomplete("no footer: the episode was not finished".into()),
        (Some(_), false) => Completeness::Complete,
    };
    Ok(Episode { file: printable(file).into_owned(), header, level, attempts, footer, footer_line, completeness })
}

fn parse_header(v: serde_json::Value) -> Result<Header, String> {
    match kind_of(&v) {
        Some("header") => {}
        Some(k) => return Err(format!("not an episode file: the first line is a \"{k}\" line, not the header")),
        None => return Err("not an episode file: the first line has no \"kind\": \"header\"".into()),
    }
    // The version first: a newer file may have any shape.
    match v.get("format").and_then(|f| f.as_u64()) {
        Some(f) if f > FORMAT_VERSION as u64 => {
            let by = v.get("cobot").and_then(|c| c.as_str()).map(|c| format!(" {c}")).unwrap_or_default();
            return Err(format!(
                "written by a newer cobot{by} (episode format {f}); this cobot {} reads format {FORMAT_VERSION}: upgrade cobot",
                env!("CARGO_PKG_VERSION")
            ));
        }
        Some(0) => return Err("episode format 0 does not exist".into()),
        Some(_) => {}
        None => return Err("the header has no format version (a positive integer \"format\")".into()),
    }
    match serde_json::from_value::<Record>(v) {
        Ok(Record::Header(h)) => Ok(h),
        Ok(_) => Err("not an episode header".into()),
        Err(e) => Err(format!("not a valid header: {e}")),
    }
}

fn embedded_level(h: &Header) -> Result<Level, String> {
    let hash = level_hash(&h.level);
    if hash != h.level_hash {
        return Err(format!(
            "the embedded level does not match its hash ({:016x} recorded, {hash:016x} computed): it was edited",
            h.level_hash
        ));
    }
    let invalid = |e: crate::level::LevelError| {
        let place = match (e.line, e.col) {
            (Some(l), Some(c)) => format!(" at its line {l}, column {c}"),
            (Some(l), None) => format!(" at its line {l}"),
            _ => String::new(),
        };
        format!("the embedded level is invalid{place}: {}", e.message)
    };
    Level::parse(&h.level, "level").and_then(|l| l.with_collisions(h.collisions, "level")).map_err(invalid)
}

fn items(level: &Level, set: ItemSet) -> String {
    let names: Vec<String> = (0..16u8)
        .filter(|i| set & (1 << i) != 0)
        .map(|i| if (i as usize) < level.n_items() { level.item_name(i).to_string() } else { format!("item #{i}") })
        .collect();
    if names.is_empty() { "none".into() } else { names.join(", ") }
}

fn agent_diff(level: &Level, agent: Agent, rec: &Option<AgentState>, sim: &Option<AgentState>, out: &mut Vec<String>) {
    match (rec, sim) {
        (Some(r), Some(s)) => {
            if r.pos != s.pos {
                out.push(format!("{agent} at {} recorded, {} re-simulated", r.pos, s.pos));
            }
            if r.holding != s.holding {
                let h = |x: Option<u8>| match x {
                    None => "nothing".to_string(),
                    Some(i) if (i as usize) < level.n_items() => level.item_name(i).to_string(),
                    Some(i) => format!("item #{i}"),
                };
                out.push(format!("{agent} holding {} recorded, {} re-simulated", h(r.holding), h(s.holding)));
            }
        }
        (None, Some(_)) => out.push(format!("{agent} absent recorded, present re-simulated")),
        (Some(_), None) => out.push(format!("{agent} present recorded, absent re-simulated")),
        (None, None) => {}
    }
}

/// What differs between a recorded state and the re-simulated one.
pub(super) fn state_diff(level: &Level, recorded: &JointState, replayed: &JointState) -> String {
    let mut out = Vec::new();
    agent_diff(level, Agent::Robot, &recorded.robot, &replayed.robot, &mut out);
    agent_diff(level, Agent::Human, &recorded.human, &replayed.human, &mut out);
    if recorded.floor != replayed.floor {
        out.push(format!("on the floor {} recorded, {} re-simulated", items(level, recorded.floor), items(level, replayed.floor)));
    }
    if recorded.delivered != replayed.delivered {
        out.push(format!("delivered {} recorded, {} re-simulated", items(level, recorded.delivered), items(level, replayed.delivered)));
    }
    out.join("; ")
}
