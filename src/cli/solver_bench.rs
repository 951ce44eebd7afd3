//! `cobot solver-bench`: how fast the exact joint solver is.

use std::path::PathBuf;
use std::time::Instant;

use cobot::generate::{SetStyle, set_level};
use cobot::level::{Level, load_dir};
use cobot::solver::{Par, Solver};
use cobot::stats::percentile;
use cobot::world::JointState;

use super::args::BudgetArgs;
use super::args::{parse_range, parse_size};
use super::{CliError, CliResult};

/// Time the exact joint optimum T* on a seeded problem set and on larger
/// levels, on one core.
///
/// For each item count n: `--per-n` random levels from a fixed seed, of
/// `--style` (open: the thesis's WxH set of section 6.1; corridor, doorway,
/// pantry or mixed: congested 7x4 to 9x5 kitchens); prints the median, p99
/// and maximum solve time (the solver's tables and the A* search, from the
/// level to T* and its plan), the mean T* and the mean number of states A*
/// expanded. Then the same for every level of `--levels` (default: the
/// shipped levels) that is larger than 5x5. With `--compare-pathfinding` the
/// same search also runs through `pathfinding::astar` (same successors, same
/// heuristic, same levels): its median search time and the median ratio of
/// the two search times (tables excluded) are printed.
/// A solve past its budget (`--solve-timeout`, `--solve-memory`) is listed
/// with its bounds.
///
/// Example: cobot solver-bench --items 2..8 --per-n 50
/// Example: cobot solver-bench --style mixed --items 2..5 --per-n 40
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Item counts, as A..B.
    #[arg(long, default_value = "2..8", value_parser = parse_range)]
    pub items: (usize, usize),
    /// Levels per item count (at least 1).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub per_n: u32,
    /// Grid size as WxH (open: default 5x5; congested: drawn from each seed).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u8, u8)>,
    /// The kind of kitchens.
    #[arg(long, value_enum, default_value_t = SetStyle::Open)]
    pub style: SetStyle,
    /// Seed of the problem set.
    #[arg(long, default_value_t = 2026)]
    pub seed: u64,
    /// Directory of levels whose larger kitchens are also timed (default:
    /// the shipped levels).
    #[arg(long)]
    pub levels: Option<PathBuf>,
    /// Also time `pathfinding::astar` on the same levels and print the ratio.
    #[arg(long)]
    pub compare_pathfinding: bool,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// One timed solve: ms, par, states expanded (0 past the budget).
fn time_solve(level: &Level, budget: &BudgetArgs) -> (f64, Par, usize) {
    let started = Instant::now();
    let solver = Solver::new(level);
    let solve = budget.solve(&solver);
    (started.elapsed().as_secs_f64() * 1e3, solve.par, solve.expanded)
}

/// The search alone (tables built), hand-written and through
/// `pathfinding::astar`, in ms.
fn time_pathfinding(level: &Level) -> (f64, f64) {
    let solver = Solver::new(level);
    let start = JointState::start(level);
    let started = Instant::now();
    let own = std::hint::black_box(solver.search(&start).0.cost());
    let own_ms = started.elapsed().as_secs_f64() * 1e3;
    let started = Instant::now();
    let theirs = std::hint::black_box(solver.optimum_by_pathfinding(&start));
    assert_eq!(own, theirs, "both searches are exact");
    (own_ms, started.elapsed().as_secs_f64() * 1e3)
}

