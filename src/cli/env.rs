//! `cobot env`: the world as an environment for a trainer, JSON Lines on
//! stdin and stdout ([`cobot::env`]), and `--bench`, its speed.

use std::io::{BufRead, Write};
use std::path::Path;
use std::sync::Arc;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use cobot::ai::ModelParams;
use cobot::env::{Env, EnvConfig, HumanFactory, RobotFactory};
use cobot::human::{HumanConflict, HumanParams};

use super::seats::ModelChoice;
use super::{CliError, CliResult, load_level};

/// Drive the kitchen from another program, such as a reinforcement-learning
/// trainer: requests in JSON Lines on standard input, one answer line each
/// on standard output (the Gymnasium pattern; `assets/AGENTS.md`, "cobot
/// env", gives every field).
///
/// `{"reset":{"level":"06-narrow-corridor","seed":3}}` starts an episode
/// (a shipped level's name, a level file, or `{"gen":{"items":5,
/// "style":"corridor","seed":9}}`) and answers both seats' observations, in
/// the agent protocol's `step` format. `{"step":{"robot":"left",
/// "human":"wait"}}` plays one timestep and answers both observations, the
/// reward (−1 a step), `done`, the `outcome` and the events (pick-ups,
/// deliveries, failed moves). A bad request is answered `{"error":"…"}`
/// and changes nothing. With `--human` (or `--model`) cobot plays that
/// seat itself, and a step gives only the other seat's action: a partner
/// to train against. `assets/cobot_env.py` wraps it in the PettingZoo
/// parallel API.
///
/// Example: echo '{"reset":{"level":"01-first-salad"}}' | cobot env
///
/// Example: cobot env --human goal   # cobot plays the human; a trainer the robot
///
/// Example: cobot env --bench 200000          # steps per second
#[derive(clap::Args, Debug)]
pub struct Args {
    /// cobot plays the robot's seat with this built-in model [possible
    /// values: static, replan, goal, joint, bayes, mcts, static-skip]
    #[arg(long, value_parser = ModelChoice::parse)]
    pub model: Option<ModelChoice>,
    /// cobot plays the human's seat with this simulated human, or
    /// `profile:FILE` (the human fitted by `cobot fit`).
    #[arg(long, value_parser = super::beyond::HumanChoice::parse)]
    pub human: Option<super::beyond::HumanChoice>,
    /// Rationality β of the `boltzmann` human (and of the models that
    /// model one).
    #[arg(long, allow_hyphen_values = true, default_value_t = 2.0, value_parser = super::args::parse_beta)]
    pub beta: f64,
    /// What a planning simulated human does when the other cook is in its
    /// way: `yield` gives way after two blocked moves, `push` never does.
    #[arg(long, value_enum, default_value_t = HumanConflict::Yield)]
    pub human_conflict: HumanConflict,
    /// Measure instead: play this many steps of random actions (seeded)
    /// through the request loop, answers written to nowhere, and print the
    /// steps per second.
    #[arg(long, value_name = "STEPS", value_parser = super::args::count(100_000_000))]
    pub bench: Option<usize>,
    /// The level `--bench` plays.
    #[arg(long, value_name = "LEVEL", default_value = "06-narrow-corridor")]
    pub bench_level: String,
    #[command(flatten)]
    pub deadline: super::args::DeadlineArg,
    #[command(flatten)]
    pub beyond: super::beyond::BeyondArgs,
    #[command(flatten)]
    pub budget: super::args::BudgetArgs,
}

pub fn run(args: Args) -> CliResult {
    let env = Env::new(config(&args)?);
    match args.bench {
        Some(steps) => bench(env, &args.bench_level, steps),
        None => serve_stdin(env),
    }
}

