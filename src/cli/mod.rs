//! Subcommands. Each lives in its own module with its clap `Args`.

use clap::{Parser, Subcommand};
use std::fmt;
use std::path::{Path, PathBuf};

use cobot::level::{Level, LevelError};
use cobot::printable::printable_lines;
use cobot::world::Collisions;

// `println!` and `print!` for every command, in scope for the modules below:
// std's panic when stdout cannot be written becomes `out`'s one-line error.
macro_rules! println {
    () => { $crate::cli::out(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::cli::out(format_args!("{}\n", format_args!($($arg)*))) };
}
macro_rules! print {
    ($($arg:tt)*) => { $crate::cli::out(format_args!($($arg)*)) };
}

mod analyze;
mod args;
mod bench;
mod bench_raw;
mod bench_reading;
mod bench_targets;
mod bench_times;
mod beyond;
mod env;
mod episodes;
mod export;
mod fit;
mod generate;
mod levels;
#[cfg(feature = "tui")]
mod play;
mod plot;
mod replay;
mod results;
mod results_glance;
mod seats;
#[cfg(feature = "serve")]
mod serve;
mod sim;
mod solve;
mod solver_bench;
mod study;
#[cfg(feature = "tui")]
mod study_run;
#[cfg(feature = "tui")]
mod terminal;
mod text;

/// A failed command: what to print and the exit status. Messages quote file
/// names and file contents: escaped for the terminal.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input (a level file, an episode file, an argument): status 2.
    #[error("{}", printable_lines(.0))]
    Input(String),
    /// Anything else: status 1.
    #[error("{}", printable_lines(.0))]
    Other(String),
}

impl CliError {
    pub fn status(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Other(_) => 1,
        }
    }
}

impl From<LevelError> for CliError {
    fn from(e: LevelError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Other(e.to_string())
    }
}

pub type CliResult = Result<(), CliError>;

/// Writes command output to stdout. When that fails, the command cannot
/// go on: a closed pipe (`cobot levels | head -1`) ends it silently, as
/// Unix tools do, and any other error (`> /dev/full`) with one line on
/// stderr and status 1; never with a panic.
pub fn out(args: fmt::Arguments) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        output_failed(&e);
    }
}

/// Flushes what [`out`] buffered (the last line without a newline): std
/// would drop a failure at exit without a word.
pub fn flush_output() {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().flush() {
        output_failed(&e);
    }
}

/// The command line, parsed; help, version and usage errors are printed
/// and end the process. clap's own `exit` drops a failed write of the help
/// (`cobot --help > /dev/full` ended 0 with nothing written): here it is a
/// failed output like any other.
pub fn parse_args() -> Cli {
    let e = match <Cli as clap::Parser>::try_parse() {
        Ok(cli) => return cli,
        Err(e) => e,
    };
    let printed = e.print();
    // Help and version go to stdout; errors go to stderr, whose failure
    // has nowhere to be said.
    if !e.use_stderr() {
        if let Err(w) = printed {
            output_failed(&w);
        }
        flush_output();
    }
    std::process::exit(e.exit_code())
}

fn output_failed(e: &std::io::Error) -> ! {
    if e.kind() != std::io::ErrorKind::BrokenPipe {
        eprintln!("cobot: cannot write the output: {e}");
    }
    std::process::exit(1)
}

/// cobot: a kitchen shared by a human and an AI partner.
///
/// Run without a command to play. The headless commands solve levels
/// exactly, simulate and benchmark the AI models of the thesis, and check
/// recorded episodes.
#[derive(Parser, Debug)]
#[command(name = "cobot", version = cobot::VERSION, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    #[cfg(feature = "tui")]
    Play(play::Args),
    Solve(solve::Args),
    Sim(sim::Args),
    Bench(bench::Args),
    Analyze(analyze::Args),
    Replay(replay::Args),
    Episodes(episodes::Args),
    Export(export::Args),
    Env(env::Args),
    Levels(levels::Args),
    Gen(generate::Args),
    SolverBench(solver_bench::Args),
    Study(study::Args),
    Fit(fit::Args),
    Results(results::Args),
    #[cfg(feature = "serve")]
    Serve(serve::Args),
}

