//! The play screen: the kitchen, the AI's panel and the move log while a
//! level is played. When the episode ends it hands over to the end screen.

use std::time::Duration;

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyCode::{BackTab, Char, Down, Esc, Left, Right, Tab, Up};
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::Rect;

use crate::ai::ModelKind;
use crate::world::Action;

use super::super::app::Shared;
use super::super::game::{Game, Pace, RobotStatus};
use super::super::keys::{self, Binding, MODEL_HINT, bind, lookup};
use super::super::screen::{Screen, Transition};
use super::super::theme::Theme;
use super::super::tutorial;
use super::super::view::{self, Scene, Thought, render_scene};
use super::end::End;
use super::help::{self, Help};
use super::picker::Picker;

/// Keys of the play screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlayInput {
    /// The human's action for the coming timestep.
    Act(Action),
    /// Choose the AI model at this place of `ModelKind::PARTNERS` (0-based).
    Model(usize),
    NextModel,
    PrevModel,
    /// Show or hide the AI's values, timings and full belief.
    Details,
    Restart,
    /// Stop the clock (realtime) and the keys; again to go on.
    Pause,
    NextLevel,
    PrevLevel,
    Help,
    Quit,
}

const MOVE_HINT: Option<(&str, &str)> = Some(("arrows/wasd/hjkl", "move"));

static PLAY: [Binding<PlayInput>; 21] = [
    bind(&[Up, Char('w'), Char('k')], "move up", MOVE_HINT, PlayInput::Act(Action::Up)),
    bind(&[Down, Char('s'), Char('j')], "move down", MOVE_HINT, PlayInput::Act(Action::Down)),
    bind(&[Left, Char('a'), Char('h')], "move left", MOVE_HINT, PlayInput::Act(Action::Left)),
    bind(&[Right, Char('d'), Char('l')], "move right", MOVE_HINT, PlayInput::Act(Action::Right)),
    bind(
        &[Char(' '), Char('e')],
        "interact: pick up an item, or deliver on a goal",
        Some(("space/e", "interact")),
        PlayInput::Act(Action::Interact),
    ),
    bind(&[Char('.')], "wait one timestep", Some((".", "wait")), PlayInput::Act(Action::Wait)),
    bind(&[Char('1')], "AI model 1 of the list below", MODEL_HINT, PlayInput::Model(0)),
    bind(&[Char('2')], "AI model 2", MODEL_HINT, PlayInput::Model(1)),
    bind(&[Char('3')], "AI model 3", MODEL_HINT, PlayInput::Model(2)),
    bind(&[Char('4')], "AI model 4", MODEL_HINT, PlayInput::Model(3)),
    bind(&[Char('5')], "AI model 5", MODEL_HINT, PlayInput::Model(4)),
    bind(&[Char('6')], "AI model 6", MODEL_HINT, PlayInput::Model(5)),
    bind(&[Tab], "next AI model (from the next step)", Some(("tab", "next model")), PlayInput::NextModel),
    bind(&[BackTab], "previous AI model", None, PlayInput::PrevModel),
    bind(&[Char('v')], "details: the AI's values, timings and full belief", Some(("v", "details")), PlayInput::Details),
    bind(&[Char('r')], "restart the level", Some(("r", "restart")), PlayInput::Restart),
    bind(&[Char('p')], "pause / go on", Some(("p", "pause")), PlayInput::Pause),
    bind(&[Char('n')], "next level", Some(("n/N", "level")), PlayInput::NextLevel),
    bind(&[Char('N')], "previous level", Some(("n/N", "level")), PlayInput::PrevLevel),
    bind(&[Char('?')], "this help", Some(("?", "help")), PlayInput::Help),
    bind(&[Char('q'), Esc], "quit (the episode is already recorded)", Some(("q", "quit")), PlayInput::Quit),
];

/// The play screen's keys as `cobot play --help` lists them, from the same
/// table as the footer and the help: "Up w k move up; …; 1-6 the AI model".
pub fn keys_text() -> String {
    let n = ModelKind::PARTNERS.len();
    let mut out: Vec<String> = Vec::new();
    for b in PLAY.iter() {
        match b.input {
            PlayInput::Model(0) => out.push(format!("1-{n} choose the AI model by its number on the help's partners page")),
            PlayInput::Model(_) => {}
            _ => out.push(format!("{} {}", b.label(), b.help)),
        }
    }
    format!("Keys: {}.", out.join("; "))
}

