//! One participant's session in a study directory: the answers file, the
//! lock, and where to go on after a crash. No terminal and no clock: the
//! screens drive it, and times are given by the caller.
//!
//! A study directory holds `protocol.toml` (the protocol's text, so that a
//! report needs nothing else) and one directory per participant id with
//! `session.jsonl` (one JSON object per line, each appended and flushed to
//! the disk as it is given), the episodes `trial-NN.jsonl` and a lock file.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use super::design::{Trial, check_participant, schedule, trial_seed};
use super::protocol::{COPIED_LEVELS, Protocol};
use crate::ai::ModelParams;
use crate::episode;
use crate::episode::{Header, HumanSpec, StudyTag};
use crate::session::Outcome;
use crate::shipped;

/// The protocol copy in a study directory.
pub const PROTOCOL_FILE: &str = "protocol.toml";
/// A participant's answers and progress.
pub const SESSION_FILE: &str = "session.jsonl";
/// Each level's hash, recorded at the study's first session and checked at
/// every later one and by the report.
pub const LEVEL_HASHES: &str = "level-hashes.json";
const LOCK_FILE: &str = "lock";
/// The largest answers file read: far above a session's (a line per
/// answer, about 100 bytes), far below what would exhaust memory.
pub const MAX_SESSION_BYTES: u64 = 16 << 20;
/// The condition label of practice episodes.
pub const PRACTICE: &str = "practice";

/// One line of `session.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LogRecord {
    /// The session began.
    Start {
        study: String,
        version: String,
        participant: String,
        time: String,
    },
    /// `study run` was started again; `at` says where it went on.
    Resume {
        time: String,
        at: String,
    },
    PracticeDone {
        time: String,
    },
    /// A trial's episode was begun in `file` (relative to the participant's directory).
    TrialStart {
        trial: u32,
        file: String,
        time: String,
    },
    /// The trial's episode ended (success or out of steps).
    TrialEnd {
        trial: u32,
        file: String,
        time: String,
    },
    /// The episode in `file` was interrupted (a crash, or the participant
    /// left): kept, not analysed; the trial is played again from its start.
    Torn {
        trial: u32,
        file: String,
    },
    /// A rating; `trial` is `None` for an end-of-session question.
    Answer {
        trial: Option<u32>,
        id: String,
        value: i64,
        time: String,
    },
    /// The free-text answer.
    Text {
        id: String,
        text: String,
        time: String,
    },
    Finished {
        time: String,
    },
}

/// Where the session goes on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Next {
    Practice,
    /// Play `trial` (index into [`ParticipantSession::trials`]) from its start.
    Play(usize),
    /// Ask question `question` (index) after `trial`.
    Question {
        trial: usize,
        question: usize,
    },
    EndQuestion(usize),
    FreeText,
    Done,
}

/// What the answers file says so far.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Progress {
    pub started: bool,
    pub practice_done: bool,
    /// Per trial number: the episode file begun last, and whether it ended.
    pub episodes: BTreeMap<u32, (String, bool)>,
    /// Per trial number (`None`: end of session): question id -> value.
    pub answers: BTreeMap<Option<u32>, BTreeMap<String, i64>>,
    pub text: Option<String>,
    pub finished: bool,
    /// Episode files marked torn.
    pub torn: Vec<String>,
    /// Every episode file begun.
    pub begun: Vec<String>,
}

impl Progress {
    fn apply(&mut self, r: &LogRecord) {
        match r {
            LogRecord::Start { .. } => self.started = true,
            LogRecord::Resume { .. } => {}
            LogRecord::PracticeDone { .. } => self.practice_done = true,
            LogRecord::TrialStart { trial, file, .. } => {
                self.begun.push(file.clone());
                self.episodes.insert(*trial, (file.clone(), false));
            }
            LogRecord::TrialEnd { trial, file, .. } => {
                self.episodes.insert(*trial, (file.clone(), true));
            }
            LogRecord::Torn { file, .. } => self.torn.push(file.clone()),
            LogRecord::Answer { trial, id, value, .. } => {
                self.answers.entry(*trial).or_default().insert(id.clone(), *value);
            }
            LogRecord::Text { text, .. } => self.text = Some(text.clone()),
            LogRecord::Finished { .. } => self.finished = true,
        }
    }

