//! The kitchen's board: cells of 3×1, 5×2 or 7×3 characters (the largest
//! that fits), painted floor, wall and goal, each cook on a coloured
//! square. A cell is composite: what a cook stands on stays visible, what
//! it carries shows beside it, and the AI's two marks have a slot each.
//!
//! Without colour (`NO_COLOR`) every distinction is a shape: goal cells in
//! brackets, walls filled, cooks as letters, marks as `›x` and `x‹` (`?x` and `x*` under `--ascii`, whose arrows are `<` and `>`).

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::widgets::Widget;

use crate::level::Level;
use crate::world::{Action, Agent, AgentState, ItemId, JointState, Pos};

use super::feedback::Tone;
use super::theme::Theme;

/// A cell's size in characters (columns, rows).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellSize {
    pub w: u16,
    pub h: u16,
}

/// The cell sizes, largest first.
pub const CELL_SIZES: [CellSize; 3] = [CellSize { w: 7, h: 3 }, CellSize { w: 5, h: 2 }, CellSize { w: 3, h: 1 }];
pub const SMALLEST: CellSize = CELL_SIZES[2];

/// The board's size in characters with cells of `cell`.
pub fn board_size(level: &Level, cell: CellSize) -> (u16, u16) {
    (level.width as u16 * cell.w, level.height as u16 * cell.h)
}

/// The largest cell size whose board fits in `w`×`h` (the smallest when none does).
pub fn fit(level: &Level, w: u16, h: u16) -> CellSize {
    CELL_SIZES
        .into_iter()
        .find(|c| {
            let (bw, bh) = board_size(level, *c);
            bw <= w && bh <= h
        })
        .unwrap_or(SMALLEST)
}

/// Everything the board shows.
pub struct Board<'a> {
    pub level: &'a Level,
    pub state: &'a JointState,
    /// The item the AI thinks the human goes for (shown above its confidence threshold).
    pub human_mark: Option<ItemId>,
    /// The robot's target item.
    pub robot_mark: Option<ItemId>,
    /// The robot's next step, drawn as an arrow in its cell.
    pub robot_next: Option<Action>,
    /// Cells lit for the frame after a step.
    pub highlights: &'a [(Pos, Tone)],
    pub theme: &'a Theme,
    pub cell: CellSize,
}

type Glyph = (char, Style);

