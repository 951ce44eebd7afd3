//! `cobot bench --shard I/N --raw FILE` and `cobot bench --merge FILE...`:
//! a benchmark cut into shards for a cluster (assets/CLUSTER.md), each
//! shard's episodes written one CSV row each, and the tables of the whole
//! printed from the rows, exactly as the unsharded run prints them.
//!
//! Every row carries the run's settings (its command line) and the version
//! of cobot that played it: a merge re-reads the settings with this
//! binary, so the pairings, parameters and tables are the unsharded run's,
//! and refuses files whose settings or version differ.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use cobot::ai::ModelKind;
use cobot::bench::{EpisodeFigures, LevelFigures, episode_seed};
use cobot::human::HumanKind;
use cobot::metrics::{Collisions, Measures, Ratio};

use super::bench::{Args, Format, Plan, report};
use super::{CliError, CliResult};

/// `--shard I/N`: shard `index` (1-based) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub fn parse(s: &str) -> Result<Shard, String> {
        let usage = "expected I/N with 1 <= I <= N, e.g. 2/8 (shard 2 of 8)";
        let (i, n) = s.split_once('/').ok_or_else(|| format!("'{s}': {usage}"))?;
        let num = |x: &str| x.trim().parse::<usize>().map_err(|_| format!("'{s}': '{x}' is not a number; {usage}"));
        let (index, count) = (num(i)?, num(n)?);
        if count == 0 {
            return Err(format!("'{s}': there is no shard of 0 shards; {usage}"));
        }
        if index == 0 {
            return Err(format!("'{s}': shards are numbered from 1; {usage}"));
        }
        if index > count {
            return Err(format!("'{s}': shard {index} of {count} does not exist; {usage}"));
        }
        Ok(Shard { index, count })
    }

    /// Whether this shard plays the level at `position` (0-based) of the
    /// problem set: every N-th, starting at the I-th.
    pub fn takes(self, position: usize) -> bool {
        position % self.count == self.index - 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A level played: its place in the problem set, name and seed.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelPlayed {
    pub index: usize,
    pub name: String,
    pub seed: u64,
}

/// The episodes of one rule over the levels, in the order of the set, and
/// the processor time of each timed decision of each level.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pass {
    pub levels: Vec<LevelPlayed>,
    pub figures: Vec<LevelFigures>,
    pub work: Vec<Vec<u64>>,
}

/// Everything the tables read: the levels' episodes under the set's rule,
/// under `collisions = "none"` for plain `bench`'s second tables, and the
/// wall time and threads that played them.
#[derive(Clone, Debug, PartialEq)]
pub struct Played {
    pub main: Pass,
    pub none: Option<Pass>,
    pub wall_s: f64,
    pub threads: usize,
}

type Solved = (cobot::bench::Problem, u32);

impl Pass {
    pub fn of(problems: &[Solved], (figures, work): (Vec<LevelFigures>, Vec<Vec<u64>>)) -> Pass {
        let levels = problems.iter().map(|(p, _)| LevelPlayed { index: p.index, name: p.level.name.clone(), seed: p.seed }).collect();
        Pass { levels, figures, work }
    }
}

/// The pass of a row: the set as given, or again under `collisions = "none"`.
const MAIN: &str = "set";
const NONE: &str = "collisions-none";

/// One episode as `--raw` writes it. Fluency shares are kept as their
/// numerator and denominator, so that merged rows pool exactly as the
/// unsharded run pools them; floats are written in their shortest exact
/// form, so a merge computes bit for bit the same figures.
#[derive(Debug, Serialize, Deserialize)]
struct RawRow {
    version: String,
    /// The command line after `bench`, as a JSON array of strings.
    settings: String,
    shard: String,
    pass: String,
    level: usize,
    level_name: String,
    level_seed: u64,
    n: usize,
    t_star: u32,
    ai: ModelKind,
    human: HumanKind,
    episode: usize,
    episode_seed: u64,
    steps: usize,
    success: bool,
    c: f64,
    c_bsr: f64,
    collision_steps: usize,
    standoffs: usize,
    measured_steps: usize,
    h_idle_num: f64,
    h_idle_den: f64,
    r_idle_num: f64,
    r_idle_den: f64,
    c_act_num: f64,
    c_act_den: f64,
    action_accuracy_num: f64,
    action_accuracy_den: f64,
    goal_accuracy_num: f64,
    goal_accuracy_den: f64,
    belief_on_actual_num: f64,
    belief_on_actual_den: f64,
    /// The model's decision times (ns), space-separated.
    decide_ns: String,
    /// The deciding thread's processor time of each (ns), space-separated.
    work_ns: String,
    wall_s: f64,
    threads: usize,
}

