//! What the commands that take the terminal share: the log file and the
//! replay screen (feature `tui`).

use std::path::Path;

use cobot::episode::Episode;
use cobot::tui::{Replay, Theme};

use super::{CliError, CliResult};

/// Sends the log to `log`, or to the default log file: the terminal belongs
/// to the screen.
/// The screen commands' first check: stdin and stdout are a terminal, else
/// a one-line error that says so (and `hint`), before anything is written.
pub fn need_terminal(command: &str, hint: &str) -> CliResult {
    use std::io::IsTerminal;
    if std::io::stdin().is_terminal() && std::io::stdout().is_terminal() {
        return Ok(());
    }
    Err(CliError::Input(format!("{command} needs a terminal; {hint}")))
}

pub fn start_logging(log: Option<&Path>) -> CliResult {
    let path = match log {
        Some(p) => p.to_path_buf(),
        None => match cobot::tui::default_log_path() {
            Some(p) => p,
            None => return Ok(()),
        },
    };
    cobot::tui::init_logging(&path)
        .map_err(|e| CliError::Input(format!("cannot write the log file {}: {e}; give --log FILE elsewhere", path.display())))
}

/// The replay screen of a loaded episode: the hook of `cobot replay FILE`.
pub fn replay_screen(episode: &Episode, ascii: bool, limits: cobot::solver::SolveLimits) -> CliResult {
    start_logging(None)?;
    cobot::tui::run_replay(Replay::from_episode(episode, limits), Theme::from_env(ascii)).map_err(|e| CliError::Other(format!("{e:#}")))
}
