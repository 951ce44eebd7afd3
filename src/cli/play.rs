//! `cobot play` (and `cobot` alone): the terminal game.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use cobot::ai::ModelKind;
use cobot::level::Level;
use cobot::shipped;
use cobot::solver::Solver;
use cobot::tui::bench::{self, Stats};
use cobot::tui::par::{ParWorker, SolveFn};
use cobot::tui::robot::{registry_factory, registry_factory_with};
use cobot::tui::{App, LevelEntry, Pace, Settings, Theme};

use super::args::BudgetArgs;
use super::terminal::start_logging;
use super::{CliError, CliResult};

/// Play a level with an AI partner in the terminal (what `cobot` does without a command).
///
/// Without a level, a picker of the shipped levels opens. You are the human
/// (H): each action key is one timestep and the robot (R) moves at the same
/// time; its move is decided from the state before your key. The keys are
/// listed below (and by `?` in the game).
///
/// Every episode is recorded (person as human, with each model switch).
///
/// Example: cobot play 07-garden-salad --model goal
#[derive(clap::Args, Debug, Default)]
#[command(after_help = cobot::tui::screens::play::keys_text())]
pub struct Args {
    /// Level: a shipped level's name (e.g. 01-first-salad) or a level file.
    pub level: Option<PathBuf>,
    /// The AI partner (default: joint) [possible values: static, replan,
    /// goal, joint, bayes, mcts, static-skip], or `exec:CMD`: an outside
    /// program in the robot's seat (`assets/AGENTS.md`; a failure stops the
    /// robot and says why).
    #[arg(long, value_parser = super::seats::ModelChoice::parse)]
    pub model: Option<super::seats::ModelChoice>,
    #[command(flatten)]
    pub agents: super::seats::AgentArgs,
    #[command(flatten)]
    pub collisions: super::CollisionsArg,
    #[command(flatten)]
    pub deadline: super::args::DeadlineArg,
    /// The budget of each level's par, solved on a worker thread while the
    /// level is played (an exact par is cached in $XDG_CACHE_HOME/cobot).
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Advance the world every MS milliseconds, your last key (or Wait) being
    /// your action, instead of one step per key.
    #[arg(long, value_name = "MS", value_parser = clap::value_parser!(u64).range(20..=60_000))]
    pub realtime: Option<u64>,
    /// Only ASCII characters on screen (colour stays unless NO_COLOR is set).
    #[arg(long)]
    pub ascii: bool,
    /// Directory of the recorded episodes (default: the platform's data
    /// directory, e.g. ~/.local/share/cobot/episodes).
    #[arg(long, value_name = "DIR")]
    pub episodes: Option<PathBuf>,
    /// Record nothing.
    #[arg(long, conflicts_with = "episodes")]
    pub no_record: bool,
    /// Log file (default: $XDG_STATE_HOME/cobot/cobot.log); levels from RUST_LOG.
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Seed of the AI partner's random choices (default: from the clock;
    /// it is recorded in the episode either way).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Instead of playing: render frames into a test backend with every
    /// model and print render and key-to-frame times.
    #[arg(long)]
    pub bench_render: bool,
    /// Key presses per model for --bench-render.
    #[arg(long, value_name = "N", default_value_t = 300, requires = "bench_render", value_parser = super::args::count(1_000_000))]
    pub bench_keys: usize,
}

/// The picker's levels: every shipped level, and the level given on the
/// command line (selected) when it is not one of them.
pub(super) fn picker_levels(arg: Option<&Path>, collisions: super::CollisionsArg) -> Result<(Vec<LevelEntry>, Option<usize>), CliError> {
    let mut levels: Vec<(Level, Option<String>)> = Vec::new();
    for s in shipped::LEVELS {
        levels.push((shipped::load(s)?, Some(format!("levels/{}", s.file))));
    }
    let mut selected = None;
    if let Some(arg) = arg {
        let by_name = arg.to_str().and_then(shipped::find).filter(|_| !arg.is_file());
        match by_name {
            Some(s) => selected = shipped::LEVELS.iter().position(|l| l.file == s.file),
            None => {
                let level = super::load_level(arg)?;
                levels.insert(0, (level, Some(arg.display().to_string())));
                selected = Some(0);
            }
        }
    }
    let levels = levels.into_iter().map(|(l, p)| Ok((collisions.apply(l)?, p))).collect::<Result<Vec<_>, CliError>>()?;
    let entries = levels.iter().map(|(l, p)| LevelEntry::pending(l, p.clone())).collect();
    Ok((entries, selected))
}

/// The player's best C on each level, from the recorded episodes (checked
/// by the listing); a level is known by its text and the rule played, not
/// its name. Only the picker's levels are solved, within the budget: of
/// any other nothing is proved (T* ≥ 0), so its episodes count for nothing.
fn best_scores(levels: &mut [LevelEntry], dir: &Path, budget: &BudgetArgs) {
    let shown: std::collections::HashSet<_> = levels.iter().map(|e| cobot::episode::level_key(e.level())).collect();
    let mut par_of = |level: &cobot::Level| {
        if shown.contains(&cobot::episode::level_key(level)) {
            budget.solve(&Solver::new(level)).par
        } else {
            cobot::solver::Par::Bounds { lower: 0, upper: None }
        }
    };
    let best = cobot::episode::best_scores_with(dir, &mut par_of);
    for e in levels.iter_mut() {
        e.best_c = best.get(&cobot::episode::level_key(e.level())).copied();
    }
}