fn join(ns: &[u64]) -> String {
    ns.iter().map(u64::to_string).collect::<Vec<_>>().join(" ")
}

fn split(s: &str) -> Result<Vec<u64>, String> {
    s.split_whitespace().map(|x| x.parse::<u64>().map_err(|_| format!("'{x}' is not a time in ns"))).collect()
}

/// The command line of this run after `bench`.
fn settings() -> String {
    let argv: Vec<String> = std::env::args_os().map(|a| a.to_string_lossy().into_owned()).collect();
    let at = argv.iter().position(|a| a == "bench").map_or(argv.len(), |i| i + 1);
    serde_json::to_string(&argv[at..]).expect("strings serialize")
}

/// `--raw FILE` may not replace a file unless `--force`: checked before
/// playing, so that a long run does not end in a refusal.
pub fn refuse_existing(path: &Path, force: bool) -> CliResult {
    if !force && std::fs::symlink_metadata(path).is_ok() {
        return Err(CliError::Input(format!("{}: exists; give --force to replace it, or another --raw FILE", path.display())));
    }
    Ok(())
}

/// Writes every episode of `played` to `path` (through a temporary file
/// beside it: a shard killed while writing leaves no half file).
pub fn write(path: &Path, args: &Args, played: &Played) -> CliResult {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let fail = |e: &dyn fmt::Display| CliError::Other(format!("{}: cannot write the raw file: {e}", path.display()));
    let tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| fail(&e))?;
    let mut out = csv::Writer::from_writer(std::io::BufWriter::new(tmp.as_file()));
    let (settings, shard) = (settings(), args.shard.unwrap_or(Shard { index: 1, count: 1 }).to_string());
    let passes = [(MAIN, Some(&played.main)), (NONE, played.none.as_ref())];
    for (name, pass) in passes.iter().filter_map(|(n, p)| p.map(|p| (*n, p))) {
        for ((level, f), work) in pass.levels.iter().zip(&pass.figures).zip(&pass.work) {
            let mut at = 0;
            for e in &f.episodes {
                let w = &work[at..(at + e.decide_ns.len()).min(work.len())];
                at += e.decide_ns.len();
                let m = &e.measures;
                let row = RawRow {
                    version: cobot::VERSION.to_string(),
                    settings: settings.clone(),
                    shard: shard.clone(),
                    pass: name.to_string(),
                    level: level.index,
                    level_name: level.name.clone(),
                    level_seed: level.seed,
                    n: f.n,
                    t_star: f.joint_optimum,
                    ai: e.ai,
                    human: e.human,
                    episode: e.episode,
                    episode_seed: episode_seed(level.seed, e.episode),
                    steps: e.steps,
                    success: e.success,
                    c: e.c,
                    c_bsr: e.c_bsr,
                    collision_steps: e.collisions.collision_steps,
                    standoffs: e.collisions.standoffs,
                    measured_steps: m.steps,
                    h_idle_num: m.h_idle.num,
                    h_idle_den: m.h_idle.den,
                    r_idle_num: m.r_idle.num,
                    r_idle_den: m.r_idle.den,
                    c_act_num: m.c_act.num,
                    c_act_den: m.c_act.den,
                    action_accuracy_num: m.action_accuracy.num,
                    action_accuracy_den: m.action_accuracy.den,
                    goal_accuracy_num: m.goal_accuracy.num,
                    goal_accuracy_den: m.goal_accuracy.den,
                    belief_on_actual_num: m.belief_on_actual.num,
                    belief_on_actual_den: m.belief_on_actual.den,
                    decide_ns: join(&e.decide_ns),
                    work_ns: join(w),
                    wall_s: played.wall_s,
                    threads: played.threads,
                };
                out.serialize(row).map_err(|e| fail(&e))?;
            }
        }
    }
    out.flush().map_err(|e| fail(&e))?;
    drop(out);
    let persisted = if args.force { tmp.persist(path).map(drop) } else { tmp.persist_noclobber(path).map(drop) };
    persisted.map_err(|e| fail(&e.error))
}

