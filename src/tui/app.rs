//! The game's state machine: level picker, play screen (with its end
//! screen), help, replay. Keys come in through the per-screen input enums;
//! the screen is drawn by `impl Widget for &App`.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

use crate::ai::ModelKind;
use crate::level::Level;
use crate::session::Outcome;
use crate::solver::Solver;

use super::game::{Game, Pace, RecordTo, RobotStatus};
use super::keys::{self, Binding, EndInput, HelpInput, PickerInput, PlayInput, ReplayInput};
use super::replay::Replay;
use super::robot::{ModelFactory, Waker};
use super::theme::Theme;
use super::view::{self, Scene, Thought, centered, render_footer, render_scene, render_too_small};

/// A level of the picker.
#[derive(Clone)]
pub struct LevelEntry {
    pub solver: Arc<Solver>,
    /// T*, the joint optimum.
    pub par: u32,
    /// Its file (`levels/01-first-salad.toml` for a shipped one), for the episode header.
    pub path: Option<String>,
    /// The player's best C on it so far.
    pub best_c: Option<f64>,
}

impl LevelEntry {
    /// Solves the level for its T*.
    pub fn new(level: &Level, path: Option<String>) -> LevelEntry {
        let solver = Arc::new(Solver::new(level));
        let par = solver.joint_optimum().cost();
        LevelEntry { solver, par, path, best_c: None }
    }
    pub fn level(&self) -> &Level {
        self.solver.level()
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

enum Screen {
    Picker,
    Play(Box<Game>),
    Replay(Box<Replay>),
}

pub struct App {
    levels: Vec<LevelEntry>,
    selected: usize,
    model: ModelKind,
    screen: Screen,
    help: bool,
    settings: Settings,
    factory: ModelFactory,
    waker: Option<Arc<dyn Fn() + Send + Sync>>,
    games: u64,
    message: Option<String>,
    quit: bool,
}

impl App {
    /// The app on its level picker.
    pub fn new(levels: Vec<LevelEntry>, model: ModelKind, settings: Settings, factory: ModelFactory) -> App {
        App {
            levels,
            selected: 0,
            model,
            screen: Screen::Picker,
            help: false,
            settings,
            factory,
            waker: None,
            games: 0,
            message: None,
            quit: false,
        }
    }

    /// The app on the replay screen of an episode.
    pub fn replay(replay: Replay, theme: Theme) -> App {
        let settings = Settings { theme, pace: Pace::TurnBased, episodes: None, seed: 0 };
        let mut app = App::new(Vec::new(), replay.first_model(), settings, super::robot::registry_factory());
        app.screen = Screen::Replay(Box::new(replay));
        app
    }

    /// Called whenever the robot has answered, to wake the event loop.
    pub fn set_waker(&mut self, waker: Arc<dyn Fn() + Send + Sync>) {
        self.waker = Some(waker);
    }

    pub fn should_quit(&self) -> bool {
        self.quit
    }
    pub fn model(&self) -> ModelKind {
        self.model
    }
    /// Moves the picker's cursor to level `i`.
    pub fn select(&mut self, i: usize) {
        if i < self.levels.len() {
            self.selected = i;
        }
    }
    pub fn selected(&self) -> usize {
        self.selected
    }
    pub fn levels(&self) -> &[LevelEntry] {
        &self.levels
    }
    pub fn help_open(&self) -> bool {
        self.help
    }
    pub fn game(&self) -> Option<&Game> {
        match &self.screen {
            Screen::Play(g) => Some(g),
            _ => None,
        }
    }
    pub fn game_mut(&mut self) -> Option<&mut Game> {
        match &mut self.screen {
            Screen::Play(g) => Some(g),
            _ => None,
        }
    }
    pub fn replay_screen(&self) -> Option<&Replay> {
        match &self.screen {
            Screen::Replay(r) => Some(r),
            _ => None,
        }
    }
    /// An error to show on the picker (e.g. the episode file could not be created).
    pub fn message(&self) -> Option<&str> {
        self.message.as_deref()
    }

    /// Starts level `i` with the current model.
    pub fn start(&mut self, i: usize) {
        if i >= self.levels.len() {
            return;
        }
        self.leave_game();
        self.selected = i;
        let entry = &self.levels[i];
        let record = self.settings.episodes.as_ref().map(|dir| RecordTo { dir: dir.clone(), level_path: entry.path.clone() });
        let waker: Option<Waker> = self.waker.clone().map(|w| Box::new(move || w()) as Waker);
        let seed = self.settings.seed.wrapping_add(self.games);
        self.games += 1;
        match Game::new(entry.solver.clone(), entry.par, self.model, self.factory.clone(), seed, self.settings.pace, record.as_ref(), waker)
        {
            Ok(game) => {
                tracing::info!(level = entry.level().name, model = self.model.name(), seed, "game starts");
                self.message = None;
                self.screen = Screen::Play(Box::new(game));
            }
            Err(e) => {
                tracing::error!("cannot start the game: {e}");
                self.message = Some(format!("cannot record the episode: {e}"));
                self.screen = Screen::Picker;
            }
        }
    }

    /// Ends the game in progress (it is recorded as quit if unfinished).
    fn leave_game(&mut self) {
        if let Screen::Play(g) = &mut self.screen {
            g.quit();
            if let (Some(Outcome::Success), Some(entry)) = (g.outcome(), self.levels.get_mut(self.selected)) {
                let c = entry.par as f64 / g.session().t().max(1) as f64;
                entry.best_c = Some(entry.best_c.map_or(c, |b| b.max(c)));
            }
        }
        self.screen = Screen::Picker;
    }

    fn choose_model(&mut self, kind: ModelKind) {
        self.model = kind;
        if let Some(g) = self.game_mut() {
            g.set_model(kind);
        }
    }

    fn model_at(i: usize) -> Option<ModelKind> {
        ModelKind::ALL.get(i).copied()
    }

    fn next_model(&self, delta: isize) -> ModelKind {
        let n = ModelKind::ALL.len() as isize;
        let i = ModelKind::ALL.iter().position(|k| *k == self.model).unwrap_or(0) as isize;
        ModelKind::ALL[((i + delta).rem_euclid(n)) as usize]
    }

    fn shift_level(&self, delta: isize) -> usize {
        let n = self.levels.len().max(1) as isize;
        (self.selected as isize + delta).rem_euclid(n) as usize
    }

    /// One key press.
    pub fn handle_key(&mut self, ev: &KeyEvent) {
        if keys::is_interrupt(ev) {
            self.leave_game();
            self.quit = true;
            return;
        }
        if self.help {
            if HelpInput::from_key_event(ev).is_some() {
                self.help = false;
            }
            return;
        }
        match &mut self.screen {
            Screen::Picker => self.picker_key(ev),
            Screen::Play(g) if g.outcome().is_some() => self.end_key(ev),
            Screen::Play(_) => {
                self.play_key(ev);
                self.note_end();
            }
            Screen::Replay(r) => match ReplayInput::from_key_event(ev) {
                Some(ReplayInput::Quit) => self.quit = true,
                Some(input) => r.input(input),
                None => {}
            },
        }
    }

    fn picker_key(&mut self, ev: &KeyEvent) {
        let Some(input) = PickerInput::from_key_event(ev) else { return };
        match input {
            PickerInput::Up => self.selected = self.shift_level(-1),
            PickerInput::Down => self.selected = self.shift_level(1),
            PickerInput::Play => self.start(self.selected),
            PickerInput::Model(i) => {
                if let Some(k) = Self::model_at(i) {
                    self.model = k;
                }
            }
            PickerInput::NextModel => self.model = self.next_model(1),
            PickerInput::PrevModel => self.model = self.next_model(-1),
            PickerInput::Help => self.help = true,
            PickerInput::Quit => self.quit = true,
        }
    }

    fn play_key(&mut self, ev: &KeyEvent) {
        let Some(input) = PlayInput::from_key_event(ev) else { return };
        match input {
            PlayInput::Act(a) => {
                if let Some(g) = self.game_mut() {
                    g.human_key(a);
                }
            }
            PlayInput::Model(i) => {
                if let Some(k) = Self::model_at(i) {
                    self.choose_model(k);
                }
            }
            PlayInput::NextModel => self.choose_model(self.next_model(1)),
            PlayInput::Restart => {
                if let Some(g) = self.game_mut() {
                    g.restart();
                }
            }
            PlayInput::NextLevel => self.start(self.shift_level(1)),
            PlayInput::PrevLevel => self.start(self.shift_level(-1)),
            PlayInput::Help => self.help = true,
            PlayInput::Quit => {
                self.leave_game();
                self.quit = true;
            }
        }
    }

    fn end_key(&mut self, ev: &KeyEvent) {
        let Some(input) = EndInput::from_key_event(ev) else { return };
        match input {
            EndInput::Retry => self.start(self.selected),
            EndInput::NextLevel => self.start(self.shift_level(1)),
            EndInput::PrevLevel => self.start(self.shift_level(-1)),
            EndInput::Picker => self.leave_game(),
            EndInput::Quit => {
                self.leave_game();
                self.quit = true;
            }
        }
    }

    /// The robot answered: take its decision (and play the keys waiting for it).
    pub fn on_robot(&mut self) -> bool {
        let changed = self.game_mut().is_some_and(|g| g.poll());
        self.note_end();
        changed
    }

    /// Keeps the picker's best C up to date as soon as a game is won.
    fn note_end(&mut self) {
        let selected = self.selected;
        let Screen::Play(g) = &self.screen else { return };
        if g.outcome() == Some(Outcome::Success) {
            let c = g.par() as f64 / g.session().t().max(1) as f64;
            if let Some(entry) = self.levels.get_mut(selected) {
                entry.best_c = Some(entry.best_c.map_or(c, |b| b.max(c)));
            }
        }
    }

    /// How often [`App::tick`] wants to be called, if at all.
    pub fn tick_period(&self) -> Option<Duration> {
        match &self.screen {
            Screen::Play(g) => match g.pace() {
                Pace::Realtime(d) if g.outcome().is_none() && !self.help => Some(d),
                _ => None,
            },
            Screen::Replay(r) => r.period(),
            Screen::Picker => None,
        }
    }

    /// A realtime step, or the replay's next frame.
    pub fn tick(&mut self) {
        match &mut self.screen {
            Screen::Play(g) => {
                g.tick();
            }
            Screen::Replay(r) => r.advance(),
            Screen::Picker => {}
        }
        self.note_end();
    }

    /// The smallest terminal the current screen fits in.
    pub fn needed_size(&self) -> (u16, u16) {
        match &self.screen {
            Screen::Picker => (64, 12 + self.levels.len().min(6) as u16),
            Screen::Play(g) => view::needed_size(g.solver().level()),
            Screen::Replay(r) => {
                let (w, h) = view::needed_size(r.level());
                (w, h + 3)
            }
        }
    }

    fn theme(&self) -> &Theme {
        &self.settings.theme
    }
}

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let need = self.needed_size();
        if area.width < need.0 || area.height < need.1 {
            render_too_small(need, self.theme(), area, buf);
            return;
        }
        let [main, footer] = Layout::vertical([Constraint::Fill(1), Constraint::Length(view::FOOTER_H)]).areas(area);
        match &self.screen {
            Screen::Picker => {
                render_picker(self, main, buf);
                render_hints(self.help, &keys::hints(PickerInput::bindings()), self.theme(), footer, buf);
            }
            Screen::Play(g) => {
                render_play(g, self.theme(), main, buf);
                let hints = if g.outcome().is_some() { keys::hints(EndInput::bindings()) } else { PlayInput::hints() };
                render_hints(self.help, &hints, self.theme(), footer, buf);
            }
            Screen::Replay(r) => {
                r.render(self.theme(), main, buf);
                render_hints(self.help, &keys::hints(ReplayInput::bindings()), self.theme(), footer, buf);
            }
        }
        if self.help {
            let play = matches!(self.screen, Screen::Play(_));
            render_help(play, self.theme(), main, buf);
        }
    }
}

