//! Hostile conditions for the real binary: output that cannot be written,
//! escape sequences in files, bad files and bad parameters.

use std::fs::File;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

mod common;
use common::{cobot, cobot_cmd, scratch, stderr};

#[test]
fn a_full_stdout_is_one_line_and_a_failure_not_a_panic() {
    let help: [&[&str]; 4] = [&["--help"], &["--version"], &["sim", "--help"], &["help", "bench"]];
    for args in
        [&["gen", "--items", "2"][..], &["levels"], &["solve", "01-first-salad"], &["episodes", "tests/fixtures"]].into_iter().chain(help)
    {
        let o = cobot_cmd(args).stdout(File::create("/dev/full").unwrap()).output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("cobot: cannot write the output: No space left on device"), "{args:?}: {err}");
    }
}

#[test]
fn a_closed_pipe_ends_the_command_silently() {
    let mut child = cobot_cmd(&["levels"]).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    assert_ne!(o.status.code(), Some(101), "no panic");
}

/// `cobot ARGS` started with its stdout closed (`>&-`), through the shell.
fn with_stdout_closed(args: &[&str]) -> Output {
    let mut c = Command::new("sh");
    c.args(["-c", "exec \"$0\" \"$@\" >&-", env!("CARGO_BIN_EXE_cobot")]).args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    c.output().expect("sh runs")
}

