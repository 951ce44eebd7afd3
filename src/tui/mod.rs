//! The terminal game (feature `tui`): a level picker, the play screen with
//! an AI partner, help, the end screen, and the replay screen, each a
//! [`Screen`] in `screens/`.
//!
//! The core never imports this module. The terminal is taken with
//! `ratatui::try_init` and given back with `ratatui::restore` on quit, on
//! error and on panic; logs go to a file, never to the screen.

pub mod app;
pub mod bench;
pub mod board;
pub mod driver;
pub mod feedback;
pub mod game;
pub mod keys;
pub mod panel;
pub mod par;
pub mod remote;
pub mod robot;
pub mod screen;
pub mod screens;
pub mod study;
pub mod theme;
pub mod tutorial;
pub mod view;

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use ratatui::crossterm::event::{self, Event};

pub use app::{App, LevelEntry, Settings, Shared};
pub use driver::{Events, Wake, drive};
pub use game::{Game, Pace};
pub use screen::{Screen, Transition};
pub use screens::play::PlayOptions;
pub use screens::replay::{self as replay, Replay};
pub use theme::Theme;

/// The log file when `--log` is not given: `$XDG_STATE_HOME/cobot/cobot.log`
/// (by default `~/.local/state/cobot/cobot.log`).
pub fn default_log_path() -> Option<PathBuf> {
    let dirs = directories::ProjectDirs::from("", "", "cobot")?;
    let dir = dirs.state_dir().unwrap_or_else(|| dirs.data_local_dir());
    Some(dir.join("cobot.log"))
}

/// Whether the game runs for the first time for this user: no marker yet in
/// `$XDG_STATE_HOME/cobot/`. The marker is left, so the next run is not.
pub fn first_run() -> bool {
    let Some(dirs) = directories::ProjectDirs::from("", "", "cobot") else { return false };
    let dir = dirs.state_dir().unwrap_or_else(|| dirs.data_local_dir());
    let marker = dir.join("welcomed");
    if marker.exists() {
        return false;
    }
    // A marker that cannot be written only means the card shows again next time.
    let _ = std::fs::create_dir_all(dir).and_then(|()| std::fs::write(&marker, "the How to play card was shown\n"));
    true
}

/// Sends `tracing` output to `path` (appending), without colour codes, at
/// the levels of `RUST_LOG` (default `info`).
pub fn init_logging(path: &Path) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let file = std::fs::OpenOptions::new().create(true).append(true).open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    // A second call (tests) keeps the first subscriber.
    let _ = tracing_subscriber::fmt().with_writer(Mutex::new(file)).with_ansi(false).with_env_filter(filter).try_init();
    Ok(())
}

/// The signals that end the game as q does: the terminal is given back and
/// the episode gets its footer. Without this each would kill the process at
/// once, leaving the terminal raw, in the alternate screen with the cursor
/// hidden, and the episode without its footer. (Raw mode turns Ctrl-C and
/// Ctrl-\\ into keys; these come from `kill`, a closed terminal or a pipe.)
#[cfg(unix)]
pub const STOP_SIGNALS: [i32; 8] = {
    use signal_hook::consts::{SIGALRM, SIGHUP, SIGINT, SIGPIPE, SIGQUIT, SIGTERM, SIGUSR1, SIGUSR2};
    [SIGINT, SIGQUIT, SIGTERM, SIGHUP, SIGUSR1, SIGUSR2, SIGALRM, SIGPIPE]
};

/// Turns the [`STOP_SIGNALS`] into a [`Wake::Stop`], SIGTSTP (`kill -TSTP`;
/// Ctrl-Z is a key in raw mode) into [`Wake::Suspend`], and SIGCONT (after
/// a stop from outside) into [`Wake::Repaint`].
#[cfg(unix)]
fn forward_signals(tx: std::sync::mpsc::Sender<Wake>) -> std::io::Result<()> {
    use signal_hook::consts::{SIGCONT, SIGTSTP};
    let mut signals = signal_hook::iterator::Signals::new(STOP_SIGNALS.iter().copied().chain([SIGTSTP, SIGCONT]))?;
    std::thread::Builder::new().name("cobot-signals".into()).spawn(move || {
        for sig in signals.forever() {
            let wake = match sig {
                SIGTSTP => Wake::Suspend,
                SIGCONT => Wake::Repaint,
                _ => {
                    tracing::info!(signal = sig, "stopped by a signal");
                    Wake::Stop
                }
            };
            if tx.send(wake).is_err() {
                return;
            }
        }
    })?;
    Ok(())
}

