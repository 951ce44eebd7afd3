//! `cobot study`: run a study session with a participant, or report on a
//! study directory (format and design in assets/STUDY.md).

use std::path::PathBuf;

use cobot::stats::Estimate;
use cobot::study::report::{StudyData, Summary, summarise};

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

/// Summarise a study directory: per condition n, mean C with a 95% CI and
/// the answers; within subjects, paired differences with a CI and a paired
/// t-test; mean C by position in the order. `--csv` writes the tidy table.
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

fn report(args: ReportArgs) -> CliResult {
    let data = StudyData::read(&args.dir).map_err(CliError::Input)?;
    match args.csv.as_deref() {
        Some(p) if p.as_os_str() == "-" => return data.write_csv(std::io::stdout().lock()).map_err(CliError::Other),
        Some(p) => {
            let f = std::fs::File::create(p).map_err(|e| CliError::Other(format!("{}: {e}", p.display())))?;
            data.write_csv(std::io::BufWriter::new(f)).map_err(CliError::Other)?;
        }
        None => {}
    }
    let summary = summarise(&data);
    match args.format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&summary).expect("serializes")),
        Format::Table => print!("{}", render(&summary, false)),
        Format::Md => print!("{}", render(&summary, true)),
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
    out.push_str(&title("Per condition (C = T*/T, mean with 95% CI over trials; answers: mean / median)"));
    let mut head = strings(&["condition", "model", "n", "C", "95% CI"]);
    if let Some(c) = s.conditions.first() {
        head.extend(c.questions.iter().map(|q| q.id.clone()));
    }
    let rows: Vec<Vec<String>> = s
        .conditions
        .iter()
        .map(|c| {
            let mut r = vec![c.condition.clone(), c.model.clone(), c.n.to_string(), num(c.c.mean, 3), ci(&c.c, 3)];
            r.extend(c.questions.iter().map(|q| format!("{} / {}", num(q.mean, 2), num(q.median, 1))));
            r
        })
        .collect();
    out.push_str(&table(&head, &rows, md));
    if !s.paired.is_empty() {
        out.push_str(&title(&format!("Within subjects: each participant's mean under A minus under B ({})", s.paired_test)));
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
                ]
            })
            .collect();
        out.push_str(&table(&strings(&["A - B", "measure", "pairs", "difference", "95% CI", "t", "p"]), &rows, md));
    }
    out.push_str(&title("Order effects: mean C by the position of the trial's condition"));
    let rows: Vec<Vec<String>> =
        s.order.iter().map(|o| vec![o.position.to_string(), o.c.n.to_string(), num(o.c.mean, 3), ci(&o.c, 3)]).collect();
    out.push_str(&table(&strings(&["position", "n", "C", "95% CI"]), &rows, md));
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
