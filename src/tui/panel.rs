//! The side panel: the level's description, the score so far, what the
//! robot says it does (one sentence; values, timings and the full belief
//! behind `v`), the key to the board, and the move log.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

use crate::agent::SubGoal;
use crate::ai::{Explanation, ModelKind};
use crate::solver::Par;
use crate::world::{Action, Agent, Events};

use super::feedback::{self, noop_mark};
use super::game::Note;
use super::theme::Theme;
use super::view::{MARK_CONFIDENCE, Scene, Thought, format_us, human_guess, wrap_words};

pub struct Panel<'a, 'b> {
    pub scene: &'b Scene<'a>,
    pub theme: &'b Theme,
}

/// Units (a few spans each) packed into lines of at most `width`
/// characters, two spaces apart; a unit never breaks.
fn flow(units: Vec<Vec<Span<'static>>>, width: usize) -> Vec<Line<'static>> {
    flow_sep(units, width, "  ")
}

fn flow_sep(units: Vec<Vec<Span<'static>>>, width: usize, sep: &'static str) -> Vec<Line<'static>> {
    let mut lines = Vec::new();
    let mut cur: Vec<Span<'static>> = Vec::new();
    let mut used = 0;
    for unit in units {
        let len: usize = unit.iter().map(|s| s.content.chars().count()).sum();
        if used > 0 && used + sep.len() + len > width {
            lines.push(Line::from(std::mem::take(&mut cur)));
            used = 0;
        }
        if used > 0 {
            cur.push(Span::raw(sep));
            used += sep.len();
        }
        cur.extend(unit);
        used += len;
    }
    if !cur.is_empty() {
        lines.push(Line::from(cur));
    }
    lines
}

/// [`flow`] with single spaces.
fn flow_tight(units: Vec<Vec<Span<'static>>>, width: usize) -> Vec<Line<'static>> {
    flow_sep(units, width, " ")
}

/// Plain text wrapped whole to `width`, in `style`.
fn para(text: &str, width: usize, style: ratatui::style::Style) -> Vec<Line<'static>> {
    wrap_words(text, width, usize::MAX).into_iter().map(|l| Line::styled(l, style)).collect()
}

fn arrow_word(a: Action, theme: &Theme) -> String {
    let arrow = match (a, theme.ascii) {
        (Action::Up, false) => "↑ ",
        (Action::Down, false) => "↓ ",
        (Action::Left, false) => "← ",
        (Action::Right, false) => "→ ",
        _ => "",
    };
    format!("{arrow}{}", a.name().to_lowercase())
}

/// The robot's one sentence: what it goes for, its next step, and where
/// it thinks the person goes (only as sure as [`MARK_CONFIDENCE`]).
pub fn robot_sentence(scene: &Scene, e: &Explanation, theme: &Theme) -> String {
    let level = scene.level;
    let holding = scene.state().robot.and_then(|r| r.holding);
    let mut s = String::from("Robot: ");
    match (holding, e.target) {
        (Some(i), _) => s.push_str(&format!("I'll deliver the {}.", level.item_name(i))),
        // A fixed plan can name an item already taken: the robot says so rather than promise it.
        (None, Some(SubGoal::Item(i))) if scene.state().floor & (1 << i) == 0 => {
            s.push_str(&format!("My plan was the {}, but it is taken.", level.item_name(i)))
        }
        (None, Some(SubGoal::Item(i))) => s.push_str(&format!("I'll fetch the {}, then deliver.", level.item_name(i))),
        (None, Some(SubGoal::Deliver)) | (None, None) => {}
    }
    if let Some(a) = scene.robot_next {
        s.push_str(&format!(" Next step: {}.", arrow_word(a, theme)));
    }
    let (you, your) = if scene.human == "you" { ("you're", "you") } else { ("the human is", "the human") };
    match human_guess(e) {
        Some((SubGoal::Item(i), p)) if p.is_none_or(|p| p >= MARK_CONFIDENCE) => {
            let sure = p.map_or(String::new(), |p| format!(" ({:.0}%)", p * 100.0));
            s.push_str(&format!(" I think {you} going for the {}{sure}.", level.item_name(i)));
        }
        Some((SubGoal::Deliver, p)) if p.is_none_or(|p| p >= MARK_CONFIDENCE) => {
            s.push_str(&format!(" I think {your} will deliver next."));
        }
        Some(_) => s.push_str(&format!(" I'm not sure yet where {you} going.")),
        None => {}
    }
    if s == "Robot: " {
        s.push_str("I follow my plan.");
    }
    s
}

