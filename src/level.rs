//! Level files (`levels/*.toml`, format in RULES.md): parsing and validation.
//!
//! Every error names the file, and the line and column where that applies.

use serde::Deserialize;
use std::collections::{BTreeMap, VecDeque};
use std::fmt;
use std::path::Path;

use crate::printable::{printable, printable_lines};
use crate::world::{Action, Agent, ItemId, ItemSet, JointAction, JointState, Pos, step};

/// The most items a level may hold ([`ItemSet`] is 16 bits).
pub const MAX_ITEMS: usize = 16;
/// The largest side of a grid, and the most cells (cells are indexed by `u8`).
pub const MAX_SIDE: usize = 16;
pub const MAX_CELLS: usize = 255;
pub const DEFAULT_MAX_STEPS: u32 = 200;

/// Built-in names of item letters (RULES.md).
pub const BUILTIN_NAMES: [(char, &str); 8] = [
    ('b', "broccoli"),
    ('c', "carrot"),
    ('g', "garlic"),
    ('l', "lettuce"),
    ('m', "mushroom"),
    ('o', "onion"),
    ('p', "pepper"),
    ('t', "tomato"),
];

pub fn builtin_name(letter: char) -> Option<&'static str> {
    BUILTIN_NAMES.iter().find(|(c, _)| *c == letter).map(|(_, n)| *n)
}

/// A vegetable lying on the floor at the start.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Item {
    pub letter: char,
    pub name: String,
    pub pos: Pos,
}

/// A validated level.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Level {
    pub name: String,
    pub description: String,
    pub max_steps: u32,
    pub width: u8,
    pub height: u8,
    walls: Vec<bool>,
    goal_cells: Vec<bool>,
    pub goals: Vec<Pos>,
    /// Items in reading order (row by row); an [`ItemId`] indexes this.
    pub items: Vec<Item>,
    item_at: Vec<Option<ItemId>>,
    pub robot_start: Pos,
    pub human_start: Pos,
    /// The `[legend]` table as written.
    pub legend: BTreeMap<char, String>,
    /// The TOML text the level was read from (episodes embed it).
    pub source: String,
}

/// A level file that cannot be played, with where and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LevelError {
    pub file: String,
    pub line: Option<usize>,
    pub col: Option<usize>,
    pub message: String,
}

impl fmt::Display for LevelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", printable(&self.file))?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.col {
                write!(f, ":{col}")?;
            }
        }
        write!(f, ": {}", printable(&self.message))
    }
}

impl std::error::Error for LevelError {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLevel {
    name: String,
    #[serde(default)]
    description: String,
    max_steps: Option<toml::Spanned<i64>>,
    map: toml::Spanned<String>,
    #[serde(default)]
    legend: BTreeMap<String, String>,
}

/// 1-based (line, column) of a byte offset, columns counted in characters.
fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// One parsed cell of the map, with its place in the source.
struct MapChar {
    ch: char,
    line: usize,
    col: usize,
}

impl Level {
    /// Reads and validates a level file.
    pub fn load(path: &Path) -> Result<Level, LevelError> {
        let file = path.display().to_string();
        if path.is_dir() {
            return Err(LevelError { file, line: None, col: None, message: "is a directory, not a level file".into() });
        }
        let text = std::fs::read_to_string(path).map_err(|e| LevelError {
            file: file.clone(),
            line: None,
            col: None,
            message: format!("cannot read: {e}"),
        })?;
        Level::parse(&text, &file)
    }

    /// Parses and validates level text; `file` names it in errors.
    pub fn parse(src: &str, file: &str) -> Result<Level, LevelError> {
        let err_at = |offset: usize, message: String| {
            let (line, col) = line_col(src, offset);
            LevelError { file: file.to_string(), line: Some(line), col: Some(col), message }
        };
        let raw: RawLevel = toml::from_str(src).map_err(|e| {
            let message = e.message().trim().replace("expected i64", "expected a whole number");
            // A missing key has no place in the file: toml points at the whole document.
            if let Some(key) = message.strip_prefix("missing field ") {
                let message = format!("missing key {key} (a level needs at least `name` and `map`, see RULES.md)");
                return LevelError { file: file.to_string(), line: None, col: None, message };
            }
            match e.span() {
                Some(span) => err_at(span.start, message),
                None => LevelError { file: file.to_string(), line: None, col: None, message },
            }
        })?;
        if raw.name.trim().is_empty() {
            return Err(err_at(src.find("name").unwrap_or(0), "the level's name is empty".into()));
        }
        let max_steps = match raw.max_steps {
            None => DEFAULT_MAX_STEPS,
            Some(m) => {
                let v = *m.get_ref();
                if !(1..=100_000).contains(&v) {
                    return Err(err_at(m.span().start, format!("max_steps must be between 1 and 100000, found {v}")));
                }
                v as u32
            }
        };
        let chars = map_chars(src, &raw.map);
        let mut legend = BTreeMap::new();
        for (key, name) in &raw.legend {
            let mut it = key.chars();
            let letter = match (it.next(), it.next()) {
                (Some(c), None) if c.is_ascii_lowercase() => c,
                _ => {
                    let off = legend_offset(src, key);
                    return Err(err_at(off, format!("legend key '{key}' must be one item letter a-z")));
                }
            };
            if name.trim().is_empty() {
                return Err(err_at(legend_offset(src, key), format!("legend name of '{key}' is empty")));
            }
            legend.insert(letter, printable(name).into_owned());
        }
        let map_start = raw.map.span().start;
        // Names reach terminals and logs: control characters arrive escaped.
        let (name, description) = (printable(&raw.name).into_owned(), printable_lines(&raw.description).into_owned());
        build(name, description, max_steps, legend, chars, src, file, map_start)
    }

