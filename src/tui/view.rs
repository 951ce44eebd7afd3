//! The kitchen on screen: the board, the side panel (see `panel`) and the
//! status line of the last step, laid out for the terminal's size. The play
//! and the replay screens both draw a [`Scene`].

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

use crate::agent::SubGoal;
use crate::ai::{Explanation, ModelKind};
use crate::level::Level;
use crate::solver::Par;
use crate::world::{Action, Events, ItemId, JointAction, JointState};

use super::board::{self, Board, SMALLEST};
use super::feedback::{self, Status, Tone};
use super::game::Note;
use super::panel::Panel;
use super::theme::Theme;

/// The side panel's narrowest readable width.
pub const PANEL_MIN_W: u16 = 36;
/// The board takes larger cells only while the panel keeps this width.
pub const PANEL_W: u16 = 48;
/// Rows under the screen: the footer.
pub const FOOTER_H: u16 = 2;
/// Rows of the status line under the board.
pub const STATUS_H: u16 = 1;
/// The AI's guess of the person's item is marked on the board only when it
/// is at least this likely (models without a belief name it outright).
pub const MARK_CONFIDENCE: f64 = 0.5;

/// What the AI shows about the coming (or last) step.
#[derive(Clone, Debug)]
pub enum Thought<'a> {
    Explained { explanation: &'a Explanation, decision_us: Option<u64> },
    Thinking,
    Failed(&'a str),
    None,
}

/// Everything the board, the panel and the status line show at one moment.
pub struct Scene<'a> {
    pub level: &'a Level,
    /// `states[t]` is the state now; one more than `actions`.
    pub states: &'a [JointState],
    pub actions: &'a [JointAction],
    pub events: &'a [Events],
    /// Model switches and restarts, at the steps taken before them.
    pub notes: &'a [(usize, Note)],
    /// Par, `None` while it is being solved.
    pub par: Option<Par>,
    pub model: ModelKind,
    /// Blinded: the robot is shown under this label, with no model name,
    /// belief or predictions.
    pub blind: Option<&'a str>,
    /// A study trial: no par and no steps over it, nothing that tells the
    /// participant how well the team is doing (assets/STUDY.md).
    pub hide_score: bool,
    pub thought: Thought<'a>,
    /// The robot's decided next step, drawn on the board.
    pub robot_next: Option<Action>,
    /// The values, timings and full belief are shown (key `v`).
    pub details: bool,
    /// Who the human is: "you", or a simulated human's name.
    pub human: &'a str,
    /// One line under the score: turn-based, realtime, replay…
    pub mode: String,
    /// The tutorial's prompt, on the tutorial level.
    pub tutorial: Option<String>,
}

impl Scene<'_> {
    pub fn state(&self) -> &JointState {
        self.states.last().expect("a scene has a state")
    }
    pub fn t(&self) -> usize {
        self.actions.len()
    }
    /// The explanation the board marks and the panel show (none when blinded).
    pub fn explanation(&self) -> Option<&Explanation> {
        match &self.thought {
            Thought::Explained { explanation, .. } if self.blind.is_none() => Some(explanation),
            _ => None,
        }
    }
    pub fn status(&self) -> Option<Status> {
        feedback::status(self.level, self.states, self.actions, self.events, feedback::Voice::of(self.human))
    }
}

/// A model as the picker and the help list it: hotkey, name, what it does, thesis name.
pub fn model_line(kind: ModelKind, theme: &Theme) -> Line<'static> {
    let place = ModelKind::PARTNERS.iter().position(|k| *k == kind).map_or(0, |i| i + 1);
    Line::from(vec![
        Span::styled(format!("{place} {}", kind.name()), theme.robot()),
        Span::raw(format!(": {}", kind.behaviour())),
        Span::styled(format!(" ({})", kind.thesis_name()), theme.dim()),
    ])
}

/// The item a sub-goal names.
fn goal_item(g: Option<SubGoal>) -> Option<ItemId> {
    match g {
        Some(SubGoal::Item(i)) => Some(i),
        _ => None,
    }
}

/// The AI's guess of the person's sub-goal and how sure it is: its
/// predicted sub-goal, else the likeliest of its belief; `None` for the
/// confidence of a model without a belief.
pub fn human_guess(e: &Explanation) -> Option<(SubGoal, Option<f64>)> {
    // With a belief, a sub-goal outside it has probability 0; without one, it is unknown.
    let p_of = |g: SubGoal| (!e.belief.is_empty()).then(|| e.belief.iter().find(|(b, _)| *b == g).map_or(0.0, |(_, p)| *p));
    match e.predicted_goal {
        Some(g) => Some((g, p_of(g))),
        None => e.belief.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1)).map(|(g, p)| (g, Some(p))),
    }
}

/// The item the AI thinks the person is heading for, when it is sure enough to mark it.
pub fn predicted_human_item(e: &Explanation) -> Option<ItemId> {
    human_guess(e).filter(|(_, p)| p.is_none_or(|p| p >= MARK_CONFIDENCE)).and_then(|(g, _)| goal_item(Some(g)))
}

