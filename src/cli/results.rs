//! `cobot results`: writes `assets/RESULTS.md` from the benchmark's own
//! commands, and checks it. Each section is one `cobot bench` command line,
//! run by this very binary, its Markdown output taken as it is: the tables
//! are the bench's, never typed or re-rendered here, and the command shown
//! is the command that ran.
//!
//! `--check` runs the deterministic sections again and compares them with
//! the file. Figures that depend on the machine (anything in ms, µs or s,
//! the thread count, the version) are masked on both sides, so only a
//! changed result fails it; the timing sections are not run.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use super::results_glance::{comparison_reading, glance};
use super::{CliError, CliResult};

/// Write `assets/RESULTS.md` from the benchmark commands it lists, or check
/// that the file still says what they print.
///
/// Every table of the file is the Markdown output of one `cobot bench`
/// command, run by this binary and shown with its command line. The
/// deterministic ones (seeded, no deadline, `mcts` on a fixed number of
/// rollouts) are checked by `--check` (and by `cargo test --release --test
/// results`); the timing ones are marked as such and not checked.
///
/// Example: cargo run --release -- results
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Do not write: run the deterministic sections again and fail (status
    /// 1, with the lines that differ) when the file says otherwise.
    #[arg(long)]
    pub check: bool,
    /// The file to write or check.
    #[arg(long, default_value = "assets/RESULTS.md")]
    pub file: PathBuf,
    /// The README whose "Results at a glance" is read from the same tables.
    #[arg(long, default_value = "README.md")]
    pub readme: PathBuf,
    /// Only these sections (comma-separated, the names in the file's
    /// markers, e.g. `thesis,compare-none`): written, the others are kept
    /// from the file (`glance` alone: only the README's glance, from the
    /// file's tables); checked, the glance is checked when every section it
    /// reads is.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub only: Vec<String>,
}

/// The one command that regenerates the file, which every failed check names.
pub const REGENERATE: &str = "cargo run --release -- results";

/// One table of the file: a `cobot` command line and what it shows.
struct Section {
    /// The marker's name, unique in the file.
    name: &'static str,
    title: &'static str,
    /// What the table is and how to read it (no figures: those are in the table).
    about: &'static str,
    args: &'static [&'static str],
    /// Decision times on the wall clock: shown, never checked.
    timing: bool,
}

const HUMANS6: &str = "static,greedy,goal,joint,boltzmann,fickle";
const ADAPTIVE: &str = "replan,goal,joint,bayes,mcts";

