//! The end screen: the ended game under a card with T, T*, C and where the
//! episode was recorded.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyCode::{Backspace, Char, Enter, Esc};
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

use crate::session::{Outcome, collaboration_score};
use crate::solver::Par;

use super::super::app::Shared;
use super::super::feedback;
use super::super::game::Game;
use super::super::keys::{self, Binding, bind, lookup};
use super::super::par;
use super::super::screen::{Screen, Transition};
use super::super::theme::Theme;
use super::super::view::{self, centered};
use super::picker::Picker;
use super::play::{self, PlayOptions, render_game};

/// Keys of the end screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndInput {
    Retry,
    NextLevel,
    PrevLevel,
    Picker,
    Quit,
}

static END: [Binding<EndInput>; 5] = [
    bind(&[Char('r')], "play the level again", Some(("r", "retry")), EndInput::Retry),
    bind(&[Char('n'), Enter], "next level", Some(("n/enter", "next level")), EndInput::NextLevel),
    bind(&[Char('p')], "previous level", None, EndInput::PrevLevel),
    bind(&[Char('b'), Backspace], "back to the level picker", Some(("b", "levels")), EndInput::Picker),
    bind(&[Char('q'), Esc], "quit", Some(("q", "quit")), EndInput::Quit),
];

impl EndInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&END, ev)
    }
    pub fn bindings() -> &'static [Binding<EndInput>] {
        &END
    }
}

pub struct End {
    game: Box<Game>,
    options: PlayOptions,
    /// The player's best C on the level before this episode (`Some(None)`:
    /// none yet); `None` when unknown (nothing is recorded).
    best_before: Option<Option<f64>>,
}

impl End {
    /// The end screen of a game that is over.
    pub fn new(game: Box<Game>, options: PlayOptions) -> End {
        End { game, options, best_before: None }
    }
    /// The best C before this episode, to say "new best" or show the record.
    pub fn with_best_before(mut self, best: Option<Option<f64>>) -> End {
        self.best_before = best;
        self
    }
}

impl Screen for End {
    fn key(&mut self, ev: &KeyEvent, app: &mut Shared) -> Transition {
        let Some(input) = EndInput::from_key_event(ev) else { return Transition::Stay };
        match input {
            EndInput::Retry => Transition::Replace(play::start_with(app, app.selected, self.options.clone())),
            EndInput::NextLevel => Transition::Replace(play::start_with(app, app.shift_level(1), self.options.clone())),
            EndInput::PrevLevel => Transition::Replace(play::start_with(app, app.shift_level(-1), self.options.clone())),
            EndInput::Picker => Transition::Replace(Box::new(Picker)),
            EndInput::Quit => Transition::Quit,
        }
    }

    fn size(&self, _app: &Shared) -> (u16, u16) {
        view::needed_size(self.game.solver().level())
    }

    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer) {
        render_game(&self.game, &self.options, app.details, app.theme(), area, buf);
        if let Some(outcome) = self.game.outcome() {
            EndCard { game: &self.game, outcome, options: &self.options, best_before: self.best_before, theme: app.theme() }
                .render(area, buf);
        }
    }

    fn hints(&self, _app: &Shared) -> Vec<(&'static str, &'static str)> {
        keys::hints(&END)
    }

    fn game(&self) -> Option<&Game> {
        Some(&self.game)
    }
    fn game_mut(&mut self) -> Option<&mut Game> {
        Some(&mut self.game)
    }
}

