//! `cobot bench`: the thesis's chapter 6 measured again: tables 6.1 and 6.2
//! with our figures beside the thesis's, or every model with every human
//! (`--matrix`).

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use cobot::ai::{ModelKind, ModelParams};
use cobot::bench::{
    Comparison, LevelFigures, Pairing, Problem, Row, THESIS_COLUMNS, aggregate, compare, matrix_pairings, problem_set,
    problems_from_levels, run_level, style_set, thesis_figures, thesis_pairings,
};
use cobot::generate::SetStyle;
use cobot::human::{HumanConflict, HumanParams};
use cobot::level::load_dir;
use cobot::solver::Solver;

use super::args::{BudgetArgs, parse_range, parse_size};
use super::bench_raw::{Pass, Played, Shard};
use super::bench_reading::{comparison_csv, comparison_table, fluency_table};
use super::text::render;
use super::{CliError, CliResult};

/// Benchmark the AI models the way thesis chapter 6 does, on its problem
/// set: random 5x5 levels with n = 2..8 items, `--per-n` levels per n.
///
/// The default report is tables 6.1 (C = T*/T, and C_bsr = t_ideal/T where
/// t_ideal is the `joint` model's episode with the same human) and 6.2 (the
/// AI's decision time per episode, and per decision), with the thesis's
/// figures beside ours. `--matrix` plays every AI model with every
/// simulated human. Levels run in parallel; every figure but the times is
/// the same for any number of threads. A level whose T* is past the solve
/// budget (`--solve-timeout`, `--solve-memory`, per level) is skipped with
/// one line on stderr that names it and its bounds; the others are played.
///
/// Example: cobot bench --matrix --format md
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Random levels per item count (1 to 100000).
    #[arg(long, default_value_t = 50, value_parser = super::args::count(100_000))]
    pub per_n: usize,
    /// Seed of the problem set (and of each episode's random choices).
    #[arg(long, default_value_t = 2026)]
    pub seed: u64,
    /// Item counts, as A..B (inclusive).
    #[arg(long, default_value = "2..8", value_parser = parse_range)]
    pub items: (usize, usize),
    /// Grid size of the random levels, as WxH (default 5x5; the congested
    /// styles draw theirs from each level's seed, 7x4 to 9x5).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u8, u8)>,
    /// Benchmark a seeded set of this kind of kitchen: open (the thesis's
    /// set), corridor, doorway, pantry, or mixed (the three congested ones
    /// in turn); `--per-n`, `--items`, `--seed` as for the thesis's set.
    #[arg(long, value_enum, conflicts_with = "levels")]
    pub style: Option<SetStyle>,
    /// Benchmark the levels of this directory instead (n = each level's
    /// item count), e.g. `levels`.
    #[arg(long)]
    pub levels: Option<PathBuf>,
    #[command(flatten)]
    pub collisions: super::CollisionsArg,
    /// Every AI model with every simulated human, per n and overall.
    #[arg(long)]
    pub matrix: bool,
    /// Only these AI models in the matrix (comma-separated; implies --matrix).
    #[arg(long, value_enum, value_delimiter = ',', value_name = "MODELS")]
    pub models: Vec<cobot::ai::ModelKind>,
    /// This one AI model with every simulated human (or `--human`,
    /// `--humans`), or `exec:CMD`: an outside program in the robot's seat
    /// (`assets/AGENTS.md`; implies --matrix).
    #[arg(long, value_parser = super::seats::ModelChoice::parse, conflicts_with_all = ["models", "compare"], value_name = "MODEL")]
    pub model: Option<super::seats::ModelChoice>,
    /// Only these simulated humans in the matrix (comma-separated; implies --matrix).
    #[arg(long, value_enum, value_delimiter = ',', value_name = "HUMANS")]
    pub humans: Vec<cobot::human::HumanKind>,
    /// Every AI model with this one simulated human, `profile:FILE`: the
    /// human fitted from people's play by `cobot fit`, or `exec:CMD`: an
    /// outside program in the human's seat (`assets/AGENTS.md`; implies
    /// --matrix).
    #[arg(long, value_parser = super::beyond::HumanChoice::parse, conflicts_with = "humans", value_name = "HUMAN")]
    pub human: Option<super::beyond::HumanChoice>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Worker threads, 1 to 256 (default: one per core).
    #[arg(long, value_parser = super::args::count(256))]
    pub threads: Option<usize>,
    /// Rationality β of the `boltzmann` human (and of the models that
    /// model one).
    #[arg(long, allow_hyphen_values = true, default_value_t = 2.0, value_parser = super::args::parse_beta)]
    pub beta: f64,
    /// After the tables, draw mean C per AI model for each human as text
    /// bars.
    #[arg(long)]
    pub plot: bool,
    /// What the planning simulated humans do when the robot is in their
    /// way (default: `yield` with `--matrix`, else `push`, as in the thesis).
    #[arg(long, value_enum)]
    pub human_conflict: Option<HumanConflict>,
    #[command(flatten)]
    pub deadline: super::args::DeadlineArg,
    #[command(flatten)]
    pub clock: super::args::ClockArg,
    /// Instead of the tables, each model's decision times per level and
    /// over all: median, p99, maximum, and the decisions past the deadline
    /// (and for `mcts`, past its budget + 1 ms)
    #[arg(long)]
    pub times: bool,
    /// Compare two AI models paired by level, with every human (or
    /// `--humans`): the mean difference of C with its 95% interval
    /// (Student's t), the paired t-test's p, and p adjusted by
    /// Holm–Bonferroni over the humans compared (implies --matrix with
    /// these two models).
    #[arg(long, value_enum, value_delimiter = ',', value_name = "A,B", num_args = 1)]
    pub compare: Vec<cobot::ai::ModelKind>,
    /// The targets of issue 24: every adaptive model with every human of
    /// the frozen tuning and held-out parts (src/targets.rs,
    /// assets/TUNING.md) on their levels, each pairing's success, collision
    /// rate and mean C checked against the targets. Run it from the
    /// repository root (it reads `assets/`).
    #[arg(long, conflicts_with_all = ["matrix", "models", "humans", "human", "compare", "times", "levels", "style"])]
    pub targets: bool,
    /// `--targets`: only this part (default: both).
    #[arg(long, value_enum, requires = "targets")]
    pub part: Option<cobot::targets::Part>,
    /// `--targets`: the baseline's figures (a `--targets --format csv`
    /// output), for the mean-C target [default: assets/targets-baseline.csv].
    #[arg(long, value_name = "FILE", requires = "targets")]
    pub baseline: Option<PathBuf>,
    #[command(flatten)]
    pub agents: super::seats::AgentArgs,
    #[command(flatten)]
    pub beyond: super::beyond::BeyondArgs,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Episodes per level of each pairing with a stochastic human (one
    /// that draws on its seed: boltzmann, random, fickle, hesitant,
    /// greedy-unstuck, lingering, profile), each with its own seed
    /// (1 to 1000). A level's C is the mean of its episodes, and the means,
    /// intervals and paired tests are over levels: the episodes are nested
    /// in them. Deterministic humans play once per level. [default: 5;
    /// with --targets 2, the episodes the targets' baseline was measured with]
    #[arg(long, value_parser = super::args::count(1000), value_name = "K")]
    pub episodes_per_level: Option<usize>,
    /// Play only shard I of N (1-based): the levels at positions I, I + N,
    /// I + 2N, ... of the problem set, the same on every machine. Give each
    /// shard `--raw FILE`, then print the tables with `--merge`
    /// (assets/CLUSTER.md).
    #[arg(long, value_parser = super::bench_raw::Shard::parse, value_name = "I/N")]
    pub shard: Option<super::bench_raw::Shard>,
    /// Also write every episode played as one CSV row to FILE: everything
    /// the tables need, with this run's settings and version. Refuses an
    /// existing FILE unless --force.
    #[arg(long, value_name = "FILE")]
    pub raw: Option<PathBuf>,
    /// With --raw: replace FILE if it exists.
    #[arg(long, requires = "raw")]
    pub force: bool,
    /// Play nothing: print the tables of these raw files (the --raw of each
    /// shard of one run), exactly as the unsharded run prints them. The
    /// settings come from the files (only --format, --plot, --times apply);
    /// files from different settings or versions, or a shard missing or
    /// given twice, are refused.
    #[arg(long, value_name = "FILE", num_args = 1.., conflicts_with_all = ["raw", "shard"])]
    pub merge: Vec<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    Csv,
    Json,
    Md,
}

