//! `cobot serve`: the game, or a study, in a web browser.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use cobot::ai::ModelKind;
use cobot::serve::free::FreePlay;
use cobot::serve::study::WebStudy;
use cobot::serve::{Limits, Mode, Server};
use cobot::solver::Solver;
use cobot::study::Protocol;
use cobot::tui::par::{ParWorker, SolveFn};
use cobot::tui::{Pace, Settings, Theme};

use super::args::BudgetArgs;

#[path = "serve_bench.rs"]
mod bench;
use super::{CliError, CliResult};

/// Serve the game, or a study, to web browsers: one game per visitor.
///
/// Free play (without --study) is `cobot play` in the page: the level
/// picker and every model; episodes are recorded on the server. With
/// --study, each visitor is a participant of the protocol, as in `cobot
/// study run`: the participant is `?participant=P07` or `?PROLIFIC_PID=…`
/// in the address (or the server assigns W001, W002, …), and a closed tab,
/// a lost connection or a restarted server resumes where they stopped.
///
/// It listens on the loopback only unless --bind says otherwise; put TLS
/// in front with a reverse proxy (assets/SERVE.md).
///
/// Examples: cobot serve --bind 127.0.0.1:8080;
/// cobot serve --study assets/study-example.toml --dir study-data
#[derive(clap::Args, Clone, Debug)]
pub struct Args {
    /// The address to listen on.
    #[arg(long, value_name = "ADDR:PORT", default_value = "127.0.0.1:8080")]
    pub bind: std::net::SocketAddr,
    /// Run this study protocol (format in assets/STUDY.md) instead of free play.
    #[arg(long, value_name = "STUDY.toml")]
    pub study: Option<PathBuf>,
    /// The study directory (answers and episodes) [default: study-<name>
    /// in the current directory, as for `study run`].
    #[arg(long, value_name = "DIR", requires = "study")]
    pub dir: Option<PathBuf>,
    /// Require every participant link to carry `&token=` the HMAC-SHA256
    /// of its id (participant or PROLIFIC_PID) under SECRET, in hex; see
    /// --token-for.
    #[arg(long, value_name = "SECRET", requires = "study")]
    pub token_secret: Option<String>,
    /// Print the token of participant link ID under --token-secret and exit.
    #[arg(long, value_name = "ID", requires = "token_secret")]
    pub token_for: Option<String>,
    /// Free play for two people in one kitchen (the human–human
    /// condition): the first visitor opens a room and is told its code;
    /// a second with `?room=CODE` joins as the other cook. Turn-based.
    #[arg(long, conflicts_with_all = ["study", "model", "realtime", "bench_clients"])]
    pub pair: bool,
    /// Free play: the AI partner a game starts with (default: joint).
    #[arg(long, value_enum, conflicts_with = "study")]
    pub model: Option<ModelKind>,
    #[command(flatten)]
    pub collisions: super::CollisionsArg,
    #[command(flatten)]
    pub deadline: super::args::DeadlineArg,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Free play: advance the world every MS milliseconds (as `play --realtime`).
    #[arg(long, value_name = "MS", conflicts_with = "study", value_parser = clap::value_parser!(u64).range(20..=60_000))]
    pub realtime: Option<u64>,
    /// Free play: the directory of the recorded episodes (default: the
    /// platform's data directory, e.g. ~/.local/share/cobot/episodes).
    #[arg(long, value_name = "DIR", conflicts_with = "study")]
    pub episodes: Option<PathBuf>,
    /// Free play: record nothing.
    #[arg(long, conflicts_with_all = ["episodes", "study"])]
    pub no_record: bool,
    /// Free play: the seed of the first session's first game (default: from the clock).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Sessions at once; more are refused until one ends.
    #[arg(long, value_name = "N", default_value_t = Limits::default().sessions, value_parser = super::args::count(100_000))]
    pub max_sessions: usize,
    /// Connections at once from one address.
    #[arg(long, value_name = "N", default_value_t = Limits::default().per_address, value_parser = super::args::count(100_000))]
    pub per_address: usize,
    /// Close a session whose page has sent nothing for this many minutes.
    #[arg(long, value_name = "MIN", default_value_t = 15, value_parser = clap::value_parser!(u64).range(1..=24 * 60))]
    pub idle_minutes: u64,
    /// Behind a reverse proxy: a client's address is the last one of its
    /// X-Forwarded-For header (for --per-address).
    #[arg(long)]
    pub behind_proxy: bool,
    /// Instead of serving: the load benchmark. N clients on the loopback
    /// at once, each playing the first level to its end (the human's half
    /// of the joint optimum) at --bench-rate keys a second; prints the
    /// key-to-frame latency, the memory per session, and checks every
    /// episode as `replay --check` does.
    #[arg(long, value_name = "N", value_parser = super::args::count(200), conflicts_with = "study")]
    pub bench_clients: Option<usize>,
    /// Keys a second of each benchmark client.
    #[arg(long, value_name = "N", default_value_t = 10, requires = "bench_clients", value_parser = clap::value_parser!(u32).range(1..=100))]
    pub bench_rate: u32,
    /// Log file (default: $XDG_STATE_HOME/cobot/cobot.log); levels from RUST_LOG.
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
}