    /// Reads an answers file. A torn last line (a crash while writing it)
    /// is skipped; any other bad line is an error naming it.
    pub fn read(path: &Path) -> io::Result<Progress> {
        Ok(Progress::of(read_records(path)?.iter().map(|(_, r)| r)))
    }

    /// The progress the records say, in order.
    pub fn of<'a>(records: impl IntoIterator<Item = &'a LogRecord>) -> Progress {
        let mut p = Progress::default();
        for r in records {
            p.apply(r);
        }
        p
    }
}

/// The records of an answers file with their line numbers (1-based); none
/// when there is no file. A torn last line (a crash while writing it) is
/// skipped; any other bad line is an error naming it.
pub fn read_records(path: &Path) -> io::Result<Vec<(usize, LogRecord)>> {
    let text = match crate::files::read_text_capped(path, MAX_SESSION_BYTES, "an answers file") {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io::Error::new(e.kind(), format!("{}: {e}", path.display()))),
    };
    let whole = text.ends_with('\n');
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::with_capacity(lines.len());
    for (i, line) in lines.iter().enumerate() {
        match serde_json::from_str::<LogRecord>(line) {
            Ok(r) => out.push((i + 1, r)),
            Err(_) if i + 1 == lines.len() && !whole => break,
            Err(e) => return Err(io::Error::new(io::ErrorKind::InvalidData, format!("{}:{}: {e}", path.display(), i + 1))),
        }
    }
    Ok(out)
}

/// Where a session goes on, from its answers file alone (what
/// [`ParticipantSession::next`] says; callable without the lock, e.g. to
/// tell where a stopped session is).
pub fn next_step(protocol: &Protocol, trials: &[Trial], p: &Progress) -> Next {
    if !protocol.practice.is_empty() && !p.practice_done {
        return Next::Practice;
    }
    for (i, t) in trials.iter().enumerate() {
        match p.episodes.get(&t.trial) {
            Some((_, true)) => {}
            _ => return Next::Play(i),
        }
        let given = p.answers.get(&Some(t.trial));
        if let Some(q) = protocol.questions.iter().position(|q| given.is_none_or(|g| !g.contains_key(&q.id))) {
            return Next::Question { trial: i, question: q };
        }
    }
    let given = p.answers.get(&None);
    if let Some(q) = protocol.end_questions.iter().position(|q| given.is_none_or(|g| !g.contains_key(&q.id))) {
        return Next::EndQuestion(q);
    }
    if protocol.free_text.is_some() && p.text.is_none() {
        return Next::FreeText;
    }
    Next::Done
}

/// What a resumed session says before it goes on at `next`.
pub fn resume_note(trials: &[Trial], next: &Next) -> String {
    match *next {
        Next::Practice => "resuming: the practice again".into(),
        Next::Play(i) => format!("resuming at trial {} of {} (the trial starts again from its beginning)", trials[i].trial, trials.len()),
        Next::Question { trial, .. } => format!("resuming at the questions after trial {} of {}", trials[trial].trial, trials.len()),
        Next::EndQuestion(_) | Next::FreeText => "resuming at the end-of-session questions".into(),
        Next::Done => "this participant's session is complete".into(),
    }
}

/// A participant's session, holding the lock of their directory.
pub struct ParticipantSession {
    pub protocol: Protocol,
    pub participant: String,
    pub number: u64,
    pub trials: Vec<Trial>,
    dir: PathBuf,
    log: File,
    progress: Progress,
    /// Held (with an OS lock) for as long as the session lives; the OS
    /// drops it when the process dies.
    lock: File,
}

impl Drop for ParticipantSession {
    fn drop(&mut self) {
        // Explicitly: a child process forked meanwhile shares the lock until it execs.
        let _ = self.lock.unlock();
    }
}

