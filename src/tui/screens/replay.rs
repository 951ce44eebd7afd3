//! The replay screen: a recorded episode, step by step, with the model in
//! use and its explanation at each step, and a timeline.

use std::time::Duration;

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

use crate::ai::{Explanation, ModelKind};
use crate::episode::{Completeness, Episode, EventRecord, Footer, HumanSpec};
use crate::level::Level;
use crate::session::Outcome;
use crate::solver::{Par, SolveLimits, Solver};
use crate::world::{Events, JointAction, JointState, step_events};

use super::super::app::Shared;
use super::super::game::Note;
use super::super::keys::{self, Binding, bind, lookup};
use super::super::par;
use super::super::screen::{Screen, Transition};
use super::super::theme::Theme;
use super::super::view::{self, Scene, Thought, render_scene};

/// Keys of the replay screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayInput {
    PlayPause,
    Back,
    Forward,
    First,
    Last,
    Faster,
    Slower,
    /// To the next (previous) step where something happened: a pick-up, a
    /// delivery, a bump, a model switch, a restart.
    NextEvent,
    PrevEvent,
    Quit,
}

use ratatui::crossterm::event::KeyCode::{Char, End, Esc, Home, Left, Right};

static REPLAY: [Binding<ReplayInput>; 10] = [
    bind(&[Char(' ')], "play / pause", Some(("space", "play/pause")), ReplayInput::PlayPause),
    bind(&[Left, Char('h')], "one step back", Some(("<- ->", "step")), ReplayInput::Back),
    bind(&[Right, Char('l')], "one step forward", Some(("<- ->", "step")), ReplayInput::Forward),
    bind(&[Home, Char('g')], "first step", Some(("home/end", "first/last")), ReplayInput::First),
    bind(&[End, Char('G')], "last step", Some(("home/end", "first/last")), ReplayInput::Last),
    bind(&[Char('+'), Char('=')], "faster", Some(("+/-", "speed")), ReplayInput::Faster),
    bind(&[Char('-')], "slower", Some(("+/-", "speed")), ReplayInput::Slower),
    bind(&[Char('n')], "next event (pick-up, delivery, bump, switch)", Some(("n/p", "events")), ReplayInput::NextEvent),
    bind(&[Char('p')], "previous event", Some(("n/p", "events")), ReplayInput::PrevEvent),
    bind(&[Char('q'), Esc], "quit", Some(("q", "quit")), ReplayInput::Quit),
];

impl ReplayInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&REPLAY, ev)
    }
    pub fn bindings() -> &'static [Binding<ReplayInput>] {
        &REPLAY
    }
}

/// The timeline's rows: its box, the bar and two lines of events.
const TIMELINE_H: u16 = 5;

/// The frames (indices into `frames`) right after a step in which
/// something happened: an item picked up or delivered, a bump, a model
/// switch; and each restart's first frame.
fn event_frames(level: &Level, attempts: &[ReplayAttempt], events: &[Vec<Events>], frames: &[(usize, usize)]) -> Vec<usize> {
    use super::super::feedback::{Blocked, CookOutcome, explain};
    let bumped = |o: CookOutcome| matches!(o, CookOutcome::Blocked { by: Blocked::SameCell | Blocked::Swap, .. });
    let happened = |a: usize, t: usize| {
        let Some(att) = attempts.get(a) else { return false };
        if t == 0 {
            return a > 0;
        }
        let ev = events.get(a).and_then(|e| e.get(t - 1)).copied().unwrap_or_default();
        let f = explain(level, &att.states[t - 1], att.steps[t - 1].action, &att.states[t], &ev);
        ev.iter().next().is_some() || bumped(f.robot) || bumped(f.human) || att.switches.iter().any(|s| s.0 == t)
    };
    frames.iter().enumerate().filter(|(_, (a, t))| happened(*a, *t)).map(|(i, _)| i).collect()
}