#[derive(Serialize)]
struct ThesisValue {
    n: usize,
    ai: cobot::ai::ModelKind,
    human: cobot::human::HumanKind,
    column: &'static str,
    c: f64,
    t_s: f64,
}

#[derive(Serialize)]
struct BenchJson<'a> {
    levels: usize,
    seed: u64,
    /// `--style`, when the set is one.
    #[serde(skip_serializing_if = "Option::is_none")]
    style: Option<SetStyle>,
    threads: usize,
    wall_s: f64,
    rows: &'a [Row],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    thesis: Vec<ThesisValue>,
}

fn find(rows: &[Row], n: Option<usize>, p: Pairing) -> Option<&Row> {
    rows.iter().find(|r| r.n == n && (r.ai, r.human) == p)
}

/// The thesis's two tables with our figures beside its own.
fn thesis_tables(rows: &[Row], md: bool) -> String {
    let mut ns: Vec<Option<usize>> = rows.iter().map(|r| r.n).collect();
    ns.dedup();
    let names: Vec<String> = THESIS_COLUMNS.iter().map(|c| c.2.to_string()).collect();
    let header = |first: &str| -> Vec<String> { std::iter::once(first.to_string()).chain(names.iter().cloned()).collect() };
    let label = |n: Option<usize>| n.map_or_else(|| "all".to_string(), |n| format!("n={n}"));
    let thesis = |col: usize, n: Option<usize>| n.and_then(|n| thesis_figures(col, n));
    let mut c_rows = Vec::new();
    let mut t_rows = Vec::new();
    for &n in &ns {
        let mut c_row = vec![label(n)];
        let mut t_row = vec![label(n)];
        for (col, &(ai, human, _)) in THESIS_COLUMNS.iter().enumerate() {
            let Some(r) = find(rows, n, (ai, human)) else {
                c_row.push("-".into());
                t_row.push("-".into());
                continue;
            };
            let th = thesis(col, n);
            c_row.push(format!(
                "{:.2}±{:.2} {:.2} ({})",
                r.mean_c,
                r.ci95_c,
                r.median_c_bsr,
                th.map_or_else(|| "-".to_string(), |(c, _)| format!("{c:.2}"))
            ));
            t_row.push(format!(
                "{:.2} ms ({}) {:.0}/{:.0} µs",
                r.episode_ai_ms,
                th.map_or_else(|| "-".to_string(), |(_, t)| format!("{t:.2} s")),
                r.decision_p50_us,
                r.decision_p99_us
            ));
        }
        c_rows.push(c_row);
        t_rows.push(t_row);
    }
    let mut success = vec!["success".to_string()];
    for &(ai, human, _) in &THESIS_COLUMNS {
        success.push(find(rows, None, (ai, human)).map_or_else(|| "-".into(), |r| success_label(r.success_rate)));
    }
    c_rows.push(success);
    let pairing_row: Vec<String> = std::iter::once("ai+human".to_string())
        .chain(THESIS_COLUMNS.iter().map(|(a, h, _)| format!("{}+{}", a.name(), h.name())))
        .collect();
    c_rows.insert(0, pairing_row);
    let mut out = String::new();
    out += "Table 6.1: collaboration. Each cell: C = T*/T (mean ± 95% CI), C_bsr = t_ideal/T (median), (the thesis's C)\n\n";
    out += &render(&header("n"), &c_rows, md);
    out += "\nTable 6.2: AI decision time. Each cell: t per episode (the thesis's t), per-decision median/p99\n\n";
    out += &render(&header("n"), &t_rows, md);
    out
}