/// The players and resolvers of the flags.
fn config(args: &Args) -> Result<EnvConfig, CliError> {
    let mut model_params = ModelParams { beta: args.beta, ..ModelParams::default() };
    let mut human_params = HumanParams { beta: args.beta, conflict: args.human_conflict, ..HumanParams::default() };
    args.beyond.apply(&mut model_params, &mut human_params)?;
    args.deadline.apply(&mut model_params);
    let robot: Option<(String, RobotFactory)> = match &args.model {
        Some(m) if m.agent.is_some() => return Err(outside_seat("--model")),
        Some(m) => {
            let (kind, params) = (m.kind, model_params);
            Some((
                kind.name().to_string(),
                Box::new(move |solver: &Arc<cobot::solver::Solver>, seed| kind.build(solver.clone(), &params, seed)),
            ))
        }
        None => None,
    };
    let human: Option<(String, HumanFactory)> = match &args.human {
        Some(h) if h.agent.is_some() => return Err(outside_seat("--human")),
        Some(h) if !h.kind.present() => {
            return Err(CliError::Input(
                "--human none: both cooks are on the grid in `cobot env`; leave --human out to play the human's seat yourself".into(),
            ));
        }
        Some(h) => {
            h.apply(&mut human_params)?;
            let (kind, params) = (h.kind, human_params);
            let build =
                move |solver: &Arc<cobot::solver::Solver>, seed| kind.build(solver.clone(), &params, seed).expect("a human on the grid");
            Some((kind.name().to_string(), Box::new(build)))
        }
        None => None,
    };
    let limits = args.budget.limits();
    Ok(EnvConfig {
        resolve: Box::new(|name: &str| load_level(Path::new(name)).map_err(|e| e.to_string())),
        par: Box::new(move |solver| {
            let origin = std::time::Instant::now();
            limits.solve(solver, &|| origin.elapsed().as_micros() as u64, &|| false).par
        }),
        robot,
        human,
    })
}

fn outside_seat(flag: &str) -> CliError {
    CliError::Input(format!(
        "{flag} exec:CMD: in `cobot env` the seats you do not give to cobot are already yours (your program sends their actions); give {flag} a built-in player or leave it out"
    ))
}

/// Answers stdin's requests until it ends. Answers are flushed after each
/// line (a trainer waits for each), buffered otherwise.
fn serve_stdin(mut env: Env) -> CliResult {
    let stdin = std::io::stdin();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (n, line) in stdin.lock().lines().enumerate() {
        let line = line.map_err(|e| CliError::Other(format!("stdin, line {}: {e}", n + 1)))?;
        if line.trim().is_empty() {
            continue;
        }
        let answer = env.answer(&line);
        let written = out.write_all(answer.as_bytes()).and_then(|()| out.write_all(b"\n")).and_then(|()| out.flush());
        if let Err(e) = written {
            // The trainer has gone: nothing is lost, there is no episode file.
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                return Ok(());
            }
            return Err(CliError::Other(format!("cannot write the answer: {e}")));
        }
    }
    Ok(())
}

/// `--bench`: random joint actions through [`Env::answer`], the whole
/// request and answer path but the pipe.
fn bench(mut env: Env, level: &str, steps: usize) -> CliResult {
    let reset = serde_json::json!({"reset": {"level": level, "seed": 0}}).to_string();
    let first = env.answer(&reset);
    if first.starts_with("{\"error\"") {
        return Err(CliError::Input(first));
    }
    let words = cobot::agent::protocol::ACTION_WORDS;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    // The request lines, made before the clock starts: a trainer's cost.
    let requests: Vec<String> = (0..steps.min(1 << 16))
        .map(|_| {
            let (r, h) = (words[rng.random_range(0..6)], words[rng.random_range(0..6)]);
            let mut step = serde_json::Map::new();
            if env_plays("robot", &env) {
                step.insert("robot".into(), r.into());
            }
            if env_plays("human", &env) {
                step.insert("human".into(), h.into());
            }
            serde_json::json!({ "step": step }).to_string()
        })
        .collect();
    let (mut bytes, mut episodes) = (0usize, 1usize);
    let (wall, cpu) = (std::time::Instant::now(), super::args::thread_cpu_ns());
    for i in 0..steps {
        if !env.in_episode() {
            bytes += env.answer(&reset).len();
            episodes += 1;
        }
        bytes += env.answer(&requests[i % requests.len()]).len();
    }
    let (wall, cpu) = (wall.elapsed().as_secs_f64(), (super::args::thread_cpu_ns() - cpu) as f64 / 1e9);
    println!("cobot env --bench {steps} on {level}: random actions, {episodes} episodes, {:.1} MB of answers", bytes as f64 / 1e6);
    println!("  {:>10.0} steps/s wall clock ({wall:.3} s)", steps as f64 / wall);
    println!("  {:>10.0} steps/s of processor time ({cpu:.3} s)", steps as f64 / cpu);
    println!("  (through the request loop, without the pipe; `python3 assets/cobot_env.py --bench N` measures the wrapper)");
    Ok(())
}

/// Whether the bench's requests give `seat`'s action (cobot does not play it).
fn env_plays(seat: &str, env: &Env) -> bool {
    env.seat_player(seat).is_none()
}