    /// Builds a level from a map written as rows of characters (as in the
    /// `map` field); used by the generator and tests.
    pub fn from_map(name: &str, description: &str, max_steps: u32, map: &str, legend: BTreeMap<char, String>) -> Result<Level, LevelError> {
        let mut level =
            Level { name: name.into(), description: description.into(), max_steps, legend, ..Level::parse(&minimal_toml(map), "<map>")? };
        level.source = level.to_toml();
        Level::parse(&level.source, "<map>")
    }

    /// The level as a TOML file in the format of RULES.md.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        out.push_str(&format!("name = {}\n", toml_str(&self.name)));
        if !self.description.is_empty() {
            out.push_str(&format!("description = {}\n", toml_str(&self.description)));
        }
        out.push_str(&format!("max_steps = {}\n", self.max_steps));
        out.push_str("map = \"\"\"\n");
        out.push_str(&self.map_string());
        out.push_str("\"\"\"\n");
        if !self.legend.is_empty() {
            out.push_str("\n[legend]\n");
            for (k, v) in &self.legend {
                out.push_str(&format!("{k} = {}\n", toml_str(v)));
            }
        }
        out
    }

    /// The map, one line per row, no spaces.
    pub fn map_string(&self) -> String {
        let mut out = String::new();
        for y in 0..self.height {
            for x in 0..self.width {
                out.push(self.char_at(Pos::new(x, y)));
            }
            out.push('\n');
        }
        out
    }

    /// The map character of a cell at the start of the level.
    pub fn char_at(&self, p: Pos) -> char {
        if p == self.robot_start {
            'R'
        } else if p == self.human_start {
            'H'
        } else if self.is_wall(p) {
            '#'
        } else if self.is_goal(p) {
            'G'
        } else if let Some(i) = self.item_at(p) {
            self.items[i as usize].letter
        } else {
            '.'
        }
    }

    pub fn cells(&self) -> usize {
        self.width as usize * self.height as usize
    }
    pub fn index(&self, p: Pos) -> usize {
        p.y as usize * self.width as usize + p.x as usize
    }
    pub fn pos_of(&self, index: usize) -> Pos {
        Pos::new((index % self.width as usize) as u8, (index / self.width as usize) as u8)
    }
    pub fn in_bounds(&self, p: Pos) -> bool {
        p.x < self.width && p.y < self.height
    }
    pub fn is_wall(&self, p: Pos) -> bool {
        !self.in_bounds(p) || self.walls[self.index(p)]
    }
    pub fn is_goal(&self, p: Pos) -> bool {
        self.in_bounds(p) && self.goal_cells[self.index(p)]
    }
    pub fn item_at(&self, p: Pos) -> Option<ItemId> {
        if self.in_bounds(p) { self.item_at[self.index(p)] } else { None }
    }
    pub fn n_items(&self) -> usize {
        self.items.len()
    }
    pub fn all_items(&self) -> ItemSet {
        ((1u32 << self.items.len()) - 1) as ItemSet
    }
    /// The item's name, e.g. "carrot".
    pub fn item_name(&self, item: ItemId) -> &str {
        &self.items[item as usize].name
    }
    /// Number of walls.
    pub fn wall_count(&self) -> usize {
        self.walls.iter().filter(|w| **w).count()
    }
}

fn toml_str(s: &str) -> String {
    // A TOML basic string is a JSON string for everything we write.
    serde_json::to_string(s).expect("string serializes")
}

fn minimal_toml(map: &str) -> String {
    format!("name = \"map\"\nmap = \"\"\"\n{}\n\"\"\"\n", map.trim_matches('\n'))
}

