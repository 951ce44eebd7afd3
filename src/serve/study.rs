//! A study through the browser: each visitor is a participant and gets the
//! session of `cobot study run` (the same [`ParticipantSession`] and study
//! screen), resumed where it stopped after a closed tab, a lost connection
//! or a restart of the server.
//!
//! The participant is `?participant=P07` (checked as `study run
//! --participant` checks it), or `?PROLIFIC_PID=…`, or nobody: then the
//! server assigns the next `W<n>`. A Prolific id is kept with the
//! participant it was given in `web-participants.csv`, so the same link
//! finds the same session; with `--token-secret` every link must carry the
//! HMAC of its id (`&token=`), and none is assigned.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use time::OffsetDateTime;
use time::format_description::well_known::Rfc3339;

use crate::ai::ModelKind;
use crate::study::design::{check_participant, participant_number};
use crate::study::participant::SESSION_FILE;
use crate::study::{ParticipantSession, Progress, Protocol};
use crate::tui::study::StudyScreen;
use crate::tui::{App, Pace, Settings, Theme};

use super::{Admission, Control, Mode};

/// Prolific's ids, and the participants they were given.
pub const ID_BOOK: &str = "web-participants.csv";

/// How long a new connection waits for the participant's previous session
/// (another tab, a dropped connection) to let go of its lock.
const TAKE_OVER: Duration = Duration::from_secs(10);

fn now() -> String {
    OffsetDateTime::now_utc().format(&Rfc3339).unwrap_or_default()
}

/// An id from a recruiting platform: 1 to 64 letters and digits.
fn check_external(id: &str) -> Result<(), String> {
    if (1..=64).contains(&id.len()) && id.bytes().all(|b| b.is_ascii_alphanumeric()) {
        Ok(())
    } else {
        Err("This link's PROLIFIC_PID is not a valid id (1 to 64 letters and digits). Please use the link you were given.".into())
    }
}

pub struct WebStudy {
    protocol: Protocol,
    dir: PathBuf,
    secret: Option<Vec<u8>>,
    /// Held while an id is looked up or assigned, so two visitors never get one participant.
    book: Mutex<()>,
}

