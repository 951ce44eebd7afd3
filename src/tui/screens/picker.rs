//! The level picker: the levels with their T* and the player's best C, and
//! the AI partner the next game starts with.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Widget, Wrap};

use crate::ai::ModelKind;

use super::super::app::Shared;
use super::super::keys::{self, Binding, MODEL_HINT, bind, lookup};
use super::super::par;
use super::super::screen::{Screen, Transition};
use super::super::view::{self, model_line};
use super::help::{self, Help};
use super::play;

/// Keys of the level picker.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PickerInput {
    Up,
    Down,
    Play,
    Model(usize),
    NextModel,
    PrevModel,
    Help,
    Quit,
}

use ratatui::crossterm::event::KeyCode::{BackTab, Char, Down, Enter, Esc, Left, Right, Tab, Up};

static PICKER: [Binding<PickerInput>; 14] = [
    bind(&[Up, Char('k'), Char('w')], "previous level", Some(("up/down", "choose")), PickerInput::Up),
    bind(&[Down, Char('j'), Char('s')], "next level", Some(("up/down", "choose")), PickerInput::Down),
    bind(&[Enter, Char(' '), Char('e')], "play the level", Some(("enter", "play")), PickerInput::Play),
    bind(&[Char('1')], "AI model 1", MODEL_HINT, PickerInput::Model(0)),
    bind(&[Char('2')], "AI model 2", MODEL_HINT, PickerInput::Model(1)),
    bind(&[Char('3')], "AI model 3", MODEL_HINT, PickerInput::Model(2)),
    bind(&[Char('4')], "AI model 4", MODEL_HINT, PickerInput::Model(3)),
    bind(&[Char('5')], "AI model 5", MODEL_HINT, PickerInput::Model(4)),
    bind(&[Char('6')], "AI model 6", MODEL_HINT, PickerInput::Model(5)),
    bind(&[Tab, Right, Char('l')], "next AI model", Some(("tab", "next model")), PickerInput::NextModel),
    bind(&[BackTab, Left, Char('h')], "previous AI model", None, PickerInput::PrevModel),
    bind(&[Char('?')], "this help", Some(("?", "help")), PickerInput::Help),
    bind(&[Char('q')], "quit", Some(("q", "quit")), PickerInput::Quit),
    bind(&[Esc], "quit", None, PickerInput::Quit),
];

impl PickerInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&PICKER, ev)
    }
    pub fn bindings() -> &'static [Binding<PickerInput>] {
        &PICKER
    }
}

/// The picker keeps its cursor in [`Shared::selected`].
pub struct Picker;

impl Screen for Picker {
    fn key(&mut self, ev: &KeyEvent, app: &mut Shared) -> Transition {
        let Some(input) = PickerInput::from_key_event(ev) else { return Transition::Stay };
        match input {
            PickerInput::Up => app.selected = app.shift_level(-1),
            PickerInput::Down => app.selected = app.shift_level(1),
            PickerInput::Play if !app.levels.is_empty() => return Transition::Replace(play::start(app, app.selected)),
            PickerInput::Play => {}
            PickerInput::Model(i) => {
                if let Some(k) = ModelKind::PARTNERS.get(i) {
                    app.model = *k;
                }
            }
            PickerInput::NextModel => app.model = app.next_model(1),
            PickerInput::PrevModel => app.model = app.next_model(-1),
            PickerInput::Help => {
                let rows = help::key_rows(PICKER.iter(), |i| if let PickerInput::Model(n) = i { Some(*n) } else { None }, app.theme());
                return Transition::Push(Box::new(Help::standard(rows, true, app.theme())));
            }
            PickerInput::Quit => return Transition::Quit,
        }
        Transition::Stay
    }

    fn size(&self, app: &Shared) -> (u16, u16) {
        (46, 12 + app.levels.len().min(3) as u16)
    }

    fn draw(&self, app: &Shared, area: Rect, buf: &mut Buffer) {
        PickerView { app }.render(area, buf);
    }

    fn hints(&self, _app: &Shared) -> Vec<(&'static str, &'static str)> {
        keys::hints(&PICKER)
    }
}

fn fmt_c(c: Option<f64>) -> String {
    c.map_or("-".into(), |c| format!("{c:.2}"))
}

/// The picker's widget: the level table and the partner box.
struct PickerView<'a> {
    app: &'a Shared,
}

impl Widget for PickerView<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let app = self.app;
        let theme = app.theme();
        // The partner box below holds the level's whole description.
        let text_w = area.width.saturating_sub(2) as usize;
        let mut about = view::wrap_words(&model_line_text(app.model), text_w, usize::MAX).len();
        if let Some(e) = app.levels.get(app.selected) {
            about += view::wrap_words(&e.level().description, text_w, usize::MAX).len();
            about += e.too_few_steps().map_or(0, |w| view::wrap_words(&w, text_w, usize::MAX).len());
        }
        about += usize::from(app.message.is_some());
        let [list, partner] = Layout::vertical([Constraint::Fill(1), Constraint::Length(about as u16 + 2)]).areas(area);
        let block = theme.block().title(Line::styled(" cobot: a kitchen shared by you and an AI partner ", theme.title()));
        let inner = block.inner(list);
        block.render(list, buf);
        let name_w = (inner.width as usize).saturating_sub(34).clamp(8, 28);
        let mut lines = vec![Line::styled(
            format!("   {:<3} {:<name_w$} {:>5} {:>5} {:>6} {:>6}", "#", "level", "size", "items", "par", "best C"),
            theme.dim(),
        )];
        let room = inner.height.saturating_sub(1) as usize;
        let offset = app.selected.saturating_sub(room.saturating_sub(1));
        for (i, e) in app.levels.iter().enumerate().skip(offset).take(room) {
            let l = e.level();
            let name: String = l.name.chars().take(name_w).collect();
            let text = format!(
                " {} {:<3} {:<name_w$} {:>5} {:>5} {:>6} {:>6}",
                if i == app.selected { '>' } else { ' ' },
                i + 1,
                name,
                format!("{}x{}", l.width, l.height),
                l.n_items(),
                format!("{}{}", if e.too_few_steps().is_some() { "!" } else { "" }, par::show_short(e.par.get(), theme)),
                fmt_c(e.best_c)
            );
            let style = if i == app.selected { theme.selected() } else { Style::new() };
            lines.push(Line::styled(text, style));
        }
        if app.levels.is_empty() {
            lines.push(Line::raw(" no levels"));
        }
        Paragraph::new(lines).render(inner, buf);

        let block = theme.block().title(" AI partner and level ");
        let inner = block.inner(partner);
        block.render(partner, buf);
        let mut lines = vec![model_line(app.model, theme)];
        if let Some(e) = app.levels.get(app.selected) {
            lines.extend(view::wrap_words(&e.level().description, text_w, usize::MAX).into_iter().map(Line::raw));
            if let Some(why) = e.too_few_steps() {
                lines.push(Line::styled(format!("warning: {why}"), theme.bad()));
            }
        }
        if let Some(m) = &app.message {
            lines.push(Line::styled(m.clone(), theme.bad()));
        }
        Paragraph::new(lines).wrap(Wrap { trim: true }).render(inner, buf);
    }
}

/// The model line's text, for measuring it.
fn model_line_text(kind: ModelKind) -> String {
    model_line(kind, &super::super::theme::Theme::default()).spans.iter().map(|s| s.content.as_ref()).collect()
}
