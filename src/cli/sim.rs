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
use super::seats::{AgentArgs, ModelChoice, agent_error, human_spec, start_agents};
use super::{CliError, CliResult, load_level};
use cobot::agent::exec::AgentSpec;
use cobot::ai::AiModel;
use cobot::human::SimHuman;
use cobot::sim::StepError;

/// Play one episode headless: an AI model (`--model`) with a simulated
/// human (`--human`), and print the timestep table, T, T* and C = T*/T.
///
/// Each row shows what the robot was heading for and what it predicted the
/// human would do. `--json` prints one object instead. A level whose T* is
/// past the solve budget (`--solve-timeout`, `--solve-memory`) is refused
/// with status 2, naming the bounds: C would mean nothing.
///
/// Either seat may be an outside program: `--model exec:CMD` or `--human
/// exec:CMD` starts CMD (split like a shell command line, no shell) and
/// plays it over the agent protocol on its stdin and stdout
/// (`assets/AGENTS.md`). An agent that is late (`--agent-timeout-ms`),
/// exits, or replies with anything but an action stops the episode with a
/// message naming it and its last lines of stderr, status 1; a recorded
/// episode stays a valid incomplete one that says why.
///
/// Example: cobot sim levels/02-thesis-example.toml --model goal --human goal
///
/// Example: cobot sim 06-narrow-corridor --human exec:"python3 assets/example_agent.py" --record=ep.jsonl
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Level file (or the name of a shipped level).
    pub level: PathBuf,
    #[command(flatten)]
    pub collisions: super::CollisionsArg,
    /// The AI model, or `exec:CMD`: an outside program in the robot's seat
    /// [possible values: static, replan, goal, joint, bayes, mcts,
    /// static-skip, exec:CMD].
    #[arg(long, default_value = "goal", value_parser = ModelChoice::parse)]
    pub model: ModelChoice,
    /// The simulated human (`none`: the robot alone), `profile:FILE`: the
    /// human fitted by `cobot fit`, or `exec:CMD`: an outside program in the
    /// human's seat [possible values: none, static, greedy, goal, joint,
    /// boltzmann, random, fickle, static-skip, hesitant, stubborn,
    /// greedy-unstuck, lingering, racer, farthest, profile:FILE, exec:CMD].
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
    pub agents: AgentArgs,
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
    /// The outside agents of the seats, with the names they gave.
    #[serde(skip_serializing_if = "Option::is_none")]
    robot_agent: Option<&'a AgentSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    human_agent: Option<&'a AgentSpec>,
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
    args.agents.apply_headless(args.model.agent.as_ref(), args.human.agent.as_ref(), &mut model_params, &mut human_params);
    let (ai, human, seed) = (args.model.kind, args.human.kind, args.seed);
    let (mut model, mut sim_human) = cobot::sim::players(&solver, ai, human, &model_params, &human_params, seed);
    // Outside agents start before the recording, which names them.
    let started = start_agents(&level, &mut *model, sim_human.as_mut());
    model_params.agent = model.exec().map(|a| Box::new(a.spec().clone()));
    let header_human = human_spec(sim_human.as_mut(), human, &human_params);
    let header_human_agent = match &header_human {
        cobot::episode::HumanSpec::Agent(a) => Some(a.clone()),
        _ => None,
    };
    let recording = args.record.start_sim(&args.level, &solver, (ai, &model_params), header_human, seed)?;
    if let Err(f) = started {
        return Err(stopped(recording, f));
    }
    let named = Named { robot: model_params.agent.as_deref().cloned(), human: header_human_agent };
    let seats = Seats { model, human: sim_human };
    match recording {
        None => {
            let session = Session::new(solver, human.present());
            let (_, text) = play_out(&args, &level, &named, seats.on(session), joint_optimum, timer).map_err(|stop| match stop {
                Stop::Error(e) => e,
                Stop::Agent(stopped) => agent_error(stopped.1),
            })?;
            print!("{text}");
            Ok(())
        }
        Some(rec) => match play_out(&args, &level, &named, seats.on(rec), joint_optimum, timer) {
            Ok((sim, text)) => {
                finish_recording(sim.into_inner(), joint_optimum)?;
                print!("{text}");
                Ok(())
            }
            Err(Stop::Error(e)) => Err(e),
            Err(Stop::Agent(s)) => {
                let (sim, f) = *s;
                Err(stopped(Some(sim.into_inner()), f))
            }
        },
    }
}

/// Both players, built and (outside agents) started.
struct Seats {
    model: Box<dyn AiModel>,
    human: Option<Box<dyn SimHuman>>,
}

impl Seats {
    fn on<S: Stepper>(self, session: S) -> Sim<S> {
        Sim::on(session, self.model, self.human)
    }
}

/// The outside agents of the seats, with the names they gave.
struct Named {
    robot: Option<AgentSpec>,
    human: Option<AgentSpec>,
}

/// Why [`play_out`] stopped short: an error, or an outside agent's failure
/// (with the sim, whose recording is then closed).
enum Stop<S: Stepper> {
    Error(CliError),
    Agent(Box<(Sim<S>, cobot::agent::exec::AgentFailure)>),
}

/// The error of an outside agent's failure, after the recording (if any)
/// is closed as a valid incomplete episode that says why.
fn stopped(recording: Option<cobot::episode::RecordingSession>, f: cobot::agent::exec::AgentFailure) -> CliError {
    let Some(rec) = recording else { return agent_error(f) };
    let (path, t) = (rec.path().to_path_buf(), rec.t());
    match rec.stop_with(&f.summary()) {
        Ok(()) => CliError::Other(format!("{f}\nthe episode up to t={t} is recorded, incomplete, in {}", path.display())),
        Err(e) => CliError::Other(format!("{f}\n{}", record_error(e))),
    }
}

/// Plays the episode to its end and writes what `sim` prints into a
/// string: a recording is finished before anything is printed, so that an
/// output that cannot be written leaves the episode whole.
fn play_out<S: Stepper>(
    args: &Args,
    level: &Level,
    seats: &Named,
    mut sim: Sim<S>,
    joint_optimum: u32,
    mut timer: super::args::DecisionTimer,
) -> Result<(Sim<S>, String), Stop<S>> {
    use std::fmt::Write;
    let mut text = String::new();
    let mut rows = Vec::new();
    loop {
        match sim.try_step(&mut timer) {
            Ok(Some(played)) => rows.push(row(level, &played, args.human.kind.present())),
            Ok(None) => break,
            Err(StepError::Record(e)) => return Err(Stop::Error(record_error(e))),
            Err(StepError::Agent(f)) => return Err(Stop::Agent(Box::new((sim, f)))),
        }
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
            model: args.model.kind,
            human: args.human.kind,
            robot_agent: seats.robot.as_ref(),
            human_agent: seats.human.as_ref(),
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
        seats.robot.as_ref().map_or(args.model.kind.name().to_string(), |a| a.describe()),
        args.model.kind.thesis_name(),
        seats.human.as_ref().map_or(args.human.kind.name().to_string(), |a| format!("exec {}", a.describe())),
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
    let _ = writeln!(text, "T = {}   T* = {}   C = {}   {result}", summary.steps, summary.joint_optimum, super::text::show_c(summary.c()));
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