fn render_hints(help: bool, hints: &[(&str, &str)], theme: &Theme, area: Rect, buf: &mut Buffer) {
    if help {
        render_footer(&keys::hints(HelpInput::bindings()), theme, area, buf);
    } else {
        render_footer(hints, theme, area, buf);
    }
}

fn fmt_c(c: Option<f64>) -> String {
    c.map_or("-".into(), |c| format!("{c:.2}"))
}

fn model_line(kind: ModelKind, theme: &Theme) -> Line<'static> {
    let place = ModelKind::ALL.iter().position(|k| *k == kind).map_or(0, |i| i + 1);
    Line::from(vec![Span::styled(format!("{place} {}", kind.name()), theme.robot()), Span::raw(format!(": {}", kind.thesis_name()))])
}

fn render_picker(app: &App, area: Rect, buf: &mut Buffer) {
    let theme = app.theme();
    let [list, partner] = Layout::vertical([Constraint::Fill(1), Constraint::Length(6)]).areas(area);
    let block = theme.block().title(Line::styled(" cobot: a kitchen shared by you and an AI partner ", theme.title()));
    let inner = block.inner(list);
    block.render(list, buf);
    let mut lines = vec![Line::styled(
        format!("   {:<3} {:<28} {:>5} {:>5} {:>6} {:>6}", "#", "level", "size", "items", "par T*", "best C"),
        theme.dim(),
    )];
    let room = inner.height.saturating_sub(1) as usize;
    let offset = app.selected.saturating_sub(room.saturating_sub(1));
    for (i, e) in app.levels.iter().enumerate().skip(offset).take(room) {
        let l = e.level();
        let name: String = l.name.chars().take(28).collect();
        let text = format!(
            " {} {:<3} {:<28} {:>5} {:>5} {:>6} {:>6}",
            if i == app.selected { '>' } else { ' ' },
            i + 1,
            name,
            format!("{}x{}", l.width, l.height),
            l.n_items(),
            e.par,
            fmt_c(e.best_c)
        );
        let style = if i == app.selected { theme.selected() } else { ratatui::style::Style::new() };
        lines.push(Line::styled(text, style));
    }
    if app.levels.is_empty() {
        lines.push(Line::raw(" no levels"));
    }
    Paragraph::new(lines).render(inner, buf);

    let block = theme.block().title(" AI partner ");
    let inner = block.inner(partner);
    block.render(partner, buf);
    let mut lines = vec![model_line(app.model, theme)];
    if let Some(e) = app.levels.get(app.selected) {
        for l in view::wrap_words(&e.level().description, inner.width as usize, 2) {
            lines.push(Line::styled(l, theme.dim()));
        }
    }
    if let Some(m) = &app.message {
        lines.push(Line::styled(m.clone(), theme.bad()));
    }
    Paragraph::new(lines).wrap(Wrap { trim: true }).render(inner, buf);
}

