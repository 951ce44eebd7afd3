//! The app: what every screen shares (levels, the chosen model, settings)
//! and the stack of screens. Keys, ticks and the robot's answers go to the
//! top screen; the app applies the [`Transition`] it asks for and draws the
//! stack through `impl Widget for &App`.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::widgets::{Paragraph, Widget};

use crate::ai::{ModelKind, ModelParams};
use crate::level::Level;
use crate::solver::cache::ParCache;
use crate::solver::{Par, SolveLimits, Solver};

use super::game::{Game, Pace, RecordTo};
use super::keys;
use super::par::{ParCell, ParSource, ParWorker, SolveFn};
use super::robot::{ModelFactory, Waker};
use super::screen::{Screen, Transition};
use super::screens::play::{self, PlayOptions};
use super::screens::{picker::Picker, replay::Replay};
use super::theme::Theme;
use super::view::{self, render_too_small};

/// A level of the picker.
#[derive(Clone)]
pub struct LevelEntry {
    pub solver: Arc<Solver>,
    /// Par: T*, the joint optimum, or its bounds; filled in by the par
    /// thread ([`super::par`]) when the entry is made pending.
    pub par: ParCell,
    /// Its file (`levels/01-first-salad.toml` for a shipped one), for the episode header.
    pub path: Option<String>,
    /// The player's best C on it so far.
    pub best_c: Option<f64>,
}

impl LevelEntry {
    /// Solves the level's par at once, within the default limits (tests,
    /// benchmarks).
    pub fn new(level: &Level, path: Option<String>) -> LevelEntry {
        let solver = Arc::new(Solver::new(level));
        let par = ParCell::ready(super::par::solve_now(&solver, SolveLimits::default()), ParSource::Solved);
        LevelEntry { solver, par, path, best_c: None }
    }

    /// The level with its par still to find ([`App::solve_pars`]).
    pub fn pending(level: &Level, path: Option<String>) -> LevelEntry {
        LevelEntry { solver: Arc::new(Solver::new(level)), par: ParCell::pending(), path, best_c: None }
    }
    pub fn level(&self) -> &Level {
        self.solver.level()
    }
    /// Why the level cannot be scored ([`Level::too_few_steps`]), once T* is known.
    pub fn too_few_steps(&self) -> Option<String> {
        self.par.get().and_then(Par::exact).and_then(|t| self.level().too_few_steps(t))
    }
}

/// How the game is played.
#[derive(Clone, Debug)]
pub struct Settings {
    pub theme: Theme,
    pub pace: Pace,
    /// Where episodes are recorded; `None` records nothing.
    pub episodes: Option<PathBuf>,
    /// The seed of the first game; each new game takes the next.
    pub seed: u64,
}

/// What every screen reads and may change: the levels and the player's
/// choices on them.
pub struct Shared {
    pub levels: Vec<LevelEntry>,
    /// The level of the picker's cursor (and of the game being played).
    pub selected: usize,
    /// The AI model the next game starts with.
    pub model: ModelKind,
    pub settings: Settings,
    pub factory: ModelFactory,
    waker: Option<Arc<dyn Fn() + Send + Sync>>,
    games: u64,
    /// An error to show on the picker (e.g. the episode file could not be created).
    pub message: Option<String>,
    /// The panel shows the AI's values, timings and full belief (key `v`).
    pub details: bool,
    /// The models' parameters, as episode headers record them (those the
    /// factory builds with).
    pub model_params: ModelParams,
    /// The thread that finds the pending pars.
    pars: Option<ParWorker>,
}

impl Shared {
    pub fn theme(&self) -> &Theme {
        &self.settings.theme
    }

    /// The level `delta` places from the selected one, wrapping around.
    pub fn shift_level(&self, delta: isize) -> usize {
        let n = self.levels.len().max(1) as isize;
        (self.selected as isize + delta).rem_euclid(n) as usize
    }

    /// The model `delta` places from the chosen one in `ModelKind::PARTNERS`, wrapping around.
    pub fn next_model(&self, delta: isize) -> ModelKind {
        let n = ModelKind::PARTNERS.len() as isize;
        let i = ModelKind::PARTNERS.iter().position(|k| *k == self.model).unwrap_or(0) as isize;
        ModelKind::PARTNERS[((i + delta).rem_euclid(n)) as usize]
    }

    /// A new game on level `i` with the chosen model, recorded if the
    /// settings say so; each game takes the next seed.
    pub fn new_game(&mut self, i: usize) -> Result<Game, String> {
        let entry = self.levels.get(i).ok_or_else(|| format!("no level {}", i + 1))?;
        self.selected = i;
        if let Some(w) = &self.pars {
            w.prioritise(i);
        }
        let record = self.settings.episodes.as_ref().map(|dir| RecordTo {
            dir: dir.clone(),
            level_path: entry.path.clone(),
            model_params: self.model_params.clone(),
            seats: None,
        });
        let waker = self.waker();
        let seed = self.settings.seed.wrapping_add(self.games);
        self.games += 1;
        let game = Game::new(
            entry.solver.clone(),
            entry.par.clone(),
            self.model,
            self.factory.clone(),
            seed,
            self.settings.pace,
            record.as_ref(),
            waker,
        )?;
        tracing::info!(level = entry.level().name, model = self.model.name(), seed, "game starts");
        Ok(game)
    }

