//! `cobot levels`: every level of a directory, with its joint optimum.

use std::path::PathBuf;

use cobot::level::load_dir;
use cobot::solver::Solver;

use super::{CliError, CliResult};

/// List every level of a directory (file, name, size, items, T*) and flag
/// each invalid file with its error, without stopping at the first.
///
/// Without DIR: `./levels` when it exists, else the levels built into cobot.
/// Exits with status 2 when any file is invalid. A T* past the solve budget
/// (`--solve-timeout`, `--solve-memory`) is listed as its bounds, `≥ L ≤ U`.
///
/// Example: cobot levels levels/
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Directory of `*.toml` level files.
    pub dir: Option<PathBuf>,
    #[command(flatten)]
    pub budget: super::args::BudgetArgs,
}

pub fn run(args: Args) -> CliResult {
    let local = PathBuf::from("levels");
    let entries = match args.dir {
        Some(dir) => {
            let entries = load_dir(&dir).map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
            if entries.is_empty() {
                return Err(CliError::Input(format!("{}: no *.toml level files", dir.display())));
            }
            entries
        }
        None if local.is_dir() => load_dir(&local)?,
        None => cobot::shipped::LEVELS.iter().map(|l| (PathBuf::from(l.file), cobot::shipped::load(l))).collect(),
    };
    println!("{:<28} {:<26} {:>5} {:>5} {:>4}", "file", "name", "size", "items", "T*");
    let mut bad = 0;
    for (path, level) in &entries {
        let file = path.file_name().map_or_else(|| path.display().to_string(), |f| f.to_string_lossy().into_owned());
        let file = cobot::printable::printable(&file);
        match level {
            Ok(l) => {
                let par = args.budget.solve(&Solver::new(l)).par;
                println!("{:<28} {:<26} {:>5} {:>5} {:>4}", file, l.name, format!("{}x{}", l.width, l.height), l.n_items(), par);
                if let Some(why) = l.too_few_steps(par.lower()) {
                    println!("{:<28} WARNING: {why}", "");
                }
            }
            Err(e) => {
                bad += 1;
                println!("{file:<28} INVALID: {e}");
            }
        }
    }
    if bad > 0 {
        return Err(CliError::Input(format!("{bad} of {} level files are invalid", entries.len())));
    }
    Ok(())
}
