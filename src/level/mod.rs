//! Level files (`levels/*.toml`, format in assets/RULES.md): parsing and validation.
//!
//! Every error names the file, and the line and column where that applies.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

use crate::grid::{Collisions, Grid};
use crate::printable::{printable, printable_lines};

mod validate;

pub use crate::grid::{Item, MAX_CELLS, MAX_ITEMS, MAX_SIDE};
pub const DEFAULT_MAX_STEPS: u32 = 200;
/// The largest level file read (a 16×15 map with long names fits many times).
pub const MAX_LEVEL_BYTES: u64 = 1 << 20;

/// Built-in names of item letters (assets/RULES.md).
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

/// A stable 64-bit hash of a level's text (FNV-1a), the same everywhere:
/// episode headers record it and the par cache keys its entries by it.
pub fn level_hash(text: &str) -> u64 {
    crate::hash::fnv1a(text.as_bytes())
}

/// A validated level.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Level {
    pub name: String,
    pub description: String,
    pub max_steps: u32,
    /// The map: `level.width`, `level.items`, `level.is_wall(p)` read it.
    pub grid: Grid,
    /// The `[legend]` table as written.
    pub legend: BTreeMap<char, String>,
    /// The TOML text the level was read from (episodes embed it).
    pub source: String,
}

/// A level file that cannot be played, with where and why.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}{}: {}", printable(&self.file), place(self.line, self.col), printable(&self.message))]
pub struct LevelError {
    pub file: String,
    pub line: Option<usize>,
    pub col: Option<usize>,
    pub message: String,
}

/// Where in a file an error is, as it follows the file's name: `:3:7`,
/// `:3` or nothing.
pub fn place(line: Option<usize>, col: Option<usize>) -> String {
    match (line, col) {
        (Some(l), Some(c)) => format!(":{l}:{c}"),
        (Some(l), None) => format!(":{l}"),
        _ => String::new(),
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLevel {
    name: String,
    #[serde(default)]
    description: String,
    max_steps: Option<toml::Spanned<i64>>,
    collisions: Option<toml::Spanned<String>>,
    map: toml::Spanned<String>,
    #[serde(default)]
    legend: BTreeMap<String, String>,
}

/// 1-based (line, column) of a byte offset, columns counted in characters.
pub(crate) fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// One parsed cell of the map, with its place in the source.
pub(crate) struct MapChar {
    pub ch: char,
    pub line: usize,
    pub col: usize,
}

impl Level {
    /// Reads and validates a level file.
    /// Only a regular file of at most [`MAX_LEVEL_BYTES`] is read.
    pub fn load(path: &Path) -> Result<Level, LevelError> {
        let file = path.display().to_string();
        let err = |message: String| LevelError { file: file.clone(), line: None, col: None, message };
        if path.is_dir() {
            return Err(err("is a directory, not a level file".into()));
        }
        let bytes = crate::files::read_capped(path, MAX_LEVEL_BYTES, "a level file").map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData => err(e.to_string()),
            _ => err(format!("cannot read: {e}")),
        })?;
        let text = String::from_utf8(bytes).map_err(|e| err(format!("is not UTF-8 text (byte {})", e.utf8_error().valid_up_to())))?;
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
                let message = format!("missing key {key} (a level needs at least `name` and `map`, see assets/RULES.md)");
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
        let collisions = match &raw.collisions {
            None => Collisions::default(),
            Some(c) => c.get_ref().parse().map_err(|e: String| err_at(c.span().start, e))?,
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
        let (ml, mc) = line_col(src, raw.map.span().start);
        let map = validate::Map { file, line: ml, col: mc };
        let mut grid = map.grid(&chars, &legend)?;
        grid.collisions = collisions;
        // Names reach terminals and logs: control characters arrive escaped.
        let (name, description) = (printable(&raw.name).into_owned(), printable_lines(&raw.description).into_owned());
        let level = Level { name, description, max_steps, grid, legend, source: src.to_string() };
        map.check_reach(&level, &chars)?;
        Ok(level)
    }

    /// Builds a level from a map written as rows of characters (as in the
    /// `map` field); used by the generator and tests.
    pub fn from_map(name: &str, description: &str, max_steps: u32, map: &str, legend: BTreeMap<char, String>) -> Result<Level, LevelError> {
        let mut level =
            Level { name: name.into(), description: description.into(), max_steps, legend, ..Level::parse(&minimal_toml(map), "<map>")? };
        level.source = level.to_toml();
        Level::parse(&level.source, "<map>")
    }

    /// The same level under another collision rule (`--collisions`); the
    /// file's text (`source`) is kept as written. Refused under `block` when
    /// the agents could block each other for good (assets/RULES.md).
    pub fn with_collisions(mut self, collisions: Collisions, file: &str) -> Result<Level, LevelError> {
        if self.collisions == collisions {
            return Ok(self);
        }
        self.grid.collisions = collisions;
        match validate::blocking(&self) {
            Some((_, message)) => {
                let message = format!("under collisions = \"block\": {message}");
                Err(LevelError { file: file.into(), line: None, col: None, message })
            }
            None => Ok(self),
        }
    }

    /// The level as a TOML file in the format of assets/RULES.md.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        out.push_str(&format!("name = {}\n", toml_str(&self.name)));
        if !self.description.is_empty() {
            out.push_str(&format!("description = {}\n", toml_str(&self.description)));
        }
        out.push_str(&format!("max_steps = {}\n", self.max_steps));
        if self.collisions != Collisions::default() {
            out.push_str(&format!("collisions = \"{}\"\n", self.collisions));
        }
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

    /// Why the level cannot be scored, if it cannot: its `max_steps` is
    /// below its joint optimum `t_star`, so no team can finish it and a
    /// failure would score C = T*/max_steps > 1. Such a level is warned
    /// about (the picker, `levels`, `solve`) and refused by `sim`.
    pub fn too_few_steps(&self, t_star: u32) -> Option<String> {
        (self.max_steps < t_star).then(|| {
            format!(
                "max_steps = {} is below the joint optimum T* = {t_star}: no team can finish this level (raise max_steps to at least {t_star})",
                self.max_steps
            )
        })
    }
}

impl std::ops::Deref for Level {
    type Target = Grid;
    fn deref(&self) -> &Grid {
        &self.grid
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
    // Blank lines before and after the map are ignored (drained at once:
    // removing them one by one is quadratic).
    let leading = rows.iter().take_while(|(_, r)| r.is_empty()).count();
    rows.drain(..leading);
    while rows.last().is_some_and(|(_, r)| r.is_empty()) {
        rows.pop();
    }
    rows.into_iter().map(|(_, r)| r).collect()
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
