//! Recording: every step goes through [`RecordingSession`] and reaches the
//! file before the next one is played.

use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::ops::Deref;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::ai::{Explanation, ModelKind};
use crate::level::level_hash;
use crate::session::Session;
use crate::solver::{Par, SolveLimits, Solver};
use crate::world::{Events, JointAction};

use super::format::{EventRecord, Footer, Header, Record, StepRecord, StepTiming};
use super::stamp::Timestamp;

/// Where an episode's lines go: a [`File`], or in tests a writer that fails
/// on demand (a full disk without root or tmpfs).
pub trait Sink: Write + Send {
    /// Cuts the output back to its first `len` bytes.
    fn truncate(&mut self, len: u64) -> io::Result<()>;
    /// Makes what was written durable.
    fn sync(&mut self) -> io::Result<()>;
}

impl Sink for File {
    fn truncate(&mut self, len: u64) -> io::Result<()> {
        self.set_len(len)
    }
    fn sync(&mut self) -> io::Result<()> {
        self.sync_data()
    }
}

/// A [`Session`] that writes itself to an episode file.
///
/// It derefs to the session for reading, but not mutably: a step can only be
/// taken through [`RecordingSession::step`], so a file cannot miss one. Each
/// line is written with one `write_all` as it happens (no buffering in the
/// process), so `kill -9` loses at most the step in flight. Dropping it
/// without [`RecordingSession::finish`] leaves a file without a footer,
/// which loads as incomplete.
///
/// The first failed write (a full disk) stops the recording for good: the
/// part of the line that got through is cut off again and nothing more is
/// written, so the file stays a valid incomplete episode of the whole lines
/// before. Every later write returns the same error; the game plays on.
pub struct RecordingSession {
    session: Session,
    file: Box<dyn Sink>,
    path: PathBuf,
    /// Bytes of whole lines written so far.
    written: u64,
    /// Why the recording stopped, once it has.
    stopped: Option<(io::ErrorKind, String)>,
    human_present: bool,
    model: ModelKind,
    paused: bool,
}

impl Deref for RecordingSession {
    type Target = Session;
    fn deref(&self) -> &Session {
        &self.session
    }
}