pub fn run(cli: Cli) -> CliResult {
    match cli.command {
        Some(Command::Solve(a)) => solve::run(a),
        Some(Command::Levels(a)) => levels::run(a),
        Some(Command::Gen(a)) => generate::run(a),
        Some(Command::SolverBench(a)) => solver_bench::run(a),
        Some(Command::Replay(a)) => replay::run(a),
        Some(Command::Episodes(a)) => episodes::run(a),
        Some(Command::Export(a)) => export::run(a),
        Some(Command::Env(a)) => env::run(a),
        Some(Command::Sim(a)) => sim::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Analyze(a)) => analyze::run(a),
        Some(Command::Study(a)) => study::run(a),
        Some(Command::Fit(a)) => fit::run(a),
        Some(Command::Results(a)) => results::run(a),
        #[cfg(feature = "serve")]
        Some(Command::Serve(a)) => serve::run(a),
        #[cfg(feature = "tui")]
        Some(Command::Play(a)) => play::run(a),
        #[cfg(feature = "tui")]
        None => play::run(play::Args::default()),
        #[cfg(not(feature = "tui"))]
        None => Err(CliError::Input("no command given; see `cobot --help`".into())),
    }
}

/// Times one decision with the wall clock.
pub fn wall_clock(f: &mut dyn FnMut()) -> u64 {
    let started = std::time::Instant::now();
    f();
    started.elapsed().as_nanos() as u64
}

/// A level given on the command line: a file path, or the name of a shipped
/// level (file stem such as `01-first-salad`, with or without `.toml`, its
/// number, or a part of its name only it has; see `shipped::find`). A
/// shipped level is read from `levels/` when that file exists here, so edits
/// show, and otherwise from the copy embedded in the binary.
pub fn load_level(arg: &Path) -> Result<Level, CliError> {
    // `symlink_metadata`, not `exists`: a symbolic link that leads nowhere
    // (or in a loop) is a file given, whose error says what it is.
    if arg.symlink_metadata().is_ok() {
        return Level::load(arg).map_err(|e| match arg.extension() {
            Some(x) if x == "jsonl" => {
                CliError::Input(format!("{e} (this looks like an episode file: use `cobot replay {}`)", arg.display()))
            }
            _ => e.into(),
        });
    }
    let local = PathBuf::from("levels").join(arg).with_extension("toml");
    if local.exists() {
        return Ok(Level::load(&local)?);
    }
    if let Some(shipped) = arg.to_str().and_then(cobot::shipped::find) {
        let local = PathBuf::from("levels").join(shipped.file);
        if local.exists() {
            return Ok(Level::load(&local)?);
        }
        return Ok(cobot::shipped::load(shipped)?);
    }
    let meant: Vec<&str> = arg.to_str().map(cobot::shipped::candidates).unwrap_or_default().iter().map(|l| l.stem()).collect();
    let hint = match meant.as_slice() {
        [] => "; `cobot levels` lists the shipped ones".to_string(),
        names => format!("; did you mean {}?", names.join(" or ")),
    };
    Err(CliError::Input(format!("{}: no such level file, nor a shipped level of that name{hint}", arg.display())))
}

/// `--collisions`, shared by solve, sim, bench and play.
#[derive(clap::Args, Debug, Default, Clone, Copy)]
pub struct CollisionsArg {
    /// The collision rule, over the level's own `collisions`: `block` (ours,
    /// assets/RULES.md: the same target cell or a swap means both stay) or `none`
    /// (the thesis's world: cooks may share a cell and pass through each
    /// other).
    #[arg(long, value_enum, value_name = "RULE")]
    pub collisions: Option<Collisions>,
}

impl CollisionsArg {
    /// `level` under the rule given, or as it is without the flag.
    pub fn apply(self, level: Level) -> Result<Level, CliError> {
        match self.collisions {
            None => Ok(level),
            Some(c) => {
                let name = level.name.clone();
                Ok(level.with_collisions(c, &name)?)
            }
        }
    }
}
