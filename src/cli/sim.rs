//! `cobot sim`: one headless episode between an AI model and a simulated
//! human, with what the robot predicted at each step.

use serde::Serialize;
use std::path::PathBuf;

use cobot::agent::SubGoal;
use cobot::ai::{Decision, ModelKind, ModelParams};
use cobot::human::{HumanConflict, HumanKind, HumanParams};
use cobot::level::Level;
use cobot::session::Session;
use cobot::sim::{Played, Sim, Stepper, Summary};
use cobot::solver::Solver;
use cobot::stats::percentile;
use cobot::world::JointAction;

use super::args::{finish_recording, record_error};
use super::{CliError, CliResult, load_level};

/// Play one episode headless: an AI model (`--model`) with a simulated
/// human (`--human`), and print the timestep table, T, T* and C = T*/T.
///
/// Each row shows what the robot was heading for and what it predicted the
/// human would do. `--json` prints one object instead. A level whose T* is
/// past the solve budget (`--solve-timeout`, `--solve-memory`) is refused
/// with status 2, naming the bounds: C would mean nothing.
///
/// Example: cobot sim levels/02-thesis-example.toml --model goal --human goal
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Level file (or the name of a shipped level).
    pub level: PathBuf,
    #[command(flatten)]
    pub collisions: super::CollisionsArg,
    /// The AI model.
    #[arg(long, value_enum, default_value_t = ModelKind::Goal)]
    pub model: ModelKind,
    /// The simulated human (`none`: the robot alone), or `profile:FILE`: the
    /// human fitted by `cobot fit` [possible values: none, static, greedy,
    /// goal, joint, boltzmann, random, fickle, static-skip, hesitant, stubborn,
    /// greedy-unstuck, lingering, racer, farthest, profile:FILE].
    #[arg(long, default_value = "goal", value_parser = super::beyond::HumanChoice::parse)]
    pub human: super::beyond::HumanChoice,
    /// Seed of every random choice of the episode.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Rationality β of the `boltzmann` human (and of the models that
    /// model one).
    #[arg(long, allow_hyphen_values = true, default_value_t = 2.0, value_parser = super::args::parse_beta)]
    pub beta: f64,
    /// What a planning simulated human does when the robot is in its way:
    /// `yield` gives way after two blocked moves, `push` never does (the
    /// thesis's humans).
    #[arg(long, value_enum, default_value_t = HumanConflict::Yield)]
    pub human_conflict: HumanConflict,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub record: super::args::RecordArgs,
    #[command(flatten)]
    pub deadline: super::args::DeadlineArg,
    #[command(flatten)]
    pub clock: super::args::ClockArg,
    #[command(flatten)]
    pub beyond: super::beyond::BeyondArgs,
    #[command(flatten)]
    pub budget: super::args::BudgetArgs,
}

#[derive(Serialize)]
struct DecisionTimes {
    total_ms: f64,
    p50_us: f64,
    p99_us: f64,
}

#[derive(Serialize)]
struct SimJson<'a> {
    level: &'a str,
    model: ModelKind,
    human: HumanKind,
    seed: u64,
    collisions: cobot::world::Collisions,
    #[serde(flatten)]
    summary: &'a Summary,
    actions: &'a [JointAction],
    decisions: &'a [Decision],
    decision_times: DecisionTimes,
}

fn goal_name(level: &Level, g: Option<SubGoal>) -> String {
    g.map_or("-".into(), |g| g.describe(level))
}

/// One row of the step table.
fn row(level: &Level, p: &Played, human_present: bool) -> String {
    let e = &p.decision.explanation;
    let predicted = match (e.predicted_action, e.predicted_goal) {
        (Some(a), Some(_)) => format!("{a} > {}", goal_name(level, e.predicted_goal)),
        (Some(a), None) => a.to_string(),
        (None, g) => goal_name(level, g),
    };
    let human = if human_present { p.action.human.name() } else { "-" };
    let line = format!(
        "{:<6} {:<9} {:<9} {:<12} {:<18} {}",
        format!("T={}", p.t),
        p.action.robot.name(),
        human,
        goal_name(level, e.target),
        if human_present { predicted } else { "-".into() },
        p.events.describe(level)
    );
    line.trim_end().to_string()
}