impl WebStudy {
    /// Checks that `dir` is (or can be made) `protocol`'s study directory.
    pub fn new(protocol: Protocol, dir: PathBuf, secret: Option<Vec<u8>>) -> std::io::Result<WebStudy> {
        crate::study::participant::prepare_dir(&dir, &protocol)?;
        Ok(WebStudy { protocol, dir, secret, book: Mutex::new(()) })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The participant of an external id: the one it was given, else the next free `W<n>`.
    fn participant_of(&self, external: Option<&str>, query: &HashMap<String, String>) -> Result<String, String> {
        let _held = self.book.lock().unwrap_or_else(|e| e.into_inner());
        let path = self.dir.join(ID_BOOK);
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        if let Some(ext) = external
            && let Some(p) = text.lines().filter_map(|l| l.split_once(',')).find(|(e, _)| *e == ext).map(|(_, rest)| rest)
        {
            return Ok(p.split(',').next().unwrap_or_default().to_string());
        }
        // Past every participant seen so far, in the book or the directory.
        let taken = std::fs::read_dir(&self.dir)
            .map_err(|e| e.to_string())?
            .filter_map(|e| e.ok().and_then(|e| e.file_name().to_str().map(String::from)))
            .chain(text.lines().filter_map(|l| l.split(',').nth(1).map(String::from)))
            .filter(|name| name.starts_with('W'))
            .filter_map(|name| participant_number(&name))
            .max()
            .unwrap_or(0);
        let id = format!("W{:03}", taken + 1);
        // Prolific adds these two; kept (validated) for the researcher.
        let extra = |k: &str| query.get(k).filter(|v| check_external(v).is_ok()).cloned().unwrap_or_default();
        let line = format!("{},{id},{},{},{}\n", external.unwrap_or(""), extra("STUDY_ID"), extra("SESSION_ID"), now());
        let mut f = std::fs::OpenOptions::new().create(true).append(true).open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        if text.is_empty() {
            f.write_all(b"external_id,participant,study_id,session_id,first_seen\n").map_err(|e| e.to_string())?;
        }
        f.write_all(line.as_bytes()).and_then(|()| f.sync_data()).map_err(|e| e.to_string())?;
        // The new participant's directory, so the next visitor counts it.
        std::fs::create_dir_all(self.dir.join(&id)).map_err(|e| e.to_string())?;
        Ok(id)
    }

    fn finished(&self, participant: &str) -> bool {
        Progress::read(&self.dir.join(participant).join(SESSION_FILE)).is_ok_and(|p| p.finished)
    }

    /// The last words of a complete session: the code, and the way back.
    fn complete(&self) -> Vec<Control> {
        let text = match &self.protocol.completion_code {
            Some(code) => format!("Your session is complete. Thank you! Your completion code is {code}."),
            None => "Your session is complete. Thank you!".into(),
        };
        let mut out = vec![Control::End { text }];
        out.extend(self.protocol.completion_url.clone().map(|url| Control::Redirect { url }));
        out
    }
}

impl Mode for WebStudy {
    fn admit(&self, query: &HashMap<String, String>) -> Result<Admission, String> {
        let given = query.get("participant").map(String::as_str);
        let external = query.get("PROLIFIC_PID").map(String::as_str).filter(|_| given.is_none());
        if let Some(id) = given {
            check_participant(id).map_err(|_| "This link's participant id is not valid. Please use the link you were given.")?;
        }
        if let Some(id) = external {
            check_external(id)?;
        }
        if let Some(secret) = &self.secret {
            let signed = given.or(external).ok_or("This study needs the personal link you were given.")?;
            let token = query.get("token").map_or("", String::as_str);
            if !super::token::verify(secret, signed, token) {
                return Err("This link is not valid. Please use the link you were given.".into());
            }
        }
        let (participant, hello) = match given {
            Some(id) => (id.to_string(), Vec::new()),
            None => {
                let id = self.participant_of(external, query)?;
                // Kept by the page when its address does not say who it is.
                let hello = if external.is_none() { vec![Control::Participant { id: id.clone() }] } else { Vec::new() };
                (id, hello)
            }
        };
        let done = self.finished(&participant).then(|| self.complete());
        Ok(Admission { key: Some(participant), hello, done })
    }

    fn open(&self, admission: &Admission) -> Result<App, String> {
        let participant = admission.key.as_deref().ok_or("no participant")?;
        let started = Instant::now();
        let mut session = loop {
            match ParticipantSession::open(&self.dir, self.protocol.clone(), participant, &now()) {
                Ok(s) => break s,
                // The previous connection's session is still closing.
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock && started.elapsed() < TAKE_OVER => {
                    std::thread::sleep(Duration::from_millis(50));
                }
                Err(e) => {
                    tracing::error!(participant, "opening the session: {e}");
                    return Err("Your session cannot be opened now. Please try again in a minute.".into());
                }
            }
        };
        session.recover(&now()).map_err(|e| e.to_string())?;
        let note = if session.is_resumed() {
            session.log_resume(&now()).map_err(|e| e.to_string())?;
            Some(session.resume_note())
        } else {
            None
        };
        tracing::info!(participant, resumed = note.is_some(), "a participant's session starts");
        let settings = Settings { theme: Theme::from_env(false), pace: Pace::TurnBased, episodes: None, seed: 0 };
        let screen = Box::new(StudyScreen::new(session, note));
        Ok(App::with_screen(Vec::new(), ModelKind::Joint, settings, crate::tui::robot::registry_factory(), screen))
    }

    fn ended(&self, admission: &Admission) -> Vec<Control> {
        match admission.key.as_deref() {
            Some(p) if self.finished(p) => self.complete(),
            _ => vec![Control::End {
                text: "Your session stopped before its end. Open the same link again to go on where you stopped.".into(),
            }],
        }
    }
}
