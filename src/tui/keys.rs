//! The key tables: each screen has one small input enum with
//! `from_key_event` and a `bindings()` table (in the screen's module). The
//! same table maps the keys, draws the footer and fills the help, so a key
//! is written down once.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// One row of a key table.
#[derive(Debug)]
pub struct Binding<I: 'static> {
    pub keys: &'static [KeyCode],
    /// What the keys do, for the help.
    pub help: &'static str,
    /// The footer's short hint (keys, what); rows with the same hint are shown once.
    pub hint: Option<(&'static str, &'static str)>,
    pub input: I,
}

pub const fn bind<I>(keys: &'static [KeyCode], help: &'static str, hint: Option<(&'static str, &'static str)>, input: I) -> Binding<I> {
    Binding { keys, help, hint, input }
}

impl<I> Binding<I> {
    /// How the help names the row's keys, e.g. "Up w k": every key bound,
    /// made from the keys themselves, so the help can name no other.
    pub fn label(&self) -> String {
        self.keys.iter().map(|k| key_name(*k)).collect::<Vec<_>>().join(" ")
    }
}

/// A key as the help and `cobot play --help` name it.
pub fn key_name(k: KeyCode) -> String {
    match k {
        KeyCode::Char(' ') => "Space".into(),
        KeyCode::Char(c) => c.to_string(),
        KeyCode::BackTab => "Shift-Tab".into(),
        KeyCode::Esc => "Esc".into(),
        other => other.to_string(),
    }
}

/// The keys a footer hint names ("arrows/wasd/hjkl", "n/N", "1-6",
/// "<- ->", "home/end"): what a player reads it to mean.
pub fn hint_keys(hint: &str) -> Vec<KeyCode> {
    use KeyCode::*;
    let mut out = Vec::new();
    for word in hint.split(['/', ' ']).filter(|w| !w.is_empty()) {
        match word {
            "arrows" => out.extend([Up, Down, Left, Right]),
            "up" => out.push(Up),
            "down" => out.push(Down),
            "<-" => out.push(Left),
            "->" => out.push(Right),
            "space" => out.push(Char(' ')),
            "enter" => out.push(Enter),
            "tab" => out.push(Tab),
            "home" => out.push(Home),
            "end" => out.push(End),
            "esc" => out.push(Esc),
            w if w.len() == 3 && w.as_bytes()[1] == b'-' => {
                let (a, b) = (w.as_bytes()[0], w.as_bytes()[2]);
                out.extend((a..=b).map(|c| Char(c as char)));
            }
            // "wasd", "hjkl", a letter or a sign: each character a key.
            w => out.extend(w.chars().map(Char)),
        }
    }
    out
}

/// The input of a key press in a table, if any. Key releases and repeats
/// are ignored; Ctrl and Alt chords are not game keys (Ctrl-C is handled by
/// the app).
pub fn lookup<I: Copy>(table: &'static [Binding<I>], ev: &KeyEvent) -> Option<I> {
    if ev.kind != KeyEventKind::Press || ev.modifiers.intersects(KeyModifiers::CONTROL | KeyModifiers::ALT) {
        return None;
    }
    table.iter().find(|b| b.keys.contains(&ev.code)).map(|b| b.input)
}

/// The footer hints of a table, in order, each once.
pub fn hints<I>(table: &'static [Binding<I>]) -> Vec<(&'static str, &'static str)> {
    let mut out: Vec<(&'static str, &'static str)> = Vec::new();
    for hint in table.iter().filter_map(|b| b.hint) {
        if !out.contains(&hint) {
            out.push(hint);
        }
    }
    out
}

/// Ctrl-C: leave the game from any screen.
pub fn is_interrupt(ev: &KeyEvent) -> bool {
    ev.kind == KeyEventKind::Press && ev.modifiers.contains(KeyModifiers::CONTROL) && ev.code == KeyCode::Char('c')
}

