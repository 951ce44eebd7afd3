//! `cobot export DIR --out OUTDIR`: recorded episodes as two tidy CSV
//! tables for pandas, R, Polars or DuckDB (columns in assets/EPISODES.md).

use rustc_hash::FxHashMap;
use serde::Serialize;
use std::path::{Path, PathBuf};

use cobot::ai::ModelKind;
use cobot::episode::{CheckReport, Episode, check_against, load};
use cobot::metrics::Measures;
use cobot::solver::{Par, Solver};
use cobot::world::{Action, Agent, AgentState, Event, move_failed, step_events};

use super::{CliError, CliResult};

/// Export recorded episodes as tidy CSV: `episodes.csv` (one row per
/// episode) and `steps.csv` (one row per step), for pandas, R, Polars or
/// DuckDB, with no options needed to load them.
///
/// Every `*.jsonl` file under DIR (searched recursively, so a study's
/// directory works) is checked as `replay --check` checks it; a file it
/// does not accept is named on stderr and skipped, and the exit status is
/// then 2. The columns are listed in assets/EPISODES.md. Existing output
/// files are never replaced without --force, and nothing is written inside
/// DIR.
///
/// Example: cobot export ~/.local/share/cobot/episodes --out tables
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Directory of episode files (`*.jsonl`), searched recursively.
    pub dir: PathBuf,
    /// Directory to write `episodes.csv` and `steps.csv` into (created if
    /// missing; not inside DIR).
    #[arg(long, value_name = "OUTDIR")]
    pub out: PathBuf,
    /// Replace `episodes.csv` and `steps.csv` in OUTDIR if they exist.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub budget: super::args::BudgetArgs,
}

/// One row of `episodes.csv`.
#[derive(Serialize)]
struct EpisodeRow<'a> {
    file: &'a str,
    level: &'a str,
    level_hash: String,
    collisions: String,
    model: &'static str,
    models: String,
    human: String,
    robot_name: String,
    human_name: String,
    outcome: String,
    complete: bool,
    attempts: usize,
    #[serde(rename = "T")]
    t: u32,
    #[serde(rename = "T_star")]
    t_star: Option<u32>,
    #[serde(rename = "T_star_lower")]
    t_star_lower: u32,
    #[serde(rename = "T_star_upper")]
    t_star_upper: Option<u32>,
    #[serde(rename = "C")]
    c: Option<f64>,
    steps: usize,
    h_idle: Option<f64>,
    r_idle: Option<f64>,
    c_act: Option<f64>,
    f_del: Option<f64>,
    handover_ms: Option<f64>,
    collision_rate: Option<f64>,
    action_accuracy: Option<f64>,
    goal_accuracy: Option<f64>,
    belief_on_actual: Option<f64>,
    seed: u64,
    start_time: &'a str,
    cobot: &'a str,
    study: Option<&'a str>,
    participant: Option<&'a str>,
    condition: Option<&'a str>,
    trial: Option<u32>,
}

/// One row of `steps.csv`: the state before step `t` and what both did.
#[derive(Serialize)]
struct StepRow<'a> {
    file: &'a str,
    attempt: usize,
    t: u32,
    robot_x: Option<u8>,
    robot_y: Option<u8>,
    human_x: Option<u8>,
    human_y: Option<u8>,
    robot_action: String,
    human_action: Option<String>,
    robot_holding: Option<String>,
    human_holding: Option<String>,
    events: String,
    model: &'static str,
    decision_us: u64,
    predicted_action: Option<String>,
    predicted_goal: Option<String>,
    robot_target: Option<String>,
}

/// Every `*.jsonl` under `dir`, sorted; symbolic links to directories are
/// not followed (no loops).
fn episode_files(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), CliError> {
    let entries = std::fs::read_dir(dir).map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        let meta = std::fs::symlink_metadata(&p).map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?;
        if meta.is_dir() {
            episode_files(&p, out)?;
        } else if p.extension().is_some_and(|e| e == "jsonl") {
            out.push(p);
        }
    }
    Ok(())
}

/// `p` made absolute with every existing part's links resolved: what it
/// will be once created.
fn resolved(p: &Path) -> std::io::Result<PathBuf> {
    let abs = std::path::absolute(p)?;
    let mut existing = abs.as_path();
    let mut rest = Vec::new();
    while !existing.exists() {
        rest.push(existing.file_name().map(PathBuf::from).unwrap_or_default());
        existing = existing.parent().unwrap_or(Path::new("/"));
    }
    let mut out = existing.canonicalize()?;
    out.extend(rest.iter().rev());
    Ok(out)
}

