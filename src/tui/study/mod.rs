//! `cobot study run`: one participant's session as one screen that goes
//! through its phases: the instructions, practice, each trial blinded (the
//! partner shown only by its label) and how its kitchen ended, the
//! questions after each trial, the end-of-session questions and a
//! thank-you page.
//!
//! Where to go on is always asked of the [`ParticipantSession`] (the
//! answers file), never kept here, so a resumed session and a fresh one
//! take the same path.

pub mod questions;

use std::sync::{Arc, Mutex};
use std::time::Duration;

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyCode::{Char, Enter};
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};
use time::OffsetDateTime;
use time::format_description::well_known::Rfc3339;

use crate::ai::{ModelKind, ModelParams};
use crate::episode::RecordingSession;
use crate::session::Outcome;
use crate::solver::{SolveLimits, Solver};
use crate::study::{Condition, Next, ParticipantSession};

use super::app::Shared;
use super::game::{Game, Pace};
use super::keys::{Binding, bind, lookup};
use super::robot::ModelFactory;
use super::screen::{Screen, Transition};
use super::screens::play::{PlayInput, PlayOptions, render_game};
use super::view;
use questions::{RateInput, Rating, render_page, text_hints, text_key};

/// Keys of the study's text pages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PageInput {
    GoOn,
}

/// Enter only: Space is Interact in the kitchen, and a Space typed as a
/// kitchen ends must not skip the page that names the next partner.
static PAGE: [Binding<PageInput>; 1] = [bind(&[Enter], "go on", Some(("enter", "go on")), PageInput::GoOn)];
static LAST_PAGE: [Binding<PageInput>; 1] = [bind(&[Enter, Char('q')], "end the session", Some(("enter/q", "end")), PageInput::GoOn)];

/// The smallest terminal of the study's pages.
const PAGE_SIZE: (u16, u16) = (60, 18);

/// The time now, UTC, for the answers file.
fn now() -> String {
    OffsetDateTime::now_utc().format(&Rfc3339).unwrap_or_default()
}

enum Phase {
    Welcome,
    /// The page before a practice level (`None`) or trial `i`.
    Intro(Option<usize>),
    Playing {
        game: Box<Game>,
        trial: Option<usize>,
        label: String,
    },
    /// The kitchen just played, over: how it ended (recorded already), until
    /// Enter. The game's score is not shown, so it does not lead the answers.
    Ended {
        game: Box<Game>,
        trial: Option<usize>,
        label: String,
    },
    Rating {
        trial: Option<usize>,
        rating: Rating,
        /// The question's place among those asked here (1-based) and their number.
        place: (usize, usize),
    },
    Text(String),
    Thanks,
    /// A file could not be written: the session stops here (it resumes later).
    Failed(String),
}

pub struct StudyScreen {
    session: ParticipantSession,
    phase: Phase,
    /// What the welcome page says first (e.g. where a resumed session goes on).
    note: Option<String>,
    /// The practice level played next.
    practice: usize,
    /// Why the session stopped, once a file could not be written: read by
    /// `study run` after the screen is gone ([`StudyScreen::failure`]).
    failure: Arc<Mutex<Option<String>>>,
}

/// The model of a condition, with the wall clock for `mcts`'s budget.
fn factory(params: &ModelParams) -> ModelFactory {
    let origin = std::time::Instant::now();
    let params = ModelParams { clock: Some(crate::ai::mcts::Clock::new(move || origin.elapsed().as_micros() as u64)), ..params.clone() };
    Arc::new(move |kind: ModelKind, solver: Arc<Solver>, seed: u64| kind.build(solver, &params, seed))
}

/// A factory whose first model is `agent`, already started (the game
/// builds its model once per episode; `rest` after that).
fn started(agent: crate::agent::exec::ExecAgent, rest: ModelFactory) -> ModelFactory {
    let slot = Mutex::new(Some(agent));
    Arc::new(move |kind: ModelKind, solver: Arc<Solver>, seed: u64| match slot.lock().ok().and_then(|mut s| s.take()) {
        Some(a) => Box::new(a),
        None => rest(kind, solver, seed),
    })
}