#[test]
fn output_that_cannot_be_written_leaves_the_recorded_episode_whole() {
    // std opens /dev/null on a closed stdout before main: the output goes
    // nowhere, and never into the episode file.
    let dir = scratch("closed-stdout");
    let o = with_stdout_closed(&["sim", "01-first-salad", "--record", "--episodes", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A full stdout: the episode was finished before anything was printed.
    let o = cobot_cmd(&["sim", "01-first-salad", "--record", "--episodes", dir.to_str().unwrap(), "--seed", "1"])
        .stdout(File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).ends_with("cobot: cannot write the output: No space left on device (os error 28)\n"), "{}", stderr(&o));
    for file in std::fs::read_dir(&dir).unwrap() {
        let o = cobot(&["replay", file.unwrap().path().to_str().unwrap(), "--check"]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains("outcome success"));
    }
}

const EVIL: &str = "\\u001b]0;pwned\\u0007\\u001b[2J\\u009b31m";

/// A level whose name, description and legend carry escape sequences.
fn evil_level(dir: &std::path::Path) -> PathBuf {
    let path = dir.join("evil.toml");
    let text =
        format!("name = \"Evil {EVIL}\"\ndescription = \"d {EVIL}\"\nmap = \"\"\"\nRa.\nG.H\n\"\"\"\n[legend]\na = \"apple {EVIL}\"\n");
    std::fs::write(&path, text).unwrap();
    path
}

fn assert_no_controls(what: &str, o: &Output) {
    for (name, bytes) in [("stdout", &o.stdout), ("stderr", &o.stderr)] {
        let text = String::from_utf8_lossy(bytes);
        assert!(!text.chars().any(|c| c.is_control() && c != '\n'), "{what}: raw control characters on {name}: {text:?}");
    }
}

#[test]
fn escape_sequences_in_a_level_never_reach_the_terminal() {
    let dir = scratch("evil");
    let level = evil_level(&dir);
    let level = level.to_str().unwrap();
    let o = cobot(&["solve", level]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("Evil \\u{1b}]0;pwned\\u{7}"), "escaped, not dropped");
    assert_no_controls("solve", &o);
    assert_no_controls("levels", &cobot(&["levels", dir.to_str().unwrap()]));
    let eps = dir.join("episodes");
    let o = cobot(&["sim", level, "--model", "joint", "--human", "joint", "--record", "--episodes", eps.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_no_controls("sim", &o);
    assert_no_controls("episodes", &cobot(&["episodes", eps.to_str().unwrap()]));
    let file = std::fs::read_dir(&eps).unwrap().next().unwrap().unwrap().path();
    assert_no_controls("replay --check", &cobot(&["replay", file.to_str().unwrap(), "--check"]));
    assert_no_controls("replay --table", &cobot(&["replay", file.to_str().unwrap(), "--table"]));
}

#[test]
fn escape_sequences_in_a_bad_file_never_reach_the_terminal() {
    let dir = scratch("evil-bad");
    let bad = dir.join("bad\u{1b}[2J.toml");
    std::fs::write(&bad, "name = \"x\"\nmap = \"\"\"\nR\u{1b}[2J\n\"\"\"\n").unwrap();
    let o = cobot(&["solve", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_no_controls("solve (bad)", &o);
    assert_no_controls("levels (bad)", &cobot(&["levels", dir.to_str().unwrap()]));
    let ep = dir.join("bad\u{1b}]0;t\u{7}.jsonl");
    std::fs::write(&ep, "{\"kind\":\"header\",\"format\":1,\"cobot\":\"\u{1b}[2J\"}\n").unwrap();
    assert_no_controls("replay (bad)", &cobot(&["replay", ep.to_str().unwrap(), "--check"]));
    assert_no_controls("episodes (bad)", &cobot(&["episodes", dir.to_str().unwrap()]));
}

/// Records one `sim` episode of `level` into a fresh directory and returns its file.
fn recorded(name: &str, level: &str) -> (PathBuf, PathBuf) {
    let dir = scratch(name);
    let o = cobot(&["sim", level, "--model", "joint", "--human", "joint", "--record", "--episodes", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = std::fs::read_dir(&dir).unwrap().next().unwrap().unwrap().path();
    (dir, file)
}

/// The file with its footer line edited.
fn forge(file: &std::path::Path, f: impl Fn(&mut serde_json::Value)) {
    let text = std::fs::read_to_string(file).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut footer: serde_json::Value = serde_json::from_str(lines.last().unwrap()).unwrap();
    f(&mut footer);
    *lines.last_mut().unwrap() = footer.to_string();
    std::fs::write(file, lines.join("\n") + "\n").unwrap();
}

#[test]
fn a_forged_footer_is_listed_as_invalid_not_as_its_score() {
    let (dir, file) = recorded("forged-c", "03-split-the-work");
    forge(&file, |f| f["C"] = serde_json::json!(99.0));
    let o = cobot(&["episodes", dir.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2));
    assert!(out.contains("INVALID") && out.contains("the footer says C=99.0000"), "{out}");
    assert!(!out.contains("99.000 "), "{out}");

    // T* and C forged together so that C = T*/T holds: the recomputed T* tells.
    let (dir, file) = recorded("forged-t-star", "03-split-the-work");
    forge(&file, |f| {
        let t = f["T"].as_u64().unwrap();
        f["T*"] = serde_json::json!(t - 1);
        f["C"] = serde_json::json!(((t - 1) as f64 / t as f64 * 1e6).round() / 1e6);
    });
    let o = cobot(&["episodes", dir.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v[0]["error"].as_str().unwrap().contains("the footer says T*="), "{v}");
}

#[test]
fn a_level_with_fewer_steps_than_its_optimum_is_warned_about_and_not_simulated_or_benched() {
    let dir = scratch("short");
    let level = dir.join("short.toml");
    std::fs::write(&level, "name = \"Short\"\nmax_steps = 3\nmap = \"\"\"\nR.....a\nG.....H\n\"\"\"\n").unwrap();
    let o = cobot(&["sim", level.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("max_steps = 3 is below the joint optimum T* = "), "{}", stderr(&o));
    let o = cobot(&["levels", dir.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("WARNING: max_steps = 3 is below"));
    let o = cobot(&["solve", level.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("warning: max_steps = 3 is below"));
    // bench refuses it as sim does, naming the file, rather than scoring failures.
    let o = cobot(&["bench", "--levels", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("short.toml: max_steps = 3 is below the joint optimum"), "{}", stderr(&o));
}

#[test]
fn only_regular_files_of_sane_size_are_read() {
    let dir = scratch("not-regular");
    let fifo = dir.join("fifo.toml");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo with a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let empty = dir.join("empty");
    std::fs::create_dir(&empty).unwrap();
    for (args, expect) in [
        (vec!["solve", fifo.to_str().unwrap()], "fifo.toml: is not a regular file (a FIFO, a socket or a device)"),
        (vec!["solve", "/dev/zero"], "/dev/zero: is not a regular file"),
        (vec!["replay", fifo.to_str().unwrap(), "--check"], "fifo.toml: is not a regular file"),
        (vec!["replay", "/dev/zero", "--check"], "/dev/zero: is not a regular file"),
        (vec!["sim", "01-first-salad", "--human", &format!("profile:{}", fifo.display())], "fifo.toml: is not a regular file"),
        (vec!["sim", "01-first-salad", "--human", "profile:/dev/zero"], "/dev/zero: is not a regular file"),
        (vec!["sim", "01-first-salad", "--model", "bayes", "--human-model", "/dev/zero"], "/dev/zero: is not a regular file"),
        (vec!["solver-bench", "--per-n", "1", "--levels", empty.to_str().unwrap()], "empty: no *.toml level files"),
    ] {
        let o = cobot(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
    }
    let big = dir.join("big.toml");
    std::fs::write(&big, format!("name = \"x\"\n#{}\nmap = \"R.aG.H\"\n", "x".repeat(1 << 20))).unwrap();
    let o = cobot(&["solve", big.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("big.toml: is larger than 1 MB, the limit for a level file"), "{}", stderr(&o));
}

#[test]
fn an_episode_given_as_a_level_says_to_use_replay() {
    let o = cobot(&["solve", "tests/fixtures/hostile/bom.jsonl"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("(this looks like an episode file: use `cobot replay tests/fixtures/hostile/bom.jsonl`)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn absurd_parameters_are_refused_with_status_2() {
    for args in [
        &["sim", "01-first-salad", "--beta", "nan"][..],
        &["sim", "01-first-salad", "--beta", "inf"],
        &["sim", "01-first-salad", "--beta=-inf"],
        &["sim", "01-first-salad", "--beta=-1"],
        &["sim", "01-first-salad", "--model", "bayes", "--model-beta", "nan"],
        &["sim", "01-first-salad", "--model", "mcts", "--rollouts", "0"],
        &["bench", "--beta", "nan"],
        &["bench", "--threads", "0"],
        &["bench", "--threads", "10000"],
        &["bench", "--per-n", "0"],
        &["bench", "--per-n", "4294967296"],
        &["play", "--bench-render", "--bench-keys", "0"],
    ] {
        let o = cobot(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).starts_with("error: invalid value"), "{args:?}: {}", stderr(&o));
    }
    let (_, file) = recorded("record-exists", "01-first-salad");
    let o = cobot(&["sim", "01-first-salad", "--record", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("already exists; episodes are never overwritten"), "{}", stderr(&o));
}

#[test]
fn play_says_what_is_wrong_before_it_takes_the_terminal() {
    let dir = scratch("play");
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let log = dir.join("cobot.log");
    let (f, l) = (file.to_str().unwrap(), log.to_str().unwrap());
    let o = cobot(&["play", "01-first-salad", "--episodes", f, "--log", l]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("a-file: it is a file, not a directory; give --episodes DIR elsewhere or play with --no-record"),
        "{}",
        stderr(&o)
    );
    let bad_log = file.join("cobot.log");
    let o = cobot(&["play", "01-first-salad", "--no-record", "--log", bad_log.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("cobot: cannot write the log file "), "{}", stderr(&o));
    let o = cobot(&["play", "01-first-salad", "--no-record", "--log", l]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).trim(), "cobot: play needs a terminal; try `cobot sim LEVEL` to play a simulated human headless");
}

/// `study run` without a terminal says so, and opens no session (it logged
/// a resume and then failed with "No such device or address").
#[test]
fn study_run_without_a_terminal_says_it_needs_one_and_writes_nothing() {
    let dir = scratch("study-no-tty");
    let d = dir.to_str().unwrap();
    let o = cobot(&["study", "run", "assets/study-example.toml", "--participant", "P01", "--dir", d]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("cobot: study run needs a terminal;"), "{}", stderr(&o));
    assert!(!dir.join("P01").exists(), "no participant directory without a session");
    std::fs::remove_dir_all(&dir).ok();
}

/// A level whose exact solve would run for minutes, with a state cap that
/// stops it at once (1 MB: deterministic, unlike a time limit).
const SERPENTINE: &str = "tests/fixtures/serpentine.toml";

#[test]
fn sim_past_the_solve_budget_is_refused_naming_the_file_and_the_bounds() {
    let o = cobot(&["sim", SERPENTINE, "--solve-memory", "1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("serpentine.toml: T* not found within the solve budget (10 s, 1 MB): T* ≥ "), "{err}");
    assert!(err.contains("raise --solve-timeout or --solve-memory"), "{err}");
    assert!(o.stdout.is_empty());
}

#[test]
fn bench_skips_a_level_past_the_solve_budget_and_plays_the_others() {
    let dir = scratch("bench-budget");
    std::fs::copy(SERPENTINE, dir.join("serpentine.toml")).unwrap();
    std::fs::copy("levels/01-first-salad.toml", dir.join("01-first-salad.toml")).unwrap();
    let d = dir.to_str().unwrap();
    let o = cobot(&["bench", "--levels", d, "--solve-memory", "1", "--format", "csv"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let skipped: Vec<&str> = err.lines().filter(|l| l.starts_with("cobot bench: skipped ")).collect();
    assert_eq!(skipped.len(), 1, "{err}");
    assert!(skipped[0].contains("serpentine.toml: T* not found within the solve budget (10 s, 1 MB): T* ≥ "), "{err}");
    assert!(err.contains("1 levels of") && err.contains("(1 skipped: T* past the solve budget, 10 s, 1 MB)"), "{err}");
    assert!(String::from_utf8_lossy(&o.stdout).lines().any(|l| l.starts_with("all,")));
    std::fs::remove_file(dir.join("01-first-salad.toml")).unwrap();
    let o = cobot(&["bench", "--levels", d, "--solve-memory", "1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no levels to benchmark: 0 levels of"), "{}", stderr(&o));
}

/// An episode of the serpentine cut off after its header: a valid,
/// incomplete file whose level's T* needs minutes.
fn serpentine_episode(dir: &std::path::Path) -> PathBuf {
    let sample = std::fs::read_to_string("assets/sample-02-thesis-example.jsonl").unwrap();
    let mut header: serde_json::Value = serde_json::from_str(sample.lines().next().unwrap()).unwrap();
    let level = std::fs::read_to_string(SERPENTINE).unwrap();
    header["level_hash"] = serde_json::json!(format!("{:016x}", cobot::level::level_hash(&level)));
    header["level"] = serde_json::json!(level);
    let file = dir.join("serpentine.jsonl");
    std::fs::write(&file, format!("{header}\n")).unwrap();
    file
}

/// [`serpentine_episode`] ended at once (quit, T = 0) with `footer`'s par fields.
fn serpentine_quit(dir: &std::path::Path, name: &str, par: &str) -> PathBuf {
    let file = serpentine_episode(dir);
    let text = std::fs::read_to_string(&file).unwrap();
    let to = dir.join(name);
    std::fs::write(&to, format!("{text}{{\"kind\":\"footer\",\"outcome\":\"quit\",\"T\":0,{par},\"C\":null}}\n")).unwrap();
    std::fs::remove_file(file).unwrap();
    to
}

#[test]
fn an_episode_whose_t_star_is_past_the_budget_is_checked_against_the_bounds() {
    let dir = scratch("episode-budget");
    // Cut short: nothing is claimed, and the bounds are said as bounds.
    let file = serpentine_episode(&dir);
    let o = cobot(&["replay", file.to_str().unwrap(), "--check", "--solve-memory", "1"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.contains("outcome none: incomplete (no footer: the episode was not finished)   T = 0 so far   T* ≥ "), "{out}");
    assert!(out.contains("T* past the solve budget (10 s, 1 MB): its bounds are given, and C is scored against the lower one"), "{out}");
    std::fs::remove_file(file).unwrap();

    // A footer with bounds that the budget's bounds prove is checked; an
    // exact T* that they cannot prove is not taken at its word.
    let bounded = serpentine_quit(&dir, "bounded.jsonl", "\"T*\":1,\"T*_bounds\":{\"lower\":1,\"upper\":100000}");
    let o = cobot(&["replay", bounded.to_str().unwrap(), "--check", "--solve-memory", "1"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.contains("outcome quit   T = 0   T* ≥ ") && out.contains("C = -"), "{out}");
    assert!(out.lines().any(|l| l == "the footer's par is a bound (the recorder's solve ran out of budget): T* ≥ 1 ≤ 100000"), "{out}");
    let exact = serpentine_quit(&dir, "exact.jsonl", "\"T*\":900");
    let o = cobot(&["replay", exact.to_str().unwrap(), "--check", "--solve-memory", "1"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("exact.jsonl:2: its score cannot be checked: the footer says T*=900 but the solve budget proved only T* ≥ "),
        "{err}"
    );
    assert!(err.trim_end().ends_with("raise --solve-timeout or --solve-memory"), "{err}");

    let o = cobot(&["episodes", dir.to_str().unwrap(), "--solve-memory", "1"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(out.contains("INVALID exact.jsonl: ") && out.contains("its score cannot be checked"), "{out}");
    let row = out.lines().find(|l| l.ends_with("bounded.jsonl")).unwrap_or_else(|| panic!("{out}"));
    assert!(row.contains(" quit ") && row.contains(" ≥"), "the lower bound, marked: {row}");
    let o = cobot(&["episodes", dir.to_str().unwrap(), "--solve-memory", "1", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let b = v.as_array().unwrap().iter().find(|e| e["file"].as_str().is_some_and(|f| f.ends_with("bounded.jsonl"))).unwrap();
    assert!(b["T*_bounds"]["lower"].as_u64().is_some() && b["T*"] == b["T*_bounds"]["lower"], "{b}");
}

#[test]
fn a_footer_scored_against_bounds_is_checked_against_t_star_and_said() {
    let o = cobot(&["replay", "tests/fixtures/hostile/bounded-par.jsonl", "--check"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.contains("outcome success   T = 10   T* = 10   C = 1.000\n"), "the true C: {out}");
    assert!(
        out.contains(
            "the footer's par is a bound (the recorder's solve ran out of budget): T* ≥ 8 ≤ 12, its C = 0.800 scored against the lower one"
        ),
        "{out}"
    );
    let o = cobot(&["replay", "tests/fixtures/hostile/forged-bounds.jsonl", "--check"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).ends_with("forged-bounds.jsonl:12: the footer says T* ≥ 11 but the level's joint optimum is 10\n"),
        "{}",
        stderr(&o)
    );
}

/// `cobot ARGS` as a user without root's rights: as root through
/// `runuser -u nobody` (root reads and writes everything), else as is.
/// `None`, with the reason printed, when root cannot become nobody.
fn unprivileged(args: &[&str]) -> Option<Command> {
    // SAFETY: geteuid has no preconditions and cannot fail.
    if unsafe { libc::geteuid() } != 0 {
        return Some(cobot_cmd(args));
    }
    let bin = env!("CARGO_BIN_EXE_cobot");
    let works = Command::new("runuser").args(["-u", "nobody", "--", bin, "--version"]).output().is_ok_and(|o| o.status.success());
    if !works {
        eprintln!("skipped: running as root, and `runuser -u nobody` cannot run {bin}");
        return None;
    }
    let mut c = Command::new("runuser");
    c.args(["-u", "nobody", "--", bin]).args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    Some(c)
}

fn chmod(path: &std::path::Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

/// One line on stderr, status 2, nothing on stdout.
fn assert_one_line_input_error(what: &str, o: &Output) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{what}: {err}");
    assert_eq!(err.lines().count(), 1, "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    err
}

#[test]
fn a_place_that_cannot_be_written_or_read_is_said_before_anything_is_lost() {
    let dir = scratch("permissions");
    let (ro, episodes, levels) = (dir.join("ro"), dir.join("episodes"), dir.join("levels"));
    std::fs::create_dir_all(&ro).unwrap();
    let o = cobot(&["sim", "01-first-salad", "--record", "--episodes", episodes.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let recorded = std::fs::read_dir(&episodes).unwrap().next().unwrap().unwrap().path();
    std::fs::copy(&recorded, episodes.join("unreadable.jsonl")).unwrap();
    std::fs::create_dir_all(&levels).unwrap();
    std::fs::copy("levels/02-thesis-example.toml", levels.join("02.toml")).unwrap();
    std::fs::copy("levels/01-first-salad.toml", levels.join("01.toml")).unwrap();
    for d in [&dir, &episodes, &levels] {
        chmod(d, 0o755);
    }
    chmod(&ro, 0o555);
    chmod(&episodes.join("unreadable.jsonl"), 0o000);
    chmod(&levels.join("01.toml"), 0o000);
    chmod(&recorded, 0o644);
    chmod(&levels.join("02.toml"), 0o644);
    let run = |args: &[&str]| unprivileged(args).map(|mut c| c.output().expect("runs"));
    let ro_s = ro.to_str().unwrap();

    let Some(o) = run(&["sim", "01-first-salad", "--record", "--episodes", ro_s]) else { return };
    let err = assert_one_line_input_error("sim --record into ro", &o);
    assert!(err.contains("cannot record the episode: ") && err.contains("Permission denied"), "{err}");
    assert!(err.contains("record elsewhere (--episodes DIR or --record FILE), or leave out --record"), "{err}");
    assert!(o.stdout.is_empty(), "nothing is played before the recording can start");
    let o = run(&["sim", "01-first-salad", "--record", &format!("{ro_s}/x.jsonl")]).unwrap();
    assert_one_line_input_error("sim --record FILE in ro", &o);
    let o = run(&["gen", "--items", "2", "--out", &format!("{ro_s}/x.toml")]).unwrap();
    let err = assert_one_line_input_error("gen --out into ro", &o);
    assert!(err.contains("x.toml: cannot write: Permission denied"), "{err}");
    let o = run(&["fit", episodes.to_str().unwrap(), "--out", &format!("{ro_s}/p.toml")]).unwrap();
    let err = assert_one_line_input_error("fit --out into ro", &o);
    assert!(err.contains("p.toml: cannot write the profile: Permission denied"), "{err}");
    assert_eq!(std::fs::read_dir(&ro).unwrap().count(), 0, "nothing was written into ro");

    // A file that cannot be read is listed as such; the others still are.
    let o = run(&["episodes", episodes.to_str().unwrap()]).unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(out.contains("First salad") && out.contains("unreadable.jsonl: cannot read: Permission denied"), "{out}");
    let o = run(&["levels", levels.to_str().unwrap()]).unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(out.contains("The thesis's example") && out.contains("01.toml: cannot read: Permission denied"), "{out}");
    let o = run(&["replay", episodes.join("unreadable.jsonl").to_str().unwrap(), "--check"]).unwrap();
    let err = assert_one_line_input_error("replay of an unreadable file", &o);
    assert!(err.contains("cannot read: Permission denied"), "{err}");
    chmod(&ro, 0o755);
}
