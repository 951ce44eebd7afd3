//! The flags and argument parsers the commands share.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use cobot::ai::deadline::{DEFAULT_DEADLINE_MS, valid_deadline_ms};
use cobot::ai::{ModelKind, ModelParams};
use cobot::episode::{Header, HumanSpec, RecordingSession, start_time};
use cobot::solver::{Budget, Solve, SolveLimits, Solver};
use std::time::Instant;

use super::{CliError, CliResult};

/// Parses `WxH`, e.g. `5x5`.
pub fn parse_size(s: &str) -> Result<(u8, u8), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("size '{s}' is not WxH (e.g. 5x5)"))?;
    let w: u8 = w.trim().parse().map_err(|_| format!("width '{w}' is not a number"))?;
    let h: u8 = h.trim().parse().map_err(|_| format!("height '{h}' is not a number"))?;
    if w == 0 || h == 0 {
        return Err("width and height must be at least 1".into());
    }
    Ok((w, h))
}

/// Parses a rationality β: a finite number >= 0 (0 is a uniformly random
/// human). NaN or an infinity would make every choice fail.
pub fn parse_beta(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(b) if b.is_finite() && b >= 0.0 => Ok(b),
        Ok(_) => Err(format!("β must be a finite number >= 0, not {s}")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// A count from 1 to `max`: zero and absurd values are refused up front
/// (`--threads 10000` would spend a minute starting threads).
pub fn count(max: u64) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(1..=max)
}

/// Parses `A..B` (or a single `N`).
pub fn parse_range(s: &str) -> Result<(usize, usize), String> {
    let num = |x: &str| x.trim().parse::<usize>().map_err(|_| format!("'{x}' is not a number (expected A..B, e.g. 2..8)"));
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (num(a)?, num(b.trim_start_matches('='))?),
        None => (num(s)?, num(s)?),
    };
    if a == 0 || a > b {
        return Err(format!("'{s}' is not a range A..B with 1 <= A <= B"));
    }
    Ok((a, b))
}

/// Times one decision (the closure), in nanoseconds, on the chosen clock.
pub type DecisionTimer = fn(&mut dyn FnMut()) -> u64;

/// `--deadline-ms`, shared by `play`, `sim` and `bench`.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct DeadlineArg {
    /// The time one decision of the AI partner may take, in milliseconds,
    /// for every model (`mcts`'s --budget-ms counts inside it; `joint`
    /// falls back to a bounded-suboptimal plan past it).
    #[arg(long, allow_hyphen_values = true, value_name = "MS", default_value_t = DEFAULT_DEADLINE_MS, value_parser = parse_deadline)]
    pub deadline_ms: f64,
}

impl Default for DeadlineArg {
    fn default() -> Self {
        DeadlineArg { deadline_ms: DEFAULT_DEADLINE_MS }
    }
}

impl DeadlineArg {
    /// Sets the deadline of `model`.
    pub fn apply(self, model: &mut ModelParams) {
        model.deadline_ms = self.deadline_ms;
    }
}

/// The clock that `sim` and `bench` hold decisions to their deadline by
/// and time them with.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DecisionClock {
    /// The wall clock, as the game (a frame is wall time).
    #[default]
    Wall,
    /// The processor time of the deciding thread: what a decision takes on
    /// an idle machine, whatever the load (a decision waiting for the
    /// processor does not count), so that an overrun here is the model's
    /// own work.
    Cpu,
}

/// `--clock` of `sim` and `bench`.
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct ClockArg {
    /// The clock the deadline, `mcts`'s budget and the decision times go
    /// by: `wall` (as in the game) or `cpu` (the deciding thread's processor
    /// time, so a loaded machine's waiting does not count)
    #[arg(long = "clock", value_enum, default_value_t = DecisionClock::Wall)]
    pub clock: DecisionClock,
}

impl ClockArg {
    /// What the output says of the decision times: nothing for the wall
    /// clock.
    pub fn describe(self) -> &'static str {
        match self.clock {
            DecisionClock::Wall => "",
            DecisionClock::Cpu => " (decisions on the processor clock)",
        }
    }

    /// Puts the clock into `model` (after [`super::beyond::BeyondArgs::apply`],
    /// which sets the wall clock) and returns the timer of a decision.
    pub fn apply(self, model: &mut ModelParams) -> DecisionTimer {
        match self.clock {
            DecisionClock::Wall => super::wall_clock,
            DecisionClock::Cpu => {
                model.clock = Some(cobot::ai::deadline::Clock::new(|| thread_cpu_ns() / 1000));
                thread_cpu_clock
            }
        }
    }
}