/// The play screen of a game (and its end screen once it is over).
fn render_play(g: &Game, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let session = g.session();
    let thought = match (g.status(), g.explanation()) {
        (RobotStatus::Failed(e), _) if g.outcome().is_none() => Thought::Failed(e),
        (RobotStatus::Thinking, _) if g.outcome().is_none() => Thought::Thinking,
        (_, Some((_, e, us))) => Thought::Explained { explanation: e, decision_us: us },
        _ => Thought::None,
    };
    let mut mode = match g.pace() {
        Pace::TurnBased => "turn-based: one key, one step".to_string(),
        Pace::Realtime(d) => {
            let next = g.last_key().map_or("Wait".to_string(), |a| a.name().to_string());
            format!("realtime: a step every {} ms, next: {next}", d.as_millis())
        }
    };
    if g.queued() > 0 {
        mode.push_str(&format!(" ({} keys waiting)", g.queued()));
    }
    if let Some(e) = g.record_error() {
        // The recorder's message starts with what happened: it reads even when cut.
        mode = e.to_string();
    }
    let scene = Scene {
        level: g.solver().level(),
        state: g.state(),
        t: session.t(),
        par: g.par(),
        model: g.model(),
        thought,
        history: session.actions().iter().copied().zip(session.events().iter().copied()).collect(),
        mode,
    };
    render_scene(&scene, theme, area, buf);
    if let Some(outcome) = g.outcome() {
        render_end(g, outcome, theme, area, buf);
    }
}

