//! `cobot study`: run a study session with a participant, or report on a
//! study directory (format and design in assets/STUDY.md).

use std::path::PathBuf;

use cobot::stats::Estimate;
use cobot::study::report::{StudyData, Summary, summarise, write_means, write_outside};

use super::{CliError, CliResult};

/// Studies with people: a blinded, counterbalanced session per participant
/// with questionnaires, and a tidy report (see assets/STUDY.md).
///
/// Example: cobot study run assets/study-example.toml --participant P01 --dir study-data
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: StudyCommand,
}

#[derive(clap::Subcommand, Debug)]
pub enum StudyCommand {
    #[cfg(feature = "tui")]
    Run(super::study_run::Args),
    Report(ReportArgs),
}

/// The format of the summary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    #[default]
    Table,
    Md,
    Json,
}

/// Summarise a study directory: every trial checked as `replay --check`
/// does (T*, C, the level by its hash, the model and seed the protocol
/// gives) and every answer against its scale; what is wrong is listed with
/// its file and line and left out of every figure. Then per condition n and
/// mean C with a 95% CI over participants' means, and the answers; within
/// subjects, paired differences of participants' means with a CI, a paired
/// t-test and Holm's adjusted p; mean C by position in the order. `--csv`
/// writes the tidy table, `--means` the participants' means; neither
/// writes inside the study directory or over a file without `--force`.
///
/// Example: cobot study report study-data --csv trials.csv
#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// The study directory (`--dir` of `study run`).
    pub dir: PathBuf,
    /// Write the tidy table (one row per participant and trial) here; `-`
    /// for standard output (then no summary is printed).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write each participant's mean of C and of each per-trial question
    /// under each condition here (what the paired tests are computed from);
    /// `-` for standard output.
    #[arg(long, value_name = "FILE")]
    pub means: Option<PathBuf>,
    /// Replace an existing `--csv`/`--means` file.
    #[arg(long)]
    pub force: bool,
    /// Exit with status 2 when any trial or answer is invalid (after the report).
    #[arg(long)]
    pub strict: bool,
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

pub fn run(args: Args) -> CliResult {
    match args.command {
        #[cfg(feature = "tui")]
        StudyCommand::Run(a) => super::study_run::run(a),
        StudyCommand::Report(a) => report(a),
    }
}

/// Writes a table to `path` (`-`: standard output) by `write`.
fn output(dir: &std::path::Path, path: &std::path::Path, force: bool, write: impl Fn(&mut Vec<u8>) -> Result<(), String>) -> CliResult {
    let mut bytes = Vec::new();
    write(&mut bytes).map_err(CliError::Other)?;
    if path.as_os_str() == "-" {
        use std::io::Write;
        return std::io::stdout().lock().write_all(&bytes).map_err(|e| CliError::Other(e.to_string()));
    }
    write_outside(dir, path, force, &bytes).map_err(CliError::Input)
}

fn report(args: ReportArgs) -> CliResult {
    let data = StudyData::read(&args.dir).map_err(CliError::Input)?;
    let to_stdout = |p: &Option<PathBuf>| p.as_ref().is_some_and(|p| p.as_os_str() == "-");
    if to_stdout(&args.csv) && to_stdout(&args.means) {
        return Err(CliError::Input("--csv - and --means - cannot both go to standard output".into()));
    }
    if let Some(p) = &args.csv {
        output(&args.dir, p, args.force, |b| data.write_csv(b))?;
    }
    if let Some(p) = &args.means {
        output(&args.dir, p, args.force, |b| write_means(&data, b))?;
    }
    let summary = summarise(&data);
    if !summary.problems.is_empty() {
        eprintln!(
            "cobot study report: {} problem(s) found; {} trial(s) invalid, left out of every figure (listed in the report)",
            summary.problems.len(),
            summary.invalid_trials
        );
    }
    if !(to_stdout(&args.csv) || to_stdout(&args.means)) {
        match args.format {
            Format::Json => println!("{}", serde_json::to_string_pretty(&summary).expect("serializes")),
            Format::Table => print!("{}", render(&summary, false)),
            Format::Md => print!("{}", render(&summary, true)),
        }
    }
    if args.strict && !summary.problems.is_empty() {
        return Err(CliError::Input(format!("{} problem(s) found (--strict)", summary.problems.len())));
    }
    Ok(())
}