const SECTIONS: &[Section] = &[
    Section {
        name: "thesis",
        title: "Tables 6.1 and 6.2 of the thesis, under both collision rules",
        about: "The thesis's problem set (350 random 5x5 levels, n = 2..8 items, 50 per n, seed 2026) and its pairings, \
                played first under our collision rule (`block`: the same target cell or a swap means both stay) and then, \
                on the same levels, in the thesis's world (`collisions = \"none\"`: the cooks may share a cell and pass \
                through each other). C = T*/T against the exact joint optimum; C_bsr = t_ideal/T against the `joint` \
                model with the same human (its median). The thesis's own C and t are in parentheses beside ours. \
                The thesis's models play as written: no deadline, no conflict rules, humans that never give way \
                (`push`). Table 6.2 is timing: its figures are this machine's and are not checked.",
        args: &["bench", "--format", "md"],
        timing: false,
    },
    Section {
        name: "compare-block",
        title: "Replanning against Goal-Predicting, paired by level, under `block`",
        about: "C of `replan` minus C of `goal` on the same level with the same simulated human (`yield` humans, the \
                conflict rules on), with a 95% interval and a paired t-test. The thesis's headline is that predicting \
                the partner's sub-goal (`goal`) beats predicting its next move (`replan`).",
        args: &["bench", "--compare", "replan,goal", "--episodes-per-level", "1", "--format", "md"],
        timing: false,
    },
    Section {
        name: "compare-none",
        title: "Replanning against Goal-Predicting, paired by level, in the thesis's world",
        about: "The same comparison under `collisions = \"none\"`, the world the thesis measured in.",
        args: &["bench", "--compare", "replan,goal", "--collisions", "none", "--episodes-per-level", "1", "--format", "md"],
        timing: false,
    },
    Section {
        name: "matrix",
        title: "Every AI model with every simulated human",
        about: "The thesis's problem set, every model but `mcts` (below, on the shipped and congested kitchens) with \
                every simulated human, `yield` humans and the conflict rules on, without a deadline \
                (`--deadline-ms 60000`) so that `joint` and `bayes` always decide exactly. Overall first, then per n. \
                The p50/p99 µs and AI ms/episode columns are timing and are not checked.",
        args: &[
            "bench",
            "--matrix",
            "--models",
            "static,replan,goal,joint,bayes",
            "--deadline-ms",
            "60000",
            "--episodes-per-level",
            "1",
            "--format",
            "md",
        ],
        timing: false,
    },
    Section {
        name: "conflicts-shipped",
        title: "Conflicts: the 16 shipped levels",
        about: "The adaptive models with the planning and noisy humans on the shipped levels, `yield` humans. `mcts` runs \
                a fixed 100 simulations per decision (`--rollouts 100`) and no model has a deadline, so every figure but \
                the times is the same on every run. `collide` is the share of steps in which a cook's move failed because \
                of the partner; `standoffs` the runs of 3 or more such steps per episode (assets/METRICS.md).",
        args: &[
            "bench",
            "--levels",
            "levels",
            "--matrix",
            "--models",
            ADAPTIVE,
            "--humans",
            HUMANS6,
            "--rollouts",
            "100",
            "--deadline-ms",
            "60000",
            "--episodes-per-level",
            "1",
            "--format",
            "md",
        ],
        timing: false,
    },
    Section {
        name: "conflicts-congested",
        title: "Conflicts: congested kitchens, humans who give way",
        about: "70 congested kitchens (`--style mixed`: corridor, doorway and pantry kitchens in turn, 7x4 to 9x5, \
                n = 2..8, 10 per n, seed 2026), `yield` humans. `--solve-timeout 600` keeps a loaded machine from \
                skipping a level whose T* takes long (the default budget is 10 s of wall clock).",
        args: &[
            "bench",
            "--style",
            "mixed",
            "--per-n",
            "10",
            "--matrix",
            "--models",
            ADAPTIVE,
            "--humans",
            HUMANS6,
            "--rollouts",
            "100",
            "--deadline-ms",
            "60000",
            "--solve-timeout",
            "600",
            "--episodes-per-level",
            "1",
            "--format",
            "md",
        ],
        timing: false,
    },
    Section {
        name: "conflicts-congested-push",
        title: "Conflicts: congested kitchens, humans who never give way",
        about: "The same kitchens with `push` humans, who never give way (the thesis's humans): a robot that has gone \
                into a one-cell passage first stays stuck there with any human but the ideal `joint` one.",
        args: &[
            "bench",
            "--style",
            "mixed",
            "--per-n",
            "10",
            "--matrix",
            "--models",
            ADAPTIVE,
            "--humans",
            HUMANS6,
            "--human-conflict",
            "push",
            "--rollouts",
            "100",
            "--deadline-ms",
            "60000",
            "--solve-timeout",
            "600",
            "--episodes-per-level",
            "1",
            "--format",
            "md",
        ],
        timing: false,
    },
    Section {
        name: "decision-times",
        title: "Decision times (timing: this machine, not checked)",
        about: "Each model's decision times on the shipped levels with the default 16 ms deadline and `mcts` on its \
                10 ms budget, as the game plays them: median, p99 and maximum on the wall clock and on the deciding \
                thread's processor time, and the decisions past the deadline (for `mcts`, past its budget + 1 ms). \
                They depend on the machine and its load; the processor-time columns show the models' own work.",
        args: &[
            "bench",
            "--levels",
            "levels",
            "--matrix",
            "--models",
            "static,replan,goal,joint,bayes,mcts",
            "--humans",
            HUMANS6,
            "--times",
            "--format",
            "md",
        ],
        timing: true,
    },
];

fn begin_marker(name: &str) -> String {
    format!("<!-- cobot results: {name} -->")
}

const END_MARKER: &str = "<!-- cobot results: end -->";

/// The processor time, user and system, of every child process that has
/// ended so far, in seconds: a measure of the work that the machine's load
/// does not inflate.
fn children_cpu_s() -> f64 {
    // SAFETY: an all-zero rusage is a valid value for getrusage to fill.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `usage` is a valid rusage to write to; RUSAGE_CHILDREN is POSIX.
    if unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) } != 0 {
        return 0.0;
    }
    let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 / 1e6;
    s(usage.ru_utime) + s(usage.ru_stime)
}

/// What one section took: wall clock and processor time, in seconds.
#[derive(Clone, Copy, Default)]
struct Took {
    wall_s: f64,
    cpu_s: f64,
}

