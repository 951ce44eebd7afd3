//! The speed benchmark of the screen: frames drawn into ratatui's
//! `TestBackend`, per AI model. It measures and reports; it asserts nothing.

use std::time::{Duration, Instant};

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use crate::agent::Context;
use crate::ai::ModelKind;
use crate::human::{HumanKind, HumanParams, SimHuman};
use crate::world::Action;

use super::app::{App, LevelEntry, Settings};
use super::game::Pace;
use super::robot::ModelFactory;
use super::theme::Theme;

/// Median and 99th percentile of a sample, in microseconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    pub median_us: f64,
    pub p99_us: f64,
}

impl Stats {
    pub fn of(samples: &mut [f64]) -> Stats {
        if samples.is_empty() {
            return Stats { median_us: 0.0, p99_us: 0.0 };
        }
        samples.sort_by(f64::total_cmp);
        let at = |q: f64| samples[((samples.len() - 1) as f64 * q).round() as usize];
        Stats { median_us: at(0.5), p99_us: at(0.99) }
    }
}

/// The figures of one model.
#[derive(Clone, Debug)]
pub struct BenchRow {
    pub model: ModelKind,
    pub keys: usize,
    /// Drawing one frame of the play screen.
    pub render: Stats,
    /// From a key press to the frame that shows the step it played (the
    /// robot's decision being computed before the key, as in the game).
    pub key_to_frame: Stats,
    /// The model's decision times, which the game hides behind the player's thinking.
    pub decision: Stats,
    /// Or why the model could not be measured.
    pub error: Option<String>,
}

/// The play screen's key for an action (what a scripted player presses).
pub fn key_of(a: Action) -> KeyEvent {
    let code = match a {
        Action::Up => KeyCode::Up,
        Action::Down => KeyCode::Down,
        Action::Left => KeyCode::Left,
        Action::Right => KeyCode::Right,
        Action::Wait => KeyCode::Char('.'),
        Action::Interact => KeyCode::Char(' '),
    };
    KeyEvent::new(code, KeyModifiers::NONE)
}

/// The key the benchmark's player presses: the library's `greedy`
/// simulated human (its own solo-optimal plan, cheap table lookups).
fn human_key(human: &mut dyn SimHuman, app: &App) -> Action {
    let Some(g) = app.game() else { return Action::Wait };
    let session = g.session();
    human.act(&Context { solver: g.solver(), states: session.states(), actions: session.actions() })
}

/// Plays `keys` key presses with each model on `entry` in a `size` terminal.
pub fn run(entry: &LevelEntry, models: &[ModelKind], factory: ModelFactory, keys: usize, size: (u16, u16)) -> Vec<BenchRow> {
    let mut rows = Vec::new();
    for &model in models {
        let settings = Settings { theme: Theme::default(), pace: Pace::TurnBased, episodes: None, seed: 1 };
        let mut app = App::new(vec![entry.clone()], model, settings, factory.clone());
        app.start(0);
        let mut human = HumanKind::Greedy.build(entry.solver.clone(), &HumanParams::default(), 1).expect("greedy is on the grid");
        let mut terminal = Terminal::new(TestBackend::new(size.0, size.1)).expect("a test terminal");
        let (mut render, mut k2f, mut decision) = (Vec::new(), Vec::new(), Vec::new());
        let mut error = None;
        let timeout = Duration::from_secs(30);
        let mut pressed = 0;
        while pressed < keys {
            let Some(g) = app.game_mut() else { break };
            if g.outcome().is_some() {
                decision.extend(g.steps().iter().map(|s| s.decision_us as f64));
                app.handle_key(&KeyEvent::new(KeyCode::Char('r'), KeyModifiers::NONE));
                continue;
            }
            if !g.wait_for_robot(timeout) {
                error = Some(format!("no decision within {} s", timeout.as_secs()));
                break;
            }
            if let super::game::RobotStatus::Failed(e) = g.status() {
                error = Some(e.clone());
                break;
            }
            let key = key_of(human_key(human.as_mut(), &app));
            let started = Instant::now();
            app.handle_key(&key);
            terminal.draw(|f| f.render_widget(&app, f.area())).expect("draws");
            k2f.push(started.elapsed().as_secs_f64() * 1e6);
            let started = Instant::now();
            terminal.draw(|f| f.render_widget(&app, f.area())).expect("draws");
            render.push(started.elapsed().as_secs_f64() * 1e6);
            pressed += 1;
        }
        if let Some(g) = app.game() {
            decision.extend(g.steps().iter().map(|s| s.decision_us as f64));
        }
        rows.push(BenchRow {
            model,
            keys: pressed,
            render: Stats::of(&mut render),
            key_to_frame: Stats::of(&mut k2f),
            decision: Stats::of(&mut decision),
            error,
        });
    }
    rows
}
