//! Loading: an episode file back into every state it went through.
//!
//! The loader re-simulates the episode from the embedded level and the
//! recorded actions and compares every recorded state, so a loaded
//! [`Episode`] is one whose states are the rules' own. A file cut short (no
//! footer, or a torn last line) loads up to its last whole step and is
//! marked incomplete; anything else that is wrong is an [`EpisodeError`].

use std::path::Path;

use crate::ai::ModelKind;
use crate::level::{Level, level_hash, place};
use crate::printable::printable;
use crate::session::Outcome;
use crate::world::{Agent, AgentState, ItemSet, JointState, step};

use super::format::{EventRecord, FORMAT_VERSION, Footer, Header, Record, StepRecord};

/// Why an episode file cannot be used: the file, the line where that
/// applies, and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}{}: {}", printable(&self.file), place(self.line, None), printable(&self.message))]
pub struct EpisodeError {
    pub file: String,
    /// 1-based line of the file.
    pub line: Option<usize>,
    pub message: String,
}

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
    /// Who played `seat`: an outside agent's name (from the header, or
    /// the game's `agent_started` event), else the model's or the human's
    /// registry name (`person` for a person).
    pub fn seat_name(&self, seat: crate::world::Agent) -> String {
        let named = self.attempts.iter().flat_map(|a| &a.events).find_map(|e| match e {
            EventRecord::AgentStarted { seat: s, name, .. } if *s == seat => Some(name.clone()),
            _ => None,
        });
        let in_header = match seat {
            crate::world::Agent::Robot => self.header.model_params.agent.as_ref().and_then(|a| a.name.clone()),
            crate::world::Agent::Human => match &self.header.human {
                super::HumanSpec::Agent(a) => a.name.clone(),
                _ => None,
            },
        };
        in_header.or(named).unwrap_or_else(|| match seat {
            crate::world::Agent::Robot => self.header.model.name().to_string(),
            crate::world::Agent::Human => self.header.human.name(),
        })
    }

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

/// Reads and re-simulates an episode file, line by line: only a regular
/// file is read, its lines hold at most [`MAX_LINE_BYTES`], and it has at
/// most [`max_lines`] lines, so a hostile file can neither block nor fill
/// the memory.
pub fn load(path: &Path) -> Result<Episode, EpisodeError> {
    let file = path.display().to_string();
    let err = |message: String| EpisodeError { file: file.clone(), line: None, message };
    if path.is_dir() {
        return Err(err("is a directory, not an episode file".into()));
    }
    let f = crate::files::open_regular(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => err("no such episode file".into()),
        std::io::ErrorKind::InvalidInput => err(format!("{e}, not an episode file")),
        _ => err(format!("cannot read: {e}")),
    })?;
    parse_from(std::io::BufReader::new(f), &file)
}

/// The longest line read: the header embeds a level file of at most
/// [`crate::level::MAX_LEVEL_BYTES`], which JSON escaping can make longer.
pub const MAX_LINE_BYTES: usize = 8 << 20;

/// The most lines an episode of `level` may have: the header and the
/// footer, and sixteen attempts' worth of steps ([`Level::max_steps`] each)
/// and events.
pub fn max_lines(level: &Level) -> usize {
    2 + 16 * (level.max_steps as usize + 64)
}

/// One line of the file, without its newline.
struct Line<'a> {
    number: usize,
    bytes: &'a [u8],
    /// Its newline was written: the line is whole.
    terminated: bool,
}

/// Reads the lines of a file one at a time, each at most [`MAX_LINE_BYTES`].
struct Lines<R> {
    reader: R,
    buf: Vec<u8>,
    number: usize,
}

impl<R: std::io::BufRead> Lines<R> {
    /// The next line, or `None` at the end; an error names the line.
    fn next(&mut self) -> Result<Option<Line<'_>>, (usize, String)> {
        use std::io::{BufRead, Read};
        self.buf.clear();
        self.number += 1;
        let n = (&mut self.reader)
            .take(MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', &mut self.buf)
            .map_err(|e| (self.number, format!("cannot read: {e}")))?;
        if n == 0 {
            return Ok(None);
        }
        let terminated = self.buf.last() == Some(&b'\n');
        if terminated {
            self.buf.pop();
        } else if self.buf.len() > MAX_LINE_BYTES {
            return Err((self.number, format!("the line is longer than {}, the limit", crate::files::size(MAX_LINE_BYTES as u64))));
        }
        Ok(Some(Line { number: self.number, bytes: &self.buf, terminated }))
    }
}