fn pace(c: Option<&Condition>) -> Pace {
    c.and_then(|c| c.realtime_ms).map_or(Pace::TurnBased, |ms| Pace::Realtime(Duration::from_millis(ms)))
}

impl StudyScreen {
    /// The session's screen, on its welcome page; `note` is shown on it.
    pub fn new(session: ParticipantSession, note: Option<String>) -> StudyScreen {
        StudyScreen { session, phase: Phase::Welcome, note, practice: 0, failure: Arc::default() }
    }

    /// Where the screen puts the error that stopped the session, if one does.
    pub fn failure(&self) -> Arc<Mutex<Option<String>>> {
        self.failure.clone()
    }

    /// The session stops here on `e` (it resumes later).
    fn set_failed(&mut self, e: String) {
        tracing::error!("study: {e}");
        if let Ok(mut f) = self.failure.lock() {
            *f = Some(e.clone());
        }
        self.phase = Phase::Failed(e);
    }

    /// Where the answers file says to go on.
    fn go_on(&mut self) {
        let p = &self.session.protocol;
        let next = match self.session.next() {
            Next::Practice => Phase::Intro(None),
            Next::Play(i) => Phase::Intro(Some(i)),
            Next::Question { trial, question } => Phase::Rating {
                trial: Some(trial),
                rating: Rating::new(p.questions[question].clone()),
                place: (question + 1, p.questions.len()),
            },
            Next::EndQuestion(q) => {
                Phase::Rating { trial: None, rating: Rating::new(p.end_questions[q].clone()), place: (q + 1, p.end_questions.len()) }
            }
            Next::FreeText => Phase::Text(String::new()),
            Next::Done => match self.session.finish(&now()) {
                Ok(()) => Phase::Thanks,
                Err(e) => return self.set_failed(e.to_string()),
            },
        };
        self.phase = next;
    }

    fn fail(&mut self, r: std::io::Result<()>) -> bool {
        match r {
            Ok(()) => false,
            Err(e) => {
                self.set_failed(e.to_string());
                true
            }
        }
    }

    /// Begins the practice level or trial of the intro page.
    fn start(&mut self, trial: Option<usize>, app: &Shared) {
        let time = now();
        let p = &self.session.protocol;
        let (level, header, condition, path) = match trial {
            None => {
                let path = self.session.dir().join("practice");
                (&p.practice[self.practice].level, self.session.practice_header(self.practice, &time), p.conditions.first(), path)
            }
            Some(i) => {
                let t = self.session.trials[i];
                let header = self.session.trial_header(i, crate::episode::HumanSpec::Person, &time);
                (&p.levels[t.level].level, header, Some(&p.conditions[t.condition]), std::path::PathBuf::new())
            }
        };
        let (level, condition) = (level.clone(), condition.cloned());
        let mut header = header;
        // An outside partner (`exec:CMD`) starts before the episode file
        // exists, so that its header records the name it gives; one that
        // cannot start stops the session (it resumes at this trial).
        let mut agent = None;
        if let (Some(c), Some(_)) = (&condition, trial)
            && let Some(spec) = c.params.agent.as_deref().filter(|_| c.model == ModelKind::Exec)
        {
            let mut a = crate::agent::exec::ExecAgent::new(spec.clone(), crate::world::Agent::Robot, header.seed);
            if let Err(f) = a.start(&level, true) {
                return self.set_failed(format!("the partner of this trial (an outside agent) could not start: {f}"));
            }
            header.model_params.agent = Some(Box::new(a.spec().clone()));
            agent = Some(a);
        }
        let solver = Arc::new(Solver::new(&level));
        // Within the default limits: a level past them is scored against its bounds.
        let par = super::par::ParCell::ready(super::par::solve_now(&solver, SolveLimits::default()), super::par::ParSource::Solved);
        let seed = header.seed;
        let mut file = None;
        let recording = match trial {
            None => RecordingSession::create_in(&path, solver, header),
            Some(i) => self.session.begin_trial(i, &time).and_then(|path| {
                file = Some(path.clone());
                RecordingSession::create(&path, solver, header)
            }),
        };
        let recording = match recording {
            Ok(r) => r,
            // Said so when the episode file is not there: a message never points to a file that is not.
            Err(e) => match file.filter(|f| !f.exists()) {
                Some(_) => return self.set_failed(format!("{e} (the episode file was not created)")),
                None => return self.set_failed(e.to_string()),
            },
        };
        let (params, label) = match (&condition, trial) {
            (Some(c), Some(_)) => (c.params.clone(), c.label.clone()),
            _ => (ModelParams::default(), "practice partner".to_string()),
        };
        let factory = match agent {
            Some(a) => started(a, factory(&params)),
            None => factory(&params),
        };
        let game = Game::with_recording(recording, seed, par, factory, pace(condition.as_ref()), app.waker());
        self.phase = Phase::Playing { game: Box::new(game), trial, label };
    }

