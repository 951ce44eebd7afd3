//! What makes a map a level (assets/RULES.md): rows of one width within the size
//! limits, known characters, exactly one robot and one human, a goal and an
//! item, everything reachable from both starts, and two agents that cannot
//! block each other for good. Each error points at the cell that breaks it.

use std::collections::{BTreeMap, VecDeque};

use super::{Level, LevelError, MapChar, builtin_name};
use crate::grid::{Collisions, Grid, Item, MAX_CELLS, MAX_ITEMS, MAX_SIDE, Pos, UNREACHABLE};
use crate::world::{Action, Agent, JointAction, JointState, step};

/// A map being checked: the file it is in and where the map starts there.
pub(super) struct Map<'a> {
    pub file: &'a str,
    pub line: usize,
    pub col: usize,
}

/// The cells of a map as read, before the counts are checked.
#[derive(Default)]
struct Cells<'m> {
    walls: Vec<bool>,
    goals: Vec<Pos>,
    items: Vec<Item>,
    robots: Vec<(Pos, &'m MapChar)>,
    humans: Vec<(Pos, &'m MapChar)>,
}

impl Map<'_> {
    fn err(&self, line: usize, col: usize, message: String) -> LevelError {
        LevelError { file: self.file.into(), line: Some(line), col: Some(col), message }
    }

    /// An error about the whole map, placed at its start.
    fn err_map(&self, message: String) -> LevelError {
        self.err(self.line, self.col, message)
    }

    fn err_cell(&self, c: &MapChar, message: String) -> LevelError {
        self.err(c.line, c.col, message)
    }

    /// The grid of a map, every check but the reachability ones done.
    pub fn grid(&self, rows: &[Vec<MapChar>], legend: &BTreeMap<char, String>) -> Result<Grid, LevelError> {
        let (width, height) = self.shape(rows)?;
        let cells = self.cells(rows, width, legend)?;
        let robot_start = self.one(&cells.robots, "robot", 'R')?;
        let human_start = self.one(&cells.humans, "human", 'H')?;
        if cells.goals.is_empty() {
            return Err(self.err_map("no goal (G) in the map; at least one is needed".into()));
        }
        if cells.items.is_empty() {
            return Err(self.err_map("no item (a-z) in the map; at least one is needed".into()));
        }
        Ok(Grid::new(width as u8, height as u8, cells.walls, cells.goals, cells.items, robot_start, human_start))
    }

    fn unknown(&self, mc: &MapChar) -> LevelError {
        let c = mc.ch;
        // An invisible or look-alike character is named by its code point too.
        let code = if c.is_ascii_graphic() { String::new() } else { format!(" (U+{:04X})", c as u32) };
        self.err_cell(mc, format!("unknown map character '{c}'{code} (expected . # G R H or a-z)"))
    }

    /// Width and height: contiguous rows of one width, within the limits.
    fn shape(&self, rows: &[Vec<MapChar>]) -> Result<(usize, usize), LevelError> {
        if rows.is_empty() {
            return Err(self.err_map("the map is empty".into()));
        }
        if let Some(blank) = rows.iter().position(|r| r.is_empty()) {
            let line = rows[..blank].last().map_or(self.line, |r| r[0].line + 1);
            return Err(self.err(line, 1, "blank line inside the map (rows must be contiguous)".into()));
        }
        // Before the widths: a stray no-break or zero-width space is named at
        // its own column, not as a row that is one cell too wide.
        if let Some(mc) = rows.iter().flatten().find(|mc| !is_map_char(mc.ch)) {
            return Err(self.unknown(mc));
        }
        let width = rows[0].len();
        for row in &rows[1..] {
            if row.len() != width {
                let (line, col) = if row.len() > width {
                    (row[width].line, row[width].col)
                } else {
                    let last = row.last().expect("blank rows were refused");
                    (last.line, last.col + 1)
                };
                return Err(self.err(
                    line,
                    col,
                    format!(
                        "row has {} cells, expected {} (the width of the first row; rows must all have the same width)",
                        row.len(),
                        width
                    ),
                ));
            }
        }
        let height = rows.len();
        if width > MAX_SIDE || height > MAX_SIDE || width * height > MAX_CELLS {
            return Err(self.err_map(format!("the map is {width}x{height}; at most {MAX_SIDE} wide and high and {MAX_CELLS} cells")));
        }
        Ok((width, height))
    }

    /// Reads every character in reading order.
    fn cells<'m>(&self, rows: &'m [Vec<MapChar>], width: usize, legend: &BTreeMap<char, String>) -> Result<Cells<'m>, LevelError> {
        let mut cells = Cells { walls: vec![false; width * rows.len()], ..Cells::default() };
        for (y, row) in rows.iter().enumerate() {
            for (x, mc) in row.iter().enumerate() {
                let p = Pos::new(x as u8, y as u8);
                match mc.ch {
                    '.' => {}
                    '#' => cells.walls[y * width + x] = true,
                    'G' => cells.goals.push(p),
                    'R' => cells.robots.push((p, mc)),
                    'H' => cells.humans.push((p, mc)),
                    c if c.is_ascii_lowercase() => {
                        if cells.items.len() == MAX_ITEMS {
                            return Err(self.err_cell(mc, format!("too many items: at most {MAX_ITEMS}")));
                        }
                        let name = legend.get(&c).cloned().or_else(|| builtin_name(c).map(String::from)).unwrap_or_else(|| c.to_string());
                        cells.items.push(Item { letter: c, name, pos: p });
                    }
                    _ => return Err(self.unknown(mc)),
                }
            }
        }
        Ok(cells)
    }

    /// The one start of `what`.
    fn one(&self, found: &[(Pos, &MapChar)], what: &str, letter: char) -> Result<Pos, LevelError> {
        match found {
            [] => Err(self.err_map(format!("no {what} ({letter}) in the map; exactly one is needed"))),
            [(p, _)] => Ok(*p),
            [(p1, _), (p2, m2), ..] => Err(self.err_cell(m2, format!("two {what}s ({letter}) at {p1} and {p2}; exactly one is allowed"))),
        }
    }

    /// Every item and a goal can be reached from both starts, first over
    /// the floor, then with the two agents in each other's way.
    pub fn check_reach(&self, level: &Level, rows: &[Vec<MapChar>]) -> Result<(), LevelError> {
        let at = |p: Pos| &rows[p.y as usize][p.x as usize];
        for agent in Agent::BOTH {
            let start = start_of(level, agent);
            let dist = level.distances(start, None);
            let reached = |p: Pos| dist[level.index(p)] != UNREACHABLE;
            for it in &level.items {
                if !reached(it.pos) {
                    let message = format!("item '{}' at {} cannot be reached from the {agent}'s start {start}", it.letter, it.pos);
                    return Err(self.err_cell(at(it.pos), message));
                }
            }
            if !level.goals.iter().any(|g| reached(*g)) {
                return Err(self.err_cell(at(start), format!("no goal (G) can be reached from the {agent}'s start {start}")));
            }
        }
        match blocking(level) {
            Some((p, message)) => Err(self.err_cell(at(p), message)),
            None => Ok(()),
        }
    }
}