/// A success rate: 100% only when every episode finished (99.7% is not
/// rounded up).
pub(super) fn success_label(rate: f64) -> String {
    if rate >= 1.0 { "100%".to_string() } else { format!("{:.1}%", (1000.0 * rate).floor() / 10.0) }
}

/// Every pairing as one row, overall first, then per n.
fn matrix_table(rows: &[Row], md: bool) -> String {
    let header: Vec<String> = [
        "n",
        "ai",
        "human",
        "levels",
        "C",
        "±95%",
        "C_bsr",
        "success",
        "steps",
        "p50 µs",
        "p99 µs",
        "AI ms/episode",
        "collide",
        "standoffs",
    ]
    .map(String::from)
    .to_vec();
    let ordered = rows.iter().filter(|r| r.n.is_none()).chain(rows.iter().filter(|r| r.n.is_some()));
    let cells: Vec<Vec<String>> = ordered
        .map(|r| {
            vec![
                r.n_label(),
                r.ai.name().into(),
                r.human.name().into(),
                r.levels.to_string(),
                format!("{:.3}", r.mean_c),
                format!("{:.3}", r.ci95_c),
                format!("{:.3}", r.mean_c_bsr),
                success_label(r.success_rate),
                format!("{:.1}", r.mean_steps),
                format!("{:.1}", r.decision_p50_us),
                format!("{:.1}", r.decision_p99_us),
                format!("{:.3}", r.episode_ai_ms),
                format!("{:.1}%", 100.0 * r.collision_rate),
                format!("{:.2}", r.standoffs),
            ]
        })
        .collect();
    render(&header, &cells, md)
}

