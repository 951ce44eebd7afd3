//! The questionnaire after a trial and at the end of the session: one
//! rating at a time (digits or arrows choose, the first arrow from the
//! middle of the scale; Enter confirms; nothing goes on until a point is
//! chosen), and the one free-text question.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyCode::{self, Backspace, Char, Enter, Left, Right};
use ratatui::crossterm::event::{KeyEvent, KeyEventKind, KeyModifiers};
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget, Wrap};

use crate::study::Question;

use super::super::keys::{Binding, bind, lookup};
use super::super::theme::Theme;

/// Keys of a rating question.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RateInput {
    Digit(u8),
    Lower,
    Higher,
    Confirm,
}

const DIGITS: [KeyCode; 10] =
    [Char('0'), Char('1'), Char('2'), Char('3'), Char('4'), Char('5'), Char('6'), Char('7'), Char('8'), Char('9')];

static RATE: [Binding<RateInput>; 13] = [
    bind(&[DIGITS[0]], "choose 0", Some(("digits/arrows", "choose")), RateInput::Digit(0)),
    bind(&[DIGITS[1]], "choose 1", Some(("digits/arrows", "choose")), RateInput::Digit(1)),
    bind(&[DIGITS[2]], "choose 2", Some(("digits/arrows", "choose")), RateInput::Digit(2)),
    bind(&[DIGITS[3]], "choose 3", Some(("digits/arrows", "choose")), RateInput::Digit(3)),
    bind(&[DIGITS[4]], "choose 4", Some(("digits/arrows", "choose")), RateInput::Digit(4)),
    bind(&[DIGITS[5]], "choose 5", Some(("digits/arrows", "choose")), RateInput::Digit(5)),
    bind(&[DIGITS[6]], "choose 6", Some(("digits/arrows", "choose")), RateInput::Digit(6)),
    bind(&[DIGITS[7]], "choose 7", Some(("digits/arrows", "choose")), RateInput::Digit(7)),
    bind(&[DIGITS[8]], "choose 8", Some(("digits/arrows", "choose")), RateInput::Digit(8)),
    bind(&[DIGITS[9]], "choose 9", Some(("digits/arrows", "choose")), RateInput::Digit(9)),
    bind(&[Left, Char('h')], "one point lower", Some(("digits/arrows", "choose")), RateInput::Lower),
    bind(&[Right, Char('l')], "one point higher", Some(("digits/arrows", "choose")), RateInput::Higher),
    bind(&[Enter], "confirm and go on", Some(("enter", "confirm")), RateInput::Confirm),
];

impl RateInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&RATE, ev)
    }
    pub fn hints() -> Vec<(&'static str, &'static str)> {
        super::super::keys::hints(&RATE)
    }
}

/// A rating being given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rating {
    pub question: Question,
    pub choice: Option<i64>,
}

impl Rating {
    pub fn new(question: Question) -> Rating {
        Rating { question, choice: None }
    }

    /// Takes a key; returns the confirmed value on Enter once a point is chosen.
    pub fn key(&mut self, ev: &KeyEvent) -> Option<i64> {
        let q = &self.question;
        match RateInput::from_key_event(ev)? {
            RateInput::Digit(d) if q.points().contains(&(d as i64)) => self.choice = Some(d as i64),
            RateInput::Digit(_) => {}
            // The first arrow starts from the middle, not an end, so as not to lead.
            RateInput::Lower => self.choice = Some(self.choice.map_or((q.min + q.max).div_euclid(2), |c| (c - 1).max(q.min))),
            RateInput::Higher => self.choice = Some(self.choice.map_or((q.min + q.max + 1).div_euclid(2), |c| (c + 1).min(q.max))),
            RateInput::Confirm => return self.choice,
        }
        None
    }

    /// The question, its scale with the chosen point marked, and its anchors.
    pub fn lines(&self, theme: &Theme) -> Vec<Line<'static>> {
        let q = &self.question;
        let mut scale = vec![Span::raw("  ")];
        for p in q.points() {
            let chosen = self.choice == Some(p);
            let text = if chosen { format!("[{p}]") } else { format!(" {p} ") };
            scale.push(Span::styled(text, if chosen { theme.selected() } else { theme.key() }));
            scale.push(Span::raw(" "));
        }
        let hint = match self.choice {
            None => "Choose with a digit key or the arrows.".to_string(),
            Some(_) => "Press Enter to confirm.".to_string(),
        };
        vec![
            Line::styled(q.text.clone(), theme.title()),
            Line::raw(""),
            Line::from(scale),
            Line::styled(format!("  {} = {}, {} = {}", q.min, q.anchors.0, q.max, q.anchors.1), theme.dim()),
            Line::raw(""),
            Line::styled(hint, theme.dim()),
        ]
    }
}

/// The free-text answer being typed (at most this many characters).
pub const MAX_TEXT: usize = 2000;

/// Takes a key for the free-text answer; true on Enter (submit).
pub fn text_key(buf: &mut String, ev: &KeyEvent) -> bool {
    if ev.kind != KeyEventKind::Press || ev.modifiers.intersects(KeyModifiers::CONTROL | KeyModifiers::ALT) {
        return false;
    }
    match ev.code {
        Enter => return true,
        Backspace => {
            buf.pop();
        }
        Char(c) if !c.is_control() && buf.chars().count() < MAX_TEXT => buf.push(c),
        _ => {}
    }
    false
}

/// The footer of the free-text question.
pub fn text_hints() -> Vec<(&'static str, &'static str)> {
    vec![("type", "your answer"), ("backspace", "delete"), ("enter", "send")]
}

/// Draws a page: a title line, then text wrapped to the area.
pub fn render_page(title: &str, body: Vec<Line<'static>>, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let block = theme.block().title(Span::styled(format!(" {title} "), theme.title()));
    Paragraph::new(body).block(block).wrap(Wrap { trim: false }).render(area, buf);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rate(min: i64, max: i64, keys: &[KeyCode]) -> Option<i64> {
        let q = Question { id: "q".into(), text: "?".into(), min, max, anchors: ("no".into(), "yes".into()) };
        let mut r = Rating::new(q);
        for k in keys {
            r.key(&KeyEvent::new(*k, KeyModifiers::NONE));
        }
        r.choice
    }

    #[test]
    fn the_first_arrow_starts_from_the_middle_and_the_ends_hold() {
        assert_eq!(rate(1, 7, &[Right]), Some(4));
        assert_eq!(rate(1, 7, &[Left]), Some(4));
        assert_eq!(rate(1, 6, &[Left]), Some(3));
        assert_eq!(rate(1, 6, &[Right]), Some(4));
        assert_eq!(rate(0, 4, &[Right, Right, Right, Right]), Some(4));
        assert_eq!(rate(1, 7, &[Char('2'), Left, Left]), Some(1));
        assert_eq!(rate(1, 7, &[Char('9'), Enter]), None);
    }
}