/// Spans packed into at most `rows` lines of `width`, breaking between
/// spans (a span longer than a line is cut); what does not fit ends the
/// last line with `…` (`...` under `--ascii`).
fn wrap_spans(spans: Vec<Span<'static>>, width: usize, rows: usize, theme: &Theme) -> Vec<Line<'static>> {
    let more = if theme.ascii { "..." } else { "…" };
    let mut lines: Vec<Vec<Span<'static>>> = vec![Vec::new()];
    let mut used = 0;
    let mut cut = false;
    for span in spans {
        let len = span.content.chars().count();
        if used > 0 && used + len > width {
            if lines.len() == rows.max(1) {
                cut = true;
                break;
            }
            lines.push(Vec::new());
            used = 0;
        }
        let text: String = span.content.chars().take(width).collect();
        cut |= text.chars().count() < len;
        used += text.chars().count();
        let line = lines.last_mut().expect("one line at least");
        // A span that starts a line drops its leading spaces.
        let text = if line.is_empty() { text.trim_start().to_string() } else { text };
        line.push(Span::styled(text, span.style));
    }
    if cut && let Some(last) = lines.last_mut() {
        let mut keep = width.saturating_sub(more.chars().count());
        for span in last.iter_mut() {
            let n = span.content.chars().count();
            if n > keep {
                span.content = span.content.chars().take(keep).collect::<String>().into();
            }
            keep = keep.saturating_sub(n);
        }
        last.push(Span::raw(more));
    }
    lines.into_iter().map(Line::from).collect()
}

/// Replay speeds, in steps per second.
const SPEEDS: [f64; 7] = [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0];
const DEFAULT_SPEED: usize = 3;

/// One recorded step.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayStep {
    pub action: JointAction,
    pub model: ModelKind,
    pub explanation: Explanation,
    pub decision_us: u64,
}

/// The steps from one start of the level.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayAttempt {
    /// `states[t]` before step `t`; one more state than steps.
    pub states: Vec<JointState>,
    pub steps: Vec<ReplayStep>,
    /// Model switches: (steps taken, from, to).
    pub switches: Vec<(usize, ModelKind, ModelKind)>,
}

pub struct Replay {
    level: Level,
    /// T\*, or its bounds (a footer's past the recorder's budget, or a
    /// solve of a file without a footer past its own).
    par: Par,
    file: String,
    /// Why the file replays only part of an episode, if it does.
    note: Option<String>,
    outcome: Option<Outcome>,
    first_model: ModelKind,
    attempts: Vec<ReplayAttempt>,
    /// Per attempt: the joint actions, the events of each step, the model switches and restart.
    actions: Vec<Vec<JointAction>>,
    events: Vec<Vec<Events>>,
    notes: Vec<Vec<(usize, Note)>>,
    /// Who the human was: "you" for a person, else the simulated human's name.
    human: String,
    /// Every frame as (attempt, steps taken).
    frames: Vec<(usize, usize)>,
    /// The frames right after something happened, in order (for n/p).
    marks: Vec<usize>,
    pos: usize,
    playing: bool,
    speed: usize,
}

