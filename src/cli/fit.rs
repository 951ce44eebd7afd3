//! `cobot fit`: a human profile fitted from recorded play.

use std::path::{Path, PathBuf};
use std::time::Instant;

use cobot::episode::{self, Episode};
use cobot::fit::{Data, Fitted, fit, profile_toml};

use super::{CliError, CliResult};

/// Fit the `profile` human (beta, switch, idle) by maximum likelihood on the
/// human actions of recorded episodes, and write it as a profile for
/// `--human profile:FILE` (sim) and `--human-model FILE` (bayes, mcts).
///
/// Directories are searched for `*.jsonl` episodes (study directories
/// too, one level down). Each value is printed with its 95%
/// profile-likelihood interval (the other two parameters maximised at
/// every point of it), a warning for a parameter the data identify only
/// weakly (flat likelihood: the interval reaches an end of the searched
/// range), and the log-likelihood per step beside the unfitted defaults.
///
/// Example: cobot fit study-data --participant P07 --out me.toml
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Episode files or directories of them.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Only the episodes of this study participant.
    #[arg(long)]
    pub participant: Option<String>,
    /// Where to write the profile (never overwritten); `-` writes it to
    /// standard output and the report to standard error.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

/// The episode files under `p`: itself, or the `*.jsonl` files in it and in
/// its subdirectories (a study directory's participants).
fn files(p: &Path, out: &mut Vec<PathBuf>, depth: u32) -> Result<(), CliError> {
    if p.is_file() {
        out.push(p.to_path_buf());
        return Ok(());
    }
    let rd = std::fs::read_dir(p).map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?;
    let mut entries: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for e in entries {
        if e.is_dir() && depth < 2 {
            files(&e, out, depth + 1)?;
        } else if e.is_file() && e.extension().is_some_and(|x| x == "jsonl") && e.file_name().is_some_and(|n| n != "session.jsonl") {
            // `is_file` follows links: a FIFO, a socket or a link in a loop
            // is skipped, as `episodes` and `analyze` skip them.
            out.push(e);
        }
    }
    Ok(())
}

fn keep(ep: &Episode, participant: Option<&str>) -> bool {
    ep.header.human.present() && participant.is_none_or(|id| ep.header.study.as_ref().is_some_and(|s| s.participant == id))
}

pub fn run(args: Args) -> CliResult {
    if args.out.as_os_str() == "-" {
        return fit_into(&args, &mut std::io::stdout(), &mut std::io::stderr());
    }
    // The profile's place first, so that a fit is never computed only to
    // find that it cannot be written; the empty file goes if the fit fails.
    let mut file =
        std::fs::OpenOptions::new().write(true).create_new(true).open(&args.out).map_err(|e| {
            CliError::Input(format!("{}: cannot write the profile: {e} (profiles are never overwritten)", args.out.display()))
        })?;
    let result = fit_into(&args, &mut file, &mut std::io::stdout());
    if result.is_err() {
        let _ = std::fs::remove_file(&args.out);
    }
    result
}

/// Fits the profile, writes it into `file` (the new file `args.out`, or
/// standard output) and the report into `report`.
fn fit_into(args: &Args, file: &mut dyn std::io::Write, report: &mut dyn std::io::Write) -> CliResult {
    let started = Instant::now();
    let mut paths = Vec::new();
    for p in &args.inputs {
        files(p, &mut paths, 0)?;
    }
    let paths = super::analyze::once(paths);
    let mut data = Data::default();
    for p in &paths {
        let ep = episode::load(p).map_err(|e| CliError::Input(e.to_string()))?;
        if keep(&ep, args.participant.as_deref()) {
            data.add(&ep);
        }
    }
    if data.steps() == 0 {
        return Err(CliError::Input("no human actions to fit in the episodes given".into()));
    }
    let f = fit(&data);
    let text = profile_toml(&f);
    file.write_all(text.as_bytes()).and_then(|_| file.flush()).map_err(|e| CliError::Other(format!("{}: {e}", args.out.display())))?;
    let d = cobot::human::HumanParams::default();
    let row = |name: &str, x: &Fitted, def: f64| {
        format!("{name:<8} {:>8.4}  [{:.4}, {:.4}]{:>w$}{def:>8}\n", x.value, x.ci_low, x.ci_high, "", w = 1)
    };
    let mut out = format!("fitted on {} human actions in {} episodes ({:.2} s)\n", f.steps, f.episodes, started.elapsed().as_secs_f64());
    out += &format!("{:<8} {:>8}  {:<20} {:>8}\n", "", "value", "95% CI (profile)", "default");
    out += &row("beta", &f.beta, d.beta);
    out += &row("switch", &f.switch, d.switch);
    out += &row("idle", &f.idle, d.idle);
    for w in f.warnings() {
        out += &format!("{w}\n");
    }
    out += &format!("log-likelihood per step: {:.4} fitted, {:.4} with the defaults\n", f.ll_per_step, f.ll_per_step_default);
    let place = if args.out.as_os_str() == "-" { "standard output".to_string() } else { args.out.display().to_string() };
    out += &format!("profile written to {place}\n");
    // A closed pipe after the profile is written loses only the report.
    let _ = report.write_all(out.as_bytes());
    Ok(())
}