pub(super) fn clock_seed() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

/// Checks before the terminal is taken (where a message would be cut) that
/// episodes can be recorded in `dir`: it is a directory, or can be made one,
/// and a file can be created in it.
pub(super) fn check_episodes_dir(dir: &Path) -> CliResult {
    let fail = |why: String| {
        CliError::Input(format!(
            "cannot record episodes in {}: {why}; give --episodes DIR elsewhere or play with --no-record",
            dir.display()
        ))
    };
    if dir.exists() && !dir.is_dir() {
        return Err(fail("it is a file, not a directory".into()));
    }
    std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    let probe = dir.join(format!(".cobot-write-check-{}", std::process::id()));
    std::fs::OpenOptions::new().write(true).create_new(true).open(&probe).map_err(|e| fail(e.to_string()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

pub fn run(args: Args) -> CliResult {
    let (mut levels, selected) = picker_levels(args.level.as_deref(), args.collisions)?;
    let model = args.model.as_ref().map_or(ModelKind::Joint, |m| m.kind);
    let mut params = cobot::ai::ModelParams::default();
    args.deadline.apply(&mut params);
    let agent = args.model.as_ref().and_then(|m| m.agent.as_ref());
    args.agents.apply(agent, None, &mut params, &mut cobot::human::HumanParams::default());
    let budget = args.budget;
    let solve: SolveFn = Arc::new(move |solver: &Solver, stop: &dyn Fn() -> bool| budget.solve_until(solver, stop));
    if args.bench_render {
        let entry = &levels[selected.unwrap_or(0)];
        let _worker = ParWorker::spawn(vec![(entry.solver.clone(), entry.par.clone())], 0, solve, super::args::platform_par_cache());
        entry.par.wait(false);
        return run_bench(entry, args.model.map(|m| m.kind), args.bench_keys, params);
    }
    let episodes = if args.no_record {
        None
    } else {
        match args.episodes.clone().or_else(super::args::default_dir) {
            Some(dir) => Some(dir),
            None => return Err(CliError::Input("no data directory on this platform: give --episodes DIR or --no-record".into())),
        }
    };
    if let Some(dir) = &episodes {
        check_episodes_dir(dir)?;
    }
    start_logging(args.log.as_deref())?;
    super::terminal::need_terminal("play", "try `cobot sim LEVEL` to play a simulated human headless")?;
    if let Some(dir) = &episodes {
        best_scores(&mut levels, dir, &budget);
    }
    let pace = args.realtime.map_or(Pace::TurnBased, |ms| Pace::Realtime(Duration::from_millis(ms)));
    let settings = Settings { theme: Theme::from_env(args.ascii), pace, episodes, seed: args.seed.unwrap_or_else(clock_seed) };
    let mut app = App::new(levels, model, settings, registry_factory()).with_model_params(params);
    if let Some(i) = selected {
        app.select(i);
    }
    app.solve_pars(solve, super::args::platform_par_cache());
    let start = if args.level.is_some() || args.model.is_some() { Some(selected.unwrap_or(0)) } else { None };
    // A newcomer starts at the picker: the How to play card opens over it, once.
    if start.is_none() && cobot::tui::first_run() {
        app = app.with_welcome();
    }
    cobot::tui::run(app, start).map_err(|e| CliError::Other(format!("{e:#}")))
}

fn ms(us: f64) -> String {
    format!("{:.3}", us / 1e3)
}

fn run_bench(entry: &LevelEntry, model: Option<ModelKind>, keys: usize, params: cobot::ai::ModelParams) -> CliResult {
    let models: Vec<ModelKind> = match model {
        Some(m) => vec![m],
        None => ModelKind::PARTNERS.to_vec(),
    };
    // The largest terminal the issue measured: the board at its biggest cells and the widest panel.
    let size = (200, 60);
    println!(
        "render benchmark: {} ({}x{}, {} items), {}x{} TestBackend, {keys} key presses per model",
        entry.level().name,
        entry.level().width,
        entry.level().height,
        entry.level().n_items(),
        size.0,
        size.1
    );
    println!(
        "{:<8} {:>5}  {:>13} {:>10}  {:>15} {:>12}  {:>14} {:>11}",
        "model", "keys", "render med ms", "p99 ms", "key->frame med", "p99 ms", "decision med", "p99 ms"
    );
    for row in bench::run(entry, &models, registry_factory_with(params), keys, size) {
        let Stats { median_us: rm, p99_us: rp, .. } = row.render;
        let Stats { median_us: km, p99_us: kp, .. } = row.key_to_frame;
        let Stats { median_us: dm, p99_us: dp, .. } = row.decision;
        println!(
            "{:<8} {:>5}  {:>13} {:>10}  {:>15} {:>12}  {:>14} {:>11}",
            row.model.name(),
            row.keys,
            ms(rm),
            ms(rp),
            ms(km),
            ms(kp),
            ms(dm),
            ms(dp)
        );
        if let Some(e) = row.error {
            println!("         stopped: {e}");
        }
    }
    Ok(())
}
