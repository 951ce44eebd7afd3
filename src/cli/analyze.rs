//! `cobot analyze`: the fluency and prediction metrics of recorded episodes
//! (definitions in assets/METRICS.md).

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use cobot::episode::{Episode, load};
use cobot::metrics::Measures;

use super::{CliError, CliResult};

/// Fluency (Hoffman 2019, adapted) and prediction metrics of recorded
/// episodes: per episode, then per group (model × human), pooled over the
/// group's steps.
///
/// H-IDLE / R-IDLE: share of steps the human / robot is idle (neither its
/// cell nor what it holds changes); C-ACT: share both are active; F-DEL:
/// mean ms from one cook completing a sub-goal to the other's next active
/// step (played episodes only); collision rate: share of steps with a move
/// toward a free cell that failed; action / goal accuracy of the robot's
/// recorded predictions; belief on actual: mean probability the robot's
/// belief gave the human's actual next sub-goal.
///
/// Example: cobot analyze ~/.local/share/cobot/episodes --json
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Episode files (`*.jsonl`) or directories of them.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// One JSON object per episode (an array for several).
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// One CSV row per episode.
    #[arg(long)]
    pub csv: bool,
}

/// One episode's figures, with the keys of issue 11.
#[derive(Serialize)]
struct Row {
    file: String,
    steps: usize,
    h_idle: Option<f64>,
    r_idle: Option<f64>,
    c_act: Option<f64>,
    f_del_ms: Option<f64>,
    collision_rate: Option<f64>,
    action_accuracy: Option<f64>,
    goal_accuracy: Option<f64>,
    belief_on_actual: Option<f64>,
}

impl Row {
    fn new(file: String, m: &Measures) -> Row {
        Row {
            file,
            steps: m.steps,
            h_idle: m.h_idle.value(),
            r_idle: m.r_idle.value(),
            c_act: m.c_act.value(),
            f_del_ms: m.f_del_ms.value(),
            collision_rate: m.collision_rate.value(),
            action_accuracy: m.action_accuracy.value(),
            goal_accuracy: m.goal_accuracy.value(),
            belief_on_actual: m.belief_on_actual.value(),
        }
    }

    fn cells(&self) -> Vec<String> {
        let f = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.3}"));
        let mut out = vec![self.steps.to_string()];
        out.extend(
            [
                self.h_idle,
                self.r_idle,
                self.c_act,
                self.f_del_ms,
                self.collision_rate,
                self.action_accuracy,
                self.goal_accuracy,
                self.belief_on_actual,
            ]
            .map(f),
        );
        out
    }
}

const COLUMNS: [&str; 9] =
    ["steps", "h_idle", "r_idle", "c_act", "f_del_ms", "collision_rate", "action_accuracy", "goal_accuracy", "belief_on_actual"];

/// The episode files of the arguments: files as given, directories' `*.jsonl` sorted.
fn files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, CliError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut inner: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && f.extension().is_some_and(|e| e == "jsonl"))
                .collect();
            inner.sort();
            out.extend(inner);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

fn load_all(paths: &[PathBuf]) -> Result<Vec<Episode>, CliError> {
    let files = files(paths)?;
    if files.is_empty() {
        return Err(CliError::Input("no episode files (*.jsonl) given".into()));
    }
    files.iter().map(|f: &PathBuf| load(Path::new(f)).map_err(|e| CliError::Input(e.to_string()))).collect()
}

pub fn run(args: Args) -> CliResult {
    let episodes = load_all(&args.paths)?;
    let rows: Vec<(String, Row)> = episodes
        .iter()
        .map(|ep| {
            (format!("{} + {}", ep.header.model.name(), ep.header.human.name()), Row::new(ep.file.clone(), &Measures::of_episode(ep)))
        })
        .collect();
    if args.json {
        let rows: Vec<&Row> = rows.iter().map(|(_, r)| r).collect();
        let out = if rows.len() == 1 { serde_json::to_string(rows[0]) } else { serde_json::to_string(&rows) };
        println!("{}", out.expect("serializes"));
        return Ok(());
    }
    if args.csv {
        println!("file,group,{}", COLUMNS.join(","));
        for (g, r) in &rows {
            // A file name with a comma or quote is quoted as CSV says.
            let file = if r.file.contains([',', '"']) { format!("\"{}\"", r.file.replace('"', "\"\"")) } else { r.file.clone() };
            println!("{file},{g},{}", r.cells().join(","));
        }
        return Ok(());
    }
    let mut groups: BTreeMap<String, Measures> = BTreeMap::new();
    for (ep, (g, _)) in episodes.iter().zip(&rows) {
        groups.entry(g.clone()).or_default().pool(&Measures::of_episode(ep));
    }
    let header: Vec<String> = std::iter::once("episode".to_string()).chain(COLUMNS.iter().map(|c| c.to_string())).collect();
    let mut cells: Vec<Vec<String>> = rows.iter().map(|(_, r)| std::iter::once(r.file.clone()).chain(r.cells()).collect()).collect();
    print!("{}", super::text::render(&header, &cells, false));
    println!();
    cells = groups.iter().map(|(g, m)| std::iter::once(g.clone()).chain(Row::new(g.clone(), m).cells()).collect()).collect();
    let header: Vec<String> = std::iter::once("model + human".to_string()).chain(COLUMNS.iter().map(|c| c.to_string())).collect();
    print!("{}", super::text::render(&header, &cells, false));
    Ok(())
}
