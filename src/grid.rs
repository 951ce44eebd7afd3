//! The kitchen's map: cells, walls, goal cells, the items at their start
//! cells, both agents' starts, and distances over floor cells.
//!
//! `world` (the rules) and `level` (files and validation) both build on it,
//! so neither needs the other's internals: `world` knows no level file, and a
//! [`crate::level::Level`] is a grid with a name (it derefs to its `Grid`).

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::fmt;

/// The most items a level may hold ([`ItemSet`] is 16 bits).
pub const MAX_ITEMS: usize = 16;
/// The largest side of a grid, and the most cells (cells are indexed by `u8`).
pub const MAX_SIDE: usize = 16;
pub const MAX_CELLS: usize = 255;

/// Whether the two cooks get in each other's way (assets/RULES.md, "A timestep").
///
/// `Block` is our rule: the same target cell or a swap means both stay.
/// `None` is the thesis's world: both always make their moves, may share a
/// cell and pass through each other. Under `None`, if both pick up the same
/// item in the same step, the robot gets it (the step resolves the robot's
/// interact first, as it always has) and the human's interact does nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
#[derive(strum::Display, strum::IntoStaticStr)]
#[strum(serialize_all = "lowercase")]
pub enum Collisions {
    #[default]
    Block,
    None,
}

impl Collisions {
    pub fn name(self) -> &'static str {
        self.into()
    }
}

impl std::str::FromStr for Collisions {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "block" => Ok(Collisions::Block),
            "none" => Ok(Collisions::None),
            _ => Err(format!("unknown collision rule '{s}' (expected \"block\" or \"none\")")),
        }
    }
}

/// A distance of [`Grid::distances`] to a cell that cannot be reached.
pub const UNREACHABLE: u32 = u32::MAX;

/// A cell, as (x, y) = (column, row), (0, 0) top left.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Pos {
    pub x: u8,
    pub y: u8,
}

impl Pos {
    pub const fn new(x: u8, y: u8) -> Self {
        Pos { x, y }
    }
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({},{})", self.x, self.y)
    }
}

/// Index of an item in [`Grid::items`].
pub type ItemId = u8;

/// A set of items as a bit mask (bit i = item i); levels have at most 16 items.
pub type ItemSet = u16;

/// A vegetable lying on the floor at the start.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Item {
    pub letter: char,
    pub name: String,
    pub pos: Pos,
}

/// The map of a level.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Grid {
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
    /// Whether the cooks block each other (the level's `collisions`).
    pub collisions: Collisions,
}

impl Grid {
    /// A grid of `width` × `height` cells; `walls` lists the wall cells in
    /// reading order, `items` are in reading order too.
    pub fn new(width: u8, height: u8, walls: Vec<bool>, goals: Vec<Pos>, items: Vec<Item>, robot_start: Pos, human_start: Pos) -> Grid {
        let cells = width as usize * height as usize;
        let mut grid = Grid {
            width,
            height,
            walls,
            goal_cells: vec![false; cells],
            goals,
            items,
            item_at: vec![None; cells],
            robot_start,
            human_start,
            collisions: Collisions::Block,
        };
        for g in grid.goals.clone() {
            let i = grid.index(g);
            grid.goal_cells[i] = true;
        }
        for k in 0..grid.items.len() {
            let i = grid.index(grid.items[k].pos);
            grid.item_at[i] = Some(k as ItemId);
        }
        grid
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

    /// The floor cell `(dx, dy)` away from `p`, or `None` when that is off
    /// the grid or a wall.
    pub fn offset(&self, p: Pos, (dx, dy): (i8, i8)) -> Option<Pos> {
        let (nx, ny) = (p.x as i16 + dx as i16, p.y as i16 + dy as i16);
        if nx < 0 || ny < 0 || nx >= self.width as i16 || ny >= self.height as i16 {
            return None;
        }
        let q = Pos::new(nx as u8, ny as u8);
        (!self.is_wall(q)).then_some(q)
    }

    /// Shortest walks over floor cells from `from` to every cell, indexed by
    /// [`Grid::index`], [`UNREACHABLE`] where there is none; `blocked` (a
    /// partner standing still) is treated as a wall. Agents do not block each
    /// other otherwise.
    ///
    /// Hand-written because it is measured faster than the crate: all-sources
    /// distances of the 350 random 5x5 bench levels took 6.8 ms here against
    /// 33.3 ms with `pathfinding::dijkstra_all` (medians of 3 rounds in one
    /// run, 2026-12-13; the 16 shipped levels 0.28 ms against 1.36 ms).
    pub fn distances(&self, from: Pos, blocked: Option<Pos>) -> Vec<u32> {
        const STEPS: [(i8, i8); 4] = [(0, -1), (0, 1), (-1, 0), (1, 0)];
        let mut dist = vec![UNREACHABLE; self.cells()];
        if self.is_wall(from) {
            return dist;
        }
        dist[self.index(from)] = 0;
        let mut queue = VecDeque::from([from]);
        while let Some(p) = queue.pop_front() {
            let d = dist[self.index(p)];
            for q in STEPS.iter().filter_map(|&step| self.offset(p, step)) {
                let qi = self.index(q);
                if Some(q) != blocked && dist[qi] == UNREACHABLE {
                    dist[qi] = d + 1;
                    queue.push_back(q);
                }
            }
        }
        dist
    }
}