impl RawRow {
    fn episode(&self) -> Result<EpisodeFigures, String> {
        let r = |num, den| Ratio { num, den };
        let measures = Measures {
            steps: self.measured_steps,
            h_idle: r(self.h_idle_num, self.h_idle_den),
            r_idle: r(self.r_idle_num, self.r_idle_den),
            c_act: r(self.c_act_num, self.c_act_den),
            action_accuracy: r(self.action_accuracy_num, self.action_accuracy_den),
            goal_accuracy: r(self.goal_accuracy_num, self.goal_accuracy_den),
            belief_on_actual: r(self.belief_on_actual_num, self.belief_on_actual_den),
            ..Measures::default()
        };
        let collisions = Collisions { steps: self.steps, collision_steps: self.collision_steps, standoffs: self.standoffs };
        Ok(EpisodeFigures {
            ai: self.ai,
            human: self.human,
            episode: self.episode,
            steps: self.steps,
            success: self.success,
            c: self.c,
            c_bsr: self.c_bsr,
            decide_ns: split(&self.decide_ns)?,
            collisions,
            measures,
        })
    }
}

/// The settings of `argv` (a run's command line after `bench`) as this
/// binary reads them, with what only chooses the output cleared: equal for
/// every shard of one run.
fn settings_args(argv: &[String]) -> Result<Args, String> {
    #[derive(clap::Parser)]
    struct Bench {
        #[command(flatten)]
        args: Args,
    }
    let parsed = <Bench as clap::Parser>::try_parse_from(std::iter::once("bench".to_string()).chain(argv.iter().cloned()))
        .map_err(|e| e.to_string().lines().next().unwrap_or_default().to_string())?;
    Ok(parsed.args)
}

fn without_output(mut args: Args) -> Args {
    (args.format, args.plot, args.times, args.threads, args.shard, args.raw, args.force) =
        (Format::Table, false, false, None, None, None, false);
    args.merge.clear();
    args
}

fn key(args: Args) -> String {
    format!("{:?}", without_output(args))
}

/// One raw file read: its shard, settings and rows.
struct RawFile {
    path: PathBuf,
    shard: Shard,
    settings: String,
    rows: Vec<RawRow>,
}

fn read(path: &Path) -> Result<RawFile, CliError> {
    let bad = |why: String| CliError::Input(format!("{}: {why}", path.display()));
    let file = cobot::files::open_regular(path).map_err(|e| bad(e.to_string()))?;
    let mut reader = csv::Reader::from_reader(std::io::BufReader::new(file));
    let header = reader.headers().map_err(|e| bad(e.to_string()))?;
    if header.iter().take(3).collect::<Vec<_>>() != ["version", "settings", "shard"] {
        return Err(bad("not a raw file of `cobot bench --raw` (its header does not start version,settings,shard)".into()));
    }
    let mut rows: Vec<RawRow> = Vec::new();
    for row in reader.deserialize() {
        let row: RawRow = row.map_err(|e| bad(format!("not a raw file of `cobot bench --raw`: {e}")))?;
        if let Some(first) = rows.first() {
            for (what, a, b) in [
                ("version", &first.version, &row.version),
                ("settings", &first.settings, &row.settings),
                ("shard", &first.shard, &row.shard),
            ] {
                if a != b {
                    return Err(bad(format!("rows of two runs ({what} {a} and {b}): one file per shard")));
                }
            }
        }
        rows.push(row);
    }
    let first = rows.first().ok_or_else(|| bad("no episodes (not a raw file of `cobot bench --raw`?)".into()))?;
    if first.version != cobot::VERSION {
        return Err(bad(format!(
            "written by cobot {}, this is cobot {}: merge with the binary that played it (the tables are its code)",
            first.version,
            cobot::VERSION
        )));
    }
    let shard = Shard::parse(&first.shard).map_err(|e| bad(format!("shard {e}")))?;
    Ok(RawFile { path: path.to_path_buf(), shard, settings: first.settings.clone(), rows })
}

