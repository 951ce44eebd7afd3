//! What every screen does, as in ratatui's demo2 and oxidris: a screen takes
//! keys, may tick, says how much room it needs and draws itself. The app
//! keeps a stack of screens (an overlay such as the help sits on top of the
//! screen it covers) and applies the [`Transition`] a screen asks for, so a
//! new screen is its own module plus one line in `screens/mod.rs`.

use std::time::Duration;

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::Rect;

use super::app::Shared;
use super::game::Game;
use super::screens::replay::Replay;

/// What the app does after a screen has handled something.
pub enum Transition {
    Stay,
    /// Open a screen over this one (it comes back on `Pop`).
    Push(Box<dyn Screen>),
    /// Go to another screen; this one is left.
    Replace(Box<dyn Screen>),
    /// Close this screen, back to the one under it.
    Pop,
    Quit,
}

pub trait Screen {
    /// One key press (Ctrl-C is the app's: it quits from every screen).
    fn key(&mut self, ev: &KeyEvent, app: &mut Shared) -> Transition;

    /// How often [`Screen::tick`] wants to be called, if at all.
    fn tick_period(&self, _app: &Shared) -> Option<Duration> {
        None
    }
    fn tick(&mut self, _app: &mut Shared) -> Transition {
        Transition::Stay
    }
    /// Something outside the screen changed: the robot has answered, or the
    /// screen is on top again.
    fn wake(&mut self, _app: &mut Shared) -> Transition {
        Transition::Stay
    }

    /// The smallest terminal (columns, rows) it fits in, footer included.
    fn size(&self, app: &Shared) -> (u16, u16);
    /// Draws the screen above the footer.
    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer);
    /// The footer's key hints, from the screen's key table.
    fn hints(&self, app: &Shared) -> Vec<(&'static str, &'static str)>;
    /// Drawn over the screen under it (which is drawn first).
    fn overlay(&self) -> bool {
        false
    }
    /// The screen is left for good (the app quits, or it is replaced):
    /// close what must be closed, e.g. write the episode's footer.
    fn leave(&mut self) {}

    /// The game this screen shows, if it shows one.
    fn game(&self) -> Option<&Game> {
        None
    }
    fn game_mut(&mut self) -> Option<&mut Game> {
        None
    }
    fn replay(&self) -> Option<&Replay> {
        None
    }
    /// The help overlay answers true.
    fn is_help(&self) -> bool {
        false
    }
}