/// Runs `cobot ARGS` with this binary: the block the file holds for it (the
/// command line, then its output) and what it took.
fn run_section(s: &Section) -> Result<String, CliError> {
    let exe = std::env::current_exe().map_err(|e| CliError::Other(format!("cannot find the cobot binary: {e}")))?;
    let (started, cpu) = (Instant::now(), children_cpu_s());
    let out = Command::new(&exe).args(s.args).output().map_err(|e| CliError::Other(format!("cannot run {}: {e}", exe.display())))?;
    let took = Took { wall_s: started.elapsed().as_secs_f64(), cpu_s: children_cpu_s() - cpu };
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        return Err(CliError::Other(format!("`cobot {}` failed ({}):\n{stderr}", s.args.join(" "), out.status)));
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    let mut block = format!(
        "cobot {}; {:.1} s of processor time, {:.1} s of wall clock{}.\n\n```sh\n$ cobot {}\n```\n\n",
        cobot::VERSION,
        took.cpu_s,
        took.wall_s,
        if s.timing { "; timing: not checked" } else { "" },
        s.args.join(" ")
    );
    block += stdout.trim_end();
    block += "\n";
    if let Some(reading) = comparison_reading(&stdout) {
        block += &format!("\n{reading}\n");
    }
    if !stderr.trim().is_empty() {
        block += "\nOn stderr:\n\n```\n";
        block += stderr.trim_end();
        block += "\n```\n";
    }
    Ok(block)
}

/// What a block says its command took, from its first line.
fn took_of(block: &str) -> Took {
    let line = block.lines().next().unwrap_or_default();
    let before = |what: &str| -> f64 { line.find(what).and_then(|at| line[..at].rsplit(' ').next()?.parse().ok()).unwrap_or(0.0) };
    Took { cpu_s: before(" s of processor time"), wall_s: before(" s of wall clock") }
}

/// The whole file from the sections' blocks.
fn document(blocks: &[String]) -> String {
    let checked = SECTIONS
        .iter()
        .zip(blocks)
        .filter(|(s, _)| !s.timing)
        .map(|(_, b)| took_of(b))
        .fold(Took::default(), |sum, t| Took { wall_s: sum.wall_s + t.wall_s, cpu_s: sum.cpu_s + t.cpu_s });
    let mut doc = String::from("# Results\n\n");
    doc += &format!(
        "Generated by `cobot results`; do not edit it by hand. Every table below is the output of the `cobot bench` \
         command shown above it, run by the build named above it, with the time it took. To regenerate the file after \
         a change to a model, a human, a level or the bench, run\n\n```sh\n{REGENERATE}\n```\n\nand commit it \
         (`-- results --only NAMES` runs only the sections named, by the names in the file's markers, and keeps the \
         others). `cobot results --check` (run by `cargo test --release --test results`, so by CI) runs the \
         deterministic sections again and fails, naming that command, when a figure differs; it also checks the \
         README's \"Results at a glance\", which is read from these tables. Figures in ms, µs or s, thread counts \
         and the version are masked, and the timing section is not run. The deterministic sections are seeded and \
         play without a deadline (`mcts` on a fixed number of simulations), so they are the same on every machine. \
         To keep the check within about two minutes of CI time, the comparison, matrix and conflict sections play \
         each level once per pairing (`--episodes-per-level 1`: the bench's default plays the humans who draw at \
         random 5 times per level) and the congested sets have 10 kitchens per n. \
         They took {:.0} s of processor time (so about {:.0} s on 2 idle cores) and {:.0} s of wall clock on the \
         2 cores of the development machine, shared with other work.\n\n",
        checked.cpu_s,
        checked.cpu_s / 2.0,
        checked.wall_s,
    );
    doc += "Sections:\n\n";
    for s in SECTIONS {
        doc += &format!("- [{}](#{})\n", s.title, anchor(s.title));
    }
    for (s, block) in SECTIONS.iter().zip(blocks) {
        doc += &format!("\n## {}\n\n{}\n\n", s.title, s.about);
        doc += &begin_marker(s.name);
        doc += "\n";
        doc += block;
        doc += END_MARKER;
        doc += "\n";
    }
    doc
}

/// GitHub's anchor for a heading: lower case, spaces to dashes, only
/// letters, digits, `-` and `_` kept.
fn anchor(title: &str) -> String {
    title
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The block between a section's markers in `doc`.
fn block_in<'a>(doc: &'a str, name: &str) -> Option<&'a str> {
    let begin = begin_marker(name);
    let start = doc.find(&begin)? + begin.len();
    let rest = doc[start..].strip_prefix('\n').unwrap_or(&doc[start..]);
    Some(&rest[..rest.find(END_MARKER)?])
}