/// The processor time the calling thread has used, in nanoseconds.
pub fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid timespec to write to, and
    // CLOCK_THREAD_CPUTIME_ID is supported by every Linux and macOS.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "the thread's processor clock is readable");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Times one decision by the deciding thread's processor time.
fn thread_cpu_clock(f: &mut dyn FnMut()) -> u64 {
    let started = thread_cpu_ns();
    f();
    thread_cpu_ns().saturating_sub(started)
}

/// Parses a deadline: a finite number of milliseconds above 0.
pub fn parse_deadline(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if valid_deadline_ms(v) => Ok(v),
        _ => Err(format!("'{s}' is not a deadline: give a number of milliseconds above 0, e.g. 16")),
    }
}

/// Where and whether to record an episode (flattened into `sim`'s flags).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RecordArgs {
    /// Record the episode: into FILE if given (never overwritten), else into
    /// a new file named after the level and the time in the episodes
    /// directory. Give it after the level, or as `--record=FILE`.
    #[arg(long, value_name = "FILE", num_args = 0..=1)]
    pub record: Option<Option<PathBuf>>,
    /// Directory for recorded episodes [default: the platform's data
    /// directory, `$XDG_DATA_HOME/cobot/episodes` on Linux].
    #[arg(long, value_name = "DIR")]
    pub episodes: Option<PathBuf>,
}

impl RecordArgs {
    pub fn enabled(&self) -> bool {
        self.record.is_some()
    }

    /// Starts recording a `sim` episode if `--record` was given; `level_arg`
    /// is the level as given on the command line.
    pub fn start_sim(
        &self,
        level_arg: &Path,
        solver: &Arc<Solver>,
        (model, model_params): (ModelKind, &ModelParams),
        human: HumanSpec,
        seed: u64,
    ) -> Result<Option<RecordingSession>, CliError> {
        if !self.enabled() {
            return Ok(None);
        }
        let level = solver.level();
        let level_path = match cobot::shipped::find(&level_arg.to_string_lossy()) {
            Some(s) if !level_arg.exists() => format!("levels/{}", s.file),
            _ => level_arg.display().to_string(),
        };
        let header =
            Header::new(level, Some(level_path), model, model_params.clone(), human, seed, start_time(time::OffsetDateTime::now_utc()));
        self.open(solver.clone(), header)
    }

    /// Starts recording if `--record` was given.
    pub fn open(&self, solver: Arc<Solver>, header: Header) -> Result<Option<RecordingSession>, CliError> {
        let rec = match &self.record {
            None => return Ok(None),
            Some(Some(file)) => RecordingSession::create(file, solver, header),
            Some(None) => RecordingSession::create_in(&episodes_dir(self.episodes.as_deref())?, solver, header),
        };
        rec.map(Some).map_err(open_error)
    }
}

/// A recording that cannot start (the place cannot be written): bad input,
/// said before anything is played, with the way out.
fn open_error(e: std::io::Error) -> CliError {
    match e.kind() {
        std::io::ErrorKind::PermissionDenied | std::io::ErrorKind::NotADirectory | std::io::ErrorKind::ReadOnlyFilesystem => {
            CliError::Input(format!(
                "cannot record the episode: {e}; record elsewhere (--episodes DIR or --record FILE), or leave out --record"
            ))
        }
        _ => record_error(e),
    }
}

/// A recording's failed write, as the commands report it: an existing
/// file given with `--record FILE` is bad input (status 2), like any other.
pub fn record_error(e: std::io::Error) -> CliError {
    let message = format!("cannot record the episode: {e}");
    match e.kind() {
        std::io::ErrorKind::AlreadyExists | std::io::ErrorKind::InvalidInput => CliError::Input(message),
        _ => CliError::Other(message),
    }
}

/// Writes the footer of a `sim` recording and says where the episode went
/// (on stderr, so that `--json` output stays one object).
pub fn finish_recording(rec: RecordingSession, joint_optimum: u32) -> CliResult {
    let path = rec.path().to_path_buf();
    rec.finish_with(joint_optimum).map_err(record_error)?;
    eprintln!("episode recorded in {}", path.display());
    Ok(())
}

/// `--episodes DIR`, or the platform's episodes directory.
pub fn episodes_dir(dir: Option<&Path>) -> Result<PathBuf, CliError> {
    match dir {
        Some(d) => Ok(d.to_path_buf()),
        None => default_dir()
            .ok_or_else(|| CliError::Other("no data directory on this platform (no home directory?); use --episodes DIR".into())),
    }
}