fn problems(args: &Args, pool: &rayon::ThreadPool) -> Result<(Vec<Solved>, String), CliError> {
    if let Some(dir) = &args.levels {
        let entries = load_dir(dir).map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
        let (mut levels, mut files) = (Vec::new(), Vec::new());
        for (path, level) in entries {
            levels.push(args.collisions.apply(level?)?);
            files.push(path);
        }
        if levels.is_empty() {
            return Err(CliError::Input(format!("{}: no *.toml level files", dir.display())));
        }
        let (set, files) = shard_of(args.shard, problems_from_levels(levels, args.seed), files)?;
        let (set, skipped) = within_budget(pool, set, &files, &args.budget, true)?;
        let what = format!("{} levels of {}{}{}", set.len(), dir.display(), shard_note(args.shard), skipped_note(skipped, &args.budget));
        return Ok((set, what));
    }
    let (a, b) = args.items;
    let (mut set, kind) = match args.style {
        Some(style) => style_problems(style, args)?,
        None => {
            let (w, h) = args.size.unwrap_or((5, 5));
            (problem_set(w, h, a..=b, args.per_n, args.seed).map_err(|e| CliError::Input(e.message))?, format!("random {w}x{h} levels"))
        }
    };
    for p in &mut set {
        p.level = args.collisions.apply(p.level.clone())?;
    }
    let names: Vec<PathBuf> = set.iter().map(|p| PathBuf::from(format!("level {} (n={}, seed {})", p.level.name, p.n, p.seed))).collect();
    let (set, names) = shard_of(args.shard, set, names)?;
    let total = set.len();
    let (set, skipped) = within_budget(pool, set, &names, &args.budget, false)?;
    let what = format!(
        "{} {kind} (n = {a}..{b}, {} per n, seed {}){}{}",
        total - skipped,
        args.per_n,
        args.seed,
        shard_note(args.shard),
        skipped_note(skipped, &args.budget)
    );
    Ok((set, what))
}

/// `--shard I/N`'s levels of the set (with their names), or all of them.
fn shard_of(shard: Option<Shard>, set: Vec<Problem>, names: Vec<PathBuf>) -> Result<(Vec<Problem>, Vec<PathBuf>), CliError> {
    let Some(shard) = shard else { return Ok((set, names)) };
    if shard.index > set.len() {
        return Err(CliError::Input(format!(
            "--shard {shard}: the problem set has only {} levels, so shard {} has none",
            set.len(),
            shard.index
        )));
    }
    Ok(set.into_iter().zip(names).filter(|(p, _)| shard.takes(p.index)).unzip())
}

fn shard_note(shard: Option<Shard>) -> String {
    shard.map_or_else(String::new, |s| format!(", shard {s}"))
}

/// A problem and its T\*, solved once (within the budget) for every
/// episode played on it.
type Solved = (Problem, u32);

/// The problems whose T* fits the solve budget, solved in the pool. Each
/// other one is skipped with one line on stderr naming it and its bounds:
/// one hard level does not end a bench over a directory. With
/// `refuse_short`, a level whose `max_steps` is below T* is refused, as in
/// `sim`: on such a level every episode fails, and C would mean nothing.
fn within_budget(
    pool: &rayon::ThreadPool,
    set: Vec<Problem>,
    names: &[PathBuf],
    budget: &BudgetArgs,
    refuse_short: bool,
) -> Result<(Vec<Solved>, usize), CliError> {
    let optima: Vec<Result<u32, String>> = pool.install(|| set.par_iter().map(|p| budget.exact(&Solver::new(&p.level))).collect());
    let (mut kept, mut skipped) = (Vec::new(), 0);
    for ((problem, optimum), name) in set.into_iter().zip(optima).zip(names) {
        let t_star = match optimum {
            Ok(t) => t,
            Err(why) => {
                skipped += 1;
                eprintln!("cobot bench: skipped {}", cobot::printable::printable(&format!("{}: {why}", name.display())));
                continue;
            }
        };
        if let Some(why) = problem.level.too_few_steps(t_star).filter(|_| refuse_short) {
            return Err(CliError::Input(format!("{}: {why}", name.display())));
        }
        kept.push((problem, t_star));
    }
    Ok((kept, skipped))
}

