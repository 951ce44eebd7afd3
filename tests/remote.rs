//! The app loop is generic over its screen and its events: the same app,
//! driven by `tui::drive` into a `RemoteBackend` (ANSI to a sink, as
//! `cobot serve` sends to a browser) with events from a channel, draws what
//! the TestBackend draws, follows keys and resizes, and stops on `Wake::Stop`.
#![cfg(feature = "tui")]

use std::num::NonZeroU16;
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

use cobot::ai::ModelKind;
use cobot::shipped;
use cobot::tui::remote::{RemoteBackend, RemoteSize};
use cobot::tui::robot::registry_factory;
use cobot::tui::{App, Events, LevelEntry, Pace, Settings, Theme, Wake, drive};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

fn app() -> App {
    let levels = ["01-first-salad", "02-thesis-example"]
        .iter()
        .map(|stem| {
            let s = shipped::find(stem).expect("a shipped level");
            LevelEntry::new(&shipped::load(s).expect("loads"), Some(format!("levels/{}", s.file)))
        })
        .collect();
    let settings = Settings { theme: Theme::from_env(false), pace: Pace::TurnBased, episodes: None, seed: 3 };
    App::new(levels, ModelKind::Joint, settings, registry_factory())
}

fn key(code: KeyCode) -> Wake {
    Wake::Key(KeyEvent::new(code, KeyModifiers::NONE))
}

/// Feeds every frame that comes within `wait` into the emulator.
fn take_frames(frames: &Receiver<Vec<u8>>, screen: &mut vt100::Parser, wait: Duration) -> usize {
    let mut n = 0;
    while let Ok(f) = frames.recv_timeout(wait) {
        screen.process(&f);
        n += 1;
    }
    n
}

fn nz(n: u16) -> NonZeroU16 {
    NonZeroU16::new(n).expect("a size")
}

fn rows(screen: &vt100::Parser) -> Vec<String> {
    screen.screen().rows(0, screen.screen().size().1.get()).map(|r| r.trim_end().to_string()).collect()
}

fn test_backend_rows(app: &App, w: u16, h: u16) -> Vec<String> {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    let buf = t.backend().buffer();
    (0..h).map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>().trim_end().to_string()).collect()
}

#[test]
fn the_same_screens_draw_into_a_remote_backend_and_follow_its_events() {
    let (w, h) = (100, 32);
    let size = RemoteSize::new(w, h);
    let (frame_tx, frames) = channel::<Vec<u8>>();
    let events = Events::default();
    let input = events.sender();
    let backend_size = size.clone();
    let runner = std::thread::spawn(move || {
        let backend = RemoteBackend::new(backend_size, move |bytes| frame_tx.send(bytes).map_err(std::io::Error::other));
        let mut terminal = Terminal::new(backend).unwrap();
        let mut app = app();
        drive(&mut terminal, &mut app, events).map(|()| app.should_quit())
    });
    let mut screen = vt100::Parser::new(nz(h), nz(w), 0);
    let wait = Duration::from_millis(300);
    assert!(take_frames(&frames, &mut screen, wait) >= 1, "the first frame is sent");
    // The picker, cell for cell what the TestBackend draws.
    assert_eq!(rows(&screen), test_backend_rows(&app(), w, h));

    // A key moves the picker's cursor in both.
    input.send(key(KeyCode::Down)).unwrap();
    take_frames(&frames, &mut screen, wait);
    let mut local = app();
    local.handle_key(&KeyEvent::new(KeyCode::Down, KeyModifiers::NONE));
    assert_eq!(rows(&screen), test_backend_rows(&local, w, h));

    // The far side is resized: the next frame is drawn at its new size.
    let (w2, h2) = (120, 40);
    size.set(w2, h2);
    screen.set_size(nz(h2), nz(w2));
    input.send(Wake::Redraw).unwrap();
    take_frames(&frames, &mut screen, wait);
    assert_eq!(rows(&screen), test_backend_rows(&local, w2, h2));

    // Too small: the screens say so, as in the terminal.
    size.set(30, 10);
    screen.set_size(nz(10), nz(30));
    input.send(Wake::Redraw).unwrap();
    take_frames(&frames, &mut screen, wait);
    assert!(screen.screen().contents().contains("too small"), "{}", screen.screen().contents());

    // A Stop ends the loop without the app quitting by itself.
    input.send(Wake::Stop).unwrap();
    assert!(!runner.join().unwrap().unwrap(), "the app did not quit by itself");
}