    /// After a key, tick or answer of the robot: the episode may be over;
    /// then it is recorded as such and its end is shown.
    fn after_step(&mut self) {
        let Phase::Playing { game, trial, .. } = &self.phase else { return };
        if let Some(e) = game.record_error() {
            let e = e.to_string();
            return self.set_failed(e);
        }
        let Some(outcome) = game.outcome() else { return };
        let trial = *trial;
        let r = match trial {
            None => {
                self.practice += 1;
                if self.practice < self.session.protocol.practice.len() { Ok(()) } else { self.session.practice_done(&now()) }
            }
            Some(i) => self.session.end_trial(i, outcome, &now()),
        };
        if self.fail(r) {
            return;
        }
        if let Phase::Playing { game, trial, label } = std::mem::replace(&mut self.phase, Phase::Welcome) {
            self.phase = Phase::Ended { game, trial, label };
        }
    }

    /// After the page of a kitchen's end: the next practice level, or where
    /// the answers file says.
    fn after_end(&mut self, trial: Option<usize>) {
        if trial.is_none() && self.practice < self.session.protocol.practice.len() {
            self.phase = Phase::Intro(None);
        } else {
            self.go_on();
        }
    }

    fn title(&self, trial: Option<usize>) -> String {
        match trial {
            Some(i) => format!("Trial {} of {}", self.session.trials[i].trial, self.session.trials.len()),
            None => "End of the session".into(),
        }
    }

    /// Blinded, and without a score unless the protocol asks for one.
    fn play_options(&self, label: &str) -> PlayOptions {
        PlayOptions { blind: Some(label.to_string()), hide_score: !self.session.protocol.show_score }
    }

    fn label(&self, i: usize) -> &str {
        &self.session.protocol.conditions[self.session.trials[i].condition].label
    }