fn render_end(g: &Game, outcome: Outcome, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let level = g.solver().level();
    let t = g.session().t();
    let (title, style) = match outcome {
        Outcome::Success => (" Level complete ", theme.good()),
        Outcome::OutOfSteps => (" Out of steps ", theme.bad()),
        Outcome::Quit => (" Left early ", theme.dim()),
    };
    let done = g.state().delivered.count_ones();
    let c = (outcome == Outcome::Success && t > 0).then(|| g.par() as f64 / t as f64);
    let mut lines = vec![
        Line::raw(format!("{done} of {} items delivered in T = {t} steps.", level.n_items())),
        Line::from(vec![
            Span::raw(format!("par T* = {}   ", g.par())),
            Span::styled(format!("C = T*/T = {}", c.map_or("- (not finished)".into(), |c| format!("{c:.2}"))), style),
        ]),
        Line::raw(format!("AI partner at the end: {} ({})", g.model().name(), g.model().thesis_name())),
        Line::raw(format!("An ideal partner (joint AI with a joint human) takes T = T* = {}: C = 1.00.", g.par())),
        Line::raw(""),
    ];
    match (g.recorded(), g.record_error()) {
        (_, Some(e)) => lines.push(Line::styled(e.to_string(), theme.bad())),
        (Some(path), None) => {
            let p = std::path::Path::new(path);
            let name = p.file_name().map_or_else(|| path.to_string(), |n| n.to_string_lossy().into_owned());
            lines.push(Line::from(vec![Span::raw("Recorded to "), Span::styled(name, theme.key())]));
            if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
                lines.push(Line::raw(format!("in {}", dir.display())));
            }
        }
        (None, None) => lines.push(Line::styled("Not recorded (no episodes directory).", theme.dim())),
    }
    let width = 64u16.min(area.width);
    let inner_w = width.saturating_sub(2).max(1) as usize;
    let rows: u16 = lines.iter().map(|l| (l.width().max(1).div_ceil(inner_w)) as u16).sum();
    let rect = centered(area, width, rows + 2);
    Clear.render(rect, buf);
    Paragraph::new(lines)
        .wrap(Wrap { trim: false })
        .block(theme.block().title(Line::styled(title, style)).border_style(style))
        .render(rect, buf);
}

