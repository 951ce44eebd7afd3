//! `cobot episodes`: the recorded episodes, newest first; and the
//! `--record [FILE]` / `--episodes DIR` flags the playing commands share.

use std::path::PathBuf;

use cobot::episode::{Summary, list_with};
use cobot::solver::Solver;

use super::args::episodes_dir;
use super::text::show_c;
use super::{CliError, CliResult};

/// List recorded episodes, newest first: date, level, AI models, human,
/// outcome, T, T* and C (C = T*/T; none for a quit episode).
///
/// Files that cannot be read are listed with their error; the exit status is
/// then 2. A level whose T* is past the solve budget (`--solve-timeout`,
/// `--solve-memory`) shows its lower bound (`≥40`), which C is scored
/// against; an episode whose footer those bounds cannot prove is listed as
/// not checked (exit status 2 too).
///
/// Example: cobot episodes --json
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Directory of `*.jsonl` episode files [default: the platform's data
    /// directory, `$XDG_DATA_HOME/cobot/episodes` on Linux].
    pub dir: Option<PathBuf>,
    /// Print one JSON array instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub budget: super::args::BudgetArgs,
}

fn show_outcome(s: &Summary) -> String {
    match s.outcome {
        Some(o) if s.complete => serde_json::to_value(o).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default(),
        _ => "incomplete".into(),
    }
}

pub fn run(args: Args) -> CliResult {
    let dir = episodes_dir(args.dir.as_deref())?;
    if !dir.exists() {
        if args.dir.is_some() {
            return Err(CliError::Input(format!("{}: no such directory", dir.display())));
        }
        // Nothing recorded yet is not an error.
        if args.json {
            println!("[]");
        } else {
            println!("no episodes recorded yet ({} does not exist)", dir.display());
        }
        return Ok(());
    }
    if !dir.is_dir() {
        return Err(CliError::Input(format!("{}: not a directory", dir.display())));
    }
    let budget = args.budget;
    let entries = list_with(&dir, &mut |level| budget.solve(&Solver::new(level)).par)
        .map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
    let bad = entries.iter().filter(|(_, r)| r.is_err()).count();
    if args.json {
        let items: Vec<serde_json::Value> = entries
            .iter()
            .map(|(path, r)| match r {
                Ok(s) => serde_json::to_value(s).expect("a summary serializes"),
                Err(e) => serde_json::json!({ "file": path.display().to_string(), "error": e.to_string() }),
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&items).expect("JSON serializes"));
    } else if entries.is_empty() {
        println!("no episodes in {}", dir.display());
    } else {
        println!(
            "{:<16} {:<24} {:<14} {:<9} {:<12} {:>4} {:>4} {:>6}  file",
            "date", "level", "models", "human", "outcome", "T", "T*", "C"
        );
        // Files carry UTC; the listing shows the local time (UTC when the
        // zone cannot be read).
        let local = time::UtcOffset::current_local_offset().unwrap_or(time::UtcOffset::UTC);
        for (path, r) in &entries {
            let file = path.file_name().map_or_else(|| path.display().to_string(), |f| f.to_string_lossy().into_owned());
            let file = cobot::printable::printable(&file);
            match r {
                Ok(s) => {
                    let date = s.start().map_or_else(|| s.start_time.clone(), |t| t.display_at(local));
                    let models: Vec<&str> = s.models.iter().map(|m| m.name()).collect();
                    // A bounded T* shows its lower bound, which C is scored against.
                    let bound = if s.t_star_bounds.is_some() { "≥" } else { "" };
                    let t_star = s.t_star.map_or("-".into(), |t| format!("{bound}{t}"));
                    let c = if s.c.is_some() { format!("{bound}{}", show_c(s.c)) } else { show_c(s.c) };
                    // The same level without collisions is another game (another T*).
                    let level = match s.collisions {
                        cobot::world::Collisions::None => format!("{} [none]", s.level),
                        cobot::world::Collisions::Block => s.level.clone(),
                    };
                    println!(
                        "{:<16} {:<24} {:<14} {:<9} {:<12} {:>4} {:>4} {:>6}  {file}",
                        date,
                        level,
                        models.join(","),
                        s.human,
                        show_outcome(s),
                        s.t,
                        t_star,
                        c
                    );
                }
                Err(e) => println!("INVALID {file}: {e}"),
            }
        }
    }
    if bad > 0 {
        return Err(CliError::Input(format!("{bad} of {} episode files in {} cannot be read", entries.len(), dir.display())));
    }
    Ok(())
}
