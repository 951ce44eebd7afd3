//! `cobot replay`: a recorded episode, shown or checked.

use std::path::{Path, PathBuf};

use cobot::ai::Explanation;
use cobot::episode::{Completeness, Episode, EventRecord, HumanSpec, check_against, load};
use cobot::level::Level;
use cobot::solver::{Par, Solver};
use cobot::world::step_events;

use super::text::show_c;
use super::{CliError, CliResult};

/// Replay a recorded episode (`*.jsonl`).
///
/// The episode is re-simulated from the level embedded in the file and the
/// recorded actions (the AI models' planners are not run, so old files
/// survive model changes) and every recorded state is compared. A file cut
/// short (no footer, torn last line) replays up to its last whole step.
///
/// On a terminal the replay screen opens; elsewhere, or with --table, the
/// step table is printed. With --check, only the check: T, T*, C and the
/// outcome, or the step where the file and the rules disagree (exit status 2);
/// T* is solved within the solve budget (`--solve-timeout`, `--solve-memory`);
/// past it T* is given as bounds, C is scored against the lower one, and a
/// footer the bounds cannot prove is not checked (exit status 2). A footer
/// whose par was a bound (`T*_bounds`) must contain T*.
///
/// Example: cobot replay assets/sample-02-thesis-example.jsonl --check
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Episode file, or the name `cobot episodes` prints (looked for in the
    /// episodes directory when no such file is here; `.jsonl` may be left off).
    pub file: PathBuf,
    /// The episodes directory a bare name is looked for in [default: the
    /// platform's data directory, `$XDG_DATA_HOME/cobot/episodes` on Linux].
    #[arg(long, value_name = "DIR")]
    pub episodes: Option<PathBuf>,
    /// Check every state and the footer, print T, T*, C and the outcome.
    #[arg(long)]
    pub check: bool,
    /// Print the step table, even on a terminal (no replay screen).
    #[arg(long, conflicts_with = "check")]
    pub table: bool,
    /// Replay screen: only ASCII characters (colour stays unless NO_COLOR is set).
    #[arg(long)]
    pub ascii: bool,
    #[command(flatten)]
    pub budget: super::args::BudgetArgs,
}

pub fn run(args: Args) -> CliResult {
    let file = find(&args.file, args.episodes.as_deref())?;
    let episode = load(&file).map_err(|e| CliError::Input(e.to_string()))?;
    if args.check {
        return check_episode(&episode, &args.budget);
    }
    show(&episode, args.table, args.ascii, &args.budget)
}

/// The file `cobot replay NAME` means: NAME itself when it is there; a bare
/// name (no directory in it) not here is looked for in the episodes
/// directory, as `cobot episodes` lists it, with or without `.jsonl`. Not
/// found, the error says every place it looked.
fn find(name: &Path, episodes: Option<&Path>) -> Result<PathBuf, CliError> {
    if name.exists() || name.is_symlink() {
        return Ok(name.to_path_buf());
    }
    let bare = name.parent().is_none_or(|p| p.as_os_str().is_empty());
    let mut looked = vec![name.to_path_buf()];
    if bare {
        let dir = super::args::episodes_dir(episodes)?;
        let mut with_ext = name.as_os_str().to_owned();
        with_ext.push(".jsonl");
        for candidate in [dir.join(name), dir.join(with_ext)] {
            if candidate.exists() {
                return Ok(candidate);
            }
            if !looked.contains(&candidate) {
                looked.push(candidate);
            }
        }
    }
    let looked: Vec<String> = looked.iter().map(|p| p.display().to_string()).collect();
    Err(CliError::Input(format!("{}: no such episode file (looked for {})", name.display(), looked.join(", "))))
}

/// The replay of an episode without `--check`: the replay screen of the
/// terminal game (`src/tui/`) on a terminal; the step table with `--table`,
/// when the output is not a terminal, or in a build without the game.
fn show(episode: &Episode, table: bool, ascii: bool, budget: &super::args::BudgetArgs) -> CliResult {
    #[cfg(feature = "tui")]
    if !table && std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        return super::terminal::replay_screen(episode, ascii, budget.limits());
    }
    #[cfg(not(feature = "tui"))]
    let _ = (table, ascii, budget);
    print!("{}", describe(episode));
    Ok(())
}

fn human_name(h: &HumanSpec) -> String {
    match h {
        HumanSpec::Person => "a person".into(),
        HumanSpec::Simulated { params, .. } => format!("simulated {} (beta {})", h.name(), params.beta),
        HumanSpec::Agent(a) => format!("outside agent {}", a.describe()),
    }
}

/// The header's model: its name, or the outside agent that played it.
fn model_name(ep: &Episode) -> String {
    let h = &ep.header;
    match &h.model_params.agent {
        Some(a) if h.model == cobot::ai::ModelKind::Exec => {
            // The game's agent names itself after the header (`agent_started`).
            let name = ep.seat_name(cobot::world::Agent::Robot);
            let named = cobot::agent::exec::AgentSpec { name: (name != h.model.name()).then_some(name), ..(**a).clone() };
            format!("outside agent {}", if a.name.is_some() { a.describe() } else { named.describe() })
        }
        _ => h.model.name().to_string(),
    }
}