/// A probability bar of `width` cells.
fn bar(p: f64, width: usize, theme: &Theme) -> String {
    let (full, empty) = theme.bar_glyphs();
    let n = ((p.clamp(0.0, 1.0) * width as f64).round() as usize).min(width);
    format!("{}{}", full.to_string().repeat(n), empty.to_string().repeat(width - n))
}

/// The details behind `v`: the full belief, the action values, the decision time.
fn details(scene: &Scene, e: &Explanation, decision_us: Option<u64>, theme: &Theme, width: usize) -> Vec<Line<'static>> {
    let level = scene.level;
    let mut out = Vec::new();
    if !e.belief.is_empty() {
        out.push(Line::raw(" belief over the human's sub-goal:"));
        let mut belief = e.belief.clone();
        belief.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let label_w = belief.iter().map(|(g, _)| g.describe_at(level).chars().count()).max().unwrap_or(0).min(18);
        let bar_w = width.saturating_sub(label_w + 10).clamp(4, 20);
        for (g, p) in belief.iter().take(6) {
            let label: String = g.describe_at(level).chars().take(label_w).collect();
            out.push(Line::from(vec![
                Span::raw(format!("  {label:<label_w$} ")),
                Span::styled(bar(*p, bar_w, theme), theme.bar()),
                Span::raw(format!(" {:>3.0}%", p * 100.0)),
            ]));
        }
        if belief.len() > 6 {
            out.push(Line::styled(format!("  ... {} more", belief.len() - 6), theme.dim()));
        }
    }
    if let Some(a) = e.predicted_action {
        out.push(Line::raw(format!(" the human's next step, predicted: {}", a.name())));
    }
    if !e.action_values.is_empty() {
        let mut vals = e.action_values.clone();
        vals.sort_by(|a, b| a.value.total_cmp(&b.value).then(a.action.cmp(&b.action)));
        // As many actions as the panel's width holds, best first.
        let mut s = String::from(" values (steps left):");
        for v in &vals {
            let part = format!(" {} {:.1}", v.action.name(), v.value);
            if s.chars().count() + part.chars().count() > width.saturating_sub(2) {
                break;
            }
            s.push_str(&part);
        }
        out.push(Line::raw(s));
    }
    if let Some(us) = decision_us {
        out.push(Line::styled(format!(" decided in {}", format_us(us)), theme.dim()));
    }
    out
}

/// What the robot says about the coming (or last) step.
fn robot_lines(scene: &Scene, theme: &Theme, width: usize) -> Vec<Line<'static>> {
    if let Some(label) = scene.blind {
        return vec![Line::from(vec![Span::raw("AI partner: "), Span::styled(label.to_string(), theme.robot())])];
    }
    let place = ModelKind::PARTNERS.iter().position(|k| *k == scene.model).map_or(String::new(), |i| format!("{} ", i + 1));
    let mut words = vec![vec![Span::raw("AI"), Span::raw(" "), Span::styled(format!("{place}{}:", scene.model.name()), theme.robot())]];
    words.extend(scene.model.behaviour().split(' ').map(|w| vec![Span::raw(w.to_string())]));
    let mut out = flow_tight(words, width);
    // A name that has its own parentheses ("… (beyond the thesis)") is not put in more.
    let name = scene.model.thesis_name();
    let name = if name.contains('(') { name.to_string() } else { format!("({name})") };
    out.extend(para(&name, width, theme.dim()));
    match &scene.thought {
        Thought::Thinking => out.push(Line::styled("Robot: thinking...", theme.dim())),
        Thought::Failed(msg) => {
            out.extend(para(&format!("The model failed: {msg}"), width, theme.bad()));
            out.push(Line::raw("Choose another with 1-9 or Tab."));
        }
        Thought::None => {}
        Thought::Explained { explanation, decision_us } => {
            out.extend(para(&robot_sentence(scene, explanation, theme), width, theme.robot()));
            if let Some(f) = explanation.fallback {
                out.extend(para(&f.describe(), width, theme.dim()));
            }
            // A conflict rule changed the model's move: say which, and why.
            if let Some(why) = explanation.giving_way.as_deref().filter(|w| !w.is_empty()) {
                out.extend(para(&format!("giving way: {why}"), width, theme.dim()));
            }
            if scene.details {
                out.extend(details(scene, explanation, *decision_us, theme, width));
            }
        }
    }
    out
}