fn at(path: &Path, e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// Creates `path` holding `bytes` unless it exists, atomically: the bytes
/// go to a temporary file beside it, which is then hard-linked to `path`
/// (refused if `path` exists), so that a reader never sees a part of them
/// and two runs starting at once cannot both create it. Says whether it
/// created the file.
pub fn create_once(path: &Path, bytes: &[u8]) -> io::Result<bool> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.{}-{}.tmp", std::process::id(), N.fetch_add(1, Ordering::Relaxed)));
    let written = (|| {
        let mut f = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    let linked = written.and_then(|()| std::fs::hard_link(&tmp, path));
    let _ = std::fs::remove_file(&tmp);
    match linked {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => Ok(false),
        Err(e) => Err(at(path, e)),
    }
}

/// The level hashes a study directory recorded at its first session (none
/// for a directory made before they were recorded), by level name.
pub fn recorded_level_hashes(dir: &Path) -> io::Result<Option<BTreeMap<String, String>>> {
    let path = dir.join(LEVEL_HASHES);
    match crate::files::read_text_capped(&path, MAX_SESSION_BYTES, "a level-hash file") {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("{}: {e}", path.display()))),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(at(&path, e)),
    }
}

/// A level's hash as the level-hash file and episode headers write it.
pub fn hash_hex(level: &crate::level::Level) -> String {
    format!("{:016x}", crate::level::level_hash(&level.source))
}

fn refuse(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

/// Makes `dir` a study directory of `protocol`, or checks that it is one:
/// the same protocol text, and every level as it was at the first session
/// (its hash). Level files that are not shipped are copied in, so that the
/// directory alone is the whole study. Safe when several runs start at once
/// in a new directory.
pub fn prepare_dir(dir: &Path, protocol: &Protocol) -> io::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| at(dir, e))?;
    let path = dir.join(PROTOCOL_FILE);
    if !create_once(&path, protocol.source.as_bytes())? {
        let text = super::protocol::read_protocol_text(&path).map_err(|e| at(&path, e))?;
        if text != protocol.source {
            return Err(refuse(format!(
                "{}: this directory holds another protocol (or another version of it); give each version its own --dir",
                path.display()
            )));
        }
    }
    let levels: Vec<_> = protocol.practice.iter().chain(&protocol.levels).collect();
    for l in levels.iter().filter(|l| shipped::find(&l.name).is_none()) {
        let ldir = dir.join(COPIED_LEVELS);
        std::fs::create_dir_all(&ldir).map_err(|e| at(&ldir, e))?;
        // A copy that differs is caught by the hashes below.
        create_once(&ldir.join(&l.name), l.level.source.as_bytes())?;
    }
    let hashes: BTreeMap<String, String> = levels.iter().map(|l| (l.name.clone(), hash_hex(&l.level))).collect();
    let text = serde_json::to_string_pretty(&hashes).map_err(io::Error::other)? + "\n";
    let hpath = dir.join(LEVEL_HASHES);
    if create_once(&hpath, text.as_bytes())? {
        return Ok(());
    }
    let recorded = recorded_level_hashes(dir)?.unwrap_or_default();
    for l in levels {
        let now = hash_hex(&l.level);
        match recorded.get(&l.name) {
            Some(h) if *h == now => {}
            Some(h) => {
                return Err(refuse(format!(
                    "level \"{}\" has changed since this study's first session (hash {h} in {}, {now} now): trials on its two versions would be pooled under one name; restore the level, or give the new version its own protocol version and --dir",
                    l.name,
                    hpath.display()
                )));
            }
            None => return Err(refuse(format!("{}: level \"{}\" is not recorded there (the file was edited?)", hpath.display(), l.name))),
        }
    }
    Ok(())
}

/// Cuts a line torn by a crash off the end of the answers file, so that the
/// next line starts on a line of its own.
fn drop_torn_tail(log: &File, path: &Path) -> io::Result<()> {
    let bytes = crate::files::read_capped(path, MAX_SESSION_BYTES, "an answers file").map_err(|e| at(path, e))?;
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if whole < bytes.len() {
        log.set_len(whole as u64).map_err(|e| at(path, e))?;
    }
    Ok(())
}