fn num(v: Option<f64>, places: usize) -> String {
    let Some(v) = v else { return "-".into() };
    let s = format!("{v:.places$}");
    // A difference of nothing rounds from -1e-17 to "-0.000": zero has no sign.
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

fn ci(e: &Estimate, places: usize) -> String {
    match (e.ci_low, e.ci_high) {
        (Some(l), Some(h)) => format!("[{l:.places$}, {h:.places$}]"),
        _ => "-".into(),
    }
}

/// One table as aligned text or as Markdown.
fn table(head: &[String], rows: &[Vec<String>], md: bool) -> String {
    let mut out = String::new();
    if md {
        out.push_str(&format!("| {} |\n", head.join(" | ")));
        out.push_str(&format!("|{}\n", head.iter().map(|_| "---|").collect::<String>()));
        for r in rows {
            out.push_str(&format!("| {} |\n", r.join(" | ")));
        }
        return out;
    }
    let widths: Vec<usize> =
        (0..head.len()).map(|i| rows.iter().map(|r| r[i].chars().count()).chain([head[i].chars().count()]).max().unwrap_or(0)).collect();
    let line =
        |cells: &[String]| cells.iter().zip(&widths).map(|(c, w)| format!("{c:<w$}")).collect::<Vec<_>>().join("  ").trim_end().to_string();
    out.push_str(&line(head));
    out.push('\n');
    for r in rows {
        out.push_str(&line(r));
        out.push('\n');
    }
    out
}

fn strings(xs: &[&str]) -> Vec<String> {
    xs.iter().map(|s| s.to_string()).collect()
}

fn render(s: &Summary, md: bool) -> String {
    let title = |t: &str| if md { format!("\n### {t}\n\n") } else { format!("\n{t}\n") };
    let mut out =
        format!("{} (version {}), {:?} design: {} participants, {} trials\n", s.study, s.version, s.design, s.participants, s.trials)
            .replace("Within", "within")
            .replace("Between", "between");
    if !s.problems.is_empty() {
        out.push_str(&title(&format!(
            "Problems ({}; {} trial(s) invalid, left out of every figure below)",
            s.problems.len(),
            s.invalid_trials
        )));
        for p in &s.problems {
            out.push_str(&format!("{}{}\n", if md { "- " } else { "" }, cobot::printable::printable(&p.to_string())));
        }
    }
    out.push_str(&title(
        "Per condition (C = T*/T; mean of the participants' means with a 95% CI over participants, Student's t; answers: mean of participants' means / median)",
    ));
    let mut head = strings(&["condition", "model", "trials", "participants", "C", "95% CI"]);
    if let Some(c) = s.conditions.first() {
        head.extend(c.questions.iter().map(|q| q.id.clone()));
    }
    let rows: Vec<Vec<String>> = s
        .conditions
        .iter()
        .map(|c| {
            let mut r =
                vec![c.condition.clone(), c.model.clone(), c.n.to_string(), c.participants.to_string(), num(c.c.mean, 3), ci(&c.c, 3)];
            r.extend(c.questions.iter().map(|q| format!("{} / {}", num(q.mean.mean, 2), num(q.median, 1))));
            r
        })
        .collect();
    out.push_str(&table(&head, &rows, md));
    if !s.paired.is_empty() {
        out.push_str(&title(&format!(
            "Within subjects: each participant's mean under A minus under B ({}; p Holm: {})",
            s.paired_test, s.correction
        )));
        let rows: Vec<Vec<String>> = s
            .paired
            .iter()
            .map(|p| {
                vec![
                    format!("{} - {}", p.a, p.b),
                    p.measure.clone(),
                    p.test.diff.n.to_string(),
                    num(p.test.diff.mean, 3),
                    ci(&p.test.diff, 3),
                    num(p.test.t, 2),
                    num(p.test.p, 4),
                    num(p.p_holm, 4),
                ]
            })
            .collect();
        out.push_str(&table(&strings(&["A - B", "measure", "pairs", "difference", "95% CI", "t", "p", "p Holm"]), &rows, md));
    }
    out.push_str(&title("Order effects: mean C by the position of the trial's condition (over participants' means)"));
    let rows: Vec<Vec<String>> =
        s.order.iter().map(|o| vec![o.position.to_string(), o.c.n.to_string(), num(o.c.mean, 3), ci(&o.c, 3)]).collect();
    out.push_str(&table(&strings(&["position", "participants", "C", "95% CI"]), &rows, md));
    out.push_str(&title("Mixed model"));
    out.push_str(&format!("{}\n", s.mixed_model));
    out
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn zero_has_no_sign_and_a_missing_value_is_a_dash() {
        assert_eq!(num(Some(-1e-17), 3), "0.000");
        assert_eq!(num(Some(-0.0), 2), "0.00");
        assert_eq!(num(Some(-0.0006), 3), "-0.001");
        assert_eq!(num(Some(2.5), 1), "2.5");
        assert_eq!(num(None, 2), "-");
    }
}