    fn page(&self, app: &Shared) -> (String, Vec<Line<'static>>) {
        let theme = app.theme();
        let p = &self.session.protocol;
        match &self.phase {
            Phase::Welcome => {
                let mut body: Vec<Line<'static>> = Vec::new();
                if let Some(n) = &self.note {
                    body.push(Line::styled(n.clone(), theme.bad()));
                    body.push(Line::raw(""));
                }
                body.extend(p.instructions.trim().lines().map(|l| Line::raw(l.to_string())));
                body.push(Line::raw(""));
                body.push(Line::styled("Press Enter to begin.", theme.key()));
                (p.name.clone(), body)
            }
            Phase::Intro(None) => {
                let n = p.practice.len();
                let text = format!(
                    "Practice {} of {n}: a kitchen to get used to the keys, with a practice partner. It does not count.",
                    self.practice + 1
                );
                ("Practice".into(), vec![Line::raw(text), Line::raw(""), Line::styled("Press Enter to start.", theme.key())])
            }
            Phase::Intro(Some(i)) => {
                let body = vec![
                    Line::raw(format!("Your partner in this kitchen: {}.", self.label(*i))),
                    Line::raw(""),
                    Line::raw("Deliver every vegetable to a goal, together."),
                    Line::raw(""),
                    Line::styled("Press Enter to start.", theme.key()),
                ];
                (self.title(Some(*i)), body)
            }
            Phase::Rating { trial, rating, place: (k, n) } => {
                let mut body = Vec::new();
                if let Some(i) = trial {
                    body.push(Line::styled(format!("About {}, your partner in the kitchen you just played:", self.label(*i)), theme.dim()));
                    body.push(Line::raw(""));
                }
                body.extend(rating.lines(theme));
                (format!("{} · question {k} of {n}", self.title(*trial)), body)
            }
            Phase::Text(text) => {
                let q = p.free_text.as_ref().map_or(String::new(), |f| f.text.clone());
                let body = vec![
                    Line::styled(q, theme.title()),
                    Line::raw(""),
                    Line::raw(format!("{text}_")),
                    Line::raw(""),
                    Line::styled("Press Enter to send (you may leave it empty).", theme.dim()),
                ];
                (self.title(None), body)
            }
            Phase::Thanks => {
                let mut body = vec![Line::raw("Thank you for taking part! Your session is complete."), Line::raw("")];
                if let Some(code) = &p.completion_code {
                    body.extend([Line::raw("Your completion code:"), Line::styled(code.clone(), theme.title()), Line::raw("")]);
                }
                body.push(Line::raw(match &p.completion_url {
                    // `cobot serve` sends the browser there when the session ends.
                    Some(_) => "Press Enter to finish: your browser is sent back to the study's site.",
                    None => "Please tell the researcher that you are done.",
                }));
                ("Thank you".into(), body)
            }
            Phase::Failed(e) => (
                "The session stopped".into(),
                vec![
                    Line::styled(e.clone(), theme.bad()),
                    Line::raw(""),
                    Line::raw("Please call the researcher: the session can be resumed where it stopped."),
                ],
            ),
            Phase::Playing { .. } | Phase::Ended { .. } => (String::new(), Vec::new()),
        }
    }
}

/// The card over a kitchen that just ended: how, in plain words, and what
/// comes next.
struct EndCard<'a> {
    game: &'a Game,
    /// `None` for practice.
    partner: Option<&'a str>,
    theme: &'a crate::tui::Theme,
}

impl Widget for EndCard<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let EndCard { game, partner, theme } = self;
        let (t, done, all) = (game.session().t(), game.state().delivered.count_ones(), game.solver().level().n_items());
        let (title, style, what) = match game.outcome() {
            Some(Outcome::Success) => (" Kitchen done ", theme.good(), format!("Every vegetable delivered, in {t} steps.")),
            _ => (" Out of steps ", theme.bad(), format!("{done} of {all} vegetables delivered in {t} steps: the time is up.")),
        };
        let next = match partner {
            Some(label) => format!("Press Enter to answer a few questions about {label}."),
            None => "That was practice. Press Enter to go on.".into(),
        };
        let lines = vec![Line::raw(what), Line::raw(""), Line::styled(next, theme.key())];
        let width = 60u16.min(area.width);
        let rows: u16 = lines
            .iter()
            .map(|l| view::wrap_words(&l.to_string(), width.saturating_sub(2).max(1) as usize, usize::MAX).len().max(1) as u16)
            .sum();
        let rect = view::centered(area, width, rows + 2);
        Clear.render(rect, buf);
        let block = theme.block().title(Span::styled(title, style)).border_style(style);
        Paragraph::new(lines).wrap(Wrap { trim: false }).block(block).render(rect, buf);
    }
}

