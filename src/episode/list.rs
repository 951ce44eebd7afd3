//! `cobot episodes`: a directory of episode files, summarised.

use serde::Serialize;
use std::path::{Path, PathBuf};

use crate::ai::ModelKind;
use crate::session::Outcome;

use super::load::{Episode, EpisodeError, load};
use super::stamp::Timestamp;

/// One episode in a listing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub file: String,
    pub start_time: String,
    /// The level's name.
    pub level: String,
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
    #[serde(rename = "T*")]
    pub t_star: Option<u32>,
    #[serde(rename = "C")]
    pub c: Option<f64>,
}

impl Summary {
    pub fn of(ep: &Episode) -> Summary {
        Summary {
            file: ep.file.clone(),
            start_time: ep.header.start_time.clone(),
            level: ep.level.name.clone(),
            models: ep.models(),
            human: ep.header.human.name(),
            outcome: ep.outcome(),
            complete: ep.is_complete(),
            t: ep.last().t(),
            t_star: ep.footer.as_ref().map(|f| f.t_star),
            c: ep.footer.as_ref().and_then(|f| f.c),
        }
    }

    /// When the episode started, for ordering; `None` when the header's
    /// time is not RFC 3339.
    pub fn start(&self) -> Option<Timestamp> {
        Timestamp::parse(&self.start_time)
    }
}

/// Every `*.jsonl` file of `dir`, loaded: the episodes newest first, then
/// the files that failed to load, by name.
pub fn list(dir: &Path) -> std::io::Result<Vec<(PathBuf, Result<Summary, EpisodeError>)>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "jsonl"))
        .collect();
    paths.sort();
    let mut out: Vec<(PathBuf, Result<Summary, EpisodeError>)> = paths
        .into_iter()
        .map(|p| {
            let s = load(&p).map(|ep| Summary::of(&ep));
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
            .then_with(|| if ka.0 == 0 { pb.cmp(pa) } else { pa.cmp(pb) })
    });
    Ok(out)
}
