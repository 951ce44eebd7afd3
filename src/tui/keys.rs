//! The key map: one small input enum per screen, each with `from_key_event`
//! and a `bindings()` table. The same table maps the keys, draws the footer
//! and fills the help, so a key is written down once.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use crate::world::Action;

/// One row of a key table.
#[derive(Debug)]
pub struct Binding<I: 'static> {
    pub keys: &'static [KeyCode],
    /// How the help names the keys, e.g. "Up w k".
    pub label: &'static str,
    /// What the keys do, for the help.
    pub help: &'static str,
    /// The footer's short hint (keys, what); rows with the same hint are shown once.
    pub hint: Option<(&'static str, &'static str)>,
    pub input: I,
}

const fn bind<I>(
    keys: &'static [KeyCode],
    label: &'static str,
    help: &'static str,
    hint: Option<(&'static str, &'static str)>,
    input: I,
) -> Binding<I> {
    Binding { keys, label, help, hint, input }
}

/// The input of a key press in a table, if any. Key releases and repeats
/// are ignored; Ctrl and Alt chords are not game keys (Ctrl-C is handled by
/// the app).
fn lookup<I: Copy>(table: &'static [Binding<I>], ev: &KeyEvent) -> Option<I> {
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

use KeyCode::{BackTab, Backspace, Char, Down, End, Enter, Esc, Home, Left, Right, Tab, Up};

const MODEL_HINT: Option<(&str, &str)> = Some(("1-9", "model"));

/// Keys of the play screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlayInput {
    /// The human's action for the coming timestep.
    Act(Action),
    /// Choose the AI model at this place of `ModelKind::ALL` (0-based).
    Model(usize),
    NextModel,
    Restart,
    NextLevel,
    PrevLevel,
    Help,
    Quit,
}

const MOVE_HINT: Option<(&str, &str)> = Some(("arrows/wasd/hjkl", "move"));

static PLAY: [Binding<PlayInput>; 21] = [
    bind(&[Up, Char('w'), Char('k')], "Up w k", "move up", MOVE_HINT, PlayInput::Act(Action::Up)),
    bind(&[Down, Char('s'), Char('j')], "Down s j", "move down", MOVE_HINT, PlayInput::Act(Action::Down)),
    bind(&[Left, Char('a'), Char('h')], "Left a h", "move left", MOVE_HINT, PlayInput::Act(Action::Left)),
    bind(&[Right, Char('d'), Char('l')], "Right d l", "move right", MOVE_HINT, PlayInput::Act(Action::Right)),
    bind(
        &[Char(' '), Char('e')],
        "Space e",
        "interact: pick up an item, or deliver on a goal",
        Some(("space/e", "interact")),
        PlayInput::Act(Action::Interact),
    ),
    bind(&[Char('.')], ".", "wait one timestep", Some((".", "wait")), PlayInput::Act(Action::Wait)),
    bind(&[Char('1')], "1", "AI model 1 of the list below", MODEL_HINT, PlayInput::Model(0)),
    bind(&[Char('2')], "2", "AI model 2", MODEL_HINT, PlayInput::Model(1)),
    bind(&[Char('3')], "3", "AI model 3", MODEL_HINT, PlayInput::Model(2)),
    bind(&[Char('4')], "4", "AI model 4", MODEL_HINT, PlayInput::Model(3)),
    bind(&[Char('5')], "5", "AI model 5", MODEL_HINT, PlayInput::Model(4)),
    bind(&[Char('6')], "6", "AI model 6", MODEL_HINT, PlayInput::Model(5)),
    bind(&[Char('7')], "7", "AI model 7", MODEL_HINT, PlayInput::Model(6)),
    bind(&[Char('8')], "8", "AI model 8", MODEL_HINT, PlayInput::Model(7)),
    bind(&[Char('9')], "9", "AI model 9", MODEL_HINT, PlayInput::Model(8)),
    bind(&[Tab], "Tab", "next AI model (from the next step)", Some(("tab", "next model")), PlayInput::NextModel),
    bind(&[Char('r')], "r", "restart the level", Some(("r", "restart")), PlayInput::Restart),
    bind(&[Char('n')], "n", "next level", Some(("n/p", "level")), PlayInput::NextLevel),
    bind(&[Char('p')], "p", "previous level", Some(("n/p", "level")), PlayInput::PrevLevel),
    bind(&[Char('?')], "?", "this help", Some(("?", "help")), PlayInput::Help),
    bind(&[Char('q'), Esc], "q Esc", "quit (the episode is already recorded)", Some(("q", "quit")), PlayInput::Quit),
];

impl PlayInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&PLAY, ev)
    }
    pub fn bindings() -> impl Iterator<Item = &'static Binding<PlayInput>> {
        PLAY.iter()
    }
    pub fn hints() -> Vec<(&'static str, &'static str)> {
        hints(&PLAY)
    }
}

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