/// The footer's hint of the model keys: one digit per model of the
/// registry, and no key for a model that does not exist.
pub const MODEL_HINT: Option<(&str, &str)> = Some(("1-6", "model"));
// The play and picker tables bind the digits 1-6: a new model adds its digit there.
const _: () = assert!(crate::ai::ModelKind::PARTNERS.len() == 6);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tui::screens::end::EndInput;
    use crate::tui::screens::picker::PickerInput;
    use crate::tui::screens::play::PlayInput;
    use crate::tui::screens::replay::ReplayInput;
    use crate::world::Action;
    use KeyCode::{Char, Down, End, Esc, Home, Left, Right, Tab, Up};
    use ratatui::crossterm::event::KeyEventState;

    fn press(code: KeyCode) -> KeyEvent {
        KeyEvent::new(code, KeyModifiers::NONE)
    }

    #[test]
    fn arrows_wasd_and_hjkl_move() {
        for (codes, action) in [
            ([Up, Char('w'), Char('k')], Action::Up),
            ([Down, Char('s'), Char('j')], Action::Down),
            ([Left, Char('a'), Char('h')], Action::Left),
            ([Right, Char('d'), Char('l')], Action::Right),
        ] {
            for c in codes {
                assert_eq!(PlayInput::from_key_event(&press(c)), Some(PlayInput::Act(action)), "{c:?}");
            }
        }
        assert_eq!(PlayInput::from_key_event(&press(Char(' '))), Some(PlayInput::Act(Action::Interact)));
        assert_eq!(PlayInput::from_key_event(&press(Char('e'))), Some(PlayInput::Act(Action::Interact)));
        assert_eq!(PlayInput::from_key_event(&press(Char('.'))), Some(PlayInput::Act(Action::Wait)));
    }

    #[test]
    fn digits_choose_models_by_place() {
        let n = crate::ai::ModelKind::PARTNERS.len() as u8;
        for d in 1..=n {
            let c = char::from(b'0' + d);
            assert_eq!(PlayInput::from_key_event(&press(Char(c))), Some(PlayInput::Model(d as usize - 1)));
            assert_eq!(PickerInput::from_key_event(&press(Char(c))), Some(PickerInput::Model(d as usize - 1)));
        }
        for d in n + 1..=9 {
            let c = char::from(b'0' + d);
            assert_eq!(PlayInput::from_key_event(&press(Char(c))), None, "no key for a model that does not exist");
            assert_eq!(PickerInput::from_key_event(&press(Char(c))), None);
        }
        assert_eq!(PlayInput::from_key_event(&press(Tab)), Some(PlayInput::NextModel));
        assert_eq!(PlayInput::from_key_event(&press(Char('0'))), None);
    }

    #[test]
    fn other_play_keys() {
        assert_eq!(PlayInput::from_key_event(&press(Char('r'))), Some(PlayInput::Restart));
        assert_eq!(PlayInput::from_key_event(&press(Char('n'))), Some(PlayInput::NextLevel));
        assert_eq!(PlayInput::from_key_event(&press(Char('N'))), Some(PlayInput::PrevLevel));
        assert_eq!(PlayInput::from_key_event(&press(Char('p'))), Some(PlayInput::Pause));
        assert_eq!(PlayInput::from_key_event(&press(Char('?'))), Some(PlayInput::Help));
        assert_eq!(PlayInput::from_key_event(&press(Char('q'))), Some(PlayInput::Quit));
        assert_eq!(PlayInput::from_key_event(&press(Esc)), Some(PlayInput::Quit));
        assert_eq!(PlayInput::from_key_event(&press(Char('x'))), None);
    }

    #[test]
    fn releases_repeats_and_chords_are_ignored() {
        let release = KeyEvent::new_with_kind(Up, KeyModifiers::NONE, KeyEventKind::Release);
        let repeat = KeyEvent::new_with_kind_and_state(Up, KeyModifiers::NONE, KeyEventKind::Repeat, KeyEventState::NONE);
        assert_eq!(PlayInput::from_key_event(&release), None);
        assert_eq!(PlayInput::from_key_event(&repeat), None);
        let ctrl_w = KeyEvent::new(Char('w'), KeyModifiers::CONTROL);
        assert_eq!(PlayInput::from_key_event(&ctrl_w), None);
        assert!(is_interrupt(&KeyEvent::new(Char('c'), KeyModifiers::CONTROL)));
        assert!(!is_interrupt(&press(Char('c'))));
        // Shift is how a terminal types 'G': it stays a key.
        assert_eq!(ReplayInput::from_key_event(&KeyEvent::new(Char('G'), KeyModifiers::SHIFT)), Some(ReplayInput::Last));
    }

    /// No key means two things on one screen.
    fn assert_unambiguous<I: std::fmt::Debug>(name: &str, rows: &[&Binding<I>]) {
        let mut seen: Vec<KeyCode> = Vec::new();
        for b in rows {
            for k in b.keys {
                assert!(!seen.contains(k), "{name}: {k:?} is bound twice");
                seen.push(*k);
            }
        }
    }

    #[test]
    fn tables_are_unambiguous() {
        assert_unambiguous("play", &PlayInput::bindings().collect::<Vec<_>>());
        assert_unambiguous("picker", &PickerInput::bindings().iter().collect::<Vec<_>>());
        assert_unambiguous("end", &EndInput::bindings().iter().collect::<Vec<_>>());
        assert_unambiguous("replay", &ReplayInput::bindings().iter().collect::<Vec<_>>());
    }

    #[test]
    fn footer_hints_come_from_the_table_once_each() {
        let h = PlayInput::hints();
        assert_eq!(h.first(), Some(&("arrows/wasd/hjkl", "move")));
        assert_eq!(h.iter().filter(|x| x.1 == "model").count(), 1);
        assert_eq!(h.last(), Some(&("q", "quit")));
        let r = hints(ReplayInput::bindings());
        assert_eq!(
            r,
            vec![
                ("space", "play/pause"),
                ("<- ->", "step"),
                ("home/end", "first/last"),
                ("+/-", "speed"),
                ("n/p", "events"),
                ("q", "quit")
            ]
        );
    }

    /// Every key a footer hint names is bound to a row with that hint,
    /// and the help's label of each row names exactly its bound keys.
    fn assert_named_and_bound<I: std::fmt::Debug>(name: &str, rows: &[&Binding<I>]) {
        for b in rows {
            assert_eq!(b.label().split(' ').count(), b.keys.len(), "{name}: {:?} names each key once", b.label());
            let Some((keys, what)) = b.hint else { continue };
            let with_hint: Vec<KeyCode> = rows.iter().filter(|r| r.hint == b.hint).flat_map(|r| r.keys.iter().copied()).collect();
            for k in hint_keys(keys) {
                assert!(with_hint.contains(&k), "{name}: the footer's {keys:?} ({what}) names {k:?}, which does not {what}");
            }
        }
    }

    #[test]
    fn every_key_a_label_names_is_bound_and_every_bound_key_is_named() {
        assert_named_and_bound("play", &PlayInput::bindings().collect::<Vec<_>>());
        assert_named_and_bound("picker", &PickerInput::bindings().iter().collect::<Vec<_>>());
        assert_named_and_bound("end", &EndInput::bindings().iter().collect::<Vec<_>>());
        assert_named_and_bound("replay", &ReplayInput::bindings().iter().collect::<Vec<_>>());
        let faster = ReplayInput::bindings().iter().find(|b| b.input == ReplayInput::Faster).unwrap();
        assert_eq!(faster.label(), "+ =", "the help names = too");
        let play = PickerInput::bindings().iter().find(|b| b.input == PickerInput::Play).unwrap();
        assert_eq!(play.label(), "Enter Space e");
        let text = crate::tui::screens::play::keys_text();
        for b in PlayInput::bindings().filter(|b| !matches!(b.input, PlayInput::Model(_))) {
            assert!(text.contains(&b.label()), "play --help names {:?}: {text}", b.label());
        }
        assert!(text.contains("1-6") && !text.contains("1-9"), "{text}");
    }

    #[test]
    fn replay_keys() {
        assert_eq!(ReplayInput::from_key_event(&press(Char(' '))), Some(ReplayInput::PlayPause));
        assert_eq!(ReplayInput::from_key_event(&press(Left)), Some(ReplayInput::Back));
        assert_eq!(ReplayInput::from_key_event(&press(Char('l'))), Some(ReplayInput::Forward));
        assert_eq!(ReplayInput::from_key_event(&press(Home)), Some(ReplayInput::First));
        assert_eq!(ReplayInput::from_key_event(&press(Char('g'))), Some(ReplayInput::First));
        assert_eq!(ReplayInput::from_key_event(&press(End)), Some(ReplayInput::Last));
        assert_eq!(ReplayInput::from_key_event(&press(Char('+'))), Some(ReplayInput::Faster));
        assert_eq!(ReplayInput::from_key_event(&press(Char('-'))), Some(ReplayInput::Slower));
        assert_eq!(ReplayInput::from_key_event(&press(Char('q'))), Some(ReplayInput::Quit));
    }
}
