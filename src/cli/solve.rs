//! `cobot solve`: the exact optima of a level and an optimal joint plan.

use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

use cobot::level::Level;
use cobot::solver::{Par, Solve, Solver};
use cobot::world::{JointAction, JointState, step_events};

use super::args::BudgetArgs;
use super::{CliError, CliResult, load_level};

/// Print T* (the joint optimum), both solo optima and one optimal joint plan.
///
/// The plan is a timestep table like the thesis's figure 5.6: one row per
/// step with the robot's action, the human's action and what was picked up
/// or delivered.
///
/// The exact solve has a budget (`--solve-timeout`, `--solve-memory`). Past
/// it, `solve` prints the bounds it has (T* is at least the least f the
/// search left open, at most the cost of a plan found by a weighted A*),
/// prints that plan, and exits with status 2.
///
/// Example: cobot solve levels/02-thesis-example.toml --json
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Level file (or the name of a shipped level).
    pub level: PathBuf,
    #[command(flatten)]
    pub collisions: super::CollisionsArg,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

#[derive(Serialize)]
struct SoloOptima {
    robot: u32,
    human: u32,
}

#[derive(Serialize)]
struct SolveJson<'a> {
    level: &'a str,
    collisions: cobot::world::Collisions,
    /// T*, or null past the budget (then `par` holds the bounds).
    joint_optimum: Option<u32>,
    par: Par,
    solo_optimum: SoloOptima,
    plan: &'a [JointAction],
    solve_ms: f64,
}

/// The timestep table of a joint plan played from `start`.
pub fn step_table(level: &Level, start: &JointState, steps: &[JointAction]) -> String {
    let mut out = format!("{:<6} {:<9} {:<9} {}\n", "T", "robot", "human", "events");
    out.push_str(&format!("{}\n", "-".repeat(48)));
    let mut s = *start;
    for (t, ja) in steps.iter().enumerate() {
        let (next, ev) = step_events(level, &s, *ja);
        let robot = if s.robot.is_some() { ja.robot.name() } else { "-" };
        let human = if s.human.is_some() { ja.human.name() } else { "-" };
        out.push_str(format!("{:<6} {:<9} {:<9} {}", format!("T={t}"), robot, human, ev.describe(level)).trim_end());
        out.push('\n');
        s = next;
    }
    out
}

pub fn run(args: Args) -> CliResult {
    let level = args.collisions.apply(load_level(&args.level)?)?;
    let started = Instant::now();
    let solver = Solver::new(&level);
    let Solve { par, plan, .. } = args.budget.solve(&solver);
    let solve_ms = started.elapsed().as_secs_f64() * 1e3;
    let start = JointState::start(&level);
    let robot = solver.solo_cost(start.robot.as_ref().expect("robot present"), start.floor);
    let human = solver.solo_cost(start.human.as_ref().expect("human present"), start.floor);
    let steps = plan.as_ref().map_or(&[][..], |p| &p.steps[..]);
    if args.json {
        let out = SolveJson {
            level: &level.name,
            collisions: level.collisions,
            joint_optimum: par.exact(),
            par,
            solo_optimum: SoloOptima { robot, human },
            plan: steps,
            solve_ms: (solve_ms * 1000.0).round() / 1000.0,
        };
        println!("{}", serde_json::to_string(&out).expect("serializes"));
    } else {
        println!("{} ({}x{}, {} items, collisions {})", level.name, level.width, level.height, level.n_items(), level.collisions);
        match par {
            Par::Exact(t) => println!("joint optimum T* = {t}   solo optima: robot {robot}, human {human}   ({solve_ms:.2} ms)"),
            Par::Bounds { lower, upper } => {
                let upper = upper.map_or_else(|| "no plan found".to_string(), |u| format!("T* <= {u} (the plan below)"));
                println!(
                    "T* not found within the budget ({}): T* >= {lower}, {upper}   solo optima: robot {robot}, human {human}",
                    args.budget.describe()
                );
            }
        }
        if let Some(why) = level.too_few_steps(par.lower()) {
            println!("warning: {why}");
        }
        println!();
        print!("{}", step_table(&level, &start, steps));
    }
    match par {
        Par::Exact(_) => Ok(()),
        Par::Bounds { .. } => Err(CliError::Input(format!(
            "the exact solve ran out of its budget ({}); raise --solve-timeout or --solve-memory",
            args.budget.describe()
        ))),
    }
}