fn is_time_unit(word: &str) -> bool {
    matches!(word, "s" | "ms" | "µs" | "us" | "ns" | "threads")
}

/// The words of `text`: runs of letters and digits (with `µ`).
fn words(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| !(c.is_alphanumeric() || c == 'µ')).filter(|w| !w.is_empty())
}

/// `line` with every machine-dependent figure replaced by `…`: in a
/// Markdown table, a whole cell that holds a time and every cell of a
/// column whose header names a time unit; elsewhere a number before a time
/// unit, and the version's commit.
fn mask_line(line: &str, timing_columns: &[usize]) -> String {
    if line.starts_with('|') {
        // Column widths follow the widest cell, a time among them.
        if line.chars().all(|c| matches!(c, '|' | '-' | ':' | ' ')) {
            return "|---|".to_string();
        }
        let cells: Vec<String> = line
            .trim_matches('|')
            .split('|')
            .enumerate()
            .map(|(i, cell)| {
                let cell = cell.trim();
                let timed = timing_columns.contains(&i) || has_timed_number(cell);
                if timed { "…".to_string() } else { cell.to_string() }
            })
            .collect();
        return format!("| {} |", cells.join(" | "));
    }
    let mut out = Vec::new();
    let tokens: Vec<&str> = line.split(' ').collect();
    for (i, token) in tokens.iter().enumerate() {
        let unit_after = tokens.get(i + 1).is_some_and(|next| words(next).next().is_some_and(is_time_unit));
        let masked = if unit_after && token.chars().any(|c| c.is_ascii_digit()) {
            "…".to_string()
        } else if let Some(at) = token.find("+g") {
            let rest = token[at + 2..].trim_start_matches(|c: char| c.is_ascii_hexdigit());
            format!("{}+g…{rest}", &token[..at])
        } else {
            token.to_string()
        };
        out.push(masked);
    }
    out.join(" ")
}

/// Whether a table cell holds a time: a number followed by a time unit.
fn has_timed_number(cell: &str) -> bool {
    let tokens: Vec<&str> = cell.split(' ').collect();
    tokens.windows(2).any(|w| w[0].chars().any(|c| c.is_ascii_digit()) && words(w[1]).next().is_some_and(is_time_unit))
}

/// `block` with its machine-dependent figures masked, line by line.
fn mask(block: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut timing_columns: Vec<usize> = Vec::new();
    let mut in_table = false;
    for line in block.lines() {
        let line = line.trim_end();
        if line.starts_with('|') && !in_table {
            // A table's header: the columns whose name is in a time unit.
            timing_columns =
                line.trim_matches('|').split('|').enumerate().filter(|(_, h)| words(h).any(is_time_unit)).map(|(i, _)| i).collect();
            in_table = true;
            out.push(mask_line(line, &[]));
            continue;
        }
        in_table = line.starts_with('|');
        out.push(mask_line(line, if in_table { &timing_columns } else { &[] }));
    }
    out
}

/// What differs between the file's block and the one run now, masked: at
/// most `limit` lines of it, as `-` (the file) and `+` (now).
fn differences(committed: &str, now: &str, limit: usize) -> Vec<String> {
    let (a, b) = (mask(committed), mask(now));
    let mut out = Vec::new();
    for i in 0..a.len().max(b.len()) {
        let (x, y) = (a.get(i), b.get(i));
        if x != y {
            if let Some(x) = x {
                out.push(format!("  line {}: - {x}", i + 1));
            }
            if let Some(y) = y {
                out.push(format!("  line {}: + {y}", i + 1));
            }
        }
        if out.len() >= limit {
            out.push("  …".to_string());
            break;
        }
    }
    out
}

/// The README's glance block, from the sections' blocks by name.
fn glance_of(blocks: &[(&Section, String)]) -> Result<String, CliError> {
    let output = |name: &str| blocks.iter().find(|(s, _)| s.name == name).map(|(_, b)| b.clone());
    glance(output)
        .ok_or_else(|| CliError::Other("a table the README's \"Results at a glance\" reads is missing from the bench's output".into()))
}

fn read(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
}