/// The platform's directory for episodes: `cobot/episodes` under the data
/// directory (`$XDG_DATA_HOME`, by default `~/.local/share`, on Linux). The
/// command line looks it up; the core is given paths.
pub fn default_dir() -> Option<PathBuf> {
    directories::ProjectDirs::from("", "", "cobot").map(|d| d.data_dir().join("episodes"))
}

/// The par cache in the platform's cache directory (`$XDG_CACHE_HOME/cobot`,
/// by default `~/.cache/cobot`, on Linux), if it has one.
pub fn platform_par_cache() -> Option<cobot::solver::cache::ParCache> {
    directories::ProjectDirs::from("", "", "cobot").map(|d| cobot::solver::cache::ParCache::new(d.cache_dir()))
}

/// The budget of an exact solve, wherever the binary runs one.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct BudgetArgs {
    /// Time limit of the exact solve of T*, in seconds (past it, par is
    /// given as bounds); a further half second at most finds the upper bound.
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS", default_value_t = Budget::DEFAULT_TIMEOUT_S, value_parser = parse_solve_timeout)]
    pub solve_timeout: f64,
    /// Memory cap of the exact solve, in MB (about 64 bytes per state kept).
    #[arg(long, value_name = "MB", default_value_t = (Budget::DEFAULT_MEMORY >> 20) as u64, value_parser = clap::value_parser!(u64).range(1..))]
    pub solve_memory: u64,
}

impl Default for BudgetArgs {
    /// The documented defaults: 10 s, 1024 MB.
    fn default() -> BudgetArgs {
        BudgetArgs { solve_timeout: Budget::DEFAULT_TIMEOUT_S, solve_memory: (Budget::DEFAULT_MEMORY >> 20) as u64 }
    }
}

/// Parses a positive number of seconds.
pub fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("'{s}' is not a positive number of seconds")),
    }
}

/// The longest solve budget taken: a week.
const MAX_SOLVE_TIMEOUT_S: f64 = 7.0 * 24.0 * 3600.0;

/// Parses `--solve-timeout`: a positive number of seconds from a
/// millisecond (the clock's grain that means anything) to a week.
fn parse_solve_timeout(s: &str) -> Result<f64, String> {
    let v = parse_seconds(s)?;
    if !(0.001..=MAX_SOLVE_TIMEOUT_S).contains(&v) {
        return Err(format!("'{s}' is not between 0.001 and {MAX_SOLVE_TIMEOUT_S} seconds (a week)"));
    }
    Ok(v)
}

impl BudgetArgs {
    /// Par of the solver's level, the best plan found and the states
    /// expanded, within this budget on the wall clock.
    pub fn solve(&self, solver: &Solver) -> Solve {
        self.solve_until(solver, &|| false)
    }

    /// [`BudgetArgs::solve`] that ends early, with the bounds proved so far,
    /// once `stop` says so (the game's par of a level the player left).
    pub fn solve_until(&self, solver: &Solver, stop: &dyn Fn() -> bool) -> Solve {
        let started = Instant::now();
        self.limits().solve(solver, &|| started.elapsed().as_micros() as u64, stop)
    }

    /// The limits in the solver's units.
    pub fn limits(&self) -> SolveLimits {
        SolveLimits { seconds: self.solve_timeout, memory: (self.solve_memory as usize).saturating_mul(1 << 20) }
    }

    /// T* when the exact solve fits this budget; past it, the sentence
    /// that says so with the budget and the bounds proved.
    pub fn exact(&self, solver: &Solver) -> Result<u32, String> {
        let par = self.solve(solver).par;
        par.exact().ok_or_else(|| {
            format!("T* not found within the solve budget ({}): T* {par}; raise --solve-timeout or --solve-memory", self.describe())
        })
    }

    /// [`BudgetArgs::exact`] for a level read from `file`: past the budget,
    /// the bad-input error that names the file.
    pub fn joint_optimum(&self, solver: &Solver, file: &Path) -> Result<u32, CliError> {
        self.exact(solver).map_err(|why| CliError::Input(format!("{}: {why}", file.display())))
    }

    /// What the budget was, for messages: "10 s, 1024 MB".
    pub fn describe(&self) -> String {
        format!("{} s, {} MB", self.solve_timeout, self.solve_memory)
    }
}
