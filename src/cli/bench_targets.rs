//! `cobot bench --targets`: the targets of issue 24 measured on the frozen
//! split of [`cobot::targets`]: every adaptive model with every human of a
//! part, on the part's levels, each pairing's success, collision rate and
//! mean C checked against the targets (mean C against a recorded
//! baseline).

use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use cobot::bench::{EpisodeFigures, Problem, problems_from_levels, run_level, style_set};
use cobot::generate::SetStyle;
use cobot::human::HumanKind;
use cobot::solver::Solver;
use cobot::targets::{Figures, LevelSet, MODELS, Part, STOCHASTIC_EPISODES, misses};

use super::bench::{Args, Format};
use super::beyond::HumanChoice;
use super::text::render;
use super::{CliError, CliResult};

/// Where the baseline figures are read from unless `--baseline` says.
pub const BASELINE: &str = "assets/targets-baseline.csv";

/// `mcts`'s simulations per decision unless `--rollouts` says.
pub const MCTS_ROLLOUTS: u32 = 100;

/// The episode seed of the shipped levels (the bench's default seed).
const SHIPPED_SEED: u64 = 2026;

/// One human of a part, ready to play: its `--human` value and how to
/// build it.
struct Seat {
    spec: &'static str,
    kind: HumanKind,
    params: cobot::human::HumanParams,
}

/// A row of the report.
struct Line {
    part: Part,
    ai: cobot::ai::ModelKind,
    human: &'static str,
    figures: Figures,
}

fn levels_of(set: LevelSet) -> Result<Vec<Problem>, CliError> {
    match set {
        LevelSet::Shipped => {
            let levels = cobot::shipped::LEVELS.iter().map(|l| cobot::shipped::load(l).map_err(|e| CliError::Input(e.to_string())));
            Ok(problems_from_levels(levels.collect::<Result<_, _>>()?, SHIPPED_SEED))
        }
        LevelSet::Mixed { per_n, seed } => style_set(SetStyle::Mixed, None, 2..=8, per_n, seed).map_err(|e| CliError::Input(e.message)),
    }
}

/// The human of a `--human` value with the matrix's parameters (`yield`
/// planning humans), or why it cannot be played here.
fn seat(spec: &'static str, base: &cobot::human::HumanParams, agents: &super::seats::AgentArgs) -> Result<Seat, String> {
    let choice = HumanChoice::parse(spec)?;
    let mut params = base.clone();
    choice.apply(&mut params).map_err(|e| format!("{e:?}"))?;
    agents.apply_headless(None, choice.agent.as_ref(), &mut cobot::ai::ModelParams::default(), &mut params);
    Ok(Seat { spec, kind: choice.kind, params })
}

/// The levels of each set, solved once (T* within the budget; a level past
/// it is left out with a line on stderr).
fn solved_sets(args: &Args, pool: &rayon::ThreadPool) -> Result<BTreeMap<String, Vec<(Problem, u32)>>, CliError> {
    let mut out = BTreeMap::new();
    let sets: Vec<LevelSet> = cobot::targets::TUNING_LEVELS.iter().chain(cobot::targets::HELD_OUT_LEVELS).copied().collect();
    for set in sets {
        let problems = levels_of(set)?;
        let optima: Vec<Result<u32, String>> =
            pool.install(|| problems.par_iter().map(|p| args.budget.exact(&Solver::new(&p.level))).collect());
        let mut kept = Vec::new();
        for (p, t) in problems.into_iter().zip(optima) {
            match t {
                Ok(t) => kept.push((p, t)),
                Err(why) => eprintln!("cobot bench --targets: skipped {} ({}): {why}", p.level.name, set.describe()),
            }
        }
        out.insert(set.describe(), kept);
    }
    Ok(out)
}

/// The baseline's mean C per (part, model, human), from a CSV this command
/// wrote; empty when the file does not exist.
fn read_baseline(path: &Path) -> Result<BTreeMap<(String, String, String), f64>, CliError> {
    let mut out = BTreeMap::new();
    if !path.exists() {
        return Ok(out);
    }
    let bad = |e: String| CliError::Input(format!("{}: {e}", path.display()));
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    for row in reader.records() {
        let row = row.map_err(|e| bad(e.to_string()))?;
        let field = |i: usize| row.get(i).map(str::to_string).ok_or_else(|| bad(format!("a row without column {i}")));
        let c: f64 = field(6)?.parse().map_err(|e| bad(format!("mean_c: {e}")))?;
        out.insert((field(0)?, field(1)?, field(2)?), c);
    }
    Ok(out)
}