    /// What wakes the event loop when the robot of a game has answered.
    pub fn waker(&self) -> Option<Waker> {
        self.waker.clone().map(|w| Box::new(move || w()) as Waker)
    }

    /// Keeps the picker's best C on the selected level.
    pub fn note_score(&mut self, c: f64) {
        if let Some(entry) = self.levels.get_mut(self.selected) {
            entry.best_c = Some(entry.best_c.map_or(c, |b| b.max(c)));
        }
    }
}

pub struct App {
    shared: Shared,
    /// The screens, the one on top last; never empty.
    stack: Vec<Box<dyn Screen>>,
    quit: bool,
    /// The "How to play" card is still to be shown (a first run).
    welcome: bool,
}

impl App {
    /// The app on its level picker.
    pub fn new(levels: Vec<LevelEntry>, model: ModelKind, settings: Settings, factory: ModelFactory) -> App {
        let shared = Shared {
            levels,
            selected: 0,
            model,
            settings,
            factory,
            waker: None,
            games: 0,
            message: None,
            details: false,
            model_params: ModelParams::default(),
            pars: None,
        };
        App { shared, stack: vec![Box::new(Picker)], quit: false, welcome: false }
    }

    /// The app with these model parameters (e.g. `play --deadline-ms`): its
    /// models built with them, its episodes recording them.
    pub fn with_model_params(mut self, params: ModelParams) -> App {
        self.shared.factory = super::robot::registry_factory_with(params.clone());
        self.shared.model_params = params;
        self
    }

    /// The app on the replay screen of an episode.
    pub fn replay(replay: Replay, theme: Theme) -> App {
        let settings = Settings { theme, pace: Pace::TurnBased, episodes: None, seed: 0 };
        let mut app = App::new(Vec::new(), replay.first_model(), settings, super::robot::registry_factory());
        app.stack = vec![Box::new(replay)];
        app
    }

    /// The app on any screen (e.g. a study's).
    pub fn with_screen(
        levels: Vec<LevelEntry>,
        model: ModelKind,
        settings: Settings,
        factory: ModelFactory,
        screen: Box<dyn Screen>,
    ) -> App {
        let mut app = App::new(levels, model, settings, factory);
        app.stack = vec![screen];
        app
    }

    /// Shows the "How to play" card over the first screen (see [`App::open_welcome`]): a first run.
    pub fn with_welcome(mut self) -> App {
        self.welcome = true;
        self
    }

    /// Opens the welcome card over the screen on top, once, if it is due.
    pub fn open_welcome(&mut self) {
        if std::mem::take(&mut self.welcome) {
            let card = super::screens::help::Help::welcome(self.shared.theme());
            self.apply(Transition::Push(Box::new(card)));
        }
    }

    /// Called whenever the robot has answered or a par is known, to wake the event loop.
    pub fn set_waker(&mut self, waker: Arc<dyn Fn() + Send + Sync>) {
        if let Some(w) = &self.shared.pars {
            w.set_waker(waker.clone());
        }
        self.shared.waker = Some(waker);
    }

    /// Finds the pending pars of the levels on a worker thread, the
    /// selected level first, each by `solve` unless `cache` holds it.
    pub fn solve_pars(&mut self, solve: SolveFn, cache: Option<ParCache>) {
        let levels = self.shared.levels.iter().map(|e| (e.solver.clone(), e.par.clone())).collect();
        let worker = ParWorker::spawn(levels, self.shared.selected, solve, cache);
        if let Some(w) = &self.shared.waker {
            worker.set_waker(w.clone());
        }
        self.shared.pars = Some(worker);
    }

    pub fn shared(&self) -> &Shared {
        &self.shared
    }
    pub fn should_quit(&self) -> bool {
        self.quit
    }
    pub fn model(&self) -> ModelKind {
        self.shared.model
    }
    /// Moves the picker's cursor to level `i`.
    pub fn select(&mut self, i: usize) {
        if i < self.shared.levels.len() {
            self.shared.selected = i;
        }
    }
    pub fn selected(&self) -> usize {
        self.shared.selected
    }
    pub fn levels(&self) -> &[LevelEntry] {
        &self.shared.levels
    }
    /// An error to show on the picker (e.g. the episode file could not be created).
    pub fn message(&self) -> Option<&str> {
        self.shared.message.as_deref()
    }