impl Replay {
    /// A replay of attempts played on `level`; `note` says why it is partial;
    /// `par` unknown is solved within the default limits.
    pub fn new(
        level: Level,
        file: String,
        first_model: ModelKind,
        attempts: Vec<ReplayAttempt>,
        par: Option<Par>,
        outcome: Option<Outcome>,
        note: Option<String>,
    ) -> Replay {
        let par = par.unwrap_or_else(|| par::solve_now(&Solver::new(&level), SolveLimits::default()));
        let events: Vec<Vec<Events>> =
            attempts.iter().map(|a| a.steps.iter().zip(&a.states).map(|(s, st)| step_events(&level, st, s.action).1).collect()).collect();
        let frames: Vec<(usize, usize)> = attempts.iter().enumerate().flat_map(|(i, a)| (0..=a.steps.len()).map(move |t| (i, t))).collect();
        let actions = attempts.iter().map(|a| a.steps.iter().map(|s| s.action).collect()).collect();
        let notes = attempts
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let restart = (i > 0).then_some((0, Note::Restart(i as u32 + 1)));
                restart.into_iter().chain(a.switches.iter().map(|&(t, from, to)| (t, Note::ModelSwitch { from, to }))).collect()
            })
            .collect();
        let marks = event_frames(&level, &attempts, &events, &frames);
        Replay {
            marks,
            level,
            par,
            file,
            note,
            outcome,
            first_model,
            attempts,
            actions,
            events,
            notes,
            human: "you".into(),
            frames,
            pos: 0,
            playing: false,
            speed: DEFAULT_SPEED,
        }
    }

    /// The replay of a loaded episode file: par from its footer, or (a file
    /// cut short) solved within `limits`.
    pub fn from_episode(ep: &Episode, limits: SolveLimits) -> Replay {
        let attempts = ep
            .attempts
            .iter()
            .map(|a| ReplayAttempt {
                states: a.states.clone(),
                steps: a
                    .steps
                    .iter()
                    .map(|s| ReplayStep {
                        action: s.action(),
                        model: s.model,
                        explanation: s.explanation.clone(),
                        decision_us: s.decision_us,
                    })
                    .collect(),
                switches: a
                    .events
                    .iter()
                    .filter_map(|e| match *e {
                        EventRecord::ModelChange { t, from, to } => Some((t as usize, from, to)),
                        _ => None,
                    })
                    .collect(),
            })
            .collect();
        let note = match &ep.completeness {
            Completeness::Complete => None,
            Completeness::Incomplete(why) => {
                Some(format!("incomplete file ({why}): replayed up to its last whole step, {}", ep.last().t()))
            }
        };
        let par = ep.footer.as_ref().map_or_else(|| par::solve_now(&Solver::new(&ep.level), limits), |f| f.par());
        let mut replay = Replay::new(ep.level.clone(), ep.file.clone(), ep.header.model, attempts, Some(par), ep.outcome(), note);
        if let HumanSpec::Simulated { model, .. } = ep.header.human {
            replay.human = format!("simulated human ({})", model.name());
        }
        replay
    }

    /// Names the human of the replay (e.g. "simulated human (greedy)").
    pub fn with_human(mut self, name: impl Into<String>) -> Replay {
        self.human = name.into();
        self
    }

    pub fn level(&self) -> &Level {
        &self.level
    }
    pub fn first_model(&self) -> ModelKind {
        self.first_model
    }
    /// The frame shown: (attempt, steps taken).
    pub fn frame(&self) -> (usize, usize) {
        self.frames.get(self.pos).copied().unwrap_or((0, 0))
    }
    pub fn is_playing(&self) -> bool {
        self.playing
    }
    /// Steps per second.
    pub fn speed(&self) -> f64 {
        SPEEDS[self.speed]
    }

    fn last(&self) -> usize {
        self.frames.len().saturating_sub(1)
    }

    pub fn input(&mut self, input: ReplayInput) {
        match input {
            ReplayInput::PlayPause => {
                if !self.playing && self.pos == self.last() {
                    self.pos = 0;
                }
                self.playing = !self.playing && self.pos < self.last();
            }
            ReplayInput::Back => {
                self.playing = false;
                self.pos = self.pos.saturating_sub(1);
            }
            ReplayInput::Forward => {
                self.playing = false;
                self.pos = (self.pos + 1).min(self.last());
            }
            ReplayInput::First => self.pos = 0,
            ReplayInput::Last => {
                self.playing = false;
                self.pos = self.last();
            }
            ReplayInput::Faster => self.speed = (self.speed + 1).min(SPEEDS.len() - 1),
            ReplayInput::Slower => self.speed = self.speed.saturating_sub(1),
            ReplayInput::NextEvent => {
                self.playing = false;
                self.pos = self.marks.iter().copied().find(|&m| m > self.pos).unwrap_or(self.last());
            }
            ReplayInput::PrevEvent => {
                self.playing = false;
                self.pos = self.marks.iter().copied().rev().find(|&m| m < self.pos).unwrap_or(0);
            }
            ReplayInput::Quit => {}
        }
    }

    /// While playing: how long a frame stays.
    pub fn period(&self) -> Option<Duration> {
        self.playing.then(|| Duration::from_secs_f64(1.0 / self.speed()))
    }

    /// The next frame while playing; stops at the end.
    pub fn advance(&mut self) {
        if self.playing {
            self.pos = (self.pos + 1).min(self.last());
            self.playing = self.pos < self.last();
        }
    }

    /// The model in use and its explanation at a frame: that of the step
    /// taken from it, or of the last step at the end.
    fn step_at(&self, a: usize, t: usize) -> Option<&ReplayStep> {
        let steps = &self.attempts.get(a)?.steps;
        steps.get(t).or_else(|| steps.last())
    }

    fn render(&self, theme: &Theme, area: Rect, buf: &mut Buffer) {
        let (a, t) = self.frame();
        let empty = ReplayAttempt { states: vec![JointState::start(&self.level)], steps: Vec::new(), switches: Vec::new() };
        let attempt = self.attempts.get(a).unwrap_or(&empty);
        let step = self.step_at(a, t);
        let model = step.map_or(self.first_model, |s| s.model);
        let thought = match step {
            Some(s) => Thought::Explained { explanation: &s.explanation, decision_us: Some(s.decision_us) },
            None => Thought::None,
        };
        let mode = if self.attempts.len() > 1 { format!("replay, attempt {} of {}", a + 1, self.attempts.len()) } else { "replay".into() };
        let t = t.min(attempt.states.len() - 1);
        let scene = Scene {
            level: &self.level,
            states: &attempt.states[..=t],
            actions: self.actions.get(a).map_or(&[][..], |x| &x[..t]),
            events: self.events.get(a).map_or(&[][..], |x| &x[..t]),
            notes: self.notes.get(a).map_or(&[][..], |x| &x[..]),
            par: Some(self.par),
            model,
            blind: None,
            hide_score: false,
            thought,
            robot_next: None,
            details: true,
            human: &self.human,
            mode,
            tutorial: None,
        };
        let [main, timeline] = Layout::vertical([Constraint::Fill(1), Constraint::Length(TIMELINE_H)]).areas(area);
        render_scene(&scene, theme, main, buf);
        self.render_timeline(attempt, a, t, theme, timeline, buf);
    }

    fn render_timeline(&self, attempt: &ReplayAttempt, a: usize, t: usize, theme: &Theme, area: Rect, buf: &mut Buffer) {
        let block = theme.block().title(Line::styled(format!(" {} ", self.file), theme.dim()));
        let inner = block.inner(area);
        block.render(area, buf);
        let total = attempt.steps.len();
        // The label keeps its width as the step counter gains digits: the timeline does not move.
        let digits = total.to_string().len();
        let label = format!(" step {t:>digits$}/{total}");
        let w = (inner.width as usize).saturating_sub(label.len() + 1).max(1);
        let (done, todo, here, switch) = if theme.ascii { ('=', '-', 'o', '|') } else { ('━', '─', '●', '┃') };
        let at = |step: usize| (step * (w - 1)).checked_div(total).unwrap_or(0);
        let cursor = at(t);
        let marks: Vec<usize> = attempt.switches.iter().map(|(s, _, _)| at(*s)).collect();
        let mut spans = Vec::new();
        for i in 0..w {
            let (c, style) = if i == cursor {
                (here, theme.key())
            } else if marks.contains(&i) {
                (switch, theme.robot())
            } else if i < cursor {
                (done, theme.key())
            } else {
                (todo, theme.dim())
            };
            spans.push(Span::styled(c.to_string(), style));
        }
        spans.push(Span::raw(label));
        let state = if self.playing { format!("playing, {} steps/s", self.speed()) } else { format!("paused ({} steps/s)", self.speed()) };
        let mut info = vec![Span::raw(state)];
        for (s, from, to) in &attempt.switches {
            info.push(Span::styled(format!("  {s}: {} {} {}", from.name(), theme.arrow(), to.name()), theme.robot()));
        }
        if let Some(note) = &self.note {
            info.push(Span::styled(format!("  {note}"), theme.bad()));
        } else if a + 1 == self.attempts.len() {
            let end = match self.outcome {
                Some(Outcome::Success) => "success",
                Some(Outcome::OutOfSteps) => "out of steps",
                Some(Outcome::Quit) => "left early",
                None => "",
            };
            if !end.is_empty() && t == total {
                let outcome = self.outcome.unwrap_or(Outcome::Quit);
                let c = Footer::with_par(outcome, total as u32, self.par).c.map_or("-".to_string(), |c| format!("{c:.2}"));
                // Bounds: C is scored against the lower one, so it is at least that.
                let (t_star, is) = match self.par {
                    Par::Exact(t) => (format!("= {t}"), "="),
                    Par::Bounds { .. } => (par::show(Some(self.par), theme), if theme.ascii { ">=" } else { "≥" }),
                };
                info.push(Span::styled(format!("  ends: {end}, T = {total}, T* {t_star}, C {is} {c}"), theme.title()));
            } else if !end.is_empty() {
                info.push(Span::styled(format!("  ends: {end}"), theme.dim()));
            }
        }
        let mut lines = vec![Line::from(spans)];
        lines.extend(wrap_spans(info, inner.width as usize, inner.height.saturating_sub(1) as usize, theme));
        Paragraph::new(lines).render(inner, buf);
    }
}

impl Screen for Replay {
    fn key(&mut self, ev: &KeyEvent, _app: &mut Shared) -> Transition {
        match ReplayInput::from_key_event(ev) {
            Some(ReplayInput::Quit) => Transition::Quit,
            Some(input) => {
                self.input(input);
                Transition::Stay
            }
            None => Transition::Stay,
        }
    }
    fn tick_period(&self, _app: &Shared) -> Option<Duration> {
        self.period()
    }
    fn tick(&mut self, _app: &mut Shared) -> Transition {
        self.advance();
        Transition::Stay
    }
    fn size(&self, _app: &Shared) -> (u16, u16) {
        let (w, h) = view::needed_size(self.level());
        (w, h + TIMELINE_H - 1)
    }
    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer) {
        self.render(app.theme(), area, buf);
    }
    fn hints(&self, _app: &Shared) -> Vec<(&'static str, &'static str)> {
        keys::hints(&REPLAY)
    }
    fn replay(&self) -> Option<&Replay> {
        Some(self)
    }
}