impl Screen for StudyScreen {
    fn key(&mut self, ev: &KeyEvent, app: &mut Shared) -> Transition {
        match &mut self.phase {
            Phase::Playing { game, .. } => {
                // Only the actions: no model keys, restart, level keys, help or quit.
                if let Some(PlayInput::Act(a)) = PlayInput::from_key_event(ev) {
                    game.human_key(a);
                }
                self.after_step();
            }
            Phase::Ended { trial, .. } => {
                if lookup(&PAGE, ev).is_some() {
                    let trial = *trial;
                    self.after_end(trial);
                }
            }
            Phase::Rating { trial, rating, .. } => {
                if let Some(v) = rating.key(ev) {
                    let (trial, id) = (*trial, rating.question.id.clone());
                    let r = self.session.answer(trial, &id, v, &now());
                    if !self.fail(r) {
                        self.go_on();
                    }
                }
            }
            Phase::Text(buf) => {
                if text_key(buf, ev) {
                    let text = buf.clone();
                    let r = self.session.free_text(&text, &now());
                    if !self.fail(r) {
                        self.go_on();
                    }
                }
            }
            Phase::Thanks | Phase::Failed(_) => {
                if lookup(&LAST_PAGE, ev).is_some() {
                    return Transition::Quit;
                }
            }
            Phase::Welcome => {
                if lookup(&PAGE, ev).is_some() {
                    self.note = None;
                    self.go_on();
                }
            }
            Phase::Intro(trial) => {
                if lookup(&PAGE, ev).is_some() {
                    let trial = *trial;
                    self.start(trial, app);
                }
            }
        }
        Transition::Stay
    }

    fn tick_period(&self, _app: &Shared) -> Option<Duration> {
        match &self.phase {
            Phase::Playing { game, .. } if game.outcome().is_none() => match game.pace() {
                Pace::Realtime(d) => Some(d),
                Pace::TurnBased => None,
            },
            _ => None,
        }
    }

    fn tick(&mut self, _app: &mut Shared) -> Transition {
        if let Phase::Playing { game, .. } = &mut self.phase {
            game.tick();
        }
        self.after_step();
        Transition::Stay
    }

    fn wake(&mut self, _app: &mut Shared) -> Transition {
        if let Phase::Playing { game, .. } = &mut self.phase {
            game.poll();
        }
        self.after_step();
        Transition::Stay
    }

    fn size(&self, _app: &Shared) -> (u16, u16) {
        match &self.phase {
            Phase::Playing { game, .. } | Phase::Ended { game, .. } => view::needed_size(game.solver().level()),
            _ => PAGE_SIZE,
        }
    }

    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer) {
        match &self.phase {
            Phase::Playing { game, label, .. } => {
                render_game(game, &self.play_options(label), false, app.theme(), area, buf);
                return;
            }
            Phase::Ended { game, label, trial } => {
                render_game(game, &self.play_options(label), false, app.theme(), area, buf);
                let partner = trial.map(|_| label.as_str());
                EndCard { game, partner, theme: app.theme() }.render(area, buf);
                return;
            }
            _ => {}
        }
        let (title, body) = self.page(app);
        render_page(&title, body, app.theme(), area, buf);
    }

    fn hints(&self, _app: &Shared) -> Vec<(&'static str, &'static str)> {
        match &self.phase {
            Phase::Playing { .. } => {
                let mut out = Vec::new();
                for h in PlayInput::bindings().filter(|b| matches!(b.input, PlayInput::Act(_))).filter_map(|b| b.hint) {
                    if !out.contains(&h) {
                        out.push(h);
                    }
                }
                out
            }
            Phase::Rating { .. } => RateInput::hints(),
            Phase::Text(_) => text_hints(),
            Phase::Thanks | Phase::Failed(_) => super::keys::hints(&LAST_PAGE),
            Phase::Welcome | Phase::Intro(_) | Phase::Ended { .. } => super::keys::hints(&PAGE),
        }
    }

    fn leave(&mut self) {
        // An unfinished trial is recorded as quit: it is played again on resume.
        if let Phase::Playing { game, .. } = &mut self.phase {
            game.quit();
        }
    }

    fn game(&self) -> Option<&Game> {
        match &self.phase {
            Phase::Playing { game, .. } => Some(game),
            _ => None,
        }
    }
    fn game_mut(&mut self) -> Option<&mut Game> {
        match &mut self.phase {
            Phase::Playing { game, .. } => Some(game),
            _ => None,
        }
    }
}