static PICKER: [Binding<PickerInput>; 17] = [
    bind(&[Up, Char('k'), Char('w')], "Up k w", "previous level", Some(("arrows", "choose")), PickerInput::Up),
    bind(&[Down, Char('j'), Char('s')], "Down j s", "next level", Some(("arrows", "choose")), PickerInput::Down),
    bind(&[Enter, Char(' '), Char('e')], "Enter Space", "play the level", Some(("enter", "play")), PickerInput::Play),
    bind(&[Char('1')], "1", "AI model 1", MODEL_HINT, PickerInput::Model(0)),
    bind(&[Char('2')], "2", "AI model 2", MODEL_HINT, PickerInput::Model(1)),
    bind(&[Char('3')], "3", "AI model 3", MODEL_HINT, PickerInput::Model(2)),
    bind(&[Char('4')], "4", "AI model 4", MODEL_HINT, PickerInput::Model(3)),
    bind(&[Char('5')], "5", "AI model 5", MODEL_HINT, PickerInput::Model(4)),
    bind(&[Char('6')], "6", "AI model 6", MODEL_HINT, PickerInput::Model(5)),
    bind(&[Char('7')], "7", "AI model 7", MODEL_HINT, PickerInput::Model(6)),
    bind(&[Char('8')], "8", "AI model 8", MODEL_HINT, PickerInput::Model(7)),
    bind(&[Char('9')], "9", "AI model 9", MODEL_HINT, PickerInput::Model(8)),
    bind(&[Tab, Right, Char('l')], "Tab Right", "next AI model", Some(("tab", "next model")), PickerInput::NextModel),
    bind(&[BackTab, Left, Char('h')], "Shift-Tab Left", "previous AI model", None, PickerInput::PrevModel),
    bind(&[Char('?')], "?", "this help", Some(("?", "help")), PickerInput::Help),
    bind(&[Char('q')], "q", "quit", Some(("q", "quit")), PickerInput::Quit),
    bind(&[Esc], "Esc", "quit", None, PickerInput::Quit),
];

impl PickerInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&PICKER, ev)
    }
    pub fn bindings() -> &'static [Binding<PickerInput>] {
        &PICKER
    }
}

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
    bind(&[Char('r')], "r", "play the level again", Some(("r", "retry")), EndInput::Retry),
    bind(&[Char('n'), Enter], "n Enter", "next level", Some(("n/enter", "next level")), EndInput::NextLevel),
    bind(&[Char('p')], "p", "previous level", None, EndInput::PrevLevel),
    bind(&[Char('b'), Backspace], "b Backspace", "back to the level picker", Some(("b", "levels")), EndInput::Picker),
    bind(&[Char('q'), Esc], "q Esc", "quit", Some(("q", "quit")), EndInput::Quit),
];

impl EndInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&END, ev)
    }
    pub fn bindings() -> &'static [Binding<EndInput>] {
        &END
    }
}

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

/// Keys of the replay screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayInput {
    PlayPause,
    Back,
    Forward,
    First,
    Last,
    Faster,
    Slower,
    Quit,
}

static REPLAY: [Binding<ReplayInput>; 8] = [
    bind(&[Char(' ')], "Space", "play / pause", Some(("space", "play/pause")), ReplayInput::PlayPause),
    bind(&[Left, Char('h')], "Left h", "one step back", Some(("<- ->", "step")), ReplayInput::Back),
    bind(&[Right, Char('l')], "Right l", "one step forward", Some(("<- ->", "step")), ReplayInput::Forward),
    bind(&[Home, Char('g')], "Home g", "first step", Some(("home/end", "first/last")), ReplayInput::First),
    bind(&[End, Char('G')], "End G", "last step", Some(("home/end", "first/last")), ReplayInput::Last),
    bind(&[Char('+'), Char('=')], "+", "faster", Some(("+/-", "speed")), ReplayInput::Faster),
    bind(&[Char('-')], "-", "slower", Some(("+/-", "speed")), ReplayInput::Slower),
    bind(&[Char('q'), Esc], "q Esc", "quit", Some(("q", "quit")), ReplayInput::Quit),
];

impl ReplayInput {
    pub fn from_key_event(ev: &KeyEvent) -> Option<Self> {
        lookup(&REPLAY, ev)
    }
    pub fn bindings() -> &'static [Binding<ReplayInput>] {
        &REPLAY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
        for d in 1..=9u8 {
            let c = char::from(b'0' + d);
            assert_eq!(PlayInput::from_key_event(&press(Char(c))), Some(PlayInput::Model(d as usize - 1)));
            assert_eq!(PickerInput::from_key_event(&press(Char(c))), Some(PickerInput::Model(d as usize - 1)));
        }
        assert_eq!(PlayInput::from_key_event(&press(Tab)), Some(PlayInput::NextModel));
        assert_eq!(PlayInput::from_key_event(&press(Char('0'))), None);
    }

    #[test]
    fn other_play_keys() {
        assert_eq!(PlayInput::from_key_event(&press(Char('r'))), Some(PlayInput::Restart));
        assert_eq!(PlayInput::from_key_event(&press(Char('n'))), Some(PlayInput::NextLevel));
        assert_eq!(PlayInput::from_key_event(&press(Char('p'))), Some(PlayInput::PrevLevel));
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
        let r = hints(&REPLAY);
        assert_eq!(r, vec![("space", "play/pause"), ("<- ->", "step"), ("home/end", "first/last"), ("+/-", "speed"), ("q", "quit")]);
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
