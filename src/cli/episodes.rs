//! `cobot episodes`: the recorded episodes, newest first; and the
//! `--record [FILE]` / `--episodes DIR` flags the playing commands share.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use cobot::ai::{ModelKind, ModelParams};
use cobot::episode::{Header, HumanSpec, RecordingSession, Summary, default_dir, list};
use cobot::human::{HumanKind, HumanParams};
use cobot::sim::Played;
use cobot::solver::Solver;

use super::{CliError, CliResult};

/// List recorded episodes, newest first: date, level, AI models, human,
/// outcome, T, T* and C (C = T*/T; none for a quit episode).
///
/// Files that cannot be read are listed with their error; the exit status is
/// then 2.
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
}

/// Where and whether to record an episode (flattened into `sim`'s flags).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RecordArgs {
    /// Record the episode: into FILE if given (never overwritten), else into
    /// a new file named after the level and the time in the episodes
    /// directory. Give it after the level, or as `--record=FILE`.
    #[arg(long, value_name = "FILE", num_args = 0..=1)]
    pub record: Option<Option<PathBuf>>,
    /// Directory for recorded episodes [default: the platform's data
    /// directory, `$XDG_DATA_HOME/cobot/episodes` on Linux].
    #[arg(long, value_name = "DIR")]
    pub episodes: Option<PathBuf>,
}

impl RecordArgs {
    pub fn enabled(&self) -> bool {
        self.record.is_some()
    }

    /// Starts recording a `sim` episode if `--record` was given; `level_arg`
    /// is the level as given on the command line.
    #[allow(clippy::too_many_arguments)]
    pub fn start_sim(
        &self,
        level_arg: &Path,
        solver: &Arc<Solver>,
        model: ModelKind,
        model_params: &ModelParams,
        human: HumanKind,
        human_params: &HumanParams,
        seed: u64,
    ) -> Result<SimRecording, CliError> {
        if !self.enabled() {
            return Ok(SimRecording(None));
        }
        let level = solver.level();
        let level_path = match cobot::shipped::find(&level_arg.to_string_lossy()) {
            Some(s) if !level_arg.exists() => format!("levels/{}", s.file),
            _ => level_arg.display().to_string(),
        };
        let human = HumanSpec::Simulated { model: human, params: human_params.clone() };
        let header = Header::new(level, Some(level_path), model, model_params.clone(), human, seed, now_rfc3339());
        Ok(SimRecording(self.open(solver.clone(), header)?))
    }

    /// Starts recording if `--record` was given.
    pub fn open(&self, solver: Arc<Solver>, header: Header) -> Result<Option<RecordingSession>, CliError> {
        let rec = match &self.record {
            None => return Ok(None),
            Some(Some(file)) => RecordingSession::create(file, solver, header),
            Some(None) => RecordingSession::create_in(&episodes_dir(self.episodes.as_deref())?, solver, header),
        };
        rec.map(Some).map_err(|e| CliError::Other(format!("cannot record the episode: {e}")))
    }
}

/// The recording of one `sim` episode (nothing without `--record`).
pub struct SimRecording(Option<RecordingSession>);

impl SimRecording {
    /// Records a step the sim played (its actions were already chosen).
    pub fn step(&mut self, played: &Played) -> CliResult {
        if let Some(rec) = &mut self.0 {
            rec.step(played.action, &played.decision.explanation, played.decide_ns / 1000)
                .map_err(|e| CliError::Other(format!("cannot record the episode: {e}")))?;
        }
        Ok(())
    }

    /// Writes the footer and says where the episode went (on stderr, so
    /// that `--json` output stays one object).
    pub fn finish(self, joint_optimum: u32) -> CliResult {
        if let Some(rec) = self.0 {
            let path = rec.path().to_path_buf();
            rec.finish_with(joint_optimum).map_err(|e| CliError::Other(format!("cannot record the episode: {e}")))?;
            eprintln!("episode recorded in {}", path.display());
        }
        Ok(())
    }
}

/// `--episodes DIR`, or the platform's episodes directory.
pub fn episodes_dir(dir: Option<&Path>) -> Result<PathBuf, CliError> {
    match dir {
        Some(d) => Ok(d.to_path_buf()),
        None => default_dir()
            .ok_or_else(|| CliError::Other("no data directory on this platform (no home directory?); use --episodes DIR".into())),
    }
}

/// The current time as RFC 3339 in UTC, to the second: an episode's start
/// time (the library reads no clock).
pub fn now_rfc3339() -> String {
    let now = time::OffsetDateTime::now_utc().replace_nanosecond(0).unwrap_or_else(|_| time::OffsetDateTime::now_utc());
    now.format(&time::format_description::well_known::Rfc3339).unwrap_or_else(|_| "1970-01-01T00:00:00Z".into())
}

fn show_c(c: Option<f64>) -> String {
    c.map_or("-".into(), |c| format!("{c:.3}"))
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
    let entries = list(&dir).map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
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
        for (path, r) in &entries {
            let file = path.file_name().map_or_else(|| path.display().to_string(), |f| f.to_string_lossy().into_owned());
            let file = cobot::printable::printable(&file);
            match r {
                Ok(s) => {
                    let date = s.start().map_or_else(|| s.start_time.clone(), |t| t.to_string());
                    let models: Vec<&str> = s.models.iter().map(|m| m.name()).collect();
                    let t_star = s.t_star.map_or("-".into(), |t| t.to_string());
                    println!(
                        "{:<16} {:<24} {:<14} {:<9} {:<12} {:>4} {:>4} {:>6}  {file}",
                        date,
                        s.level,
                        models.join(","),
                        s.human,
                        show_outcome(s),
                        s.t,
                        t_star,
                        show_c(s.c)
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