/// The refusals that come before any work: OUTDIR inside DIR, output files
/// that exist (without --force).
fn check_out(args: &Args) -> Result<[PathBuf; 2], CliError> {
    let io = |p: &Path, e: std::io::Error| CliError::Input(format!("{}: {e}", p.display()));
    let dir = args.dir.canonicalize().map_err(|e| io(&args.dir, e))?;
    if !dir.is_dir() {
        return Err(CliError::Input(format!("{}: not a directory of episodes", args.dir.display())));
    }
    let out = resolved(&args.out).map_err(|e| io(&args.out, e))?;
    if out.starts_with(&dir) {
        return Err(CliError::Input(format!(
            "--out {} is inside {}: export never writes among the episodes; choose a directory outside it",
            args.out.display(),
            args.dir.display()
        )));
    }
    let files = ["episodes.csv", "steps.csv"].map(|f| args.out.join(f));
    for f in &files {
        if !args.force && std::fs::symlink_metadata(f).is_ok() {
            return Err(CliError::Input(format!("{}: exists; give --force to replace it", f.display())));
        }
    }
    Ok(files)
}

/// The episode's figures as `replay --check` checks them, with one solve
/// per level (by its hash); the error names what the checker refused.
fn checked(path: &Path, pars: &mut FxHashMap<u64, Par>, budget: &super::args::BudgetArgs) -> Result<(Episode, CheckReport), String> {
    let ep = load(path).map_err(|e| e.to_string())?;
    let par = *pars.entry(ep.header.level_hash).or_insert_with(|| budget.solve(&Solver::new(&ep.level)).par);
    let report = check_against(&ep, par).map_err(|e| e.to_string())?;
    Ok((ep, report))
}

fn episode_row<'a>(ep: &'a Episode, r: &CheckReport) -> EpisodeRow<'a> {
    let m = Measures::of_episode(ep);
    let mut models: Vec<ModelKind> = vec![ep.header.model];
    for s in ep.attempts.iter().flat_map(|a| &a.steps) {
        if !models.contains(&s.model) {
            models.push(s.model);
        }
    }
    let (t_star, lower, upper) = match r.par {
        Par::Exact(t) => (Some(t), t, Some(t)),
        Par::Bounds { lower, upper } => (None, lower, upper),
    };
    let study = ep.header.study.as_deref();
    let outcome = r.outcome.filter(|_| r.complete).map(|o| serde_json::to_value(o).ok().and_then(|v| v.as_str().map(String::from)));
    EpisodeRow {
        file: &ep.file,
        level: &ep.level.name,
        level_hash: format!("{:016x}", ep.header.level_hash),
        collisions: ep.level.collisions.to_string(),
        model: ep.header.model.name(),
        models: models.iter().map(|m| m.name()).collect::<Vec<_>>().join(" "),
        human: ep.header.human.name(),
        robot_name: ep.seat_name(cobot::world::Agent::Robot),
        human_name: ep.seat_name(cobot::world::Agent::Human),
        outcome: outcome.flatten().unwrap_or_default(),
        complete: r.complete,
        attempts: r.attempts,
        t: r.t,
        t_star,
        t_star_lower: lower,
        t_star_upper: upper,
        c: r.c,
        steps: m.steps,
        h_idle: m.h_idle.value(),
        r_idle: m.r_idle.value(),
        c_act: m.c_act.value(),
        f_del: m.f_del.value(),
        handover_ms: m.handover_ms.value(),
        collision_rate: m.collision_rate.value(),
        action_accuracy: m.action_accuracy.value(),
        goal_accuracy: m.goal_accuracy.value(),
        belief_on_actual: m.belief_on_actual.value(),
        seed: ep.header.seed,
        start_time: &ep.header.start_time,
        cobot: &ep.header.cobot,
        study: study.map(|s| s.study.as_str()),
        participant: study.map(|s| s.participant.as_str()),
        condition: study.map(|s| s.condition.as_str()),
        trial: study.and_then(|s| s.trial),
    }
}

