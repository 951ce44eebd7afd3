//! The kitchen on screen: the grid, its legend, the side panel with the AI's
//! explanation and the move log. The play and the replay screens both draw
//! a [`Scene`].

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

use crate::agent::SubGoal;
use crate::ai::{Explanation, ModelKind};
use crate::level::Level;
use crate::world::{Agent, Event, Events, ItemId, JointAction, JointState, Pos};

use super::theme::Theme;

/// Width of one grid cell in columns.
pub const CELL_W: u16 = 3;
/// The side panel's narrowest readable width.
pub const PANEL_MIN_W: u16 = 44;
/// Rows under the panels: the footer.
pub const FOOTER_H: u16 = 2;

/// What the AI shows about the coming (or last) step.
#[derive(Clone, Debug)]
pub enum Thought<'a> {
    Explained { explanation: &'a Explanation, decision_us: Option<u64> },
    Thinking,
    Failed(&'a str),
    None,
}

/// Everything the grid and the panel show at one moment.
pub struct Scene<'a> {
    pub level: &'a Level,
    pub state: &'a JointState,
    /// Steps taken so far.
    pub t: usize,
    pub par: u32,
    pub model: ModelKind,
    /// Blinded: the robot is shown under this label, with no model name,
    /// belief or predictions.
    pub blind: Option<&'a str>,
    pub thought: Thought<'a>,
    /// Past steps: (joint action, events), oldest first.
    pub history: Vec<(JointAction, Events)>,
    /// One line under the level's name: turn-based, realtime, replay…
    pub mode: String,
}

impl Scene<'_> {
    /// The explanation the board marks and the panel show (none when blinded).
    fn explanation(&self) -> Option<&Explanation> {
        match &self.thought {
            Thought::Explained { explanation, .. } if self.blind.is_none() => Some(explanation),
            _ => None,
        }
    }
}

/// A model as the picker and the help list it: its hotkey, name and thesis name.
pub fn model_line(kind: ModelKind, theme: &Theme) -> Line<'static> {
    let place = ModelKind::PARTNERS.iter().position(|k| *k == kind).map_or(0, |i| i + 1);
    Line::from(vec![Span::styled(format!("{place} {}", kind.name()), theme.robot()), Span::raw(format!(": {}", kind.thesis_name()))])
}

/// The item a sub-goal names.
fn goal_item(g: Option<SubGoal>) -> Option<ItemId> {
    match g {
        Some(SubGoal::Item(i)) => Some(i),
        _ => None,
    }
}

/// The item the robot thinks the human is heading for: its predicted
/// sub-goal, else the most likely one of its belief.
pub fn predicted_human_item(e: &Explanation) -> Option<ItemId> {
    match e.predicted_goal {
        Some(g) => goal_item(Some(g)),
        None => {
            let best = e.belief.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1))?;
            goal_item(Some(best.0))
        }
    }
}

/// The three columns of one cell.
fn cell(level: &Level, state: &JointState, p: Pos, marks: (Option<ItemId>, Option<ItemId>), theme: &Theme) -> Vec<Span<'static>> {
    if level.is_wall(p) {
        let w = theme.wall_glyph().to_string().repeat(CELL_W as usize);
        return vec![Span::styled(w, theme.wall())];
    }
    let goal = level.is_goal(p);
    let base = if goal { theme.goal() } else { Style::new() };
    let (left, right) = if goal { ('[', ']') } else { (' ', ' ') };
    let agent = Agent::BOTH.into_iter().find_map(|a| state.agent(a).filter(|s| s.pos == p).map(|s| (a, *s)));
    if let Some((agent, s)) = agent {
        let (ch, style) = match agent {
            Agent::Robot => ('R', theme.robot()),
            Agent::Human => ('H', theme.human()),
        };
        let held = s.holding.map(|i| {
            let letter = level.items[i as usize].letter;
            Span::styled(letter.to_string(), base.patch(theme.item(letter)))
        });
        return vec![
            Span::styled(left.to_string(), base),
            Span::styled(ch.to_string(), base.patch(style)),
            held.unwrap_or_else(|| Span::styled(right.to_string(), base)),
        ];
    }
    if let Some(i) = level.item_at(p).filter(|i| state.floor & (1 << i) != 0) {
        let letter = level.items[i as usize].letter;
        let (human_mark, robot_mark) = marks;
        let l = if human_mark == Some(i) {
            '>'
        } else if robot_mark == Some(i) {
            '('
        } else {
            ' '
        };
        let r = if human_mark == Some(i) && robot_mark != Some(i) {
            '<'
        } else if robot_mark == Some(i) {
            ')'
        } else {
            ' '
        };
        let mark_style = |c: char| match c {
            '>' | '<' => theme.human(),
            _ => theme.robot(),
        };
        return vec![
            Span::styled(l.to_string(), mark_style(l)),
            Span::styled(letter.to_string(), theme.item(letter)),
            Span::styled(r.to_string(), mark_style(r)),
        ];
    }
    if goal {
        return vec![Span::styled("[G]", base)];
    }
    vec![Span::raw(" "), Span::styled(theme.floor_glyph().to_string(), theme.floor()), Span::raw(" ")]
}