impl PlayInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&PLAY, ev)
    }
    pub fn bindings() -> impl Iterator<Item = &'static Binding<PlayInput>> {
        PLAY.iter()
    }
    pub fn hints() -> Vec<(&'static str, &'static str)> {
        keys::hints(&PLAY)
    }
    /// Whether the key is about the AI model (not bound when blinded).
    pub fn is_model_key(self) -> bool {
        matches!(self, PlayInput::Model(_) | PlayInput::NextModel | PlayInput::PrevModel | PlayInput::Details)
    }
}

/// How the play screen shows the robot.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PlayOptions {
    /// Blinded (a study): the model's name, belief, predictions and model
    /// keys are hidden; the robot is shown under this label.
    pub blind: Option<String>,
    /// The panel shows no par and no steps over it (a study trial, unless
    /// its protocol sets `show_score`).
    pub hide_score: bool,
}

pub struct Play {
    /// The game; handed over to the end screen when the episode is over.
    game: Option<Box<Game>>,
    options: PlayOptions,
    /// Realtime: seconds of the 3-2-1 before the clock runs (at the start,
    /// after a restart and after a pause).
    countdown: u8,
    paused: bool,
    /// Realtime: the help was opened while the clock ran, so it paused the
    /// game and closing it resumes, with the countdown, as `p` does.
    paused_for_help: bool,
}

/// Realtime: the seconds counted down before the world moves.
pub const COUNTDOWN: u8 = 3;

/// The play screen of level `i` with the chosen model, or the picker with
/// the reason when the game cannot start.
pub fn start(app: &mut Shared, i: usize) -> Box<dyn Screen> {
    start_with(app, i, PlayOptions::default())
}

/// [`start`] with options (e.g. blinded).
pub fn start_with(app: &mut Shared, i: usize, options: PlayOptions) -> Box<dyn Screen> {
    match app.new_game(i) {
        Ok(game) => {
            app.message = None;
            Box::new(Play::new(game, options))
        }
        Err(e) => {
            tracing::error!("cannot start the game: {e}");
            app.message = Some(format!("cannot record the episode: {e} (or play with --no-record)"));
            Box::new(Picker)
        }
    }
}

impl Play {
    pub fn new(game: Game, options: PlayOptions) -> Play {
        let countdown = if matches!(game.pace(), Pace::Realtime(_)) { COUNTDOWN } else { 0 };
        Play { game: Some(Box::new(game)), options, countdown, paused: false, paused_for_help: false }
    }

    fn realtime(&self) -> bool {
        self.game.as_ref().is_some_and(|g| matches!(g.pace(), Pace::Realtime(_)))
    }

    /// The countdown's seconds left (realtime), and whether the game is paused.
    pub fn countdown(&self) -> u8 {
        self.countdown
    }
    pub fn is_paused(&self) -> bool {
        self.paused
    }

    fn toggle_pause(&mut self) {
        self.paused = !self.paused;
        let paused = self.paused;
        self.g().set_paused(paused);
        if !paused && self.realtime() {
            self.countdown = COUNTDOWN;
        }
    }

    fn g(&mut self) -> &mut Game {
        self.game.as_mut().expect("the play screen has its game until it hands it over")
    }

    fn blind(&self) -> bool {
        self.options.blind.is_some()
    }

    fn choose_model(&mut self, app: &mut Shared, kind: ModelKind) {
        app.model = kind;
        self.g().set_model(kind);
    }