/// `text` cut into lines of at most `width` characters at spaces, at most
/// `max_lines` of them (the last ends with "..." when text is left over).
pub fn wrap_words(text: &str, width: usize, max_lines: usize) -> Vec<String> {
    let width = width.max(8);
    let mut lines: Vec<String> = textwrap_simple(text, width);
    if lines.len() > max_lines {
        lines.truncate(max_lines);
        if let Some(last) = lines.last_mut() {
            let keep: String = last.chars().take(width.saturating_sub(3)).collect();
            *last = format!("{keep}...");
        }
    }
    lines
}

/// Greedy word wrap at spaces; a word longer than the width is cut.
fn textwrap_simple(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for word in text.split_whitespace() {
        let word: String = word.chars().take(width).collect();
        if !cur.is_empty() && cur.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(&word);
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
}

/// A duration in µs, readably.
pub fn format_us(us: u64) -> String {
    if us < 1000 {
        format!("{us} us")
    } else if us < 1_000_000 {
        format!("{:.1} ms", us as f64 / 1e3)
    } else {
        format!("{:.2} s", us as f64 / 1e6)
    }
}

/// The board in its box.
fn render_board(scene: &Scene, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let block = theme.block().title(" kitchen ");
    let inner = block.inner(area);
    block.render(area, buf);
    let e = scene.explanation();
    let cells = scene.status().map(|s| s.cells).unwrap_or_default();
    Board {
        level: scene.level,
        state: scene.state(),
        human_mark: e.and_then(predicted_human_item),
        robot_mark: e.and_then(|e| goal_item(e.target)),
        // Blinded, the board shows no intent of the model either.
        robot_next: scene.robot_next.filter(|_| scene.blind.is_none()),
        highlights: &cells,
        theme,
        cell: board::fit(scene.level, inner.width, inner.height),
    }
    .render(inner, buf);
}

/// The status line: what the last step did, in plain words, and its style.
fn status_text(scene: &Scene, theme: &Theme) -> (String, Style) {
    match scene.status() {
        Some(s) if !s.text.is_empty() => {
            let style = match s.tone {
                Tone::Bad => theme.bad(),
                Tone::Good => theme.good(),
                Tone::Plain => theme.title(),
            };
            (s.text, style)
        }
        Some(_) => (String::new(), Style::new()),
        // A study has no help screen: the hint names only keys that work there.
        None if scene.blind.is_some() => ("Move with the arrow keys; Space picks up and delivers.".into(), theme.dim()),
        None => ("Move with the arrow keys; Space picks up and delivers; ? explains the game.".into(), theme.dim()),
    }
}

/// The board's box with cells of `cell`.
fn box_size(level: &Level, cell: board::CellSize) -> (u16, u16) {
    let (w, h) = board::board_size(level, cell);
    (w + 2, h + 2)
}

/// The smallest terminal the play and replay screens of a level fit in:
/// the compact layout (board and status line) with the smallest cells.
pub fn needed_size(level: &Level) -> (u16, u16) {
    let (w, h) = box_size(level, SMALLEST);
    (w.max(40), h + STATUS_H + FOOTER_H)
}

/// The board, the panel and the status line, laid out for `area`: the
/// board takes the largest cells that leave the panel its width; a
/// terminal too narrow for both puts the panel under the board, or leaves
/// it out. Returns where the panel went, if it has a place.
pub fn render_scene(scene: &Scene, theme: &Theme, area: Rect, buf: &mut Buffer) -> Option<Rect> {
    let level = scene.level;
    // The status takes a second row when it needs one and the terminal has it to spare.
    let (text, style) = status_text(scene, theme);
    let spare = area.height > needed_size(level).1 - FOOTER_H;
    let rows = if spare { 2 } else { STATUS_H as usize };
    let lines = wrap_words(&text, area.width.saturating_sub(1) as usize, rows);
    let [body, status] = Layout::vertical([Constraint::Fill(1), Constraint::Length(lines.len().max(1) as u16)]).areas(area);
    Paragraph::new(lines.into_iter().map(|l| Line::styled(format!(" {l}"), style)).collect::<Vec<_>>()).render(status, buf);
    let beside = body.width.saturating_sub(PANEL_MIN_W);
    let (small_w, _) = box_size(level, SMALLEST);
    if small_w <= beside {
        let roomy = body.width.saturating_sub(PANEL_W).max(small_w);
        let cell = board::fit(level, roomy - 2, body.height.saturating_sub(2));
        let (w, _) = box_size(level, cell);
        let [left, right] = Layout::horizontal([Constraint::Length(w), Constraint::Fill(1)]).areas(body);
        render_board(scene, theme, left, buf);
        Panel { scene, theme }.render(right, buf);
        return Some(right);
    }
    let cell = board::fit(level, body.width.saturating_sub(2), body.height.saturating_sub(2 + 6));
    let (w, h) = box_size(level, cell);
    let [top, below] = Layout::vertical([Constraint::Length(h.min(body.height)), Constraint::Fill(1)]).areas(body);
    let [_, board_area, _] =
        Layout::horizontal([Constraint::Fill(1), Constraint::Length(w.min(body.width)), Constraint::Fill(1)]).areas(top);
    render_board(scene, theme, board_area, buf);
    if below.height < 3 {
        return None;
    }
    Panel { scene, theme }.render(below, buf);
    Some(below)
}

/// The footer: key hints of the current screen, from its key table, in
/// whole hints (a hint never breaks across lines), as many lines as needed.
pub fn footer_lines(hints: &[(&'static str, &'static str)], theme: &Theme, width: u16) -> Vec<Line<'static>> {
    let sep = theme.sep();
    let sep_len = sep.chars().count();
    let width = width as usize;
    let mut lines: Vec<Line<'static>> = Vec::new();
    let mut cur: Vec<Span<'static>> = Vec::new();
    let mut used = 0;
    for (keys, what) in hints {
        let len = keys.chars().count() + 1 + what.chars().count();
        if used > 0 && used + sep_len + len > width {
            lines.push(Line::from(std::mem::take(&mut cur)));
            used = 0;
        }
        if used > 0 {
            cur.push(Span::styled(sep, theme.dim()));
            used += sep_len;
        }
        cur.push(Span::styled(keys.to_string(), theme.key()));
        cur.push(Span::raw(format!(" {what}")));
        used += len;
    }
    if !cur.is_empty() {
        lines.push(Line::from(cur));
    }
    lines
}