/// The grid's lines, one per row.
pub fn grid_lines(level: &Level, state: &JointState, explanation: Option<&Explanation>, theme: &Theme) -> Vec<Line<'static>> {
    let marks = (explanation.and_then(predicted_human_item), explanation.and_then(|e| goal_item(e.target)));
    (0..level.height)
        .map(|y| Line::from((0..level.width).flat_map(|x| cell(level, state, Pos::new(x, y), marks, theme)).collect::<Vec<_>>()))
        .collect()
}

/// The legend under the grid: agents, goal, items still in play, marks.
pub fn legend_lines(level: &Level, state: &JointState, theme: &Theme) -> Vec<Line<'static>> {
    let carry = |a: Agent| state.agent(a).and_then(|s| s.holding).map_or(String::new(), |i| format!(" +{}", level.item_name(i)));
    let mut lines = vec![
        Line::from(vec![Span::styled("R", theme.robot()), Span::raw(format!(" robot{}", carry(Agent::Robot)))]),
        Line::from(vec![Span::styled("H", theme.human()), Span::raw(format!(" you{}", carry(Agent::Human)))]),
        Line::from(vec![Span::styled("[G]", theme.goal()), Span::raw(" goal")]),
    ];
    let mut seen = Vec::new();
    for (i, item) in level.items.iter().enumerate() {
        if state.delivered & (1 << i) != 0 || seen.contains(&item.letter) {
            continue;
        }
        seen.push(item.letter);
        lines.push(Line::from(vec![Span::styled(item.letter.to_string(), theme.item(item.letter)), Span::raw(format!(" {}", item.name))]));
    }
    lines.push(Line::from(vec![Span::styled(">x<", theme.human()), Span::raw(" AI: you go here")]));
    lines.push(Line::from(vec![Span::styled("(x)", theme.robot()), Span::raw(" AI's target")]));
    lines
}

/// A sub-goal in words, e.g. "carrot (3,0)" or "deliver".
pub fn describe_goal(level: &Level, g: SubGoal) -> String {
    match g {
        SubGoal::Item(i) if (i as usize) < level.items.len() => format!("{} {}", level.item_name(i), level.items[i as usize].pos),
        SubGoal::Item(i) => format!("item {i}"),
        SubGoal::Deliver => "deliver".into(),
    }
}

/// A probability bar of `width` cells.
fn bar(p: f64, width: usize, theme: &Theme) -> String {
    let (full, empty) = theme.bar_glyphs();
    let n = ((p.clamp(0.0, 1.0) * width as f64).round() as usize).min(width);
    format!("{}{}", full.to_string().repeat(n), empty.to_string().repeat(width - n))
}

