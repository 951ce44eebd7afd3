//! `cobot episodes`: a directory of episode files, summarised.

use serde::Serialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::ai::ModelKind;
use crate::session::Outcome;

use super::check::{CheckReport, check_against};
use super::format::ParBounds;
use super::load::{Episode, EpisodeError, load};
use super::stamp::Timestamp;
use crate::level::Level;
use crate::solver::{Par, SolveLimits, Solver};
use crate::world::Collisions;

/// What a level's T\* and a person's best C belong to: the level's text
/// ([`crate::level::level_hash`], the header's `level_hash`) and the collision
/// rule it was played under (the header's `collisions`). The same text
/// played with `--collisions none` is another game, with another T\*; the
/// recorded `level_hash` stays the hash of the embedded text alone, as it
/// checks that text, and old files without the rule are `block`.
pub type LevelKey = (u64, Collisions);

/// The [`LevelKey`] of a level as it is played (its `collisions` after any
/// override).
pub fn level_key(level: &Level) -> LevelKey {
    (crate::level::level_hash(&level.source), level.collisions)
}

/// One episode in a listing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub file: String,
    pub start_time: String,
    /// The level's name.
    pub level: String,
    /// [`crate::level::level_hash`] of the embedded level: what identifies a level
    /// (two levels may share a name).
    #[serde(with = "super::format::hex64")]
    pub level_hash: u64,
    /// The collision rule it was played under.
    pub collisions: Collisions,
    /// The AI models used, in order of first use.
    pub models: Vec<ModelKind>,
    /// `person` or the simulated human's name.
    pub human: String,
    /// `None` for an incomplete file.
    pub outcome: Option<Outcome>,
    pub complete: bool,
    /// Steps of the last attempt (of those recorded, when incomplete).
    #[serde(rename = "T")]
    pub t: u32,
    /// T\* of a complete episode, or the lower bound of `T*_bounds`.
    #[serde(rename = "T*")]
    pub t_star: Option<u32>,
    /// The level's par was past the solve budget: its bounds, and C is
    /// scored against the lower one (at most the true C).
    #[serde(rename = "T*_bounds", skip_serializing_if = "Option::is_none")]
    pub t_star_bounds: Option<ParBounds>,
    #[serde(rename = "C")]
    pub c: Option<f64>,
}

impl Summary {
    /// The summary of a loaded episode and what [`check_against`] found:
    /// T is counted from the steps and C recomputed from T\*, so a forged
    /// footer shows nowhere.
    pub fn of(ep: &Episode, report: &CheckReport) -> Summary {
        Summary {
            file: ep.file.clone(),
            start_time: ep.header.start_time.clone(),
            level: ep.level.name.clone(),
            level_hash: ep.header.level_hash,
            collisions: ep.level.collisions,
            models: ep.models(),
            human: ep.header.human.name(),
            outcome: report.outcome,
            complete: report.complete,
            t: report.t,
            t_star: report.complete.then_some(report.par.lower()),
            t_star_bounds: match report.par {
                Par::Bounds { lower, upper } if report.complete => Some(ParBounds { lower, upper }),
                _ => None,
            },
            c: report.c,
        }
    }

    /// When the episode started, for ordering; `None` when the header's
    /// time is not RFC 3339.
    pub fn start(&self) -> Option<Timestamp> {
        Timestamp::parse(&self.start_time)
    }
}

/// A person's best C on each level recorded in `dir`, by [`LevelKey`]: a
/// level is known by its text and rule, not its name, and only episodes
/// that pass [`list`]'s check count.
pub fn best_scores(dir: &Path) -> HashMap<LevelKey, f64> {
    best_scores_with(dir, &mut bounded_par)
}

