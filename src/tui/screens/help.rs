//! The help overlay: every binding of the screen under it, from that
//! screen's key table.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyCode::{Char, Enter, Esc};
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget};

use crate::ai::ModelKind;

use super::super::app::Shared;
use super::super::keys::{self, Binding, bind, lookup};
use super::super::screen::{Screen, Transition};
use super::super::theme::Theme;
use super::super::view::{centered, model_line};

/// Keys of the help overlay.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HelpInput {
    Close,
}

static HELP: [Binding<HelpInput>; 1] = [bind(
    &[Char('?'), Esc, Char('q'), Enter, Char(' ')],
    "? Esc q Enter",
    "close the help",
    Some(("?/esc", "close help")),
    HelpInput::Close,
)];

impl HelpInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&HELP, ev)
    }
    pub fn bindings() -> &'static [Binding<HelpInput>] {
        &HELP
    }
}

/// The help's rows for a key table: one per binding, the model keys as
/// one row followed by the list of models. `is_model` gives the place of a
/// model key's model.
pub fn rows<I: 'static>(
    bindings: impl Iterator<Item = &'static Binding<I>>,
    is_model: impl Fn(&I) -> Option<usize>,
    theme: &Theme,
) -> Vec<Line<'static>> {
    let mut out = Vec::new();
    for b in bindings {
        match is_model(&b.input) {
            Some(0) => {
                out.push(Line::from(vec![Span::styled(format!(" {:<14}", "1-9"), theme.key()), Span::raw("choose the AI model:")]));
                for kind in ModelKind::PARTNERS {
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

pub struct Help {
    lines: Vec<Line<'static>>,
}

impl Help {
    pub fn new(lines: Vec<Line<'static>>) -> Help {
        Help { lines }
    }
}

impl Screen for Help {
    fn key(&mut self, ev: &KeyEvent, _app: &mut Shared) -> Transition {
        match HelpInput::from_key_event(ev) {
            Some(HelpInput::Close) => Transition::Pop,
            None => Transition::Stay,
        }
    }
    fn size(&self, _app: &Shared) -> (u16, u16) {
        (0, 0)
    }
    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer) {
        let theme = app.theme();
        let rect = centered(area, 72, self.lines.len() as u16 + 2);
        Clear.render(rect, buf);
        Paragraph::new(self.lines.clone()).block(theme.block().title(Line::styled(" Help: keys ", theme.title()))).render(rect, buf);
    }
    fn hints(&self, _app: &Shared) -> Vec<(&'static str, &'static str)> {
        keys::hints(&HELP)
    }
    fn overlay(&self) -> bool {
        true
    }
    fn is_help(&self) -> bool {
        true
    }
}
