//! The help overlay, in pages: how to play, the keys of the screen under
//! it (from that screen's key table), and the AI partners by what they do.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyCode::{BackTab, Char, Enter, Esc, Left, Right, Tab};
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

use crate::ai::ModelKind;

use super::super::app::Shared;
use super::super::keys::{self, Binding, bind, lookup};
use super::super::screen::{Screen, Transition};
use super::super::theme::Theme;
use super::super::view::centered;

/// Keys of the help overlay.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HelpInput {
    Close,
    NextPage,
    PrevPage,
}

static HELP: [Binding<HelpInput>; 3] = [
    bind(&[Right, Tab, Char('l')], "next page", Some(("<- ->", "page")), HelpInput::NextPage),
    bind(&[Left, BackTab, Char('h')], "previous page", Some(("<- ->", "page")), HelpInput::PrevPage),
    bind(&[Char('?'), Esc, Char('q'), Enter, Char(' ')], "close the help", Some(("?/esc", "close help")), HelpInput::Close),
];

impl HelpInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&HELP, ev)
    }
    pub fn bindings() -> &'static [Binding<HelpInput>] {
        &HELP
    }
}

/// The rules in a newcomer's words: the first page of the help.
pub fn how_to_play(theme: &Theme) -> Vec<Line<'static>> {
    let k = |s: &'static str| Span::styled(s, theme.key());
    vec![
        Line::raw("You (H) and an AI robot (R) share a kitchen. Together, bring every vegetable to a goal cell G."),
        Line::raw(""),
        Line::from(vec![k("Move"), Span::raw(" with the arrow keys (or WASD, hjkl). "), k("Wait"), Span::raw(" with '.'.")]),
        Line::from(vec![k("Interact"), Span::raw(" with Space: on a vegetable it picks it up; on a goal it delivers what you carry.")]),
        Line::raw("One item per hand: deliver it before you pick up the next."),
        Line::raw("One cook per cell: if you both step into the same cell, or try to swap places, both stay where you are."),
        Line::raw("You and the robot move at the same time: every key is one step for both, waiting included."),
        Line::raw(""),
        Line::from(vec![
            Span::styled("The score. ", theme.title()),
            Span::raw(
                "The best possible team needs T* steps (\"best possible\"); you took T. Your score is C = T*/T: 1.00 is a perfect team, more steps score less.",
            ),
        ]),
        Line::raw(""),
        Line::styled("The robot says what it is doing in the panel, and marks its guess of your vegetable on the board.", theme.dim()),
    ]
}

/// The keys page: one row per binding, the label column as wide as the
/// longest label, the model keys as one row.
pub fn key_rows<I: 'static>(
    bindings: impl Iterator<Item = &'static Binding<I>>,
    is_model: impl Fn(&I) -> Option<usize>,
    theme: &Theme,
) -> Vec<Line<'static>> {
    let rows: Vec<&Binding<I>> = bindings.collect();
    let n = ModelKind::PARTNERS.len();
    let model_label = if n > 1 { format!("1-{n}") } else { "1".into() };
    let width =
        rows.iter().map(|b| if is_model(&b.input).is_some() { model_label.len() } else { b.label().chars().count() }).max().unwrap_or(0)
            + 2;
    let mut out = Vec::new();
    for b in rows {
        match is_model(&b.input) {
            Some(0) => out.push(Line::from(vec![
                Span::styled(format!(" {model_label:<width$}"), theme.key()),
                Span::raw("choose the AI partner (see the next page)"),
            ])),
            Some(_) => {}
            None => out.push(Line::from(vec![Span::styled(format!(" {:<width$}", b.label()), theme.key()), Span::raw(b.help)])),
        }
    }
    out
}

/// The AI partners page: each model by what it does, the thesis name second.
pub fn partners(theme: &Theme) -> Vec<Line<'static>> {
    let mut out = vec![Line::raw("Choose a partner with its number key. A switch takes effect from the next step."), Line::raw("")];
    for (i, k) in ModelKind::PARTNERS.iter().enumerate() {
        out.push(Line::from(vec![
            Span::styled(format!(" {} {}", i + 1, k.name()), theme.robot()),
            Span::raw(format!(": {}", k.behaviour())),
        ]));
        out.push(Line::styled(format!("     in the thesis: {}", k.thesis_name()), theme.dim()));
    }
    out
}

