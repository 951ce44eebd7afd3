//! Par on disk: the exact T* of a level, kept in the cache directory so
//! that a level the game has solved once loads with its par at once.
//!
//! An entry is named by [`key`]: a hash of what T* depends on, the map and
//! the collision rule, so the same map under `--collisions none` never
//! shares an entry with its `block` world (the episodes' `level_hash` is of
//! the file's text, which a `--collisions` override leaves as written).
//!
//! Only an exact par is stored, with its optimal plan. Bounds are not
//! stored: they say what one budget on one machine reached, and a later
//! load with more time may find T* itself. Nothing read is trusted: an
//! entry is used only when its checksum matches (a truncated or corrupt
//! file does not), its map and rule are the level's, its plan replays
//! through [`crate::world::step`] to every item delivered in exactly par
//! steps, and par is not below the solver's admissible bound. Anything
//! else is ignored and solved again. Writes go to a temporary file renamed
//! into place, so a reader never sees half an entry.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Par, Plan, Solve, Solver};
use crate::grid::Collisions;
use crate::level::Level;
use crate::level::level_hash;
use crate::world::{JointState, step};

/// The entry format; a new one makes old entries unreadable, hence ignored.
const FORMAT: u32 = 1;

/// The cache key of a level's par: the map and the collision rule.
pub fn key(level: &Level) -> u64 {
    level_hash(&format!("cobot par {FORMAT}\ncollisions = {}\n{}", level.collisions, level.map_string()))
}

#[derive(Serialize, Deserialize)]
struct Entry {
    format: u32,
    map: String,
    collisions: Collisions,
    par: u32,
    plan: Plan,
}

/// A directory of par entries.
#[derive(Clone, Debug)]
pub struct ParCache {
    dir: PathBuf,
}

impl ParCache {
    pub fn new(dir: impl Into<PathBuf>) -> ParCache {
        ParCache { dir: dir.into() }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where the entry of `level` is.
    pub fn path(&self, level: &Level) -> PathBuf {
        self.dir.join(format!("par-{:016x}.json", key(level)))
    }

    /// The exact par of the solver's level and an optimal plan, when a valid
    /// entry holds them; `None` for a missing, unreadable or invalid one.
    pub fn load(&self, solver: &Solver) -> Option<Solve> {
        let text = std::fs::read_to_string(self.path(solver.level())).ok()?;
        let (check, body) = text.split_once('\n')?;
        if check != format!("{:016x}", level_hash(body)) {
            return None;
        }
        let entry: Entry = serde_json::from_str(body).ok()?;
        valid(solver, &entry).then_some(Solve { par: Par::Exact(entry.par), plan: Some(entry.plan), expanded: 0 })
    }

    /// Keeps an exact solve (bounds are not kept; the module says why).
    /// Returns whether an entry was written.
    pub fn store(&self, solver: &Solver, solve: &Solve) -> std::io::Result<bool> {
        let (Par::Exact(par), Some(plan)) = (solve.par, &solve.plan) else { return Ok(false) };
        let level = solver.level();
        let entry = Entry { format: FORMAT, map: level.map_string(), collisions: level.collisions, par, plan: plan.clone() };
        let body = serde_json::to_string(&entry).map_err(std::io::Error::other)?;
        std::fs::create_dir_all(&self.dir)?;
        let mut file = tempfile::NamedTempFile::new_in(&self.dir)?;
        writeln!(file, "{:016x}", level_hash(&body))?;
        file.write_all(body.as_bytes())?;
        file.as_file().sync_all()?;
        file.persist(self.path(level)).map_err(|e| e.error)?;
        Ok(true)
    }
}

/// The entry is the level's and its par is proved: its plan delivers every
/// item in exactly `par` steps, and par is not below the admissible bound.
fn valid(solver: &Solver, entry: &Entry) -> bool {
    let level = solver.level();
    if entry.format != FORMAT || entry.map != level.map_string() || entry.collisions != level.collisions {
        return false;
    }
    let start = JointState::start(level);
    if entry.plan.cost() != entry.par || solver.heuristic(&start) > entry.par {
        return false;
    }
    let mut state = start;
    for &action in &entry.plan.steps {
        if state.is_done(level) {
            return false; // done before par: the plan would be shorter
        }
        state = step(level, &state, action);
    }
    state.is_done(level)
}