/// The files' settings, checked equal, and each shard there exactly once.
fn check(files: &[RawFile]) -> Result<Args, CliError> {
    let first = &files[0];
    let argv = |f: &RawFile| -> Result<Vec<String>, CliError> {
        serde_json::from_str(&f.settings).map_err(|e| CliError::Input(format!("{}: settings unreadable: {e}", f.path.display())))
    };
    let parse =
        |f: &RawFile| settings_args(&argv(f)?).map_err(|e| CliError::Input(format!("{}: settings {}: {e}", f.path.display(), f.settings)));
    let first_key = key(parse(first)?);
    for f in &files[1..] {
        if key(parse(f)?) != first_key {
            return Err(CliError::Input(format!(
                "{} and {} come from runs with different settings ({} and {}): merge the shards of one run",
                first.path.display(),
                f.path.display(),
                first.settings,
                f.settings
            )));
        }
    }
    let count = first.shard.count;
    let mut seen: Vec<Option<&Path>> = vec![None; count];
    for f in files {
        if f.shard.count != count {
            return Err(CliError::Input(format!(
                "{} is shard {} but {} is shard {}: the shards of one run have one N",
                f.path.display(),
                f.shard,
                first.path.display(),
                first.shard
            )));
        }
        if let Some(other) = seen[f.shard.index - 1].replace(&f.path) {
            return Err(CliError::Input(format!("shard {} twice: {} and {}", f.shard, other.display(), f.path.display())));
        }
    }
    let missing: Vec<String> = (1..=count).filter(|i| seen[i - 1].is_none()).map(|i| format!("{i}/{count}")).collect();
    if !missing.is_empty() {
        return Err(CliError::Input(format!("shard {} missing: give the raw file of every shard", missing.join(", "))));
    }
    parse(first)
}

/// The rows of one pass as levels in the order of the set.
fn pass_of(files: &[RawFile], pass: &str) -> Result<Option<Pass>, CliError> {
    let mut levels: BTreeMap<usize, (LevelPlayed, LevelFigures, Vec<u64>)> = BTreeMap::new();
    for f in files {
        for (line, row) in f.rows.iter().enumerate().filter(|(_, r)| r.pass == pass) {
            let bad = |why: String| CliError::Input(format!("{}: row {}: {why}", f.path.display(), line + 1));
            let episode = row.episode().map_err(bad)?;
            let meta = LevelPlayed { index: row.level, name: row.level_name.clone(), seed: row.level_seed };
            let entry = levels
                .entry(row.level)
                .or_insert_with(|| (meta, LevelFigures { n: row.n, joint_optimum: row.t_star, episodes: Vec::new() }, Vec::new()));
            if entry.1.episodes.iter().any(|e| (e.ai, e.human, e.episode) == (episode.ai, episode.human, episode.episode)) {
                return Err(bad(format!("level {} ({}) has this episode twice", row.level, row.level_name)));
            }
            entry.2.extend(split(&row.work_ns).map_err(bad)?);
            entry.1.episodes.push(episode);
        }
    }
    if levels.is_empty() {
        return Ok(None);
    }
    let mut out = Pass::default();
    for (_, (meta, figures, work)) in levels {
        out.levels.push(meta);
        out.figures.push(figures);
        out.work.push(work);
    }
    Ok(Some(out))
}

/// `--merge FILE...`: the tables of the shards' raw files.
pub fn merge(args: Args) -> CliResult {
    let (format, plot, times, paths) = (args.format, args.plot, args.times, args.merge.clone());
    if key(args) != key(settings_args(&[]).expect("no arguments parse")) {
        return Err(CliError::Input(
            "--merge takes the settings from the raw files: give it only --format, --plot or --times (and the files)".into(),
        ));
    }
    let files: Vec<RawFile> = paths.iter().map(|p| read(p)).collect::<Result<_, _>>()?;
    let mut settings = check(&files)?;
    (settings.format, settings.plot, settings.times) = (format, plot, times);
    let plan = Plan::of(&settings)?;
    let main = pass_of(&files, MAIN)?.ok_or_else(|| CliError::Input("the raw files hold no episodes".into()))?;
    let none = pass_of(&files, NONE)?.filter(|_| plan.second_rule);
    let (wall_s, threads) = files.iter().fold((0.0, 0), |(w, t), f| (w + f.rows[0].wall_s, t + f.rows[0].threads));
    let summary = format!(
        "cobot bench --merge: {} levels from {} shards; {} pairings; {} humans; {threads} threads in all; {wall_s:.1} s summed{}",
        main.figures.len(),
        files.len(),
        plan.pairings.len(),
        plan.human_params.conflict.name(),
        settings.clock.describe()
    );
    let played = Played { main, none, wall_s, threads };
    report(&settings, &plan, &played, &summary)
}