/// The events of a step in a few words.
fn describe_events(level: &Level, ev: &Events) -> String {
    ev.iter()
        .map(|e| match *e {
            Event::PickedUp { agent, item } => format!("{} picks {}", agent_short(agent), level.item_name(item)),
            Event::Delivered { agent, item } => format!("{} delivers {}", agent_short(agent), level.item_name(item)),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn agent_short(a: Agent) -> &'static str {
    match a {
        Agent::Robot => "R",
        Agent::Human => "H",
    }
}

fn delivered(level: &Level, state: &JointState) -> (u32, usize) {
    (state.delivered.count_ones(), level.n_items())
}

/// The explanation part of the panel.
fn thought_lines(scene: &Scene, theme: &Theme, width: usize) -> Vec<Line<'static>> {
    let level = scene.level;
    let mut out = vec![Line::styled("What the AI thinks", theme.title())];
    match &scene.thought {
        Thought::Thinking => out.push(Line::styled(" thinking...", theme.dim())),
        Thought::Failed(msg) => {
            out.push(Line::styled(format!(" the model failed: {msg}"), theme.bad()));
            out.push(Line::raw(" choose another with 1-9 or Tab"));
        }
        Thought::None => out.push(Line::styled(" (nothing recorded)", theme.dim())),
        Thought::Explained { explanation: e, decision_us } => {
            let mut said = false;
            if e.predicted_action.is_some() || e.predicted_goal.is_some() {
                let mut s = String::from(" you next: ");
                if let Some(a) = e.predicted_action {
                    s.push_str(a.name());
                }
                if let Some(g) = e.predicted_goal {
                    if e.predicted_action.is_some() {
                        s.push_str(", ");
                    }
                    s.push_str(&format!("{} {}", theme.arrow(), describe_goal(level, g)));
                }
                out.push(Line::from(vec![Span::raw(s)]).style(theme.human()));
                said = true;
            }
            if !e.belief.is_empty() {
                out.push(Line::raw(" belief over your sub-goal:"));
                let mut belief = e.belief.clone();
                belief.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
                let label_w = belief.iter().map(|(g, _)| describe_goal(level, *g).chars().count()).max().unwrap_or(0).min(18);
                let bar_w = width.saturating_sub(label_w + 10).clamp(4, 20);
                for (g, p) in belief.iter().take(6) {
                    let label: String = describe_goal(level, *g).chars().take(label_w).collect();
                    out.push(Line::from(vec![
                        Span::raw(format!("  {label:<label_w$} ")),
                        Span::styled(bar(*p, bar_w, theme), theme.bar()),
                        Span::raw(format!(" {:>3.0}%", p * 100.0)),
                    ]));
                }
                if belief.len() > 6 {
                    out.push(Line::styled(format!("  ... {} more", belief.len() - 6), theme.dim()));
                }
                said = true;
            }
            if let Some(g) = e.target {
                out.push(Line::from(vec![Span::raw(format!(" robot target: {}", describe_goal(level, g)))]).style(theme.robot()));
                said = true;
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
                said = true;
            }
            if !said {
                out.push(Line::styled(" (this model explains nothing)", theme.dim()));
            }
            if let Some(us) = decision_us {
                out.push(Line::styled(format!(" decided in {}", format_us(*us)), theme.dim()));
            }
        }
    }
    out
}

/// `text` cut into lines of at most `width` characters at spaces, at most
/// `max_lines` of them (the last ends with "..." when text is left over).
pub fn wrap_words(text: &str, width: usize, max_lines: usize) -> Vec<String> {
    let width = width.max(8);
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
    if lines.len() > max_lines {
        lines.truncate(max_lines);
        if let Some(last) = lines.last_mut() {
            let keep: String = last.chars().take(width.saturating_sub(3)).collect();
            *last = format!("{keep}...");
        }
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

/// The side panel: level, model, counts, the AI's explanation, the log.
pub struct Panel<'a, 'b> {
    pub scene: &'b Scene<'a>,
    pub theme: &'b Theme,
}

impl Widget for Panel<'_, '_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let Panel { scene, theme } = self;
        let level = scene.level;
        let block = theme.block().title(Line::styled(format!(" {} ", level.name), theme.title()));
        let inner = block.inner(area);
        block.render(area, buf);
        let (done, total) = delivered(level, scene.state);
        let mut lines = Vec::new();
        for l in wrap_words(&level.description, inner.width as usize, 3) {
            lines.push(Line::styled(l, theme.dim()));
        }
        let place = crate::ai::ModelKind::PARTNERS.iter().position(|k| *k == scene.model).map_or(String::new(), |i| format!("{} ", i + 1));
        let model = format!("{place}{}", scene.model.name());
        let thesis = scene.model.thesis_name();
        if let Some(label) = scene.blind {
            lines.push(Line::from(vec![Span::raw("AI "), Span::styled(label.to_string(), theme.robot())]));
        } else if 3 + model.len() + 2 + thesis.chars().count() <= inner.width as usize {
            lines.push(Line::from(vec![Span::raw("AI "), Span::styled(model, theme.robot()), Span::raw(format!(": {thesis}"))]));
        } else {
            lines.push(Line::from(vec![Span::raw("AI "), Span::styled(model, theme.robot())]));
            lines.push(Line::raw(format!("   {thesis}")));
        }
        lines.push(Line::from(vec![
            Span::raw("step T "),
            Span::styled(scene.t.to_string(), theme.title()),
            Span::raw("   par T* "),
            Span::styled(scene.par.to_string(), theme.title()),
            Span::raw(format!("   delivered {done}/{total}")),
        ]));
        lines.push(Line::styled(scene.mode.clone(), theme.dim()));
        lines.push(Line::raw(""));
        if scene.blind.is_none() {
            lines.extend(thought_lines(scene, theme, inner.width as usize));
            lines.push(Line::raw(""));
        }
        lines.push(Line::styled("Last moves", theme.title()));
        let used = lines.len() as u16;
        let room = inner.height.saturating_sub(used) as usize;
        let start = scene.history.len().saturating_sub(room);
        for (i, (ja, ev)) in scene.history.iter().enumerate().skip(start).rev() {
            let mut spans = vec![
                Span::styled(format!(" {:>3} ", i), theme.dim()),
                Span::styled("R ", theme.robot()),
                Span::raw(format!("{:<8} ", ja.robot.name())),
                Span::styled("H ", theme.human()),
                Span::raw(format!("{:<8} ", ja.human.name())),
            ];
            let evs = describe_events(level, ev);
            if !evs.is_empty() {
                spans.push(Span::styled(evs, theme.good()));
            }
            lines.push(Line::from(spans));
        }
        if scene.history.is_empty() {
            lines.push(Line::styled(" (none yet)", theme.dim()));
        }
        Paragraph::new(lines).render(inner, buf);
    }
}

/// The grid and its legend, in a bordered box.
pub struct Kitchen<'a, 'b> {
    pub scene: &'b Scene<'a>,
    pub theme: &'b Theme,
}

impl Widget for Kitchen<'_, '_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let Kitchen { scene, theme } = self;
        let level = scene.level;
        let block = theme.block().title(" kitchen ");
        let inner = block.inner(area);
        block.render(area, buf);
        let [grid, _, legend] =
            Layout::vertical([Constraint::Length(level.height as u16), Constraint::Length(1), Constraint::Fill(1)]).areas(inner);
        Paragraph::new(grid_lines(level, scene.state, scene.explanation(), theme)).render(grid, buf);
        let mut legend_text = legend_lines(level, scene.state, theme);
        if scene.blind.is_some() {
            // Blinded, no marks are drawn: their two legend lines go too.
            legend_text.truncate(legend_text.len().saturating_sub(2));
        }
        Paragraph::new(legend_text).render(legend, buf);
    }
}