/// [`best_scores`] with each level's par from `par_of` (the game's budget,
/// and no solve at all for a level it does not show).
pub fn best_scores_with(dir: &Path, par_of: &mut dyn FnMut(&Level) -> Par) -> HashMap<LevelKey, f64> {
    let mut best: HashMap<LevelKey, f64> = HashMap::new();
    for (_, s) in list_with(dir, par_of).unwrap_or_default() {
        let Ok(s) = s else { continue };
        if let (Some(c), "person") = (s.c, s.human.as_str()) {
            let b = best.entry((s.level_hash, s.collisions)).or_insert(c);
            *b = b.max(c);
        }
    }
    best
}

/// Every `*.jsonl` file of `dir`, loaded and checked ([`check_against`]:
/// a footer whose T\* or C is not the rules' makes the file invalid): the
/// episodes newest first, then the files that failed, by name. Each level
/// (and rule, [`LevelKey`]) is solved once, however many episodes it has,
/// within the default memory cap ([`bounded_par`]).
pub fn list(dir: &Path) -> std::io::Result<Vec<(PathBuf, Result<Summary, EpisodeError>)>> {
    list_with(dir, &mut bounded_par)
}

/// A level's par within the default limits' memory cap (the core has no
/// clock, so no time limit): T\*, or the bounds proved, which an episode's
/// check takes for no more than they prove.
pub fn bounded_par(level: &Level) -> Par {
    SolveLimits::default().solve_without_clock(&Solver::new(level)).par
}

/// [`list`] with the level's par from `par_of`: the binary's solve budget.
pub fn list_with(dir: &Path, par_of: &mut dyn FnMut(&Level) -> Par) -> std::io::Result<Vec<(PathBuf, Result<Summary, EpisodeError>)>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "jsonl"))
        .collect();
    paths.sort();
    let mut pars: HashMap<LevelKey, Par> = HashMap::new();
    let mut out: Vec<(PathBuf, Result<Summary, EpisodeError>)> = paths
        .into_iter()
        .map(|p| {
            let s = load(&p).and_then(|ep| {
                // An episode without a footer shows no T* and has no C: its
                // level is not solved (a big level's solve is long and large).
                let par = match ep.footer {
                    None => Par::Bounds { lower: 0, upper: None },
                    Some(_) => *pars.entry(level_key(&ep.level)).or_insert_with(|| par_of(&ep.level)),
                };
                check_against(&ep, par).map(|report| Summary::of(&ep, &report))
            });
            (p, s)
        })
        .collect();
    // Newest first; equal or unreadable times by file name, newest name first.
    out.sort_by(|(pa, a), (pb, b)| {
        let key = |r: &Result<Summary, EpisodeError>| match r {
            Ok(s) => (0, s.start().map(|t| std::cmp::Reverse(t.instant()))),
            Err(_) => (1, None),
        };
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then_with(|| match (ka.1, kb.1) {
                (Some(x), Some(y)) => x.cmp(&y),
                (Some(_), None) => std::cmp::Ordering::Less,
                (None, Some(_)) => std::cmp::Ordering::Greater,
                (None, None) => std::cmp::Ordering::Equal,
            })
            .then_with(|| if ka.0 == 0 { name_key(pb).cmp(&name_key(pa)) } else { pa.cmp(pb) })
    });
    Ok(out)
}

/// A file name for ordering: the name and the number of its `-N` suffix
/// (`x-2.jsonl` before `x-10.jsonl`, which a string order would swap).
fn name_key(p: &Path) -> (String, u64) {
    let stem = p.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    match stem.rsplit_once('-') {
        Some((base, n)) if n.len() < 6 && !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) => {
            (base.to_string(), n.parse().unwrap_or(0))
        }
        _ => (stem, 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbered_names_order_by_their_number() {
        let mut names = ["a-20261212-054106-10.jsonl", "a-20261212-054106-2.jsonl", "a-20261212-054106.jsonl", "a-20261212-054106-3.jsonl"]
            .map(|n| name_key(Path::new(n)));
        names.sort();
        let n: Vec<u64> = names.iter().map(|k| k.1).collect();
        assert_eq!(n, [1, 2, 3, 10]);
        assert!(names.iter().all(|k| k.0 == "a-20261212-054106"));
    }
}