    /// The end screen once the episode is over.
    fn after_step(&mut self, app: &mut Shared) -> Transition {
        let Some(outcome) = self.game.as_ref().and_then(|g| g.outcome()) else { return Transition::Stay };
        let Some(game) = self.game.take() else { return Transition::Stay };
        // Without recorded episodes the player's past is unknown: no "new best" claim.
        let before = app.settings.episodes.as_ref().map(|_| app.levels.get(app.selected).and_then(|e| e.best_c));
        // With bounds the best C kept is the proved L/T, never above the true C.
        if let Some(c) = game.par().and_then(|par| crate::session::collaboration_score(outcome, game.session().t(), par.lower())) {
            app.note_score(c);
        }
        Transition::Replace(Box::new(End::new(game, self.options.clone()).with_best_before(before)))
    }

    fn help(&self, theme: &Theme) -> Help {
        let blind = self.blind();
        let rows = help::key_rows(
            PLAY.iter().filter(|b| !(blind && b.input.is_model_key())),
            |i| if let PlayInput::Model(n) = i { Some(*n) } else { None },
            theme,
        );
        let help = Help::standard(rows, !blind, theme);
        match self.game.as_ref().map(|g| g.pace()) {
            Some(Pace::Realtime(_)) => help.paused("paused"),
            _ => help,
        }
    }
}

impl Screen for Play {
    fn key(&mut self, ev: &KeyEvent, app: &mut Shared) -> Transition {
        let Some(input) = PlayInput::from_key_event(ev).filter(|i| !(self.blind() && i.is_model_key())) else {
            return Transition::Stay;
        };
        match input {
            PlayInput::Act(_) | PlayInput::Restart if self.paused => {}
            PlayInput::Act(a) => self.g().human_key(a),
            PlayInput::Pause => self.toggle_pause(),
            PlayInput::Model(i) => {
                if let Some(k) = ModelKind::PARTNERS.get(i) {
                    self.choose_model(app, *k);
                }
            }
            PlayInput::NextModel => self.choose_model(app, app.next_model(1)),
            PlayInput::PrevModel => self.choose_model(app, app.next_model(-1)),
            PlayInput::Details => app.details = !app.details,
            PlayInput::Restart => {
                self.g().restart();
                if self.realtime() {
                    self.countdown = COUNTDOWN;
                }
            }
            PlayInput::NextLevel => return Transition::Replace(start_with(app, app.shift_level(1), self.options.clone())),
            PlayInput::PrevLevel => return Transition::Replace(start_with(app, app.shift_level(-1), self.options.clone())),
            PlayInput::Help => {
                if self.realtime() && !self.paused {
                    self.toggle_pause();
                    self.paused_for_help = true;
                }
                return Transition::Push(Box::new(self.help(app.theme())));
            }
            PlayInput::Quit => return Transition::Quit,
        }
        self.after_step(app)
    }

    fn tick_period(&self, _app: &Shared) -> Option<Duration> {
        match self.game.as_ref().map(|g| (g.pace(), g.outcome())) {
            _ if self.paused => None,
            Some((Pace::Realtime(_), None)) if self.countdown > 0 => Some(Duration::from_secs(1)),
            Some((Pace::Realtime(d), None)) => Some(d),
            _ => None,
        }
    }

    fn tick(&mut self, app: &mut Shared) -> Transition {
        if self.paused {
            return Transition::Stay;
        }
        if self.countdown > 0 {
            self.countdown -= 1;
            return Transition::Stay;
        }
        self.g().tick();
        self.after_step(app)
    }

    fn wake(&mut self, app: &mut Shared) -> Transition {
        if std::mem::take(&mut self.paused_for_help) {
            self.toggle_pause();
        }
        self.g().poll();
        self.after_step(app)
    }

    fn size(&self, _app: &Shared) -> (u16, u16) {
        self.game.as_ref().map_or((0, 0), |g| view::needed_size(g.solver().level()))
    }

    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer) {
        if let Some(g) = &self.game {
            let panel = render_game(g, &self.options, app.details, app.theme(), area, buf);
            let card = if self.paused {
                Some(("Paused".to_string(), "press p to go on".to_string()))
            } else if self.countdown > 0 {
                Some((format!("{}", self.countdown), "get ready: the world moves on its own; keys you press now are kept".to_string()))
            } else {
                None
            };
            if let Some((big, small)) = card {
                view::render_card(&big, &small, app.theme(), panel.unwrap_or(area), buf);
            }
        }
    }

    fn hints(&self, _app: &Shared) -> Vec<(&'static str, &'static str)> {
        let blind = self.blind();
        let mut out = Vec::new();
        for b in PLAY.iter().filter(|b| !(blind && b.input.is_model_key())) {
            if let Some(h) = b.hint.filter(|h| !out.contains(h)) {
                out.push(h);
            }
        }
        out
    }

    fn leave(&mut self) {
        if let Some(g) = &mut self.game {
            g.quit();
        }
    }

    fn game(&self) -> Option<&Game> {
        self.game.as_deref()
    }
    fn game_mut(&mut self) -> Option<&mut Game> {
        self.game.as_deref_mut()
    }
}

