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

/// Turns SIGTERM and SIGHUP into a [`Wake::Stop`]: without this the
/// process dies at once, leaving the terminal raw, in the alternate screen
/// with the cursor hidden, and the episode without its footer.
#[cfg(unix)]
fn forward_signals(tx: std::sync::mpsc::Sender<Wake>) -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGTERM, SIGHUP])?;
    std::thread::Builder::new().name("cobot-signals".into()).spawn(move || {
        if let Some(sig) = signals.forever().next() {
            tracing::info!(signal = sig, "stopped by a signal");
            let _ = tx.send(Wake::Stop);
        }
    })?;
    Ok(())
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