/// The set's table: one row per item count.
fn print_set(args: &Args, levels: &[(usize, Level)]) {
    let ratio_head = if args.compare_pathfinding { format!(" {:>11} {:>7}", "pf med ms", "pf/own") } else { String::new() };
    println!(
        "{:>3} {:>6} {:>11} {:>11} {:>11} {:>8} {:>10}{ratio_head}",
        "n", "levels", "median ms", "p99 ms", "max ms", "mean T*", "expanded"
    );
    for n in args.items.0..=args.items.1 {
        let (mut times, mut ratios, mut pf_times) = (Vec::new(), Vec::new(), Vec::new());
        let (mut t_sum, mut e_sum, mut over) = (0u64, 0usize, 0);
        for level in levels.iter().filter(|(k, _)| *k == n).map(|(_, l)| l) {
            let (ms, par, e) = time_solve(level, &args.budget);
            times.push(ms);
            t_sum += par.lower() as u64;
            e_sum += e;
            over += par.exact().is_none() as usize;
            if args.compare_pathfinding && par.exact().is_some() {
                let (own, pf) = time_pathfinding(level);
                pf_times.push(pf);
                ratios.push(pf / own);
            }
        }
        times.sort_by(f64::total_cmp);
        let k = times.len() as f64;
        let ratio = if ratios.is_empty() {
            String::new()
        } else {
            pf_times.sort_by(f64::total_cmp);
            ratios.sort_by(f64::total_cmp);
            format!(" {:>11.3} {:>7.1}", percentile(&pf_times, 50.0), percentile(&ratios, 50.0))
        };
        let over = if over > 0 { format!("   {over} past the budget (T* there: its lower bound)") } else { String::new() };
        println!(
            "{n:>3} {:>6} {:>11.3} {:>11.3} {:>11.3} {:>8.1} {:>10.0}{ratio}{over}",
            times.len(),
            percentile(&times, 50.0),
            percentile(&times, 99.0),
            times[times.len() - 1],
            t_sum as f64 / k,
            e_sum as f64 / k
        );
    }
}

/// The larger levels of a directory, or of the shipped ones.
fn large_levels(dir: Option<&PathBuf>) -> Result<Vec<(String, Level)>, CliError> {
    let all: Vec<(String, Level)> = match dir {
        Some(dir) => {
            let entries = load_dir(dir).map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
            if entries.is_empty() {
                return Err(CliError::Input(format!("{}: no *.toml level files", dir.display())));
            }
            // An invalid level is refused, as `bench --levels` does: a timing
            // must not quietly leave a level out.
            let mut all = Vec::new();
            for (p, l) in entries {
                all.push((p.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned()), l?));
            }
            all
        }
        None => cobot::shipped::LEVELS.iter().filter_map(|s| Some((s.file.to_string(), cobot::shipped::load(s).ok()?))).collect(),
    };
    Ok(all.into_iter().filter(|(_, l)| l.cells() > 25).collect())
}

pub fn run(args: Args) -> CliResult {
    let large = large_levels(args.levels.as_ref())?;
    let mut set = Vec::new();
    for n in args.items.0..=args.items.1 {
        for i in 0..args.per_n as usize {
            let (_, level) = set_level(args.style, args.size, n, i, args.seed).map_err(|e| CliError::Input(e.message))?;
            set.push((n, level));
        }
    }
    let kind = match (args.style, args.size) {
        (SetStyle::Open, size) => {
            let (w, h) = size.unwrap_or((5, 5));
            format!("random {w}x{h} levels")
        }
        (style, None) => format!("{style:?} kitchens").to_lowercase(),
        (style, Some((w, h))) => format!("{style:?} {w}x{h} kitchens").to_lowercase(),
    };
    println!("exact joint optimum T*, {kind}, {} per n, seed {}, one thread", args.per_n, args.seed);
    print_set(&args, &set);
    if !large.is_empty() {
        println!();
        let pf_head = if args.compare_pathfinding { format!(" {:>9} {:>7}", "pf ms", "pf/own") } else { String::new() };
        println!("{:<30} {:>5} {:>5} {:>9} {:>4} {:>9}{pf_head}", "level", "size", "items", "ms", "T*", "expanded");
        for (file, level) in large {
            let (ms, par, e) = time_solve(&level, &args.budget);
            let pf = if args.compare_pathfinding && par.exact().is_some() {
                let (own, pf) = time_pathfinding(&level);
                format!(" {pf:>9.3} {:>7.1}", pf / own)
            } else {
                String::new()
            };
            println!("{file:<30} {:>5} {:>5} {ms:>9.3} {par:>4} {e:>9}{pf}", format!("{}x{}", level.width, level.height), level.n_items());
        }
    }
    Ok(())
}