/// The par and score lines of the card, and C (for the stars): T*/T, or
/// with bounds the proved L/T, which the true C is never below; nothing
/// while par is still being solved (the card is drawn again when it is in).
fn score_lines(par: Option<Par>, t: usize, outcome: Outcome, style: Style, theme: &Theme) -> (Option<f64>, Vec<Line<'static>>) {
    let success = outcome == Outcome::Success;
    let ratio = |x: u32| collaboration_score(outcome, t, x);
    let show = |c: Option<f64>| c.map_or("- (not finished)".to_string(), |c| format!("{c:.2}"));
    let shown = par::show(par, theme);
    match par {
        None => (None, vec![Line::raw(format!("par T* = {shown}   C = T*/T = {}", if success { &shown } else { "- (not finished)" }))]),
        Some(Par::Exact(t_star)) => (
            ratio(t_star),
            vec![
                Line::from(vec![
                    Span::raw(format!("par T* = {shown}   ")),
                    Span::styled(format!("C = T*/T = {}", show(ratio(t_star))), style),
                ]),
                Line::raw(format!("An ideal partner (joint AI with a joint human) takes T = T* = {t_star}: C = 1.00.")),
            ],
        ),
        Some(Par::Bounds { lower, upper }) => {
            let c = ratio(lower);
            let cmp = if theme.ascii { ">=" } else { "≥" };
            let mut lines = vec![Line::from(vec![
                Span::raw(format!("par T* {shown}   ")),
                Span::styled(c.map_or_else(|| "C = - (not finished)".to_string(), |c| format!("C = T*/T {cmp} {c:.2}")), style),
            ])];
            // U/T is no score: above 1 when the team beat the best plan found.
            let plan = match (upper, success && t > 0) {
                (Some(u), true) => format!("; the best plan found takes {u} steps, you took {t} (U/T = {:.2})", u as f64 / t as f64),
                (Some(u), false) => format!("; the best plan found takes {u} steps"),
                (None, _) => String::new(),
            };
            lines.push(Line::raw(format!("T* was not found within the solve budget: C is scored against its lower bound {lower}{plan}.")));
            (c, lines)
        }
    }
}

/// The card over the kitchen.
struct EndCard<'a> {
    game: &'a Game,
    outcome: Outcome,
    options: &'a PlayOptions,
    best_before: Option<Option<f64>>,
    theme: &'a Theme,
}

impl Widget for EndCard<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let EndCard { game: g, outcome, options, best_before, theme } = self;
        let level = g.solver().level();
        let t = g.session().t();
        let (title, style) = match outcome {
            Outcome::Success => (" Level complete ", theme.good()),
            Outcome::OutOfSteps => (" Out of steps ", theme.bad()),
            Outcome::Quit => (" Left early ", theme.dim()),
        };
        let done = g.state().delivered.count_ones();
        let (c, score) = score_lines(g.par(), t, outcome, style, theme);
        // With bounds C is the proved L/T: the true C is at least that.
        let is = if matches!(g.par(), Some(Par::Bounds { .. })) { if theme.ascii { ">=" } else { "≥" } } else { "=" };
        let partner = match &options.blind {
            Some(label) => label.clone(),
            None => format!("{} ({})", g.model().name(), g.model().thesis_name()),
        };
        let mut lines = vec![Line::raw(format!("{done} of {} items delivered in T = {t} steps.", level.n_items()))];
        lines.push(score[0].clone());
        lines.push(Line::raw(format!("AI partner at the end: {partner}")));
        lines.extend(score.into_iter().skip(1));
        if let Some(c) = c {
            // Stars: 3 within 5% of the best possible team, 2 within 25%, else 1.
            let stars = if c >= 0.95 {
                3
            } else if c >= 0.75 {
                2
            } else {
                1
            };
            let (on, off) = if theme.ascii { ("*", ".") } else { ("★", "☆") };
            let mut top = vec![Span::styled(format!("{}{}  team score C {is} {c:.2}", on.repeat(stars), off.repeat(3 - stars)), style)];
            match best_before {
                // Scores are shown to two places: a gain that does not show there is no new best.
                Some(Some(b)) if (c * 100.0).round() <= (b * 100.0).round() => {
                    top.push(Span::styled(format!("  (your best: {b:.2})"), theme.dim()))
                }
                Some(Some(b)) => top.push(Span::styled(format!("  new best! (was {b:.2})"), theme.good())),
                Some(None) => top.push(Span::styled("  new best!", theme.good())),
                None => {}
            }
            lines.insert(0, Line::from(top));
        }
        let s = g.session();
        let pm = feedback::post_mortem(level, s.states(), s.actions(), s.events());
        lines.push(Line::styled("Where the steps went:", theme.title()));
        lines.push(Line::raw(format!(
            " collisions {} · on the goal while the other waited {} · idle: you {}, robot {}",
            pm.collisions, pm.goal_blocking, pm.idle.1, pm.idle.0
        )));
        lines.push(Line::raw(""));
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
        // Rows as the words wrap (a long message, such as a full disk's, is not cut).
        let text = |l: &Line| l.spans.iter().map(|s| s.content.as_ref()).collect::<String>();
        let rows: u16 = lines.iter().map(|l| view::wrap_words(&text(l), inner_w, usize::MAX).len().max(1) as u16).sum();
        let rect = centered(area, width, rows + 2);
        Clear.render(rect, buf);
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(theme.block().title(Line::styled(title, style)).border_style(style))
            .render(rect, buf);
    }
}