    fn top(&self) -> &dyn Screen {
        self.stack.last().expect("the stack is never empty").as_ref()
    }
    fn top_mut(&mut self) -> &mut Box<dyn Screen> {
        self.stack.last_mut().expect("the stack is never empty")
    }
    fn on_top(&mut self, f: impl FnOnce(&mut dyn Screen, &mut Shared) -> Transition) -> Transition {
        let App { shared, stack, .. } = self;
        f(stack.last_mut().expect("the stack is never empty").as_mut(), shared)
    }

    pub fn help_open(&self) -> bool {
        self.top().is_help()
    }
    /// The game being played or just ended, under any overlay.
    pub fn game(&self) -> Option<&Game> {
        self.stack.iter().rev().find_map(|s| s.game())
    }
    pub fn game_mut(&mut self) -> Option<&mut Game> {
        self.stack.iter_mut().rev().find_map(|s| s.game_mut())
    }
    pub fn replay_screen(&self) -> Option<&Replay> {
        self.stack.iter().rev().find_map(|s| s.replay())
    }

    /// Starts level `i` with the current model, in place of every screen open.
    pub fn start(&mut self, i: usize) {
        self.start_with(i, PlayOptions::default());
    }

    /// [`App::start`] with play options, e.g. blinded for a study.
    pub fn start_with(&mut self, i: usize, options: PlayOptions) {
        if i >= self.shared.levels.len() {
            return;
        }
        let next = play::start_with(&mut self.shared, i, options);
        self.apply(Transition::Replace(next));
        while self.stack.len() > 1 {
            let mut s = self.stack.remove(0);
            s.leave();
        }
    }

    fn apply(&mut self, t: Transition) {
        match t {
            Transition::Stay => return,
            Transition::Push(s) => self.stack.push(s),
            Transition::Replace(s) => {
                self.top_mut().leave();
                *self.top_mut() = s;
            }
            Transition::Pop if self.stack.len() > 1 => {
                let mut s = self.stack.pop().expect("more than one screen");
                s.leave();
            }
            Transition::Pop => {}
            Transition::Quit => {
                for s in self.stack.iter_mut().rev() {
                    s.leave();
                }
                self.quit = true;
                return;
            }
        }
        // The new top may have missed a wake-up while it was covered.
        let next = self.on_top(|s, shared| s.wake(shared));
        self.apply(next);
    }

    /// One key press.
    pub fn handle_key(&mut self, ev: &KeyEvent) {
        if keys::is_interrupt(ev) {
            self.apply(Transition::Quit);
            return;
        }
        let t = self.on_top(|s, shared| s.key(ev, shared));
        self.apply(t);
    }

    /// One key press on a terminal of `size`. While the screens do not fit
    /// ("Terminal too small") nothing is played blind: only q, Esc and
    /// Ctrl-C act, and they quit.
    pub fn handle_key_sized(&mut self, ev: &KeyEvent, size: (u16, u16)) {
        let need = self.needed_size();
        if size.0 >= need.0 && size.1 >= need.1 {
            return self.handle_key(ev);
        }
        let quit = matches!(ev.code, KeyCode::Char('q') | KeyCode::Esc) && ev.kind == KeyEventKind::Press;
        if quit || keys::is_interrupt(ev) {
            self.apply(Transition::Quit);
        }
    }

    /// The robot answered: the top screen takes its decision.
    pub fn on_robot(&mut self) {
        let t = self.on_top(|s, shared| s.wake(shared));
        self.apply(t);
    }

    /// How often [`App::tick`] wants to be called, if at all.
    pub fn tick_period(&self) -> Option<Duration> {
        self.top().tick_period(&self.shared)
    }

    /// A realtime step, or the replay's next frame.
    pub fn tick(&mut self) {
        let t = self.on_top(|s, shared| s.tick(shared));
        self.apply(t);
    }

    /// The smallest terminal the current screens fit in.
    pub fn needed_size(&self) -> (u16, u16) {
        self.stack.iter().map(|s| s.size(&self.shared)).fold((0, 0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
    }
}

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let theme = self.shared.theme();
        let footer = view::footer_lines(&self.top().hints(&self.shared), theme, area.width);
        let footer_h = (footer.len() as u16).max(view::FOOTER_H);
        let need = self.needed_size();
        let need = (need.0, need.1 + footer_h - view::FOOTER_H);
        if area.width < need.0 || area.height < need.1 {
            render_too_small(need, theme, area, buf);
            return;
        }
        let [main, footer_area] = Layout::vertical([Constraint::Fill(1), Constraint::Length(footer_h)]).areas(area);
        // From the lowest screen that shows, up to the top.
        let base = self.stack.iter().rposition(|s| !s.overlay()).unwrap_or(0);
        for s in &self.stack[base..] {
            s.draw(&self.shared, main, buf);
        }
        Paragraph::new(footer).render(footer_area, buf);
    }
}