impl ParticipantSession {
    /// Opens (or begins) `participant`'s session in study directory `dir`,
    /// refusing when another run holds it. `time` (RFC 3339) is logged.
    pub fn open(dir: &Path, protocol: Protocol, participant: &str, time: &str) -> io::Result<ParticipantSession> {
        let number = check_participant(participant).map_err(|m| io::Error::new(io::ErrorKind::InvalidInput, m))?;
        prepare_dir(dir, &protocol)?;
        let pdir = dir.join(participant);
        std::fs::create_dir_all(&pdir).map_err(|e| at(&pdir, e))?;
        let lock_path = pdir.join(LOCK_FILE);
        if let Ok(meta) = std::fs::metadata(&lock_path)
            && !meta.is_file()
        {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("{}: is not a regular file", lock_path.display())));
        }
        let lock = OpenOptions::new().create(true).truncate(false).write(true).open(&lock_path).map_err(|e| at(&lock_path, e))?;
        if lock.try_lock().is_err() {
            return Err(io::Error::new(
                io::ErrorKind::WouldBlock,
                format!("participant {participant} is already running in {} (another `study run` holds its lock)", dir.display()),
            ));
        }
        let log_path = pdir.join(SESSION_FILE);
        let progress = Progress::read(&log_path)?;
        let log = OpenOptions::new().create(true).append(true).open(&log_path).map_err(|e| at(&log_path, e))?;
        drop_torn_tail(&log, &log_path)?;
        let trials = schedule(&protocol, number);
        let mut s = ParticipantSession { protocol, participant: participant.into(), number, trials, dir: pdir, log, progress, lock };
        if !s.progress.started {
            let r = LogRecord::Start {
                study: s.protocol.name.clone(),
                version: s.protocol.version.clone(),
                participant: participant.into(),
                time: time.into(),
            };
            s.append(r)?;
        }
        Ok(s)
    }

    /// The participant's directory (episodes go there).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn progress(&self) -> &Progress {
        &self.progress
    }

    fn append(&mut self, r: LogRecord) -> io::Result<()> {
        let mut line = serde_json::to_string(&r).map_err(io::Error::other)?;
        line.push('\n');
        let path = self.dir.join(SESSION_FILE);
        self.log.write_all(line.as_bytes()).and_then(|()| self.log.sync_data()).map_err(|e| at(&path, e))?;
        self.progress.apply(&r);
        Ok(())
    }

    /// Whether anything beyond the start was done in an earlier run.
    pub fn is_resumed(&self) -> bool {
        self.progress.practice_done || !self.progress.episodes.is_empty()
    }

    /// Where the session goes on, from the answers file alone.
    pub fn next(&self) -> Next {
        next_step(&self.protocol, &self.trials, &self.progress)
    }

    /// What a resumed session says before it goes on.
    pub fn resume_note(&self) -> String {
        resume_note(&self.trials, &self.next())
    }

    /// Logs the resume; call once after [`ParticipantSession::open`] when
    /// [`ParticipantSession::is_resumed`].
    pub fn log_resume(&mut self, time: &str) -> io::Result<()> {
        let at = self.resume_note();
        self.append(LogRecord::Resume { time: time.into(), at })
    }

    /// The header of trial `i`'s episode, played by `human` and starting
    /// at `time`: the condition's model and parameters, the trial's seed,
    /// the study's fields, and the level by its study name (no path).
    pub fn trial_header(&self, i: usize, human: HumanSpec, time: &str) -> Header {
        let t = self.trials[i];
        let c = &self.protocol.conditions[t.condition];
        let level = &self.protocol.levels[t.level];
        let seed = trial_seed(self.protocol.seed, self.number, t.trial);
        let mut h = Header::new(&level.level, Some(level.name.clone()), c.model, c.params.clone(), human, seed, time.into());
        h.study = Some(Box::new(self.tag(c.label.clone(), Some(t.trial))));
        h
    }

    /// The header of practice level `i` (with the practice partner; no trial number).
    pub fn practice_header(&self, i: usize, time: &str) -> Header {
        let level = &self.protocol.practice[i];
        let seed = trial_seed(self.protocol.seed, self.number, 0);
        let mut h = Header::new(
            &level.level,
            Some(level.name.clone()),
            self.protocol.practice_model,
            ModelParams::default(),
            HumanSpec::Person,
            seed,
            time.into(),
        );
        h.study = Some(Box::new(self.tag(PRACTICE.into(), None)));
        h
    }

    fn tag(&self, condition: String, trial: Option<u32>) -> StudyTag {
        StudyTag {
            study: self.protocol.name.clone(),
            study_version: self.protocol.version.clone(),
            participant: self.participant.clone(),
            condition,
            trial,
        }
    }

    pub fn practice_done(&mut self, time: &str) -> io::Result<()> {
        self.append(LogRecord::PracticeDone { time: time.into() })
    }

    /// Begins trial `i`: marks an earlier interrupted episode of it torn,
    /// logs the start and returns the path of the new episode file
    /// (`trial-03.jsonl`, then `trial-03-2.jsonl`, ...).
    pub fn begin_trial(&mut self, i: usize, time: &str) -> io::Result<PathBuf> {
        let trial = self.trials[i].trial;
        if let Some((file, false)) = self.progress.episodes.get(&trial).cloned()
            && !self.progress.torn.contains(&file)
        {
            self.append(LogRecord::Torn { trial, file })?;
        }
        let mut n = 1;
        let name = loop {
            let name = if n == 1 { format!("trial-{trial:02}.jsonl") } else { format!("trial-{trial:02}-{n}.jsonl") };
            if !self.progress.begun.contains(&name) && !self.dir.join(&name).exists() {
                break name;
            }
            n += 1;
        };
        self.append(LogRecord::TrialStart { trial, file: name.clone(), time: time.into() })?;
        Ok(self.dir.join(name))
    }

    /// Logs that trial `i`'s episode ended with `outcome`; a quit episode is
    /// interrupted instead (played again on resume).
    pub fn end_trial(&mut self, i: usize, outcome: Outcome, time: &str) -> io::Result<()> {
        let trial = self.trials[i].trial;
        let Some((file, _)) = self.progress.episodes.get(&trial).cloned() else {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("trial {trial} was never begun")));
        };
        if outcome == Outcome::Quit {
            return self.append(LogRecord::Torn { trial, file });
        }
        self.append(LogRecord::TrialEnd { trial, file, time: time.into() })
    }

    /// Records a rating (`trial` an index, `None` at the end of the session).
    pub fn answer(&mut self, trial: Option<usize>, id: &str, value: i64, time: &str) -> io::Result<()> {
        let trial = trial.map(|i| self.trials[i].trial);
        self.append(LogRecord::Answer { trial, id: id.into(), value, time: time.into() })
    }

    pub fn free_text(&mut self, text: &str, time: &str) -> io::Result<()> {
        let id = self.protocol.free_text.as_ref().map_or_else(|| "comments".into(), |f| f.id.clone());
        self.append(LogRecord::Text { id, text: text.into(), time: time.into() })
    }

    pub fn finish(&mut self, time: &str) -> io::Result<()> {
        if !self.progress.finished {
            self.append(LogRecord::Finished { time: time.into() })?;
        }
        Ok(())
    }

    /// An episode begun but not ended whose file is in fact complete (the
    /// process died between its footer and the log line) is ended now, so
    /// that the trial is not played twice.
    pub fn recover(&mut self, time: &str) -> io::Result<()> {
        let open: Vec<(usize, String)> = self
            .trials
            .iter()
            .enumerate()
            .filter_map(|(i, t)| match self.progress.episodes.get(&t.trial) {
                Some((f, false)) if !self.progress.torn.contains(f) => Some((i, f.clone())),
                _ => None,
            })
            .collect();
        for (i, file) in open {
            if let Ok(ep) = episode::load(&self.dir.join(&file))
                && let Some(outcome) = ep.outcome().filter(|o| *o != Outcome::Quit)
            {
                self.end_trial(i, outcome, time)?;
            }
        }
        Ok(())
    }
}