/// The help overlay: every binding of the screen, from its key table.
fn render_help(play: bool, theme: &Theme, area: Rect, buf: &mut Buffer) {
    fn rows<I: 'static>(
        bindings: impl Iterator<Item = &'static Binding<I>>,
        is_model: impl Fn(&I) -> Option<usize>,
        theme: &Theme,
    ) -> Vec<Line<'static>> {
        let mut out = Vec::new();
        for b in bindings {
            match is_model(&b.input) {
                Some(0) => {
                    out.push(Line::from(vec![Span::styled(format!(" {:<14}", "1-9"), theme.key()), Span::raw("choose the AI model:")]));
                    for kind in ModelKind::ALL {
                        let mut l = model_line(*kind, theme);
                        l.spans.insert(0, Span::raw(" ".repeat(17)));
                        out.push(l);
                    }
                }
                Some(_) => {}
                None => out.push(Line::from(vec![Span::styled(format!(" {:<14}", b.label), theme.key()), Span::raw(b.help)])),
            }
        }
        out
    }
    let lines = if play {
        let mut l = rows(PlayInput::bindings(), |i| if let PlayInput::Model(n) = i { Some(*n) } else { None }, theme);
        l.push(Line::styled(" A model switch takes effect from the next step.", theme.dim()));
        l
    } else {
        rows(PickerInput::bindings().iter(), |i| if let PickerInput::Model(n) = i { Some(*n) } else { None }, theme)
    };
    let rect = centered(area, 72, lines.len() as u16 + 2);
    Clear.render(rect, buf);
    Paragraph::new(lines).block(theme.block().title(Line::styled(" Help: keys ", theme.title()))).render(rect, buf);
}