/// The key to the board: cooks, goal, the items left, the marks.
fn legend(scene: &Scene, theme: &Theme, width: usize) -> Vec<Line<'static>> {
    let level = scene.level;
    let state = scene.state();
    let carry = |a: Agent| state.agent(a).and_then(|s| s.holding).map_or(String::new(), |i| format!(" +{}", level.item_name(i)));
    let mut units = vec![
        vec![
            Span::styled("R", theme.cook_cell(Agent::Robot).patch(theme.cook_letter())),
            Span::raw(format!(" robot{}", carry(Agent::Robot))),
        ],
        vec![
            Span::styled("H", theme.cook_cell(Agent::Human).patch(theme.cook_letter())),
            Span::raw(format!(" {}{}", scene.human, carry(Agent::Human))),
        ],
        vec![Span::styled("[G]", theme.goal_cell().patch(theme.goal_mark())), Span::raw(" goal")],
    ];
    let mut seen = Vec::new();
    for (i, item) in level.items.iter().enumerate() {
        if state.delivered & (1 << i) != 0 || seen.contains(&item.letter) {
            continue;
        }
        seen.push(item.letter);
        units.push(vec![Span::styled(item.letter.to_string(), theme.item(item.letter)), Span::raw(format!(" {}", item.name))]);
    }
    if scene.blind.is_none() {
        units.push(vec![Span::styled(format!("{}x", theme.human_mark_glyph()), theme.human()), Span::raw(" AI's guess of your item")]);
        units.push(vec![Span::styled(format!("x{}", theme.robot_mark_glyph()), theme.robot()), Span::raw(" robot's target")]);
    }
    flow(units, width)
}

/// The events of a step in a few words.
fn describe_events(scene: &Scene, ev: &Events) -> String {
    ev.iter().map(|e| e.describe_short(scene.level)).collect::<Vec<_>>().join(", ")
}

fn note_line(note: Note, theme: &Theme) -> Line<'static> {
    let text = match note {
        Note::ModelSwitch { from, to } => format!("     model {} {} {}", from.name(), theme.arrow(), to.name()),
        Note::Restart(n) => format!("     restarted: attempt {n}"),
    };
    Line::styled(text, theme.robot())
}