/// What went wrong with one line's JSON.
enum LineError {
    /// The line stops short of a whole JSON value: it was torn.
    Torn,
    Bad(String),
}

fn parse_json(line: &Line) -> Result<serde_json::Value, LineError> {
    // A byte order mark is accepted at the start, as in level files.
    let bytes = if line.number == 1 { line.bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(line.bytes) } else { line.bytes };
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        // A write cut inside a multi-byte character.
        Err(e) if e.error_len().is_none() && !line.terminated => return Err(LineError::Torn),
        Err(_) => return Err(LineError::Bad("is not UTF-8 text".into())),
    };
    if text.trim().is_empty() {
        return Err(LineError::Bad("is empty".into()));
    }
    super::strict::from_str(text).map_err(|e| {
        if e.classify() == serde_json::error::Category::Eof { LineError::Torn } else { LineError::Bad(format!("is not JSON ({e})")) }
    })
}

/// The `"kind"` of a line, for messages.
fn kind_of(v: &serde_json::Value) -> Option<&str> {
    v.get("kind").and_then(|k| k.as_str())
}

/// Parses and re-simulates episode bytes; `file` names them in errors.
pub fn parse(bytes: &[u8], file: &str) -> Result<Episode, EpisodeError> {
    parse_from(bytes, file)
}

/// Parses and re-simulates an episode read line by line from `reader`.
fn parse_from(reader: impl std::io::BufRead, file: &str) -> Result<Episode, EpisodeError> {
    let at = |line: usize, message: String| EpisodeError { file: file.to_string(), line: Some(line), message };
    let mut lines = Lines { reader, buf: Vec::new(), number: 0 };
    let mut replay: Option<Replayer> = None;
    let mut torn = None;
    while let Some(line) = lines.next().map_err(|(n, m)| at(n, m))? {
        let number = line.number;
        let value = match parse_json(&line) {
            Ok(v) => v,
            // A last line without its newline was never finished: whatever
            // it holds (a prefix, or the zeros a power cut can leave), it is torn.
            Err(_) if !line.terminated && number > 1 => {
                torn = Some(number);
                break;
            }
            Err(LineError::Torn) if number == 1 => return Err(at(1, "the header line is cut off: nothing to replay".into())),
            Err(LineError::Torn) => {
                return Err(at(number, "this line is cut off (torn), but more lines follow: the file was damaged".into()));
            }
            Err(LineError::Bad(why)) if number == 1 => return Err(at(1, format!("not an episode file: the first line {why}"))),
            Err(LineError::Bad(why)) => return Err(at(number, format!("the line {why}"))),
        };
        match &mut replay {
            None => replay = Some(Replayer::new(value).map_err(|m| at(1, m))?),
            Some(r) if number > max_lines(&r.level) => {
                return Err(at(number, format!("more than {} lines, the most an episode of this level may have", max_lines(&r.level))));
            }
            Some(r) => r.line(number, value).map_err(|m| at(number, m))?,
        }
    }
    let Some(r) = replay else {
        return Err(EpisodeError { file: file.into(), line: None, message: "is empty, not an episode file".into() });
    };
    let completeness = match (&r.footer, torn) {
        (_, Some(n)) => Completeness::Incomplete(format!("the last line (line {n}) is cut off")),
        (None, None) if r.stopped.is_some() => Completeness::Incomplete(r.stopped.clone().expect("checked")),
        (None, None) => Completeness::Incomplete("no footer: the episode was not finished".into()),
        (Some(_), None) => Completeness::Complete,
    };
    let Replayer { header, level, attempts, footer, footer_line, .. } = r;
    Ok(Episode { file: printable(file).into_owned(), header, level, attempts, footer, footer_line, completeness })
}