fn with_path(path: &Path, e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

impl RecordingSession {
    /// Starts recording into a new file at `path`; an existing file is never
    /// overwritten. `header` must describe `solver`'s level.
    pub fn create(path: &Path, solver: Arc<Solver>, header: Header) -> io::Result<RecordingSession> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| with_path(dir, e))?;
        }
        let file = OpenOptions::new().write(true).create_new(true).open(path).map_err(|e| {
            if e.kind() == io::ErrorKind::AlreadyExists {
                io::Error::new(e.kind(), format!("{}: already exists; episodes are never overwritten", path.display()))
            } else {
                with_path(path, e)
            }
        })?;
        Self::start_file(file, path.to_path_buf(), solver, header)
    }

    /// Starts recording into a new file in `dir` named after the level and
    /// the start time ([`episode_file_name`]), with `-2`, `-3`… added when
    /// that name is taken.
    pub fn create_in(dir: &Path, solver: Arc<Solver>, header: Header) -> io::Result<RecordingSession> {
        let start = Timestamp::parse(&header.start_time).ok_or_else(|| {
            io::Error::new(io::ErrorKind::InvalidInput, format!("start time \"{}\" is not an RFC 3339 date-time", header.start_time))
        })?;
        std::fs::create_dir_all(dir).map_err(|e| with_path(dir, e))?;
        let stem = level_stem(header.level_path.as_deref(), &solver.level().name);
        let base = episode_file_name(&stem, &start);
        let mut n = 1u32;
        loop {
            let name = if n == 1 { base.clone() } else { base.replacen(".jsonl", &format!("-{n}.jsonl"), 1) };
            let path = dir.join(name);
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(file) => return Self::start_file(file, path, solver, header),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && n < u32::MAX => n += 1,
                Err(e) => return Err(with_path(&path, e)),
            }
        }
    }

    /// A file whose header cannot be written holds nothing to replay: it is removed.
    fn start_file(file: File, path: PathBuf, solver: Arc<Solver>, header: Header) -> io::Result<RecordingSession> {
        Self::start(Box::new(file), path.clone(), solver, header).inspect_err(|_| {
            let _ = std::fs::remove_file(&path);
        })
    }

    /// Starts recording into `sink`, which `path` names in messages; the
    /// header is written at once.
    pub fn start(sink: Box<dyn Sink>, path: PathBuf, solver: Arc<Solver>, header: Header) -> io::Result<RecordingSession> {
        if header.level_hash != level_hash(&solver.level().source) || header.level != solver.level().source {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, "the episode header describes another level than the solver's"));
        }
        let human_present = header.human.present();
        let model = header.model;
        let session = Session::new(solver, human_present);
        let mut rec = RecordingSession { session, file: sink, path, written: 0, stopped: None, human_present, model, paused: false };
        rec.write(&Record::Header(header))?;
        Ok(rec)
    }

    /// Why the recording stopped (the first failed write), if it has.
    pub fn stopped(&self) -> Option<&str> {
        self.stopped.as_ref().map(|(_, m)| m.as_str())
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The AI model in use.
    pub fn model(&self) -> ModelKind {
        self.model
    }

    fn write(&mut self, record: &Record) -> io::Result<()> {
        if let Some((kind, message)) = &self.stopped {
            return Err(io::Error::new(*kind, message.clone()));
        }
        let mut line = serde_json::to_string(record).map_err(io::Error::other)?;
        line.push('\n');
        match self.file.write_all(line.as_bytes()).and_then(|()| self.file.flush()) {
            Ok(()) => {
                self.written += line.len() as u64;
                Ok(())
            }
            Err(e) => Err(self.stop(record, e)),
        }
    }

    /// Stops the recording after a failed write of `record`: the torn part
    /// of its line is cut off (when that fails too, the torn line is the
    /// last one, which still loads as incomplete) and nothing more is written.
    fn stop(&mut self, record: &Record, e: io::Error) -> io::Error {
        let _ = self.file.truncate(self.written);
        let what = match record {
            Record::Header(_) => "the header".to_string(),
            Record::Step(s) => format!("step t={}", s.t),
            Record::Event(ev) => format!("an event at t={}", ev.t()),
            Record::Footer(_) => "the footer".to_string(),
        };
        let message = format!(
            "recording stopped ({}): {what} could not be written ({e}); the episode up to there is kept, incomplete, in {}",
            e.kind(),
            self.path.display()
        );
        self.stopped = Some((e.kind(), message.clone()));
        io::Error::new(e.kind(), message)
    }

    /// Steps taken so far in the current attempt.
    pub fn t(&self) -> u32 {
        self.session.t() as u32
    }

    /// Plays one timestep and records it, with the explanation of the model
    /// in use and how long its decision took. Once the episode is over it
    /// does nothing and returns `None`, like [`Session::step`].
    pub fn step(&mut self, action: JointAction, explanation: &Explanation, decision_us: u64) -> io::Result<Option<Events>> {
        self.step_timed(action, explanation, decision_us, StepTiming::default())
    }

    /// [`RecordingSession::step`] for a played episode: with the step's
    /// wall-clock time and whether the person gave input.
    pub fn step_timed(
        &mut self,
        action: JointAction,
        explanation: &Explanation,
        decision_us: u64,
        timing: StepTiming,
    ) -> io::Result<Option<Events>> {
        let t = self.t();
        let Some(events) = self.session.step(action) else { return Ok(None) };
        let state = *self.session.state();
        let record = StepRecord {
            t,
            robot: action.robot,
            human: action.human,
            model: self.model,
            explanation: finite(explanation),
            decision_us,
            hash: state.hash64(),
            state,
            ms: timing.ms,
            idle: timing.idle,
        };
        self.write(&Record::Step(record))?;
        Ok(Some(events))
    }

    /// Switches the AI model from the next step on.
    pub fn set_model(&mut self, to: ModelKind) -> io::Result<()> {
        if to != self.model {
            let event = EventRecord::ModelChange { t: self.t(), from: self.model, to };
            self.model = to;
            self.write(&Record::Event(event))?;
        }
        Ok(())
    }

    pub fn pause(&mut self) -> io::Result<()> {
        if !self.paused {
            self.paused = true;
            self.write(&Record::Event(EventRecord::Pause { t: self.t() }))?;
        }
        Ok(())
    }

    pub fn resume(&mut self) -> io::Result<()> {
        if self.paused {
            self.paused = false;
            self.write(&Record::Event(EventRecord::Resume { t: self.t() }))?;
        }
        Ok(())
    }

    /// An outside agent started in `seat` and gave `name`.
    pub fn agent_started(&mut self, seat: crate::world::Agent, name: &str) -> io::Result<()> {
        self.write(&Record::Event(EventRecord::AgentStarted { t: self.t(), seat, name: name.to_string() }))
    }

    /// Starts again from the level's start, in the same file.
    pub fn restart(&mut self) -> io::Result<()> {
        self.write(&Record::Event(EventRecord::Restart { t: self.t() }))?;
        self.session = Session::new(self.session.solver().clone(), self.human_present);
        Ok(())
    }

    /// Ends the recording of an episode that stopped before its end because
    /// a player failed (`reason`, e.g. an outside agent's failure): a
    /// `stopped` event and no footer, so that the file loads as a valid
    /// incomplete episode that says why.
    pub fn stop_with(mut self, reason: &str) -> io::Result<()> {
        let event = EventRecord::Stopped { t: self.t(), reason: reason.to_string() };
        self.write(&Record::Event(event))?;
        self.file.sync().map_err(|e| with_path(&self.path, e))
    }

    /// Ends the episode (as quit if it is not over) and writes the footer,
    /// with par solved within the default limits' memory cap (the core has
    /// no clock): T\*, or past the cap its bounds (`T*_bounds`).
    pub fn finish(self) -> io::Result<Footer> {
        let par = SolveLimits::default().solve_without_clock(self.session.solver()).par;
        self.finish_with(par)
    }

    /// [`RecordingSession::finish`] for a caller that already knows par:
    /// T\* (a `u32`), or bounds, which the footer marks as such and scores
    /// against the lower one.
    pub fn finish_with(mut self, par: impl Into<Par>) -> io::Result<Footer> {
        self.session.quit();
        let outcome = self.session.outcome().expect("a quit session has an outcome");
        let footer = Footer::with_par(outcome, self.t(), par.into());
        self.write(&Record::Footer(footer.clone()))?;
        self.file.sync().map_err(|e| with_path(&self.path, e))?;
        Ok(footer)
    }
}

