//! `cobot solver-bench`: how fast the exact joint solver is.

use std::path::PathBuf;
use std::time::Instant;

use cobot::bench::problem_set;
use cobot::level::load_dir;
use cobot::solver::Solver;
use cobot::stats::percentile;
use cobot::world::JointState;

use super::args::{parse_range, parse_size};
use super::{CliError, CliResult};

/// Time the exact joint optimum T* on the thesis's problem set and on the
/// shipped levels, on one core.
///
/// For each item count n: random WxH levels (thesis 6.1), `--per-n` per n,
/// from a fixed seed; prints the median, p99 and maximum solve time (the
/// solver's tables and the A* search, from the level to T* and its plan),
/// the mean T* and the mean number of states A* expanded. Then the same for
/// every level of `--levels` that is larger than 5x5.
///
/// Example: cobot solver-bench --items 2..8 --per-n 50
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Item counts, as A..B.
    #[arg(long, default_value = "2..8", value_parser = parse_range)]
    pub items: (usize, usize),
    /// Levels per item count.
    #[arg(long, default_value_t = 50)]
    pub per_n: usize,
    /// Grid size as WxH.
    #[arg(long, default_value = "5x5", value_parser = parse_size)]
    pub size: (u8, u8),
    /// Seed of the problem set.
    #[arg(long, default_value_t = 2026)]
    pub seed: u64,
    /// Directory of levels whose larger kitchens are also timed.
    #[arg(long, default_value = "levels")]
    pub levels: PathBuf,
}

fn time_solve(level: &cobot::Level) -> (f64, u32, usize) {
    let started = Instant::now();
    let solver = Solver::new(level);
    let (plan, expanded) = solver.search(&JointState::start(level));
    (started.elapsed().as_secs_f64() * 1e3, plan.cost(), expanded)
}

pub fn run(args: Args) -> CliResult {
    let (w, h) = args.size;
    let set = problem_set(w, h, args.items.0..=args.items.1, args.per_n, args.seed).map_err(|e| CliError::Input(e.message))?;
    println!("exact joint optimum T*, random {w}x{h} levels, {} per n, seed {}, one thread", args.per_n, args.seed);
    println!("{:>3} {:>6} {:>11} {:>11} {:>11} {:>8} {:>10}", "n", "levels", "median ms", "p99 ms", "max ms", "mean T*", "expanded");
    for n in args.items.0..=args.items.1 {
        let mut times = Vec::new();
        let (mut t_sum, mut e_sum) = (0u64, 0usize);
        for level in set.iter().filter(|p| p.n == n).map(|p| &p.level) {
            let (ms, t, e) = time_solve(level);
            times.push(ms);
            t_sum += t as u64;
            e_sum += e;
        }
        times.sort_by(f64::total_cmp);
        let k = times.len() as f64;
        println!(
            "{n:>3} {:>6} {:>11.3} {:>11.3} {:>11.3} {:>8.1} {:>10.0}",
            times.len(),
            percentile(&times, 50.0),
            percentile(&times, 99.0),
            times[times.len() - 1],
            t_sum as f64 / k,
            e_sum as f64 / k
        );
    }
    if let Ok(entries) = load_dir(&args.levels) {
        let large: Vec<_> = entries.into_iter().filter_map(|(p, l)| l.ok().map(|l| (p, l))).filter(|(_, l)| l.cells() > 25).collect();
        if !large.is_empty() {
            println!();
            println!("{:<30} {:>5} {:>5} {:>9} {:>4} {:>9}", "level", "size", "items", "ms", "T*", "expanded");
            for (path, level) in large {
                let (ms, t, e) = time_solve(&level);
                let file = path.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned());
                let file = cobot::printable::printable(&file);
                println!("{file:<30} {:>5} {:>5} {ms:>9.3} {t:>4} {e:>9}", format!("{}x{}", level.width, level.height), level.n_items());
            }
        }
    }
    Ok(())
}