/// Under [`Collisions::Block`], the first start or item that the two agents'
/// blocking makes unusable, with what is wrong; `None` when there is none.
pub(super) fn blocking(level: &Level) -> Option<(Pos, String)> {
    // The agents can block each other for good in a corridor. Moves can
    // always be undone, so the joint positions reachable from the start are
    // one connected set; every item and each agent's way to a goal must lie
    // in it, or some episode could never end. Without collisions nobody
    // blocks anybody, and the reachability over the floor is enough.
    if level.collisions == Collisions::None {
        return None;
    }
    let (agent_at, item_touched) = joint_reach(level);
    for agent in Agent::BOTH {
        let start = start_of(level, agent);
        if !level.goals.iter().any(|g| agent_at[agent.index()][level.index(*g)]) {
            return Some((start, format!("the {agent} at {start} can never reach a goal: the robot and the human block each other's way")));
        }
    }
    let (it, _) = level.items.iter().zip(item_touched).find(|(_, touched)| !touched)?;
    let message =
        format!("item '{}' at {} can never be picked up: the robot and the human block each other's way to it", it.letter, it.pos);
    Some((it.pos, message))
}

fn start_of(level: &Level, agent: Agent) -> Pos {
    match agent {
        Agent::Robot => level.robot_start,
        Agent::Human => level.human_start,
    }
}

/// Breadth-first search over the two agents' joint positions under the move
/// rules of [`crate::world::step`]: for each agent, the cells it can stand
/// on, and for each item, whether some agent can reach its cell.
fn joint_reach(level: &Level) -> ([Vec<bool>; 2], Vec<bool>) {
    let cells = level.cells();
    let mut seen = vec![false; cells * cells];
    let start = JointState::start(level);
    let key = |s: &JointState| {
        let (r, h) = (s.robot.expect("both present"), s.human.expect("both present"));
        level.index(r.pos) * cells + level.index(h.pos)
    };
    seen[key(&start)] = true;
    let mut queue = VecDeque::from([start]);
    let mut agent_at = [vec![false; cells], vec![false; cells]];
    let moves = [Action::Wait, Action::Up, Action::Down, Action::Left, Action::Right];
    while let Some(s) = queue.pop_front() {
        for agent in Agent::BOTH {
            agent_at[agent.index()][level.index(s.agent(agent).expect("both present").pos)] = true;
        }
        for r in moves {
            for h in moves {
                let next = step(level, &s, JointAction::new(r, h));
                let k = key(&next);
                if !seen[k] {
                    seen[k] = true;
                    queue.push_back(next);
                }
            }
        }
    }
    let touched = level.items.iter().map(|it| agent_at.iter().any(|a| a[level.index(it.pos)])).collect();
    (agent_at, touched)
}

/// The characters of assets/RULES.md's map table.
fn is_map_char(c: char) -> bool {
    matches!(c, '.' | '#' | 'G' | 'R' | 'H') || c.is_ascii_lowercase()
}