fn check(file: &Path, readme: &Path, only: &[String]) -> CliResult {
    let doc = read(file).map_err(|e| CliError::Input(format!("{e}; write it with `{REGENERATE}`")))?;
    let mut stale = Vec::new();
    let started = Instant::now();
    let mut blocks = Vec::new();
    for s in SECTIONS.iter().filter(|s| !s.timing && (only.is_empty() || only.iter().any(|n| n == s.name))) {
        let now = run_section(s)?;
        match block_in(&doc, s.name) {
            None => stale.push(format!("section `{}` ({}) is missing", s.name, s.title)),
            Some(committed) => {
                let diff = differences(committed, &now, 12);
                if !diff.is_empty() {
                    stale.push(format!("`cobot {}` prints other figures than the file:\n{}", s.args.join(" "), diff.join("\n")));
                }
            }
        }
        blocks.push((s, now));
    }
    if GLANCE_READS.iter().all(|name| blocks.iter().any(|(s, _)| s.name == *name)) {
        let glance_now = glance_of(&blocks)?;
        let text = read(readme)?;
        match block_in(&text, GLANCE) {
            Some(committed) if committed.trim_end() == glance_now.trim_end() => {}
            Some(committed) => stale.push(format!(
                "{}'s \"Results at a glance\" says other figures than the tables:\n{}",
                readme.display(),
                differences(committed, &glance_now, 12).join("\n")
            )),
            None => stale.push(format!("{} has no \"Results at a glance\" block ({})", readme.display(), begin_marker(GLANCE))),
        }
    }
    let (wall_s, cpu_s) = (started.elapsed().as_secs_f64(), children_cpu_s());
    if stale.is_empty() {
        println!(
            "{} and {}: every deterministic table is up to date ({wall_s:.1} s, {cpu_s:.1} s of processor time)",
            file.display(),
            readme.display()
        );
        return Ok(());
    }
    Err(CliError::Other(format!(
        "{} is out of date:\n{}\nRegenerate it with `{REGENERATE}` and commit it (never edit it by hand).",
        file.display(),
        stale.join("\n")
    )))
}

/// The marker name of the README's glance block.
const GLANCE: &str = "glance";

/// The sections the glance reads.
const GLANCE_READS: [&str; 4] = ["thesis", "compare-block", "compare-none", "matrix"];

/// `text` with the block between `name`'s markers replaced by `block`.
fn replace_block(text: &str, name: &str, block: &str) -> Option<String> {
    let begin = begin_marker(name);
    let start = text.find(&begin)? + begin.len();
    let end = start + text[start..].find(END_MARKER)?;
    Some(format!("{}\n{}\n{}", &text[..start], block.trim_end(), &text[end..]))
}

/// `--only`'s names, each a section's or `glance`.
fn check_names(only: &[String]) -> CliResult {
    match only.iter().find(|n| n.as_str() != GLANCE && !SECTIONS.iter().any(|s| s.name == n.as_str())) {
        None => Ok(()),
        Some(unknown) => {
            let names: Vec<&str> = SECTIONS.iter().map(|s| s.name).collect();
            Err(CliError::Input(format!("--only: no section `{unknown}`; the sections are {} (and `{GLANCE}`)", names.join(", "))))
        }
    }
}