/// What a too-small terminal shows instead of a garbled screen.
pub fn render_too_small(need: (u16, u16), theme: &Theme, area: Rect, buf: &mut Buffer) {
    Clear.render(area, buf);
    let lines = vec![
        Line::styled("Terminal too small", theme.bad()),
        Line::raw(format!("it is {}x{}, this screen needs {}x{}", area.width, area.height, need.0, need.1)),
        Line::raw("enlarge the window, or press q to quit"),
    ];
    Paragraph::new(lines).wrap(Wrap { trim: true }).render(area, buf);
}

/// A small card across the middle of `area` (the panel, so the board stays
/// in sight; whole rows, so no cut-off text shows beside it): a big word
/// (the countdown's second, "Paused") over a line that says why.
pub fn render_card(big: &str, small: &str, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let width = area.width;
    let lines = wrap_words(small, width.saturating_sub(2) as usize, 3);
    let rect = centered(area, width, lines.len() as u16 + 3);
    Clear.render(rect, buf);
    let mut text = vec![Line::styled(big.to_string(), theme.title()).centered()];
    text.extend(lines.into_iter().map(|l| Line::raw(l).centered()));
    Paragraph::new(text).block(theme.block().border_style(theme.key())).render(rect, buf);
}

/// A centred rectangle of at most `w`×`h` inside `area`.
pub fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(area.width);
    let h = h.min(area.height);
    Rect { x: area.x + (area.width - w) / 2, y: area.y + (area.height - h) / 2, width: w, height: h }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_wrap_within_the_width_and_the_last_line_says_more() {
        assert_eq!(wrap_words("one two three four", 9, 5), vec!["one two", "three", "four"]);
        assert_eq!(wrap_words("one two three four", 9, 2), vec!["one two", "three..."]);
        assert!(wrap_words("", 10, 3).is_empty());
        assert!(wrap_words("a ".repeat(50).as_str(), 12, 3).iter().all(|l| l.chars().count() <= 12));
    }

    #[test]
    fn the_human_mark_needs_confidence() {
        let mut e = Explanation { belief: vec![(SubGoal::Item(0), 0.2), (SubGoal::Item(3), 0.8)], ..Explanation::default() };
        assert_eq!(predicted_human_item(&e), Some(3));
        e.predicted_goal = Some(SubGoal::Item(1));
        assert_eq!(predicted_human_item(&e), None, "item 1 has no weight in the belief: below the threshold");
        e.belief = vec![(SubGoal::Item(1), 0.5), (SubGoal::Item(3), 0.5)];
        assert_eq!(predicted_human_item(&e), Some(1), "at the threshold it is marked");
        e.belief = vec![(SubGoal::Item(1), 0.1), (SubGoal::Item(3), 0.9)];
        assert_eq!(predicted_human_item(&e), None, "10% is not marked");
        e.belief.clear();
        assert_eq!(predicted_human_item(&e), Some(1), "a model without a belief names it outright");
        e.predicted_goal = Some(SubGoal::Deliver);
        assert_eq!(predicted_human_item(&e), None, "a predicted delivery marks no item");
    }

    #[test]
    fn times() {
        assert_eq!(format_us(999), "999 us");
        assert_eq!(format_us(1500), "1.5 ms");
        assert_eq!(format_us(2_500_000), "2.50 s");
    }
}
