//! Colours and glyphs: `--ascii` swaps the glyphs, `NO_COLOR` drops colour.

use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::border;
use ratatui::widgets::Block;

use crate::world::Agent;

use super::feedback::Tone;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Theme {
    /// Only ASCII characters on screen.
    pub ascii: bool,
    /// Colours on screen (off under `NO_COLOR`).
    pub color: bool,
}

impl Default for Theme {
    fn default() -> Self {
        Theme { ascii: false, color: true }
    }
}

impl Theme {
    /// The theme of the command line: `--ascii`, and colour unless `NO_COLOR`
    /// is set to something non-empty (<https://no-color.org>).
    pub fn from_env(ascii: bool) -> Theme {
        let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
        Theme { ascii, color: !no_color }
    }

    fn fg(&self, c: Color) -> Style {
        if self.color { Style::new().fg(c) } else { Style::new() }
    }

    pub fn robot(&self) -> Style {
        self.fg(Color::Cyan).add_modifier(Modifier::BOLD)
    }
    pub fn human(&self) -> Style {
        self.fg(Color::Yellow).add_modifier(Modifier::BOLD)
    }
    pub fn wall(&self) -> Style {
        self.fg(Color::DarkGray)
    }
    pub fn floor(&self) -> Style {
        self.fg(Color::DarkGray)
    }
    /// A goal cell; without colour its brackets mark it.
    pub fn goal(&self) -> Style {
        if self.color { Style::new().fg(Color::Black).bg(Color::Green) } else { Style::new() }
    }
    fn bg(&self, c: Color) -> Style {
        if self.color { Style::new().bg(c) } else { Style::new() }
    }
    /// The square under a floor cell.
    pub fn floor_cell(&self) -> Style {
        self.bg(Color::Indexed(236))
    }
    /// The square under a goal cell.
    pub fn goal_cell(&self) -> Style {
        self.bg(Color::Green)
    }
    /// The goal's letter and brackets.
    pub fn goal_mark(&self) -> Style {
        self.fg(Color::Black).add_modifier(Modifier::BOLD)
    }
    /// A cook's square: cyan for the robot, yellow for the person.
    pub fn cook_cell(&self, agent: Agent) -> Style {
        match agent {
            Agent::Robot => self.bg(Color::Cyan),
            Agent::Human => self.bg(Color::Yellow),
        }
    }
    /// Letters on a cook's square.
    pub fn cook_letter(&self) -> Style {
        self.fg(Color::Black).add_modifier(Modifier::BOLD)
    }
    /// A cell lit for the frame after a step; without colour, reversed.
    pub fn highlight(&self, tone: Tone) -> Style {
        match (self.color, tone) {
            (_, Tone::Plain) => Style::new(),
            (false, _) => Style::new().add_modifier(Modifier::REVERSED),
            (true, Tone::Bad) => Style::new().bg(Color::LightRed),
            (true, Tone::Good) => Style::new().bg(Color::LightGreen),
        }
    }
    /// The mark left of an item the AI thinks the person goes for.
    pub fn human_mark_glyph(&self) -> char {
        // Not '>': that is the robot's arrow to the right under --ascii.
        if self.ascii { '?' } else { '›' }
    }
    /// The mark right of the robot's target item.
    pub fn robot_mark_glyph(&self) -> char {
        // Not '<': that is the robot's arrow to the left under --ascii.
        if self.ascii { '*' } else { '‹' }
    }
    pub fn item(&self, letter: char) -> Style {
        let c = match letter {
            'b' => Color::Green,
            'c' => Color::LightRed,
            'g' => Color::White,
            'l' => Color::LightGreen,
            'm' => Color::Gray,
            'o' => Color::LightYellow,
            'p' => Color::Magenta,
            't' => Color::Red,
            _ => Color::LightBlue,
        };
        self.fg(c).add_modifier(Modifier::BOLD)
    }
    pub fn title(&self) -> Style {
        Style::new().add_modifier(Modifier::BOLD)
    }
    pub fn dim(&self) -> Style {
        if self.color { Style::new().fg(Color::DarkGray) } else { Style::new() }
    }
    pub fn key(&self) -> Style {
        self.fg(Color::LightCyan).add_modifier(Modifier::BOLD)
    }
    pub fn good(&self) -> Style {
        self.fg(Color::LightGreen).add_modifier(Modifier::BOLD)
    }
    pub fn bad(&self) -> Style {
        self.fg(Color::LightRed).add_modifier(Modifier::BOLD)
    }
    pub fn selected(&self) -> Style {
        Style::new().add_modifier(Modifier::REVERSED)
    }
    pub fn bar(&self) -> Style {
        self.fg(Color::LightMagenta)
    }

    /// A bordered block, with `+-|` borders under `--ascii`.
    pub fn block(&self) -> Block<'static> {
        let b = Block::bordered();
        if self.ascii { b.border_set(ASCII_BORDER) } else { b }
    }

    pub fn floor_glyph(&self) -> char {
        if self.ascii { '.' } else { '·' }
    }
    pub fn wall_glyph(&self) -> char {
        if self.ascii { '#' } else { '█' }
    }
    /// Full and empty parts of a probability bar.
    pub fn bar_glyphs(&self) -> (char, char) {
        if self.ascii { ('#', '-') } else { ('█', '░') }
    }
    pub fn arrow(&self) -> &'static str {
        if self.ascii { "->" } else { "→" }
    }
    pub fn sep(&self) -> &'static str {
        if self.ascii { " | " } else { " · " }
    }
}

const ASCII_BORDER: border::Set = border::Set {
    top_left: "+",
    top_right: "+",
    bottom_left: "+",
    bottom_right: "+",
    vertical_left: "|",
    vertical_right: "|",
    horizontal_top: "-",
    horizontal_bottom: "-",
};