fn check_episode(ep: &Episode, budget: &super::args::BudgetArgs) -> CliResult {
    let par = budget.solve(&Solver::new(&ep.level)).par;
    let r = check_against(ep, par).map_err(|e| CliError::Input(e.to_string()))?;
    let restarts = if r.attempts > 1 { format!(" in {} attempts", r.attempts) } else { String::new() };
    println!("{}: {} steps{restarts} re-simulated, every recorded state matches", ep.file, r.steps_checked);
    println!(
        "level \"{}\", model {}, human: {}, seed {}, collisions {}",
        ep.level.name,
        model_name(ep),
        human_name(&ep.header.human),
        ep.header.seed,
        ep.level.collisions
    );
    let c = show_c_of(r.c, r.par);
    match r.outcome {
        Some(o) if r.complete => println!("outcome {}   T = {}   T* {}   {c}", o, r.t, equals(r.par)),
        _ => println!("outcome none: incomplete ({})   T = {} so far   T* {}", incomplete_reason(ep), r.t, equals(r.par)),
    }
    if par.exact().is_none() {
        println!("T* past the solve budget ({}): its bounds are given, and C is scored against the lower one", budget.describe());
    }
    if let Some(f) = ep.footer.as_ref().filter(|f| f.bounds.is_some()) {
        let scored = f.c.map_or(String::new(), |c| format!(", its C = {} scored against the lower one", show_c(Some(c))));
        println!("the footer's par is a bound (the recorder's solve ran out of budget): T* {}{scored}", f.par());
    }
    Ok(())
}

/// `= 45` for T\*, or its bounds `≥ 40 ≤ 71`.
fn equals(par: Par) -> String {
    match par {
        Par::Exact(t) => format!("= {t}"),
        Par::Bounds { .. } => par.to_string(),
    }
}

/// `C = 0.562`, or `C ≥ 0.500` when scored against a lower bound of T\*.
fn show_c_of(c: Option<f64>, par: Par) -> String {
    let sign = if par.exact().is_some() || c.is_none() { "=" } else { "≥" };
    format!("C {sign} {}", show_c(c))
}

fn incomplete_reason(ep: &Episode) -> &str {
    match &ep.completeness {
        Completeness::Incomplete(w) => w,
        Completeness::Complete => "complete",
    }
}

fn explain(level: &Level, e: &Explanation) -> String {
    let mut parts = Vec::new();
    if let Some(t) = e.target {
        parts.push(format!("-> {}", t.describe(level)));
    }
    match (e.predicted_action, e.predicted_goal) {
        (Some(a), Some(g)) => parts.push(format!("human: {a} to {}", g.describe(level))),
        (Some(a), None) => parts.push(format!("human: {a}")),
        (None, Some(g)) => parts.push(format!("human to {}", g.describe(level))),
        (None, None) => {}
    }
    parts.join(", ")
}

fn event_line(e: &EventRecord) -> String {
    match e {
        EventRecord::ModelChange { from, to, .. } => format!("-- model {} -> {}", from.name(), to.name()),
        EventRecord::Restart { .. } => "-- restart".into(),
        EventRecord::Pause { .. } => "-- pause".into(),
        EventRecord::Resume { .. } => "-- resume".into(),
        EventRecord::Stopped { reason, .. } => format!("-- stopped: {reason}"),
        EventRecord::AgentStarted { seat, name, .. } => {
            format!("-- the {seat}'s outside agent started: {}", cobot::printable::printable(name))
        }
    }
}

/// The episode as text: header, one table per attempt, events where they
/// happened, the outcome.
fn describe(ep: &Episode) -> String {
    let level = &ep.level;
    let mut out = String::new();
    out.push_str(&format!(
        "{} ({}x{}, {} items), started {}\nmodel {}, human: {}, seed {}, collisions {}\n",
        level.name,
        level.width,
        level.height,
        level.n_items(),
        ep.header.start_time,
        model_name(ep),
        human_name(&ep.header.human),
        ep.header.seed,
        level.collisions
    ));
    for (k, attempt) in ep.attempts.iter().enumerate() {
        out.push('\n');
        if ep.attempts.len() > 1 {
            out.push_str(&format!("attempt {}\n", k + 1));
        }
        out.push_str(&format!("{:<6} {:<9} {:<9} {:<7} {:>7}  {:<40} {}\n", "T", "robot", "human", "model", "us", "explanation", "events"));
        out.push_str(&format!("{}\n", "-".repeat(100)));
        for (t, s) in attempt.steps.iter().enumerate() {
            for e in attempt.events_at(t as u32) {
                out.push_str(&event_line(e));
                out.push('\n');
            }
            let before = &attempt.states[t];
            let (_, ev) = step_events(level, before, s.action());
            let human = if before.human.is_some() { s.human.name() } else { "-" };
            let row = format!(
                "{:<6} {:<9} {:<9} {:<7} {:>7}  {:<40} {}",
                format!("T={t}"),
                s.robot.name(),
                human,
                s.model.name(),
                s.decision_us,
                explain(level, &s.explanation),
                ev.describe(level)
            );
            out.push_str(row.trim_end());
            out.push('\n');
        }
        for e in attempt.events_at(attempt.t()) {
            out.push_str(&event_line(e));
            out.push('\n');
        }
    }
    out.push('\n');
    match (&ep.footer, &ep.completeness) {
        (Some(f), Completeness::Complete) => {
            let par = f.par();
            out.push_str(&format!("outcome {}   T = {}   T* {}   {}\n", f.outcome, f.t, equals(par), show_c_of(f.c, par)));
        }
        _ => out.push_str(&format!("incomplete ({}): {} whole steps\n", incomplete_reason(ep), ep.last().t())),
    }
    out
}