/// The kitchen and panel of a game, as the play and the end screen show it.
pub fn render_game(g: &Game, options: &PlayOptions, details: bool, theme: &Theme, area: Rect, buf: &mut Buffer) -> Option<Rect> {
    let session = g.session();
    let thought = match (g.status(), g.explanation()) {
        (RobotStatus::Failed(e), _) if g.outcome().is_none() => Thought::Failed(e),
        (RobotStatus::Thinking, _) if g.outcome().is_none() => Thought::Thinking,
        (_, Some((_, e, us))) => Thought::Explained { explanation: e, decision_us: us },
        _ => Thought::None,
    };
    let mut mode = match g.pace() {
        Pace::TurnBased if g.queued() > 0 => format!("({} keys waiting)", g.queued()),
        Pace::TurnBased => String::new(),
        Pace::Realtime(d) => {
            // Every key waiting, one mark each, so a run of fast keys reads at a glance.
            let next: Vec<&str> = g.queued_keys().map(|a| key_mark(a, theme)).collect();
            let next = match next.len() {
                0 => "Wait".to_string(),
                n => format!("{n} key{} {}", if n == 1 { "" } else { "s" }, next.join(" ")),
            };
            let next = match g.dropped_keys() {
                0 => next,
                d => format!("{next} (full: {d} dropped)"),
            };
            // The tick: a mark that flips at every step, so the clock is seen to run.
            let beat = match (session.t().is_multiple_of(2), theme.ascii) {
                (true, false) => "●",
                (false, false) => "○",
                (true, true) => "*",
                (false, true) => "o",
            };
            format!("{beat} realtime: a step every {} ms; next: {next}", d.as_millis())
        }
    };
    if let Some(e) = g.record_error() {
        // The recorder's message starts with what happened: it reads even when cut.
        mode = e.to_string();
    }
    let scene = Scene {
        level: g.solver().level(),
        states: session.states(),
        actions: session.actions(),
        events: session.events(),
        notes: g.notes(),
        par: g.par(),
        model: g.model(),
        blind: options.blind.as_deref(),
        hide_score: options.hide_score,
        thought,
        robot_next: g.robot_next(),
        details,
        human: "you",
        mode,
        tutorial: tutorial_line(g, options),
    };
    render_scene(&scene, theme, area, buf)
}

/// One waiting key on the realtime line: the arrow, `!` for interact (as the board draws it), `.` for wait (its key).
fn key_mark(a: Action, theme: &Theme) -> &'static str {
    match (a, theme.ascii) {
        (Action::Up, false) => "↑",
        (Action::Down, false) => "↓",
        (Action::Left, false) => "←",
        (Action::Right, false) => "→",
        (Action::Up, true) => "^",
        (Action::Down, true) => "v",
        (Action::Left, true) => "<",
        (Action::Right, true) => ">",
        (Action::Interact, _) => "!",
        (Action::Wait, _) => ".",
    }
}

/// "Tutorial 2/4: …" on the tutorial level while it is played (never blinded).
fn tutorial_line(g: &Game, options: &PlayOptions) -> Option<String> {
    let level = g.solver().level();
    if options.blind.is_some() || g.outcome().is_some() || !tutorial::is_tutorial(level) {
        return None;
    }
    let s = g.session();
    let (stage, text) = tutorial::prompt(level, s.states(), s.events());
    Some(match stage {
        Some(k) => format!("Tutorial {k}/{}: {text}", tutorial::STAGES),
        None => format!("Tutorial: {text}"),
    })
}
