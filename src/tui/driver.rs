//! The app loop, the same for every place the game is shown: it draws the
//! screens into any ratatui [`Backend`] and takes its events from a channel
//! that anything may feed (the terminal's input thread, signals, the robot's
//! waker, or a browser's WebSocket in `cobot serve`). The screens and the
//! game core do not know which.

use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use ratatui::Terminal;
use ratatui::backend::Backend;
use ratatui::crossterm::event::KeyEvent;

use super::App;

/// What wakes the app loop.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Wake {
    Key(KeyEvent),
    /// The screen changed size (the backend reports the new one) or must be
    /// drawn again.
    Redraw,
    /// The robot has answered, or a par is known.
    Robot,
    /// Leave as on q (the episode is recorded as quit): a signal such as
    /// SIGTERM or SIGHUP in the terminal, a closed connection in the browser.
    Stop,
    /// Ctrl-Z or SIGTSTP: give the terminal back and stop until continued
    /// ([`Events::with_suspend`]); nothing where there is no terminal.
    Suspend,
    /// Draw every cell again: the screen may hold anything (after SIGCONT).
    Repaint,
}

/// The channel the app loop reads; clone [`Events::sender`] for each source.
pub struct Events {
    tx: Sender<Wake>,
    rx: Receiver<Wake>,
    /// What [`Wake::Suspend`] does; it returns once the program goes on.
    suspend: Option<fn()>,
}

impl Default for Events {
    fn default() -> Self {
        let (tx, rx) = channel();
        Events { tx, rx, suspend: None }
    }
}

impl Events {
    /// Suspends with `f` on [`Wake::Suspend`] (a real terminal's job control).
    pub fn with_suspend(mut self, f: fn()) -> Events {
        self.suspend = Some(f);
        self
    }

    pub fn sender(&self) -> Sender<Wake> {
        self.tx.clone()
    }

    /// Makes the robot's and the pars' answers wake the loop. [`drive`] does
    /// it too; call it first when a game is started before the loop runs,
    /// so that its robot has the waker.
    pub fn attach(&self, app: &mut App) {
        let robot_tx = Mutex::new(self.tx.clone());
        app.set_waker(Arc::new(move || {
            if let Ok(tx) = robot_tx.lock() {
                let _ = tx.send(Wake::Robot);
            }
        }));
    }
}

/// Runs `app` in `terminal` until it quits or a [`Wake::Stop`] comes. The
/// robot's and the pars' answers wake it through `events` too.
pub fn drive<B: Backend>(terminal: &mut Terminal<B>, app: &mut App, events: Events) -> Result<(), B::Error> {
    if app.shared().waker().is_none() {
        events.attach(app);
    }
    event_loop(terminal, app, &events.rx, events.suspend)
}

fn event_loop<B: Backend>(terminal: &mut Terminal<B>, app: &mut App, rx: &Receiver<Wake>, suspend: Option<fn()>) -> Result<(), B::Error> {
    let mut next_tick: Option<Instant> = None;
    loop {
        terminal.draw(|f| f.render_widget(&*app, f.area()))?;
        if app.should_quit() {
            return Ok(());
        }
        next_tick = match (app.tick_period(), next_tick) {
            (None, _) => None,
            (Some(p), None) => Some(Instant::now() + p),
            (Some(_), t) => t,
        };
        let first = match next_tick {
            None => match rx.recv() {
                Ok(w) => w,
                Err(_) => return Ok(()),
            },
            Some(at) => match rx.recv_timeout(at.saturating_duration_since(Instant::now())) {
                Ok(w) => w,
                Err(RecvTimeoutError::Timeout) => {
                    app.tick();
                    next_tick = app.tick_period().map(|p| Instant::now() + p);
                    continue;
                }
                Err(RecvTimeoutError::Disconnected) => return Ok(()),
            },
        };
        // Take everything that is waiting before the next frame.
        for wake in std::iter::once(first).chain(rx.try_iter()) {
            match wake {
                Wake::Key(k) => app.handle_key_sized(&k, terminal.size().map_or((0, 0), |s| (s.width, s.height))),
                Wake::Stop => return Ok(()),
                Wake::Robot => {
                    app.on_robot();
                }
                Wake::Redraw => terminal.autoresize()?,
                Wake::Suspend => {
                    if let Some(f) = suspend {
                        f();
                        terminal.autoresize()?;
                        repaint(terminal)?;
                    }
                }
                Wake::Repaint => repaint(terminal)?,
            }
            if app.should_quit() {
                break;
            }
        }
    }
}

/// Makes the next frame draw every cell: the screen is cleared and both
/// frames forgotten. Not `Terminal::clear`, which asks the terminal for its
/// cursor, an answer the input thread may read first.
fn repaint<B: Backend>(terminal: &mut Terminal<B>) -> Result<(), B::Error> {
    terminal.backend_mut().clear_region(ratatui::backend::ClearType::All)?;
    // Resets the frame last drawn, the one the next is compared with (the
    // buffer drawn into next is empty already).
    terminal.swap_buffers();
    Ok(())
}