/// The summary's note of the levels skipped past the solve budget.
fn skipped_note(skipped: usize, budget: &BudgetArgs) -> String {
    if skipped == 0 { String::new() } else { format!(" ({skipped} skipped: T* past the solve budget, {})", budget.describe()) }
}

/// `--style`: the seeded set and what to call it.
fn style_problems(style: SetStyle, args: &Args) -> Result<(Vec<Problem>, String), CliError> {
    let (a, b) = args.items;
    let set = style_set(style, args.size, a..=b, args.per_n, args.seed).map_err(|e| CliError::Input(e.message))?;
    let size = match (style, args.size) {
        (SetStyle::Open, None) => "5x5 ".to_string(),
        (_, None) => String::new(),
        (_, Some((w, h))) => format!("{w}x{h} "),
    };
    let name = clap::ValueEnum::to_possible_value(&style).expect("no skipped values");
    Ok((set, format!("{size}{} kitchens", name.get_name())))
}

/// The pool that plays the levels: `--threads` of them, or one per core.
pub(super) fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, CliError> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            return Err(CliError::Input("--threads must be at least 1".into()));
        }
        pool = pool.num_threads(t);
    }
    pool.build().map_err(|e| CliError::Other(e.to_string()))
}

/// The thesis's figures, for the JSON beside ours.
fn thesis_values() -> Vec<ThesisValue> {
    let mut v = Vec::new();
    for (col, &(ai, human, column)) in THESIS_COLUMNS.iter().enumerate() {
        for n in 2..=8 {
            if let Some((c, t_s)) = thesis_figures(col, n) {
                v.push(ThesisValue { n, ai, human, column, c, t_s });
            }
        }
    }
    v
}

/// The figures of every level, each level's decision work, and the wall
/// time in seconds.
type Playing = (Vec<LevelFigures>, Vec<Vec<u64>>, f64);

/// Plays every pairing on every problem in the pool (with a progress bar on
/// a terminal): the figures and the wall time in seconds.
fn play_levels(
    pool: &rayon::ThreadPool,
    problems: &[Solved],
    pairings: &[Pairing],
    per_level: usize,
    params: (&ModelParams, &HumanParams),
    timer: super::args::DecisionTimer,
) -> Result<Playing, CliError> {
    let bar = if std::io::stderr().is_terminal() { ProgressBar::new(problems.len() as u64) } else { ProgressBar::hidden() };
    bar.set_style(ProgressStyle::with_template("{spinner} {bar:40} {pos}/{len} levels  {elapsed} (eta {eta})").expect("valid template"));
    let started = Instant::now();
    let played: Result<Vec<_>, _> = pool.install(|| {
        problems
            .par_iter()
            .map(|(p, t_star)| {
                let mut work = Vec::new();
                let f = run_level(p, *t_star, pairings, per_level, params, &mut super::bench_times::with_work(timer, &mut work));
                bar.inc(1);
                f.map(|f| (f, work))
            })
            .collect()
    });
    bar.finish_and_clear();
    let (figures, work) = played.map_err(super::seats::agent_error)?.into_iter().unzip();
    Ok((figures, work, started.elapsed().as_secs_f64()))
}

/// The problems again under `collisions = "none"`, for the second set of
/// thesis tables that plain `cobot bench` prints, with T\* solved again
/// under that rule (within the budget).
fn under_no_collisions(pool: &rayon::ThreadPool, problems: &[Solved], budget: &BudgetArgs) -> Result<Vec<Solved>, CliError> {
    let rule = super::CollisionsArg { collisions: Some(cobot::world::Collisions::None) };
    let set: Vec<Problem> =
        problems.iter().map(|(p, _)| Ok(Problem { level: rule.apply(p.level.clone())?, ..p.clone() })).collect::<Result<_, CliError>>()?;
    let names: Vec<PathBuf> = set.iter().map(|p| PathBuf::from(format!("level {} under collisions = \"none\"", p.level.name))).collect();
    Ok(within_budget(pool, set, &names, budget, false)?.0)
}

