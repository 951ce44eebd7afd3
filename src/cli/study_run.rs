//! `cobot study run`: one participant's session in the terminal.

use std::path::{Path, PathBuf};

use cobot::ai::ModelKind;
use cobot::study::{ParticipantSession, Progress, Protocol};
use cobot::tui::study::StudyScreen;
use cobot::tui::{App, Pace, Settings, Theme};

use super::{CliError, CliResult};

/// Run one participant's session: the instructions, practice, the trials
/// in this participant's counterbalanced order (blinded: the partner is
/// shown only by its label), questions after each trial, end-of-session
/// questions. Every answer is written as it is given; run it again with
/// the same participant to resume where it stopped.
///
/// Example: cobot study run assets/study-example.toml --participant P01 --dir study-data
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The protocol file (format in assets/STUDY.md).
    pub protocol: PathBuf,
    /// The participant's pseudonymous id, ending in their number (e.g. P07);
    /// the number picks their order of conditions.
    #[arg(long)]
    pub participant: String,
    /// The study directory (answers and episodes) [default: study-<name> in
    /// the current directory].
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
    /// Only ASCII characters on screen.
    #[arg(long)]
    pub ascii: bool,
}

/// The default study directory: `study-<name>` with the name made file-safe.
pub(super) fn default_dir(p: &Protocol) -> PathBuf {
    let slug: String = p.name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    let slug: Vec<&str> = slug.split('-').filter(|s| !s.is_empty()).collect();
    PathBuf::from(format!("study-{}", slug.join("-")))
}

fn now() -> String {
    time::OffsetDateTime::now_utc().format(&time::format_description::well_known::Rfc3339).unwrap_or_default()
}

/// Refuses a participant whose session is complete: most likely a mistyped
/// id, and the next participant must not meet a thank-you page.
fn refuse_finished(dir: &Path, participant: &str) -> CliResult {
    cobot::study::design::check_participant(participant).map_err(CliError::Input)?;
    let file = dir.join(participant).join(cobot::study::participant::SESSION_FILE);
    if Progress::read(&file).is_ok_and(|p| p.finished) {
        return Err(CliError::Input(format!(
            "{participant}'s session in {} is already complete: nothing to run (each participant needs an id of their own)",
            dir.display()
        )));
    }
    Ok(())
}

pub fn run(args: Args) -> CliResult {
    let protocol = Protocol::load(&args.protocol)?;
    let dir = args.dir.clone().unwrap_or_else(|| default_dir(&protocol));
    refuse_finished(&dir, &args.participant)?;
    // Before the session is opened, so a run with no terminal logs no resume.
    super::terminal::need_terminal("study run", "run it in the participant's terminal (`cobot study report DIR` needs none)")?;
    let mut session = ParticipantSession::open(&dir, protocol, &args.participant, &now()).map_err(|e| match e.kind() {
        std::io::ErrorKind::InvalidInput | std::io::ErrorKind::WouldBlock => CliError::Input(e.to_string()),
        _ => CliError::Other(e.to_string()),
    })?;
    session.recover(&now())?;
    let note = if session.is_resumed() {
        session.log_resume(&now())?;
        Some(session.resume_note())
    } else {
        None
    };
    if let Some(n) = &note {
        eprintln!("{}: {n}", args.participant);
    }
    super::terminal::start_logging(None)?;
    let settings = Settings { theme: Theme::from_env(args.ascii), pace: Pace::TurnBased, episodes: None, seed: 0 };
    let session_file = session.dir().join(cobot::study::participant::SESSION_FILE);
    let (protocol, trials) = (session.protocol.clone(), session.trials.clone());
    let screen = StudyScreen::new(session, note);
    let failure = screen.failure();
    let app = App::with_screen(Vec::new(), ModelKind::Joint, settings, cobot::tui::robot::registry_factory(), Box::new(screen));
    cobot::tui::run(app, None).map_err(|e| CliError::Other(format!("{e:#}")))?;
    // Said to the researcher, who may not have seen the session stop (Ctrl-C, SIGTERM, a full disk).
    let progress = Progress::read(&session_file);
    if progress.as_ref().is_ok_and(|p| p.finished) {
        eprintln!("{}'s session is complete; answers and episodes are in {}", args.participant, dir.display());
        return Ok(());
    }
    let at = match &progress {
        Ok(p) => {
            let next = cobot::study::participant::next_step(&protocol, &trials, p);
            cobot::study::participant::resume_note(&trials, &next).replacen("resuming", "it will resume", 1)
        }
        Err(e) => format!("its answers file cannot be read: {e}"),
    };
    let why = failure.lock().ok().and_then(|f| f.clone()).map_or(String::new(), |e| format!(": {e}"));
    Err(CliError::Other(format!(
        "{}'s session stopped before its end{why}. Run the same command again to resume it ({at}; answers and episodes so far are in {})",
        args.participant,
        dir.display()
    )))
}