/// The move log, newest first, in at most `room` lines: each step with its
/// no-op marks, model switches and restarts between them.
fn log_lines(scene: &Scene, theme: &Theme, room: usize, width: usize) -> Vec<Line<'static>> {
    let mut out = Vec::new();
    let t = scene.t();
    // A blinded game does not say which model took over.
    let blind = scene.blind.is_some();
    let notes_at = move |k: usize| {
        scene.notes.iter().filter(move |(at, n)| *at == k && !(blind && matches!(n, Note::ModelSwitch { .. }))).rev().map(|(_, n)| *n)
    };
    for n in notes_at(t) {
        out.push(note_line(n, theme));
    }
    for i in (0..t).rev() {
        if out.len() >= room {
            break;
        }
        let (ja, ev) = (scene.actions[i], scene.events.get(i).copied().unwrap_or_default());
        let f = feedback::explain(scene.level, &scene.states[i], ja, &scene.states[i + 1], &ev);
        let cook = |a: Action, o| {
            let mark = noop_mark(o, theme.ascii).map_or(String::new(), |m| format!(" {m}"));
            format!("{:<12}", format!("{}{mark}", a.name()))
        };
        let mut spans = vec![
            Span::styled(format!(" {:>3} ", i + 1), theme.dim()),
            Span::styled("R ", theme.robot()),
            Span::raw(cook(ja.robot, f.robot)),
            Span::styled(" H ", theme.human()),
            Span::raw(cook(ja.human, f.human)),
        ];
        let evs = describe_events(scene, &ev);
        if !evs.is_empty() {
            // Cut to the panel with a mark, not silently at its border.
            let used: usize = spans.iter().map(|s| s.content.chars().count()).sum();
            let room = width.saturating_sub(used + 1);
            let more = if theme.ascii { "..." } else { "…" };
            let evs = if evs.chars().count() > room {
                format!("{}{more}", evs.chars().take(room.saturating_sub(more.chars().count())).collect::<String>())
            } else {
                evs
            };
            spans.push(Span::styled(format!(" {evs}"), theme.good()));
        }
        out.push(Line::from(spans));
        for n in notes_at(i) {
            out.push(note_line(n, theme));
        }
    }
    if t == 0 && out.is_empty() {
        out.push(Line::styled(" (none yet)", theme.dim()));
    }
    out.truncate(room);
    out
}

/// The rows of "Last moves" that the level's description leaves free once
/// the game has moves to show (before, the description may take them).
const MIN_LOG_LINES: usize = 3;

impl Widget for Panel<'_, '_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let Panel { scene, theme } = self;
        let level = scene.level;
        let block = theme.block().title(Line::styled(format!(" {} ", level.name), theme.title()));
        let inner = block.inner(area);
        block.render(area, buf);
        let width = inner.width as usize;
        let state = scene.state();
        let t = scene.t();
        let mut lines = scene.tutorial.as_deref().map_or_else(Vec::new, |t| para(t, width, theme.key()));
        let sep = theme.sep().trim().to_string();
        let par = super::par::show(scene.par, theme);
        let mut score = vec![vec![Span::styled(format!("steps {t}"), theme.title())]];
        if !scene.hide_score {
            score.push(vec![Span::raw(format!("{sep} best possible {par}"))]);
            if let Some(over) = scene.par.and_then(Par::exact).and_then(|u| (t as u32).checked_sub(u)).filter(|&o| o > 0) {
                score.push(vec![Span::styled(format!("{sep} +{over}"), theme.bad())]);
            }
        }
        score.push(vec![Span::raw(format!("{sep} delivered {}/{}", state.delivered.count_ones(), level.n_items()))]);
        lines.extend(flow_tight(score, width));
        if !scene.mode.is_empty() {
            // Wrapped, not cut: the realtime line lists every key waiting.
            lines.extend(para(&scene.mode, width, theme.dim()));
        }
        lines.extend(robot_lines(scene, theme, width));
        lines.extend(legend(scene, theme, width));
        lines.push(Line::styled("Last moves", theme.title()));
        // The level's description gives way first, down to one line, so a
        // short panel still shows the last moves.
        let tutorial = scene.tutorial.as_deref().map_or(0, |t| para(t, width, theme.key()).len());
        let log = if t == 0 { 1 } else { MIN_LOG_LINES };
        let spare = (inner.height as usize).saturating_sub(lines.len() + log).max(1);
        // A level's description may tell what a model does (e.g. 04's): a
        // blinded game, a study's, leaves it to the study's instructions.
        let description = if scene.blind.is_none() { wrap_words(&level.description, width, spare) } else { Vec::new() };
        let at = tutorial.min(lines.len());
        lines.splice(at..at, description.into_iter().map(Line::raw));
        let room = (inner.height as usize).saturating_sub(lines.len());
        lines.extend(log_lines(scene, theme, room, width));
        Paragraph::new(lines).render(inner, buf);
    }
}
