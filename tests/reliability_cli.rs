//! Hostile conditions for the real binary: output that cannot be written,
//! escape sequences in files, bad files and bad parameters.

use std::fs::File;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

fn cobot_cmd(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cobot"));
    c.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn cobot(args: &[&str]) -> Output {
    cobot_cmd(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("reliability_cli").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_full_stdout_is_one_line_and_a_failure_not_a_panic() {
    for args in [&["gen", "--items", "2"][..], &["levels"], &["solve", "01-first-salad"], &["episodes", "tests/fixtures"]] {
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