/// JSON has no infinities or NaN (serde_json would write `null`, which does
/// not read back as a number): such values are written as the nearest finite
/// number, NaN as 0.
fn finite(e: &Explanation) -> Explanation {
    let fix = |v: f64| if v.is_nan() { 0.0 } else { v.clamp(f64::MIN, f64::MAX) };
    let mut e = e.clone();
    for (_, p) in &mut e.belief {
        *p = fix(*p);
    }
    for av in &mut e.action_values {
        av.value = fix(av.value);
    }
    e
}

/// The level part of an episode's file name: the level file's stem, or the
/// level's name made file-safe.
fn level_stem(level_path: Option<&str>, level_name: &str) -> String {
    let raw = level_path
        .and_then(|p| Path::new(p).file_stem())
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| level_name.to_string());
    let mut slug = String::new();
    for c in raw.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            slug.push(c.to_ascii_lowercase());
        } else if !slug.ends_with('-') {
            slug.push('-');
        }
    }
    let slug: String = slug.trim_matches('-').chars().take(48).collect();
    if slug.is_empty() { "episode".into() } else { slug }
}

/// `<level>-<YYYYMMDD-HHMMSS>.jsonl`.
pub fn episode_file_name(level_stem: &str, start: &Timestamp) -> String {
    format!("{level_stem}-{}.jsonl", start.compact())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_carry_the_level_and_the_time() {
        let t = Timestamp::parse("2026-12-12T05:41:06Z").unwrap();
        assert_eq!(
            episode_file_name(&level_stem(Some("levels/02-thesis-example.toml"), "x"), &t),
            "02-thesis-example-20261212-054106.jsonl"
        );
        assert_eq!(level_stem(None, "Random 5x5 n=4 seed=7"), "random-5x5-n-4-seed-7");
        assert_eq!(level_stem(None, "!!!"), "episode");
    }

    #[test]
    fn non_finite_explanation_values_become_finite() {
        let e = Explanation { belief: vec![(crate::agent::SubGoal::Deliver, f64::NAN)], ..Explanation::default() };
        assert_eq!(finite(&e).belief[0].1, 0.0);
        let mut e = Explanation::default();
        e.action_values.push(crate::ai::ActionValue { action: crate::world::Action::Wait, visits: 0, value: f64::INFINITY });
        assert_eq!(finite(&e).action_values[0].value, f64::MAX);
    }
}