/// The episode so far, re-simulated as its lines come.
struct Replayer {
    header: Header,
    level: Level,
    start: JointState,
    attempts: Vec<Attempt>,
    model: ModelKind,
    footer: Option<Footer>,
    footer_line: Option<usize>,
    /// Why the episode stopped early, from its `stopped` event.
    stopped: Option<String>,
}

impl Replayer {
    /// From the header line.
    fn new(first: serde_json::Value) -> Result<Replayer, String> {
        let mut header = parse_header(first)?;
        if super::Timestamp::parse(&header.start_time).is_none() {
            return Err(format!("start_time \"{}\" is not an RFC 3339 time (such as 2026-12-24T14:00:00Z)", printable(&header.start_time)));
        }
        // The header's free text reaches terminals and tables: escaped here, once.
        for text in [&mut header.cobot, &mut header.start_time] {
            *text = printable(text).into_owned();
        }
        if let Some(p) = &mut header.level_path {
            *p = printable(p).into_owned();
        }
        let level = embedded_level(&header)?;
        let start = if header.human.present() { JointState::start(&level) } else { JointState::start_solo(&level, Agent::Robot) };
        let model = header.model;
        Ok(Replayer { header, level, start, attempts: vec![Attempt::new(start)], model, footer: None, footer_line: None, stopped: None })
    }

    /// One line after the header: checked against the rules and kept.
    fn line(&mut self, number: usize, value: serde_json::Value) -> Result<(), String> {
        if self.footer.is_some() {
            return Err("more lines after the footer".into());
        }
        if self.stopped.is_some() {
            return Err("more lines after the episode stopped (its \"stopped\" event)".into());
        }
        let kind = kind_of(&value).map(str::to_string);
        let record: Record = serde_json::from_value(value).map_err(|e| match &kind {
            Some(k) => format!("not a valid \"{k}\" line: {e}"),
            None => format!("not an episode line: {e}"),
        })?;
        let (level, start, attempts, model) = (&self.level, self.start, &mut self.attempts, &mut self.model);
        let attempt = attempts.last_mut().expect("an episode has an attempt");
        match record {
            Record::Header(_) => return Err("a second header".into()),
            Record::Step(s) => {
                let t = attempt.t();
                if s.t != t {
                    return Err(format!("step t={} where step t={t} was expected", s.t));
                }
                if let Some(o) = attempt.rules_outcome(level) {
                    return Err(format!("step t={t} after the episode ended ({o})"));
                }
                if s.model != *model {
                    return Err(format!("step t={t} was played by model {} but the model in use is {}", s.model.name(), model.name()));
                }
                let next = step(level, attempt.last_state(), s.action());
                if next != s.state {
                    return Err(format!("step t={t}: the recorded state is not the rules' ({})", state_diff(level, &s.state, &next)));
                }
                if s.hash != next.hash64() {
                    return Err(format!("step t={t}: state hash {:016x} recorded, {:016x} re-simulated", s.hash, next.hash64()));
                }
                attempt.states.push(next);
                attempt.steps.push(s);
            }
            Record::Event(e) => {
                let t = attempt.t();
                if e.t() != t {
                    return Err(format!("event at t={} where t={t} was expected", e.t()));
                }
                if let EventRecord::ModelChange { from, to, .. } = e {
                    if from != *model {
                        return Err(format!("model change from {} but the model in use is {}", from.name(), model.name()));
                    }
                    *model = to;
                }
                if let EventRecord::Stopped { t, reason } = &e {
                    self.stopped = Some(format!("stopped at t={t}: {}", printable(reason)));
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
                    return Err(format!("footer says T={} but the episode has {t} steps", f.t));
                }
                let replayed = attempt.rules_outcome(level).unwrap_or(Outcome::Quit);
                if f.outcome != replayed {
                    return Err(format!("footer says {} but the steps end in {}", f.outcome, replayed));
                }
                if let Some(b) = f.bounds
                    && (b.lower != f.t_star || b.upper.is_some_and(|u| u < b.lower))
                {
                    return Err(format!("footer says T*={} but its bounds are T* {}", f.t_star, f.par()));
                }
                self.footer = Some(f);
                self.footer_line = Some(number);
            }
        }
        Ok(())
    }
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
                crate::VERSION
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
