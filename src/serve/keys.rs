//! What the page sends: a key as the browser names it (`KeyboardEvent.key`
//! and its modifiers), or the terminal's size. Anything else is refused.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use serde::Deserialize;

/// The largest screen a page may ask for; a bigger one is clamped.
pub const MAX_SIZE: (u16, u16) = (400, 200);

#[derive(Debug, Deserialize, PartialEq)]
#[serde(tag = "t", rename_all = "lowercase", deny_unknown_fields)]
pub enum Incoming {
    Key {
        key: String,
        #[serde(default)]
        ctrl: bool,
        #[serde(default)]
        alt: bool,
        #[serde(default)]
        shift: bool,
    },
    Size {
        cols: u16,
        rows: u16,
    },
}

/// Parses one message of the page.
pub fn parse(text: &str) -> Result<Incoming, String> {
    serde_json::from_str(text).map_err(|e| e.to_string())
}

/// The key event of a browser key, if it is one the game may use.
pub fn key_event(key: &str, ctrl: bool, alt: bool, shift: bool) -> Option<KeyEvent> {
    let mut chars = key.chars();
    let code = match (chars.next(), chars.next()) {
        (Some(c), None) if !c.is_control() => KeyCode::Char(c),
        _ => match key {
            "ArrowUp" => KeyCode::Up,
            "ArrowDown" => KeyCode::Down,
            "ArrowLeft" => KeyCode::Left,
            "ArrowRight" => KeyCode::Right,
            "Enter" => KeyCode::Enter,
            "Escape" => KeyCode::Esc,
            "Tab" if shift => KeyCode::BackTab,
            "Tab" => KeyCode::Tab,
            "Backspace" => KeyCode::Backspace,
            "Delete" => KeyCode::Delete,
            "Home" => KeyCode::Home,
            "End" => KeyCode::End,
            "PageUp" => KeyCode::PageUp,
            "PageDown" => KeyCode::PageDown,
            "F1" => KeyCode::F(1),
            _ => return None,
        },
    };
    let mut m = KeyModifiers::NONE;
    m.set(KeyModifiers::CONTROL, ctrl);
    m.set(KeyModifiers::ALT, alt);
    // As a terminal reports them: Shift is in the character itself ("N"),
    // and named in the modifiers only for keys without one.
    m.set(KeyModifiers::SHIFT, shift && !matches!(code, KeyCode::Char(_)));
    Some(KeyEvent::new(code, m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn browser_keys_become_terminal_keys() {
        assert_eq!(key_event("ArrowUp", false, false, false), Some(KeyEvent::new(KeyCode::Up, KeyModifiers::NONE)));
        assert_eq!(key_event(" ", false, false, false), Some(KeyEvent::new(KeyCode::Char(' '), KeyModifiers::NONE)));
        assert_eq!(key_event("N", false, false, true), Some(KeyEvent::new(KeyCode::Char('N'), KeyModifiers::NONE)));
        assert_eq!(key_event("c", true, false, false), Some(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)));
        assert_eq!(key_event("Tab", false, false, true), Some(KeyEvent::new(KeyCode::BackTab, KeyModifiers::SHIFT)));
        for junk in ["", "Unidentified", "\u{7}", "ab", "F13"] {
            assert_eq!(key_event(junk, false, false, false), None, "{junk:?}");
        }
    }

    #[test]
    fn only_keys_and_sizes_are_messages() {
        assert_eq!(parse(r#"{"t":"size","cols":80,"rows":24}"#), Ok(Incoming::Size { cols: 80, rows: 24 }));
        assert!(matches!(parse(r#"{"t":"key","key":"a"}"#), Ok(Incoming::Key { .. })));
        for junk in
            [r#"{"t":"file","path":"/etc/passwd"}"#, r#"{"t":"size","cols":-1,"rows":2}"#, "not json", r#"{"t":"key","key":"a","x":1}"#]
        {
            assert!(parse(junk).is_err(), "{junk}");
        }
    }
}