pub fn run(args: Args) -> CliResult {
    check_names(&args.only)?;
    if args.check {
        return check(&args.file, &args.readme, &args.only);
    }
    let readme = read(&args.readme)?;
    let kept = if args.only.is_empty() { String::new() } else { read(&args.file)? };
    let started = Instant::now();
    let mut blocks = Vec::new();
    for s in SECTIONS {
        if args.only.is_empty() || args.only.iter().any(|n| n == s.name) {
            eprintln!("cobot results: cobot {}", s.args.join(" "));
            blocks.push(run_section(s)?);
        } else {
            let block = block_in(&kept, s.name).ok_or_else(|| {
                CliError::Input(format!(
                    "{} has no section `{}` to keep; regenerate it all with `{REGENERATE}`",
                    args.file.display(),
                    s.name
                ))
            })?;
            blocks.push(block.to_string());
        }
    }
    let named: Vec<(&Section, String)> = SECTIONS.iter().zip(&blocks).map(|(s, b)| (s, b.clone())).collect();
    let readme = replace_block(&readme, GLANCE, &glance_of(&named)?).ok_or_else(|| {
        CliError::Input(format!("{} has no block {} … {END_MARKER} to write the glance into", args.readme.display(), begin_marker(GLANCE)))
    })?;
    let write =
        |path: &Path, text: &str| std::fs::write(path, text).map_err(|e| CliError::Other(format!("cannot write {}: {e}", path.display())));
    write(&args.file, &document(&blocks))?;
    write(&args.readme, &readme)?;
    println!("{} and {}: written in {:.1} s", args.file.display(), args.readme.display(), started.elapsed().as_secs_f64());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const OUTPUT: &str = "cobot bench: 350 levels; 6 pairings; push humans; 2 threads; 12.6 s\n\n\
        | n   | ai     | C     | p50 µs | AI ms/episode | collide |\n\
        |-----|--------|-------|--------|---------------|---------|\n\
        | all | replan | 0.885 | 13.7   | 0.992         | 4.3%    |\n\
        \n| n | Replanning |\n|---|---|\n| n=2 | 0.93 ms (0.63 s) 4/34 µs |\n";

    #[test]
    fn times_threads_and_the_commit_are_masked_and_figures_are_not() {
        let masked = mask(OUTPUT).join("\n");
        assert!(masked.contains("push humans; … threads; … s"), "{masked}");
        assert!(masked.contains("| all | replan | 0.885 | … | … | 4.3% |"), "{masked}");
        assert!(masked.contains("| n=2 | … |"), "{masked}");
        assert_eq!(mask_line("cobot 0.1.0+g1ad15b8e0f1a, 12.3 s.", &[]), "cobot 0.1.0+g…, … s.");
        // Another machine, another load: the same.
        let slower = OUTPUT
            .replace("12.6 s", "88.0 s")
            .replace("13.7", "40.2")
            .replace("0.63 s) 4/34", "0.63 s) 9/80")
            .replace("2 threads", "8 threads");
        assert!(differences(OUTPUT, &slower, 10).is_empty());
        // A longer time widens its column, and with it the header and the rule.
        let wider = OUTPUT
            .replace("| n=2 | 0.93 ms (0.63 s) 4/34 µs |", "| n=2 | 10.93 ms (0.63 s) 40/340 µs |")
            .replace("|---|---|\n| n=2", "|-----|------|\n| n=2")
            .replace("| n | Replanning |", "| n   | Replanning     |");
        assert!(differences(OUTPUT, &wider, 10).is_empty(), "{:?}", differences(OUTPUT, &wider, 10));
    }

    #[test]
    fn a_changed_figure_is_a_difference() {
        let changed = OUTPUT.replace("0.885", "0.886");
        let diff = differences(OUTPUT, &changed, 10);
        assert_eq!(diff.len(), 2, "{diff:?}");
        assert!(diff[0].contains("- | all | replan | 0.885") && diff[1].contains("+ | all | replan | 0.886"), "{diff:?}");
        assert!(!differences(OUTPUT, &OUTPUT.replace("4.3%", "4.4%"), 10).is_empty());
    }

    #[test]
    fn the_glance_block_is_replaced_and_nothing_else() {
        let readme = "# cobot\n\n<!-- cobot results: glance -->\nold\n<!-- cobot results: end -->\n\n## Layout\n";
        let new = replace_block(readme, GLANCE, "- new\n").expect("the markers");
        assert_eq!(new, "# cobot\n\n<!-- cobot results: glance -->\n- new\n<!-- cobot results: end -->\n\n## Layout\n");
        assert_eq!(block_in(&new, GLANCE), Some("- new\n"));
        assert_eq!(replace_block("no markers", GLANCE, "x"), None);
    }

    #[test]
    fn a_block_is_read_back_between_its_markers() {
        let blocks: Vec<String> = SECTIONS
            .iter()
            .map(|s| {
                format!(
                    "cobot 0.1.0; 2.5 s of processor time, 9.0 s of wall clock.\n\n```sh\n$ cobot {}\n```\n\nrow of {}\n",
                    s.args.join(" "),
                    s.name
                )
            })
            .collect();
        let doc = document(&blocks);
        let took = took_of(&blocks[0]);
        assert_eq!((took.cpu_s, took.wall_s), (2.5, 9.0));
        assert!(
            doc.contains(&format!("They took {:.0} s of processor time", 2.5 * SECTIONS.iter().filter(|s| !s.timing).count() as f64)),
            "{doc}"
        );
        for (s, block) in SECTIONS.iter().zip(&blocks) {
            assert_eq!(block_in(&doc, s.name), Some(block.as_str()), "{}", s.name);
        }
        let names: std::collections::HashSet<_> = SECTIONS.iter().map(|s| s.name).collect();
        assert_eq!(names.len(), SECTIONS.len(), "section names are unique");
        assert!(GLANCE_READS.iter().all(|n| names.contains(n)), "the glance reads sections that exist");
    }
}