/// The width of the kitchen box of a level.
pub fn kitchen_width(level: &Level) -> u16 {
    (level.width as u16 * CELL_W + 2).max(24)
}

/// The smallest terminal the play and replay screens of a level fit in.
pub fn needed_size(level: &Level) -> (u16, u16) {
    let legend = 3 + level.items.len().min(8) as u16 + 2;
    let kitchen_h = level.height as u16 + 1 + legend + 2;
    (kitchen_width(level) + PANEL_MIN_W, kitchen_h.max(20) + FOOTER_H)
}

/// The kitchen and panel side by side.
pub fn render_scene(scene: &Scene, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let [left, right] = Layout::horizontal([Constraint::Length(kitchen_width(scene.level)), Constraint::Fill(1)]).areas(area);
    Kitchen { scene, theme }.render(left, buf);
    Panel { scene, theme }.render(right, buf);
}

/// The footer: key hints of the current screen, from its key table.
pub fn render_footer(hints: &[(&str, &str)], theme: &Theme, area: Rect, buf: &mut Buffer) {
    let mut spans = Vec::new();
    for (i, (keys, what)) in hints.iter().enumerate() {
        if i > 0 {
            spans.push(Span::styled(theme.sep(), theme.dim()));
        }
        spans.push(Span::styled(keys.to_string(), theme.key()));
        spans.push(Span::raw(format!(" {what}")));
    }
    Paragraph::new(Line::from(spans)).wrap(Wrap { trim: true }).render(area, buf);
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

/// A centred rectangle of at most `w`×`h` inside `area`.
pub fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(area.width);
    let h = h.min(area.height);
    Rect { x: area.x + (area.width - w) / 2, y: area.y + (area.height - h) / 2, width: w, height: h }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ai::ActionValue;
    use crate::world::Action;

    #[test]
    fn words_wrap_within_the_width_and_the_last_line_says_more() {
        assert_eq!(wrap_words("one two three four", 9, 5), vec!["one two", "three", "four"]);
        assert_eq!(wrap_words("one two three four", 9, 2), vec!["one two", "three..."]);
        assert!(wrap_words("", 10, 3).is_empty());
        assert!(wrap_words("a ".repeat(50).as_str(), 12, 3).iter().all(|l| l.chars().count() <= 12));
    }

    #[test]
    fn the_human_mark_is_the_predicted_goal_else_the_likeliest_belief() {
        let mut e = Explanation { belief: vec![(SubGoal::Item(0), 0.2), (SubGoal::Item(3), 0.8)], ..Explanation::default() };
        assert_eq!(predicted_human_item(&e), Some(3));
        e.predicted_goal = Some(SubGoal::Item(1));
        assert_eq!(predicted_human_item(&e), Some(1));
        e.predicted_goal = Some(SubGoal::Deliver);
        assert_eq!(predicted_human_item(&e), None, "a predicted delivery marks no item");
    }

    #[test]
    fn bars_and_times() {
        let t = Theme { ascii: true, color: false };
        assert_eq!(bar(0.5, 10, &t), "#####-----");
        assert_eq!(bar(1.5, 4, &t), "####");
        assert_eq!(bar(-1.0, 4, &t), "----");
        assert_eq!(format_us(999), "999 us");
        assert_eq!(format_us(1500), "1.5 ms");
        assert_eq!(format_us(2_500_000), "2.50 s");
    }

    #[test]
    fn action_values_are_listed_best_first_within_the_width() {
        let level = Level::parse("name = \"x\"\nmap = \"\"\"\nR.a\n..H\nG..\n\"\"\"\n", "x").unwrap();
        let state = JointState::start(&level);
        let values = [(Action::Up, 9.0), (Action::Left, 7.5), (Action::Wait, 8.0)];
        let e = Explanation {
            action_values: values.iter().map(|&(action, value)| ActionValue { action, visits: 10, value }).collect(),
            ..Explanation::default()
        };
        let scene = Scene {
            level: &level,
            state: &state,
            t: 0,
            par: 4,
            model: ModelKind::PARTNERS[0],
            thought: Thought::Explained { explanation: &e, decision_us: None },
            blind: None,
            history: Vec::new(),
            mode: String::new(),
        };
        let text: Vec<String> =
            thought_lines(&scene, &Theme::default(), 60).iter().map(|l| l.spans.iter().map(|s| s.content.as_ref()).collect()).collect();
        assert!(text.contains(&" values (steps left): Left 7.5 Wait 8.0 Up 9.0".to_string()), "{text:?}");
        let narrow: Vec<String> =
            thought_lines(&scene, &Theme::default(), 36).iter().map(|l| l.spans.iter().map(|s| s.content.as_ref()).collect()).collect();
        assert!(narrow.contains(&" values (steps left): Left 7.5".to_string()), "{narrow:?}");
    }
}