fn legend_offset(src: &str, key: &str) -> usize {
    let mut off = 0;
    let mut in_legend = false;
    for line in src.split_inclusive('\n') {
        let t = line.trim();
        if t.starts_with('[') {
            in_legend = t == "[legend]";
        } else if in_legend {
            let k = t.split('=').next().unwrap_or("").trim().trim_matches('"').trim_matches('\'');
            if k == key {
                return off + (line.len() - line.trim_start().len());
            }
        }
        off += line.len();
    }
    src.find("[legend]").unwrap_or(0)
}

/// The map's characters with their line and column in the file. When the raw
/// text of the string is its value (no escapes), positions are exact;
/// otherwise they count from the map's first line.
fn map_chars(src: &str, map: &toml::Spanned<String>) -> Vec<Vec<MapChar>> {
    let span = map.span();
    let raw = &src[span.clone()];
    let value = map.get_ref();
    let (body, body_off) = if let Some(inner) = raw.strip_prefix("\"\"\"").or_else(|| raw.strip_prefix("'''")) {
        let inner = &inner[..inner.len().saturating_sub(3)];
        let skip = if inner.starts_with("\r\n") {
            2
        } else if inner.starts_with('\n') {
            1
        } else {
            0
        };
        (&inner[skip..], span.start + 3 + skip)
    } else {
        let inner = raw.get(1..raw.len().saturating_sub(1)).unwrap_or("");
        (inner, span.start + 1)
    };
    let (text, base) = if body == value.as_str() { (body, body_off) } else { (value.as_str(), span.start) };
    let (base_line, base_col) = line_col(src, base);
    let mut rows = Vec::new();
    for (i, line) in text.split('\n').enumerate() {
        let mut row = Vec::new();
        for (j, ch) in line.trim_end_matches('\r').chars().enumerate() {
            if ch == ' ' || ch == '\t' {
                continue;
            }
            let (l, c) = if i == 0 { (base_line, base_col + j) } else { (base_line + i, j + 1) };
            row.push(MapChar { ch, line: l, col: c });
        }
        rows.push((line, row));
    }
    // Blank lines before and after the map are ignored.
    while rows.first().is_some_and(|(_, r)| r.is_empty()) {
        rows.remove(0);
    }
    while rows.last().is_some_and(|(_, r)| r.is_empty()) {
        rows.pop();
    }
    rows.into_iter().map(|(_, r)| r).collect()
}