impl Board<'_> {
    fn arrow(&self, a: Action) -> char {
        let t = self.theme;
        match (a, t.ascii) {
            (Action::Up, false) => '↑',
            (Action::Down, false) => '↓',
            (Action::Left, false) => '←',
            (Action::Right, false) => '→',
            (Action::Up, true) => '^',
            (Action::Down, true) => 'v',
            (Action::Left, true) => '<',
            (Action::Right, true) => '>',
            (Action::Interact, _) => '!',
            (Action::Wait, _) => ' ',
        }
    }

    /// The three slots of a cell's middle (left, centre, right) and its
    /// base style (the square under them).
    fn slots(&self, p: Pos) -> ([Glyph; 3], Style) {
        let (level, state, t) = (self.level, self.state, self.theme);
        let goal = level.is_goal(p);
        let floor_style = if goal { t.goal_cell() } else { t.floor_cell() };
        let item_here = level.item_at(p).filter(|i| state.floor & (1 << i) != 0);
        let item = |i: ItemId, base: Style| {
            let letter = level.items[i as usize].letter;
            (letter, base.patch(t.item(letter)))
        };
        let bracket = |c: char, base: Style| if goal { (c, base.patch(t.goal_mark())) } else { (' ', base) };
        let cooks: Vec<(Agent, AgentState)> =
            Agent::BOTH.into_iter().filter_map(|a| state.agent(a).filter(|s| s.pos == p).map(|s| (a, *s))).collect();
        let letter = |agent: Agent| match agent {
            Agent::Robot => 'R',
            Agent::Human => 'H',
        };
        if let [(a, _), (b, _)] = cooks[..] {
            // Both cooks on one cell (collisions = "none"): each letter on its own square, what lies
            // under them between; what they carry goes on the row below when the cell has one.
            let mid = match item_here {
                Some(i) => item(i, floor_style),
                None if goal => ('G', floor_style.patch(t.goal_mark())),
                None => (' ', floor_style),
            };
            let side = |agent: Agent| (letter(agent), t.cook_cell(agent).patch(t.cook_letter()));
            return ([side(a), mid, side(b)], floor_style);
        }
        if let Some(&(agent, s)) = cooks.first() {
            let base = t.cook_cell(agent);
            // On a cook's square item letters are drawn in the cook's letter style: readable on its colour.
            let on_cook = |i: ItemId| (level.items[i as usize].letter, base.patch(t.cook_letter()));
            let left = item_here.map_or_else(|| bracket('[', base), on_cook);
            let arrow = (agent == Agent::Robot).then_some(self.robot_next).flatten().filter(|a| *a != Action::Wait);
            let right = match (s.holding, arrow) {
                (Some(i), _) => on_cook(i),
                // At 3x1 the arrow takes the right slot only when it is free: never a goal's bracket.
                (None, Some(a)) if self.cell.h == 1 && !goal => (self.arrow(a), base),
                _ => bracket(']', base),
            };
            return ([left, (letter(agent), base.patch(t.cook_letter())), right], base);
        }
        if let Some(i) = item_here {
            let h = if self.human_mark == Some(i) { (t.human_mark_glyph(), floor_style.patch(t.human())) } else { (' ', floor_style) };
            let r = if self.robot_mark == Some(i) { (t.robot_mark_glyph(), floor_style.patch(t.robot())) } else { (' ', floor_style) };
            return ([h, item(i, floor_style), r], floor_style);
        }
        if goal {
            return ([bracket('[', floor_style), ('G', floor_style.patch(t.goal_mark())), bracket(']', floor_style)], floor_style);
        }
        ([(' ', floor_style), (t.floor_glyph(), floor_style.patch(t.floor())), (' ', floor_style)], floor_style)
    }

    fn draw_cell(&self, p: Pos, x0: u16, y0: u16, buf: &mut Buffer) {
        let CellSize { w, h } = self.cell;
        let light = self.highlights.iter().find(|(q, _)| *q == p).map(|(_, k)| self.theme.highlight(*k));
        let put = |buf: &mut Buffer, x: u16, y: u16, (c, s): Glyph| {
            let s = light.map_or(s, |l| s.patch(l));
            if let Some(cell) = buf.cell_mut((x0 + x, y0 + y)) {
                cell.set_char(c).set_style(s);
            }
        };
        if self.level.is_wall(p) {
            let g = (self.theme.wall_glyph(), self.theme.wall());
            for y in 0..h {
                for x in 0..w {
                    put(buf, x, y, g);
                }
            }
            return;
        }
        let (slots, base) = self.slots(p);
        let goal = self.level.is_goal(p);
        // The slots' row: the middle one, or the first of two (the robot's arrow goes under it).
        let mid = (h - 1) / 2;
        for y in 0..h {
            for x in 0..w {
                let edge = if x == 0 {
                    Some('[')
                } else if x == w - 1 {
                    Some(']')
                } else {
                    None
                };
                let g = match edge {
                    Some(c) if goal && w > 3 => (c, base.patch(self.theme.goal_mark())),
                    _ => (' ', base),
                };
                put(buf, x, y, g);
            }
        }
        let cx = w / 2;
        for (i, g) in slots.into_iter().enumerate() {
            // At 3 columns the slots are the cell; wider, the brackets sit at its edges.
            let x = cx + i as u16 - 1;
            let g = if w > 3 && (g.0 == '[' || g.0 == ']') && (i == 0 || i == 2) { (' ', base) } else { g };
            put(buf, x, mid, g);
        }
        let robot_here = self.state.robot.filter(|r| r.pos == p);
        if h > 1
            && let Some(a) = self.robot_next.filter(|a| *a != Action::Wait)
            && robot_here.is_some()
        {
            put(buf, cx, mid + 1, (self.arrow(a), base.patch(self.theme.cook_letter())));
        }
        // Two cooks on one cell: each one's item under its letter.
        if h > 1
            && let (Some(r), Some(hu)) = (robot_here, self.state.human.filter(|s| s.pos == p))
        {
            for (x, held) in [(cx - 1, r.holding), (cx + 1, hu.holding)] {
                if let Some(i) = held {
                    let letter = self.level.items[i as usize].letter;
                    put(buf, x, mid + 1, (letter, base.patch(self.theme.item(letter))));
                }
            }
        }
    }
}