/// `--compare A,B`: the paired comparison in the format asked for.
fn print_comparison(args: &Args, cs: &[Comparison], rows: &[Row], wall_s: f64) -> CliResult {
    match args.format {
        Format::Csv => print!("{}", comparison_csv(cs)),
        Format::Json => {
            let out = serde_json::json!({ "seed": args.seed, "wall_s": wall_s, "compare": cs, "rows": rows });
            println!("{out}");
        }
        Format::Table | Format::Md => {
            let md = args.format == Format::Md;
            println!("cobot bench --compare: {} levels; {wall_s:.1} s\n", cs.first().map_or(0, |c| c.test.diff.n));
            print!("{}", comparison_table(cs, md));
        }
    }
    Ok(())
}

/// The matrix's pairings that `--models` and `--humans` keep, or every kept
/// model with `--human`'s one (a `profile` human is in no matrix: it needs
/// its file).
fn wanted_pairings(args: &Args, models: &[cobot::ai::ModelKind]) -> Vec<Pairing> {
    let model = |a: &cobot::ai::ModelKind| models.is_empty() || models.contains(a);
    if let Some(m) = &args.model {
        let humans = match &args.human {
            Some(h) => vec![h.kind],
            None => cobot::human::HumanKind::ALL.iter().copied().filter(|h| args.humans.is_empty() || args.humans.contains(h)).collect(),
        };
        return humans.into_iter().map(|h| (m.kind, h)).collect();
    }
    if let Some(h) = &args.human {
        return cobot::ai::ModelKind::ALL.iter().filter(|a| model(a)).map(|&a| (a, h.kind)).collect();
    }
    matrix_pairings().into_iter().filter(|(a, h)| model(a) && (args.humans.is_empty() || args.humans.contains(h))).collect()
}

/// The models' and humans' parameters of a run, and the clock that times
/// the decisions (`matrix`: the matrix, else the thesis tables).
pub(super) fn params(args: &Args, matrix: bool) -> Result<(ModelParams, HumanParams, super::args::DecisionTimer), CliError> {
    // The thesis tables play the thesis's models as it specifies them.
    let mut model_params = ModelParams { beta: args.beta, resolve_conflicts: matrix, ..ModelParams::default() };
    let conflict = args.human_conflict.unwrap_or(if matrix { HumanConflict::Yield } else { HumanConflict::Push });
    let mut human_params = HumanParams { beta: args.beta, conflict, ..HumanParams::default() };
    args.beyond.apply(&mut model_params, &mut human_params)?;
    if let Some(h) = &args.human {
        h.apply(&mut human_params)?;
    }
    args.deadline.apply(&mut model_params);
    let timer = args.clock.apply(&mut model_params);
    let (model_agent, human_agent) =
        (args.model.as_ref().and_then(|m| m.agent.as_ref()), args.human.as_ref().and_then(|h| h.agent.as_ref()));
    args.agents.apply_headless(model_agent, human_agent, &mut model_params, &mut human_params);
    if !matrix {
        // The thesis's models as written: joint's exact plan, never a
        // fallback on the wall clock, so the tables do not depend on the
        // machine's load (mcts's own --budget-ms still holds).
        model_params.deadline_ms = f64::INFINITY;
    }
    Ok((model_params, human_params, timer))
}

/// What a run plays, from its settings: the pairings, whether it is the
/// matrix, the two models of `--compare`, and the parameters.
pub struct Plan {
    pub matrix: bool,
    pub compare: Option<(ModelKind, ModelKind)>,
    pub pairings: Vec<Pairing>,
    pub model_params: ModelParams,
    pub human_params: HumanParams,
    pub timer: super::args::DecisionTimer,
    /// The thesis's tables again under `collisions = "none"` (plain `bench`
    /// without `--collisions`).
    pub second_rule: bool,
}

impl Plan {
    pub fn of(args: &Args) -> Result<Plan, CliError> {
        if !args.compare.is_empty() && (args.compare.len() != 2 || args.compare[0] == args.compare[1]) {
            return Err(CliError::Input("--compare takes two different models, as A,B (e.g. goal,replan)".into()));
        }
        let matrix = args.matrix
            || !args.models.is_empty()
            || !args.humans.is_empty()
            || !args.compare.is_empty()
            || args.human.is_some()
            || args.model.is_some();
        let models = if args.models.is_empty() { args.compare.clone() } else { args.models.clone() };
        let pairings = if matrix { wanted_pairings(args, &models) } else { thesis_pairings() };
        let (model_params, human_params, timer) = params(args, matrix)?;
        let compare = if let [a, b] = args.compare[..] { Some((a, b)) } else { None };
        let second_rule = !matrix && args.collisions.collisions.is_none();
        Ok(Plan { matrix, compare, pairings, model_params, human_params, timer, second_rule })
    }
}

