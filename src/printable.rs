//! Text from files made safe to show: a level's name, a legend, an episode's
//! fields and file names reach terminals, tables and logs, where an ESC
//! sequence would clear the screen or set the window title.

use std::borrow::Cow;

/// `s` with every control character (C0, DEL, C1) and every bidirectional
/// override escaped as Rust writes it (`\u{1b}`, `\n`): what a terminal
/// shows is then exactly the text, and nothing acts on the terminal.
pub fn printable(s: &str) -> Cow<'_, str> {
    if !s.chars().any(unsafe_char) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if unsafe_char(c) {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// [`printable`] for text of several lines: each line escaped, the line
/// breaks kept.
pub fn printable_lines(s: &str) -> Cow<'_, str> {
    if !s.chars().any(|c| c != '\n' && unsafe_char(c)) {
        return Cow::Borrowed(s);
    }
    Cow::Owned(s.split('\n').map(printable).collect::<Vec<_>>().join("\n"))
}

/// Controls, the bidi marks, embeddings, overrides and isolates that
/// reorder what is shown ("Trojan source"), and the line and paragraph
/// separators that break a line where a table expects none.
fn unsafe_char(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{200e}' | '\u{200f}' | '\u{061c}' | '\u{2028}' | '\u{2029}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_are_escaped_and_the_rest_is_kept() {
        assert_eq!(printable("First salad"), "First salad");
        assert!(matches!(printable("Käse 🥕"), Cow::Borrowed(_)));
        assert_eq!(printable("a\u{1b}[2Jb\u{7}"), "a\\u{1b}[2Jb\\u{7}");
        assert_eq!(printable("\u{9b}31m\u{7f}"), "\\u{9b}31m\\u{7f}");
        assert_eq!(printable("x\ny\tz"), "x\\ny\\tz");
        assert_eq!(printable("abc\u{202e}fed"), "abc\\u{202e}fed");
        for c in ['\u{200e}', '\u{200f}', '\u{061c}', '\u{2028}', '\u{2029}'] {
            assert_eq!(printable(&format!("a{c}b")), format!("a\\u{{{:x}}}b", c as u32));
        }
        assert_eq!(printable_lines("one\u{1b}]0;t\u{7}\ntwo"), "one\\u{1b}]0;t\\u{7}\ntwo");
    }
}