pub fn run(args: Args) -> CliResult {
    let level = args.collisions.apply(load_level(&args.level)?)?;
    let solver = std::sync::Arc::new(Solver::new(&level));
    let joint_optimum = args.budget.joint_optimum(&solver, &args.level)?;
    if let Some(why) = level.too_few_steps(joint_optimum) {
        return Err(CliError::Input(format!("{}: {why}", args.level.display())));
    }
    let mut model_params = ModelParams { beta: args.beta, ..ModelParams::default() };
    let mut human_params = HumanParams { beta: args.beta, conflict: args.human_conflict, ..HumanParams::default() };
    args.beyond.apply(&mut model_params, &mut human_params)?;
    args.deadline.apply(&mut model_params);
    let timer = args.clock.apply(&mut model_params);
    args.human.apply(&mut human_params)?;
    let recording = args.record.start_sim(&args.level, &solver, args.model, &model_params, args.human.kind, &human_params, args.seed)?;
    let (ai, human, seed) = (args.model, args.human.kind, args.seed);
    match recording {
        None => {
            let session = Session::new(solver, human.present());
            let (_, text) =
                play_out(&args, &level, Sim::build_on(session, ai, human, &model_params, &human_params, seed), joint_optimum, timer)?;
            print!("{text}");
            Ok(())
        }
        Some(rec) => {
            let (sim, text) =
                play_out(&args, &level, Sim::build_on(rec, ai, human, &model_params, &human_params, seed), joint_optimum, timer)?;
            finish_recording(sim.into_inner(), joint_optimum)?;
            print!("{text}");
            Ok(())
        }
    }
}

/// Plays the episode to its end and writes what `sim` prints into a
/// string: a recording is finished before anything is printed, so that an
/// output that cannot be written leaves the episode whole.
fn play_out<S: Stepper>(
    args: &Args,
    level: &Level,
    mut sim: Sim<S>,
    joint_optimum: u32,
    mut timer: super::args::DecisionTimer,
) -> Result<(Sim<S>, String), CliError> {
    use std::fmt::Write;
    let mut text = String::new();
    let mut rows = Vec::new();
    while let Some(played) = sim.try_step(&mut timer).map_err(record_error)? {
        rows.push(row(level, &played, args.human.kind.present()));
    }
    let summary = sim.summary(joint_optimum);
    let mut times = sim.decide_ns().to_vec();
    times.sort_unstable();
    let decision_times = DecisionTimes {
        total_ms: times.iter().sum::<u64>() as f64 / 1e6,
        p50_us: percentile(&times, 50.0) as f64 / 1e3,
        p99_us: percentile(&times, 99.0) as f64 / 1e3,
    };
    if args.json {
        let out = SimJson {
            level: &level.name,
            model: args.model,
            human: args.human.kind,
            seed: args.seed,
            collisions: level.collisions,
            summary: &summary,
            actions: sim.session().actions(),
            decisions: sim.decisions(),
            decision_times,
        };
        let _ = writeln!(text, "{}", serde_json::to_string(&out).expect("serializes"));
        return Ok((sim, text));
    }
    let _ = writeln!(
        text,
        "{} ({}x{}, {} items): AI {} ({}) with human {}, seed {}, collisions {}",
        level.name,
        level.width,
        level.height,
        level.n_items(),
        args.model.name(),
        args.model.thesis_name(),
        args.human.kind.name(),
        args.seed,
        level.collisions
    );
    text.push('\n');
    let _ = writeln!(text, "{:<6} {:<9} {:<9} {:<12} {:<18} events", "T", "robot", "human", "robot heads", "robot predicts");
    let _ = writeln!(text, "{}", "-".repeat(72));
    for r in &rows {
        let _ = writeln!(text, "{r}");
    }
    text.push('\n');
    let result = if summary.success { "success".to_string() } else { format!("failure: out of steps ({})", level.max_steps) };
    let _ = writeln!(text, "T = {}   T* = {}   C = {:.3}   {result}", summary.steps, summary.joint_optimum, summary.score);
    let _ = writeln!(
        text,
        "AI decisions{}: {:.3} ms in total, median {:.1} µs, p99 {:.1} µs",
        args.clock.describe(),
        decision_times.total_ms,
        decision_times.p50_us,
        decision_times.p99_us
    );
    Ok((sim, text))
}