pub fn run(args: Args) -> CliResult {
    if args.targets {
        return super::bench_targets::run(&args);
    }
    if !args.merge.is_empty() {
        return super::bench_raw::merge(args);
    }
    let plan = Plan::of(&args)?;
    if let Some(raw) = &args.raw {
        super::bench_raw::refuse_existing(raw, args.force)?;
    }
    let pool = thread_pool(args.threads)?;
    let (problems, what) = problems(&args, &pool)?;
    if problems.is_empty() {
        return Err(CliError::Input(format!("no levels to benchmark: {what}")));
    }
    let threads = pool.current_num_threads();
    let params = (&plan.model_params, &plan.human_params);
    let play = |problems: &[Solved]| play_levels(&pool, problems, &plan.pairings, args.episodes_per_level.unwrap_or(5), params, plan.timer);
    let (figures, work, wall_s) = play(&problems)?;
    // The second rule's tables are printed in the table formats only, and
    // kept in the raw file for a merge that prints them.
    let text = matches!(args.format, Format::Table | Format::Md) && plan.compare.is_none() && !args.times;
    let none = if plan.second_rule && (text || args.raw.is_some()) {
        let none = under_no_collisions(&pool, &problems, &args.budget)?;
        let (figures, work, _) = play(&none)?;
        Some(Pass::of(&none, (figures, work)))
    } else {
        None
    };
    let played = Played { main: Pass::of(&problems, (figures, work)), none, wall_s, threads };
    if let Some(raw) = &args.raw {
        super::bench_raw::write(raw, &args, &played)?;
    }
    let summary = format!(
        "cobot bench: {what}; {} pairings; {} humans; {threads} threads; {wall_s:.1} s{}",
        plan.pairings.len(),
        plan.human_params.conflict.name(),
        args.clock.describe()
    );
    report(&args, &plan, &played, &summary)
}

/// Prints what `args` asks for of the episodes `played` (a run's own, or a
/// merge's), after `summary`.
pub fn report(args: &Args, plan: &Plan, played: &Played, summary: &str) -> CliResult {
    let main = &played.main;
    let rows = aggregate(&main.figures, &plan.pairings);
    if let Some((a, b)) = plan.compare {
        let humans: Vec<_> = plan.pairings.iter().filter(|p| p.0 == a).map(|p| p.1).collect();
        return print_comparison(args, &compare(&main.figures, a, b, &humans), &rows, played.wall_s);
    }
    if args.times {
        let names: Vec<&str> = main.levels.iter().map(|l| l.name.as_str()).collect();
        super::bench_times::print(&names, (&main.figures, &main.work), &plan.model_params, args.format, summary);
        return Ok(());
    }
    match args.format {
        Format::Csv => {
            println!("{}", Row::CSV_HEADER);
            for r in &rows {
                println!("{}", r.to_csv());
            }
            eprintln!("{summary}");
        }
        Format::Json => {
            let thesis = if plan.matrix { Vec::new() } else { thesis_values() };
            let (levels, threads, wall_s) = (main.figures.len(), played.threads, played.wall_s);
            let out = BenchJson { levels, seed: args.seed, style: args.style, threads, wall_s, rows: &rows, thesis };
            println!("{}", serde_json::to_string(&out).expect("serializes"));
        }
        Format::Table | Format::Md => {
            let md = args.format == Format::Md;
            println!("{summary}\n");
            if plan.matrix {
                print!("{}", matrix_table(&rows, md));
            } else {
                print!("{}", thesis_tables(&rows, md));
            }
            println!();
            print!("{}", fluency_table(&rows, md));
            if let Some(none) = &played.none {
                let rows = aggregate(&none.figures, &plan.pairings);
                println!(
                    "\nThe same levels and models in the thesis's world (collisions = \"none\": the cooks may share a cell and pass through each other)\n"
                );
                print!("{}", thesis_tables(&rows, md));
                println!();
                print!("{}", fluency_table(&rows, md));
            }
            if args.plot {
                println!();
                print!("{}", super::plot::plot(&rows));
            }
        }
    }
    Ok(())
}