impl Widget for Board<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let (bw, bh) = board_size(self.level, self.cell);
        let x0 = area.x + area.width.saturating_sub(bw) / 2;
        let y0 = area.y + area.height.saturating_sub(bh) / 2;
        for y in 0..self.level.height {
            for x in 0..self.level.width {
                let (cx, cy) = (x0 + x as u16 * self.cell.w, y0 + y as u16 * self.cell.h);
                if cx + self.cell.w <= area.right() && cy + self.cell.h <= area.bottom() {
                    self.draw_cell(Pos::new(x, y), cx, cy, buf);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(board: Board, y: u16) -> String {
        let (w, h) = board_size(board.level, board.cell);
        let area = Rect::new(0, 0, w, h);
        let mut buf = Buffer::empty(area);
        board.render(area, &mut buf);
        (0..w).map(|x| buf[(x, y)].symbol().to_string()).collect()
    }

    fn board<'a>(level: &'a Level, state: &'a JointState, next: Option<Action>, theme: &'a Theme, cell: CellSize) -> Board<'a> {
        Board { level, state, human_mark: None, robot_mark: None, robot_next: next, highlights: &[], theme, cell }
    }

    #[test]
    fn at_3x1_the_robots_arrow_never_takes_a_goals_bracket() {
        let level = Level::parse("name = \"x\"\nmap = \"\"\"\nGR.H\n..a.\n\"\"\"\n", "x").unwrap();
        let theme = Theme { ascii: true, color: false };
        let mut state = JointState::start(&level);
        assert_eq!(row(board(&level, &state, Some(Action::Left), &theme, SMALLEST), 0), "[G] R< .  H ");
        state.robot = Some(AgentState { pos: Pos::new(0, 0), holding: None });
        assert_eq!(row(board(&level, &state, Some(Action::Right), &theme, SMALLEST), 0), "[R] .  .  H ");
    }

    #[test]
    fn ascii_marks_are_not_arrows() {
        let theme = Theme { ascii: true, color: false };
        for c in [theme.human_mark_glyph(), theme.robot_mark_glyph()] {
            assert!(!['<', '>', '^', 'v', '!'].contains(&c), "{c}");
        }
    }

    #[test]
    fn two_cooks_on_one_cell_are_both_drawn() {
        let level = Level::parse("name = \"x\"\ncollisions = \"none\"\nmap = \"\"\"\nGR.H\n..ab\n\"\"\"\n", "x").unwrap();
        let theme = Theme { ascii: true, color: false };
        let mut state = JointState::start(&level);
        let a = level.item_at(Pos::new(2, 1)).unwrap();
        let b = level.item_at(Pos::new(3, 1)).unwrap();
        state.robot = Some(AgentState { pos: Pos::new(2, 0), holding: Some(a) });
        state.human = Some(AgentState { pos: Pos::new(2, 0), holding: Some(b) });
        state.floor &= !((1 << a) | (1 << b));
        assert_eq!(row(board(&level, &state, None, &theme, SMALLEST), 0), "[G] . R H . ");
        let big = CellSize { w: 5, h: 2 };
        assert_eq!(row(board(&level, &state, Some(Action::Up), &theme, big), 0), "[ G ]  .   R H   .  ");
        assert_eq!(row(board(&level, &state, Some(Action::Up), &theme, big), 1), "[   ]      a^b      ");
    }
}