/// Plays one part: every model with every seat of the part, on its levels.
fn play_part(
    part: Part,
    sets: &BTreeMap<String, Vec<(Problem, u32)>>,
    base: &cobot::human::HumanParams,
    model_params: &cobot::ai::ModelParams,
    agents: &super::seats::AgentArgs,
    pool: &rayon::ThreadPool,
    per_level: usize,
) -> Vec<Line> {
    let mut seats: Vec<Seat> = Vec::new();
    let plays = part.plays();
    for (_, humans) in &plays {
        for &spec in *humans {
            match seat(spec, base, agents) {
                Ok(s) => seats.push(s),
                Err(why) => eprintln!("cobot bench --targets: {} part: not played: {spec}: {why}", part.name()),
            }
        }
    }
    // One job per seat and level.
    let mut jobs: Vec<(usize, &Problem, u32)> = Vec::new();
    for (levels, humans) in &plays {
        for (i, _) in seats.iter().enumerate().filter(|(_, s)| humans.contains(&s.spec)) {
            for set in levels {
                jobs.extend(sets[&set.describe()].iter().map(|(p, t)| (i, p, *t)));
            }
        }
    }
    let played: Vec<(usize, Vec<EpisodeFigures>)> = pool.install(|| {
        jobs.par_iter()
            .map(|(i, p, t)| {
                let seat = &seats[*i];
                let pairings: Vec<_> = MODELS.iter().map(|&m| (m, seat.kind)).collect();
                let figures = run_level(p, *t, &pairings, per_level, (model_params, &seat.params), &mut cobot::sim::untimed);
                // An outside agent that fails stops its level: said on
                // stderr, and the level is left out of that human's rows.
                let figures = figures.map_err(|f| eprintln!("cobot bench --targets: {} on {}: {}", seat.spec, p.level.name, f.summary()));
                (*i, figures.map(|f| f.episodes).unwrap_or_default())
            })
            .collect()
    });
    let mut lines = Vec::new();
    for (i, seat) in seats.iter().enumerate() {
        for &ai in &MODELS {
            let eps: Vec<&EpisodeFigures> =
                played.iter().filter(|(j, _)| *j == i).flat_map(|(_, es)| es.iter().filter(|e| e.ai == ai)).collect();
            lines.push(Line { part, ai, human: seat.spec, figures: Figures::of(&eps) });
        }
    }
    lines
}

/// The `--format csv` report (what `assets/targets-baseline.csv` holds).
fn print_csv(lines: &[Line], base_c: &dyn Fn(&Line) -> Option<f64>) {
    println!("part,ai,human,episodes,success_rate,collision_rate,mean_c,misses");
    for l in lines {
        let f = &l.figures;
        let miss = misses(l.human, f, base_c(l)).join("; ");
        println!(
            "{},{},{},{},{:.4},{:.4},{:.4},{}",
            l.part.name(),
            l.ai.name(),
            l.human,
            f.episodes,
            f.success_rate,
            f.collision_rate,
            f.mean_c,
            miss
        );
    }
}

/// `--targets`: the report of the parts asked for.
pub fn run(args: &Args) -> CliResult {
    let started = Instant::now();
    let pool = super::bench::thread_pool(args.threads)?;
    let (mut model_params, base, _) = super::bench::params(args, true)?;
    // Without a clock, so that the figures are the same on a loaded machine
    // (and comparable with the baseline): no decision deadline, and `mcts`
    // a fixed number of simulations. The decision times are measured by
    // `bench --times`.
    model_params.deadline_ms = f64::INFINITY;
    model_params.rollouts = Some(args.beyond.rollouts.unwrap_or(MCTS_ROLLOUTS));
    let baseline_path = args.baseline.clone().unwrap_or_else(|| PathBuf::from(BASELINE));
    let baseline = read_baseline(&baseline_path)?;
    let sets = solved_sets(args, &pool)?;
    let parts: Vec<Part> = args.part.map_or_else(|| vec![Part::Tuning, Part::HeldOut], |p| vec![p]);
    // The baseline was measured with STOCHASTIC_EPISODES a level; another
    // count is honoured (the spread of a stochastic human's C) and said.
    let per_level = args.episodes_per_level.unwrap_or(STOCHASTIC_EPISODES);
    if per_level != STOCHASTIC_EPISODES {
        eprintln!(
            "cobot bench --targets: {per_level} episodes per level with a stochastic human (the baseline's C was measured with {STOCHASTIC_EPISODES})"
        );
    }
    let lines: Vec<Line> =
        parts.iter().flat_map(|&part| play_part(part, &sets, &base, &model_params, &args.agents, &pool, per_level)).collect();
    let wall_s = started.elapsed().as_secs_f64();
    let base_c = |l: &Line| baseline.get(&(l.part.name().to_string(), l.ai.name().to_string(), l.human.to_string())).copied();
    if args.format == Format::Csv {
        print_csv(&lines, &base_c);
        eprintln!("cobot bench --targets: {} pairings; {wall_s:.1} s", lines.len());
        return Ok(());
    }
    let md = args.format == Format::Md;
    println!(
        "cobot bench --targets: the targets of issue 24 on the split frozen in src/targets.rs (assets/TUNING.md); {} threads; {wall_s:.1} s",
        pool.current_num_threads()
    );
    println!(
        "baseline C: {}\n",
        if baseline.is_empty() { format!("none ({} not found)", baseline_path.display()) } else { baseline_path.display().to_string() }
    );
    for part in parts {
        let rows: Vec<&Line> = lines.iter().filter(|l| l.part == part).collect();
        let header: Vec<String> =
            ["ai", "human", "episodes", "success", "collide", "C", "baseline C", "targets"].map(String::from).to_vec();
        let mut cells = Vec::new();
        let mut missed = 0;
        for l in &rows {
            let f = &l.figures;
            let miss = misses(l.human, f, base_c(l));
            missed += usize::from(!miss.is_empty());
            cells.push(vec![
                l.ai.name().to_string(),
                l.human.to_string(),
                f.episodes.to_string(),
                super::bench::success_label(f.success_rate),
                format!("{:.1}%", 100.0 * f.collision_rate),
                format!("{:.3}", f.mean_c),
                base_c(l).map_or_else(|| "-".into(), |c| format!("{c:.3}")),
                if miss.is_empty() { "met".to_string() } else { format!("MISSED: {}", miss.join("; ")) },
            ]);
        }
        println!("{} part: {} pairings, {} meet every target, {missed} miss one or more\n", part.name(), rows.len(), rows.len() - missed);
        print!("{}", render(&header, &cells, md));
        println!();
    }
    Ok(())
}