/// Ctrl-Z as terminal programs do it: the terminal given back (cooked, the
/// main screen, the cursor shown), the process stopped until the shell's
/// `fg`, then the terminal taken again (the loop then draws the whole screen).
#[cfg(unix)]
fn suspend() {
    use ratatui::crossterm::{cursor, execute, terminal};
    tracing::info!("suspended");
    let _ = ratatui::try_restore();
    let _ = execute!(std::io::stdout(), cursor::Show);
    // SAFETY: raise(2) of a stop signal to this process; SIGSTOP cannot be caught, so
    // no handler of ours runs, and it returns once the process is continued.
    unsafe {
        libc::raise(libc::SIGSTOP);
    }
    tracing::info!("resumed");
    let _ = terminal::enable_raw_mode();
    let _ = execute!(std::io::stdout(), terminal::EnterAlternateScreen, cursor::Hide);
}

/// Ctrl-Z: suspend (Ctrl chords are never game keys).
fn is_suspend(k: &event::KeyEvent) -> bool {
    use event::{KeyCode, KeyEventKind, KeyModifiers};
    k.kind == KeyEventKind::Press && k.modifiers.contains(KeyModifiers::CONTROL) && k.code == KeyCode::Char('z')
}

/// Panics of the robot's thread are caught and shown in the panel: they
/// must neither give the terminal back nor print over the screen.
fn install_panic_hook() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let name = std::thread::current().name().map(str::to_string);
        if name.as_deref() == Some(robot::THREAD_NAME) {
            tracing::error!("the robot's model panicked: {info}");
        } else if name.as_deref() == Some(par::THREAD_NAME) {
            tracing::error!("the solve of par panicked: {info}");
        } else {
            previous(info);
        }
    }));
}

/// Plays the game in the terminal until the player quits; `start` opens
/// that level directly instead of the picker.
pub fn run(mut app: App, start: Option<usize>) -> color_eyre::Result<()> {
    // Installed once per process; a second call only fails.
    let _ = color_eyre::install();
    let mut terminal = ratatui::try_init()?;
    install_panic_hook();
    #[cfg(unix)]
    let events = Events::default().with_suspend(suspend);
    #[cfg(not(unix))]
    let events = Events::default();
    events.attach(&mut app);
    let tx = events.sender();
    #[cfg(unix)]
    forward_signals(tx.clone())?;
    if let Some(i) = start {
        app.start(i);
    }
    app.open_welcome();
    std::thread::Builder::new().name("cobot-input".into()).spawn(move || {
        loop {
            let wake = match event::read() {
                Ok(Event::Key(k)) if is_suspend(&k) => Wake::Suspend,
                Ok(Event::Key(k)) => Wake::Key(k),
                Ok(Event::Resize(..) | Event::FocusGained) => Wake::Redraw,
                Ok(_) => continue,
                Err(e) => {
                    tracing::error!("reading the terminal: {e}");
                    return;
                }
            };
            if tx.send(wake).is_err() {
                return;
            }
        }
    })?;
    let result = drive(&mut terminal, &mut app, events).map_err(color_eyre::Report::from);
    // The footers first: after a SIGHUP the terminal may be gone, and
    // giving it back can then fail.
    drop(app);
    if ratatui::try_restore().and_then(|()| terminal.show_cursor()).is_err() {
        // Nothing to give back; the terminal's Drop would report on a
        // stderr that is gone too, and panic.
        std::mem::forget(terminal);
    }
    result
}

/// Shows a replay until the player quits.
pub fn run_replay(replay: Replay, theme: Theme) -> color_eyre::Result<()> {
    run(App::replay(replay, theme), None)
}