pub(super) fn free_play(args: &Args) -> Result<(FreePlay, ParWorker), CliError> {
    let (levels, _) = super::play::picker_levels(None, args.collisions)?;
    let episodes = if args.no_record {
        None
    } else {
        match args.episodes.clone().or_else(super::args::default_dir) {
            Some(dir) => Some(dir),
            None => return Err(CliError::Input("no data directory on this platform: give --episodes DIR or --no-record".into())),
        }
    };
    if let Some(dir) = &episodes {
        super::play::check_episodes_dir(dir)?;
    }
    let mut params = cobot::ai::ModelParams::default();
    args.deadline.apply(&mut params);
    let budget = args.budget;
    let solve: SolveFn = Arc::new(move |solver: &Solver, stop: &dyn Fn() -> bool| budget.solve_until(solver, stop));
    // One par thread for every session: each level is solved once.
    let worker =
        ParWorker::spawn(levels.iter().map(|e| (e.solver.clone(), e.par.clone())).collect(), 0, solve, super::args::platform_par_cache());
    let pace = args.realtime.map_or(Pace::TurnBased, |ms| Pace::Realtime(Duration::from_millis(ms)));
    let seed = args.seed.unwrap_or_else(super::play::clock_seed);
    let settings = Settings { theme: Theme::from_env(false), pace, episodes, seed };
    Ok((FreePlay::new(levels, args.model.unwrap_or(ModelKind::Joint), settings, params), worker))
}

pub fn run(args: Args) -> CliResult {
    if let (Some(secret), Some(id)) = (&args.token_secret, &args.token_for) {
        println!("{}", cobot::serve::token::token(secret.as_bytes(), id));
        return Ok(());
    }
    super::terminal::start_logging(args.log.as_deref())?;
    if let Some(n) = args.bench_clients {
        return bench::run(&args, n);
    }
    let limits = Limits {
        sessions: args.max_sessions,
        per_address: args.per_address,
        idle: Duration::from_secs(args.idle_minutes * 60),
        behind_proxy: args.behind_proxy,
        ..Limits::default()
    };
    let mut _pars = None;
    let (mode, what): (Arc<dyn Mode>, String) = match &args.study {
        Some(file) => {
            let protocol = Protocol::load(file)?;
            let dir = args.dir.clone().unwrap_or_else(|| super::study_run::default_dir(&protocol));
            let secret = args.token_secret.as_ref().map(|s| s.as_bytes().to_vec());
            let study = WebStudy::new(protocol, dir.clone(), secret).map_err(|e| CliError::Input(e.to_string()))?;
            (Arc::new(study), format!("study {} (answers and episodes in {})", file.display(), dir.display()))
        }
        None if args.pair => {
            let (free, worker) = free_play(&args)?;
            _pars = Some(worker);
            let pair = cobot::serve::pair::PairPlay::new(free.levels, free.settings, free.params);
            (Arc::new(pair), "free play for two (open it, then send your partner ?room=CODE)".to_string())
        }
        None => {
            let (free, worker) = free_play(&args)?;
            _pars = Some(worker);
            (Arc::new(free), "free play".to_string())
        }
    };
    let server = Server::new(mode, limits);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| CliError::Other(format!("cannot start the server's runtime: {e}")))?;
    runtime.block_on(async {
        let listener =
            tokio::net::TcpListener::bind(args.bind).await.map_err(|e| CliError::Input(format!("cannot listen on {}: {e}", args.bind)))?;
        let at = listener.local_addr().map_or(args.bind, |a| a);
        eprintln!("cobot serve: {what} at http://{at}/ (Ctrl-C stops it)");
        tracing::info!(%at, what, "serving");
        cobot::serve::run(server, listener).await.map_err(|e| CliError::Other(e.to_string()))
    })
}