/// One page of the help.
pub struct Page {
    pub title: &'static str,
    pub lines: Vec<Line<'static>>,
}

pub struct Help {
    pages: Vec<Page>,
    page: usize,
    /// Shown while the game under the help waits (realtime).
    note: Option<String>,
    /// The card of the first run: titled as a welcome, one page.
    welcome: bool,
}

impl Help {
    pub fn new(pages: Vec<Page>) -> Help {
        Help { pages, page: 0, note: None, welcome: false }
    }
    /// The "How to play" card shown on the first run, over the picker.
    pub fn welcome(theme: &Theme) -> Help {
        let mut lines = how_to_play(theme);
        lines.push(Line::raw(""));
        lines.push(Line::from(vec![
            Span::raw("Level 1 is a guided tutorial. Press "),
            Span::styled("Enter", theme.key()),
            Span::raw(" to choose a level; "),
            Span::styled("?", theme.key()),
            Span::raw(" shows this card again."),
        ]));
        Help { welcome: true, ..Help::new(vec![Page { title: "How to play", lines }]) }
    }
    /// The standard help: how to play, `keys`, and the AI partners when `models`.
    pub fn standard(keys: Vec<Line<'static>>, models: bool, theme: &Theme) -> Help {
        let mut pages = vec![Page { title: "How to play", lines: how_to_play(theme) }, Page { title: "Keys", lines: keys }];
        if models {
            pages.push(Page { title: "AI partners", lines: partners(theme) });
        }
        Help::new(pages)
    }
    /// Says (in its title) that the game under it is paused.
    pub fn paused(mut self, note: &str) -> Help {
        self.note = Some(note.to_string());
        self
    }
    pub fn page(&self) -> usize {
        self.page
    }
}

impl Screen for Help {
    fn key(&mut self, ev: &KeyEvent, _app: &mut Shared) -> Transition {
        let n = self.pages.len().max(1);
        match HelpInput::from_key_event(ev) {
            Some(HelpInput::Close) => return Transition::Pop,
            Some(HelpInput::NextPage) => self.page = (self.page + 1) % n,
            Some(HelpInput::PrevPage) => self.page = (self.page + n - 1) % n,
            None => {}
        }
        Transition::Stay
    }
    fn size(&self, _app: &Shared) -> (u16, u16) {
        (0, 0)
    }
    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer) {
        let theme = app.theme();
        let Some(page) = self.pages.get(self.page) else { return };
        let width = area.width.min(78);
        let inner_w = width.saturating_sub(2).max(1) as usize;
        let rows: usize = page.lines.iter().map(|l| l.width().max(1).div_ceil(inner_w)).sum();
        let rect = centered(area, width, rows as u16 + 2);
        let tabs: Vec<String> = self
            .pages
            .iter()
            .enumerate()
            .map(|(i, p)| if i == self.page { format!("[{}]", p.title) } else { p.title.to_string() })
            .collect();
        let mut title = if self.welcome {
            " Welcome to cobot: how to play ".to_string()
        } else {
            format!(" Help {}: {} ", self.page + 1, tabs.join(" "))
        };
        if let Some(n) = &self.note {
            title = format!("{title}- {n} ");
        }
        Clear.render(rect, buf);
        Paragraph::new(page.lines.clone())
            .wrap(Wrap { trim: false })
            .block(theme.block().title(Line::styled(title, theme.title())))
            .render(rect, buf);
    }
    fn hints(&self, _app: &Shared) -> Vec<(&'static str, &'static str)> {
        if self.welcome {
            // One page: no page keys; Enter (or Esc, Space, ?) closes the card.
            return vec![("enter", "choose a level")];
        }
        keys::hints(&HELP)
    }
    fn overlay(&self) -> bool {
        true
    }
    fn is_help(&self) -> bool {
        true
    }
}