#[allow(clippy::too_many_arguments)]
fn build(
    name: String,
    description: String,
    max_steps: u32,
    legend: BTreeMap<char, String>,
    rows: Vec<Vec<MapChar>>,
    src: &str,
    file: &str,
    map_start: usize,
) -> Result<Level, LevelError> {
    let err = |line: usize, col: usize, message: String| LevelError { file: file.into(), line: Some(line), col: Some(col), message };
    let (ml, mc) = line_col(src, map_start);
    if rows.is_empty() {
        return Err(err(ml, mc, "the map is empty".into()));
    }
    if let Some(blank) = rows.iter().position(|r| r.is_empty()) {
        let line = rows[..blank].last().map_or(ml, |r| r[0].line + 1);
        return Err(err(line, 1, "blank line inside the map (rows must be contiguous)".into()));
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
            return Err(err(
                line,
                col,
                format!("row has {} cells, expected {} (the width of the first row; rows must all have the same width)", row.len(), width),
            ));
        }
    }
    let height = rows.len();
    if width > MAX_SIDE || height > MAX_SIDE || width * height > MAX_CELLS {
        return Err(err(ml, mc, format!("the map is {width}x{height}; at most {MAX_SIDE} wide and high and {MAX_CELLS} cells")));
    }
    let cells = width * height;
    let mut walls = vec![false; cells];
    let mut goal_cells = vec![false; cells];
    let mut item_at = vec![None; cells];
    let mut items: Vec<(Item, &MapChar)> = Vec::new();
    let mut robots: Vec<(Pos, &MapChar)> = Vec::new();
    let mut humans: Vec<(Pos, &MapChar)> = Vec::new();
    let mut goals = Vec::new();
    for (y, row) in rows.iter().enumerate() {
        for (x, mc) in row.iter().enumerate() {
            let p = Pos::new(x as u8, y as u8);
            let i = y * width + x;
            match mc.ch {
                '.' => {}
                '#' => walls[i] = true,
                'G' => {
                    goal_cells[i] = true;
                    goals.push(p);
                }
                'R' => robots.push((p, mc)),
                'H' => humans.push((p, mc)),
                c if c.is_ascii_lowercase() => {
                    if items.len() == MAX_ITEMS {
                        return Err(err(mc.line, mc.col, format!("too many items: at most {MAX_ITEMS}")));
                    }
                    item_at[i] = Some(items.len() as ItemId);
                    let name = legend.get(&c).cloned().or_else(|| builtin_name(c).map(String::from)).unwrap_or_else(|| c.to_string());
                    items.push((Item { letter: c, name, pos: p }, mc));
                }
                c => {
                    return Err(err(mc.line, mc.col, format!("unknown map character '{c}' (expected . # G R H or a-z)")));
                }
            }
        }
    }
    let one = |found: &[(Pos, &MapChar)], what: &str, letter: char| -> Result<Pos, LevelError> {
        match found {
            [] => Err(err(ml, mc, format!("no {what} ({letter}) in the map; exactly one is needed"))),
            [(p, _)] => Ok(*p),
            [(p1, _), (p2, m2), ..] => {
                Err(err(m2.line, m2.col, format!("two {what}s ({letter}) at {p1} and {p2}; exactly one is allowed")))
            }
        }
    };
    let robot_start = one(&robots, "robot", 'R')?;
    let human_start = one(&humans, "human", 'H')?;
    if goals.is_empty() {
        return Err(err(ml, mc, "no goal (G) in the map; at least one is needed".into()));
    }
    if items.is_empty() {
        return Err(err(ml, mc, "no item (a-z) in the map; at least one is needed".into()));
    }
    // Reachability over floor cells (agents do not block it).
    let reach = |from: Pos| -> Vec<bool> {
        let mut seen = vec![false; cells];
        let mut queue = VecDeque::from([from]);
        seen[from.y as usize * width + from.x as usize] = true;
        while let Some(p) = queue.pop_front() {
            for (dx, dy) in [(0i16, -1i16), (0, 1), (-1, 0), (1, 0)] {
                let (nx, ny) = (p.x as i16 + dx, p.y as i16 + dy);
                if nx < 0 || ny < 0 || nx >= width as i16 || ny >= height as i16 {
                    continue;
                }
                let j = ny as usize * width + nx as usize;
                if !walls[j] && !seen[j] {
                    seen[j] = true;
                    queue.push_back(Pos::new(nx as u8, ny as u8));
                }
            }
        }
        seen
    };
    for (who, start, m) in [("robot", robot_start, robots[0].1), ("human", human_start, humans[0].1)] {
        let seen = reach(start);
        for (it, imc) in &items {
            if !seen[it.pos.y as usize * width + it.pos.x as usize] {
                return Err(err(
                    imc.line,
                    imc.col,
                    format!("item '{}' at {} cannot be reached from the {who}'s start {start}", it.letter, it.pos),
                ));
            }
        }
        if !goals.iter().any(|g| seen[g.y as usize * width + g.x as usize]) {
            return Err(err(m.line, m.col, format!("no goal (G) can be reached from the {who}'s start {start}")));
        }
    }
    let items_src = items;
    let level = Level {
        name,
        description,
        max_steps,
        width: width as u8,
        height: height as u8,
        walls,
        goal_cells,
        goals,
        items: items_src.iter().map(|(it, _)| it.clone()).collect(),
        item_at,
        robot_start,
        human_start,
        legend,
        source: src.to_string(),
    };
    // The agents can block each other for good in a corridor. Moves can
    // always be undone, so the joint positions reachable from the start are
    // one connected set; every item and each agent's way to a goal must lie
    // in it, or some episode could never end.
    let (agent_at, item_touched) = joint_reach(&level);
    for (agent, start, m) in [(Agent::Robot, robot_start, robots[0].1), (Agent::Human, human_start, humans[0].1)] {
        if !level.goals.iter().any(|g| agent_at[agent.index()][level.index(*g)]) {
            return Err(err(
                m.line,
                m.col,
                format!("the {agent} at {start} can never reach a goal: the robot and the human block each other's way"),
            ));
        }
    }
    for (i, (it, imc)) in items_src.iter().enumerate() {
        if !item_touched[i] {
            return Err(err(
                imc.line,
                imc.col,
                format!("item '{}' at {} can never be picked up: the robot and the human block each other's way to it", it.letter, it.pos),
            ));
        }
    }
    Ok(level)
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

/// Loads every `*.toml` file of a directory, sorted by file name; each entry
/// is the path and the level or its error.
pub fn load_dir(dir: &Path) -> std::io::Result<Vec<(std::path::PathBuf, Result<Level, LevelError>)>> {
    let mut paths: Vec<_> =
        std::fs::read_dir(dir)?.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|e| e == "toml")).collect();
    paths.sort();
    Ok(paths
        .into_iter()
        .map(|p| {
            let l = Level::load(&p);
            (p, l)
        })
        .collect())
}