/// The step's events in a few words each, robot first: `robot picks up c`,
/// `human delivers o`, `robot blocked` (a move that failed because of the
/// partner), joined by `; `.
fn events(ep: &Episode, before: &cobot::world::JointState, s: &cobot::episode::StepRecord) -> String {
    let level = &ep.level;
    let (after, ev) = step_events(level, before, s.action());
    let mut words: Vec<String> = ev
        .iter()
        .map(|e| match *e {
            Event::PickedUp { agent, item } => format!("{agent} picks up {}", level.items[item as usize].letter),
            Event::Delivered { agent, item } => format!("{agent} delivers {}", level.items[item as usize].letter),
        })
        .collect();
    for agent in Agent::BOTH {
        if move_failed(level, before, s.action(), &after, agent) {
            words.push(format!("{agent} blocked"));
        }
    }
    words.join("; ")
}

/// An action as the agent protocol's word (`up`, `interact`).
fn word(a: Action) -> String {
    a.name().to_lowercase()
}

fn step_rows(ep: &Episode, out: &mut csv::Writer<impl std::io::Write>) -> csv::Result<()> {
    let level = &ep.level;
    let letter = |a: &Option<AgentState>| a.and_then(|a| a.holding).map(|i| level.items[i as usize].letter.to_string());
    for (k, attempt) in ep.attempts.iter().enumerate() {
        for (t, s) in attempt.steps.iter().enumerate() {
            let before = &attempt.states[t];
            let (r, h) = (before.robot, before.human);
            let e = &s.explanation;
            out.serialize(StepRow {
                file: &ep.file,
                attempt: k + 1,
                t: t as u32,
                robot_x: r.map(|a| a.pos.x),
                robot_y: r.map(|a| a.pos.y),
                human_x: h.map(|a| a.pos.x),
                human_y: h.map(|a| a.pos.y),
                robot_action: word(s.robot),
                human_action: h.map(|_| word(s.human)),
                robot_holding: letter(&r),
                human_holding: letter(&h),
                events: events(ep, before, s),
                model: s.model.name(),
                decision_us: s.decision_us,
                predicted_action: e.predicted_action.map(word),
                predicted_goal: e.predicted_goal.map(|g| g.describe(level)),
                robot_target: e.target.map(|g| g.describe(level)),
            })?;
        }
    }
    Ok(())
}

pub fn run(args: Args) -> CliResult {
    let targets = check_out(&args)?;
    let mut files = Vec::new();
    episode_files(&args.dir, &mut files)?;
    if files.is_empty() {
        return Err(CliError::Input(format!("{}: no episode files (*.jsonl)", args.dir.display())));
    }
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::Other(format!("{}: {e}", args.out.display())))?;
    let fail = |p: &Path, e: &dyn std::fmt::Display| CliError::Other(format!("{}: cannot write: {e}", p.display()));
    let tmp = |p: &Path| tempfile::NamedTempFile::new_in(&args.out).map_err(|e| fail(p, &e));
    let (ep_tmp, step_tmp) = (tmp(&targets[0])?, tmp(&targets[1])?);
    let mut ep_out = csv::Writer::from_writer(std::io::BufWriter::new(ep_tmp.as_file()));
    let mut step_out = csv::Writer::from_writer(std::io::BufWriter::new(step_tmp.as_file()));
    let (mut pars, mut skipped, mut written, mut steps) = (FxHashMap::default(), 0, 0, 0);
    for path in &files {
        match checked(path, &mut pars, &args.budget) {
            Ok((ep, report)) => {
                ep_out.serialize(episode_row(&ep, &report)).map_err(|e| fail(&targets[0], &e))?;
                step_rows(&ep, &mut step_out).map_err(|e| fail(&targets[1], &e))?;
                written += 1;
                steps += ep.attempts.iter().map(|a| a.steps.len()).sum::<usize>();
            }
            Err(why) => {
                skipped += 1;
                eprintln!("cobot export: skipped {}", cobot::printable::printable(&why));
            }
        }
    }
    ep_out.flush().map_err(|e| fail(&targets[0], &e))?;
    step_out.flush().map_err(|e| fail(&targets[1], &e))?;
    drop((ep_out, step_out));
    for (tmp, target) in [(ep_tmp, &targets[0]), (step_tmp, &targets[1])] {
        let kept = if args.force { tmp.persist(target).map(drop) } else { tmp.persist_noclobber(target).map(drop) };
        kept.map_err(|e| fail(target, &e.error))?;
    }
    eprintln!("cobot export: {written} episodes, {steps} steps to {} and {}", targets[0].display(), targets[1].display());
    if skipped > 0 {
        return Err(CliError::Input(format!("{skipped} of {} files skipped: `replay --check` does not accept them (above)", files.len())));
    }
    Ok(())
}
