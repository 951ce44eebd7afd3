//! Bad input, bounded and consistent across the commands (issue 27, item
//! 18): each test names what used to go wrong.

use std::path::Path;

mod common;
use common::{cobot, manifest_dir, scratch, stderr, stdout};

const SAMPLE: &str = "assets/sample-02-thesis-example.jsonl";

#[test]
fn fit_out_dash_writes_the_profile_to_standard_output() {
    let dir = scratch("fit-dash");
    let o = common::cobot_in(&dir, &["fit", manifest_dir().join(SAMPLE).to_str().unwrap(), "--out", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("beta"), "the profile on stdout: {}", stdout(&o));
    assert!(stderr(&o).contains("profile written to standard output"), "{}", stderr(&o));
    assert!(!dir.join("-").exists(), "no file named -");
}

#[cfg(unix)]
#[test]
fn fit_skips_fifos_and_link_loops_and_counts_an_episode_once() {
    let dir = scratch("fit-odd");
    let eps = dir.join("eps");
    std::fs::create_dir_all(&eps).unwrap();
    std::fs::copy(manifest_dir().join(SAMPLE), eps.join("a.jsonl")).unwrap();
    assert!(std::process::Command::new("mkfifo").arg(eps.join("fifo.jsonl")).status().unwrap().success());
    std::os::unix::fs::symlink(eps.join("loop.jsonl"), eps.join("loop.jsonl")).unwrap();
    std::os::unix::fs::symlink(eps.join("a.jsonl"), eps.join("b.jsonl")).unwrap();
    let a = eps.join("a.jsonl");
    let o = cobot(&["fit", eps.to_str().unwrap(), a.to_str().unwrap(), "--out", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains(" in 1 episodes"), "a.jsonl, b.jsonl (a link to it) and a.jsonl again are one episode: {}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn analyze_counts_an_episode_once() {
    let dir = scratch("analyze-once");
    let a = dir.join("a.jsonl");
    std::fs::copy(manifest_dir().join(SAMPLE), &a).unwrap();
    std::os::unix::fs::symlink(&a, dir.join("b.jsonl")).unwrap();
    let once = cobot(&["analyze", a.to_str().unwrap(), "--csv"]);
    let thrice = cobot(&["analyze", a.to_str().unwrap(), dir.to_str().unwrap(), "--csv"]);
    assert!(once.status.success() && thrice.status.success(), "{}{}", stderr(&once), stderr(&thrice));
    assert_eq!(stdout(&thrice).lines().count(), stdout(&once).lines().count(), "{}", stdout(&thrice));
}

#[cfg(unix)]
#[test]
fn solve_names_a_link_loop_as_what_it_is() {
    let dir = scratch("solve-loop");
    let l = dir.join("loop.toml");
    std::os::unix::fs::symlink(&l, &l).unwrap();
    let o = cobot(&["solve", l.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!stderr(&o).contains("no such level file"), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot read"), "{}", stderr(&o));
}

#[test]
fn solver_bench_refuses_an_invalid_level_as_bench_does() {
    let dir = scratch("solver-bench");
    std::fs::write(dir.join("bad.toml"), "name = \"bad\"\nmap = \"\"\"\nRa!\nG.H\n\"\"\"\n").unwrap();
    for cmd in ["bench", "solver-bench"] {
        let o = cobot(&[cmd, "--levels", dir.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}{}", stdout(&o), stderr(&o));
        assert!(stderr(&o).contains("bad.toml"), "{cmd}: {}", stderr(&o));
    }
}

#[test]
fn a_solve_timeout_is_bounded() {
    for bad in ["1e-300", "0.0001", "1e9"] {
        let o = cobot(&["solve", "01-first-salad", "--solve-timeout", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let e = stderr(&o);
        assert!(e.contains("is not between 0.001 and 604800 seconds") && e.len() < 400, "{bad}: {e}");
    }
    assert!(cobot(&["solve", "01-first-salad", "--solve-timeout", "0.5"]).status.success());
}

/// The sample with its header's `start_time` set to `time`.
fn with_start_time(dir: &Path, time: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(manifest_dir().join(SAMPLE)).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut h: serde_json::Value = serde_json::from_str(&lines[0]).unwrap();
    h["start_time"] = time.into();
    lines[0] = serde_json::to_string(&h).unwrap();
    let path = dir.join("ep.jsonl");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    path
}

#[test]
fn start_time_must_be_a_time() {
    let dir = scratch("start-time");
    assert!(cobot::episode::load(&with_start_time(&dir, "2026-12-24T14:00:00+01:00")).is_ok());
    let e = cobot::episode::load(&with_start_time(&dir, "yesterday\u{1b}[2J")).unwrap_err().to_string();
    assert!(e.contains("ep.jsonl:1:") && e.contains("start_time \"yesterday\\u{1b}[2J\" is not an RFC 3339 time"), "{e}");
}

#[test]
fn episodes_does_not_solve_the_level_of_an_incomplete_episode() {
    let dir = scratch("incomplete");
    let text = std::fs::read_to_string(manifest_dir().join(SAMPLE)).unwrap();
    let header = text.lines().next().unwrap();
    std::fs::write(dir.join("header-only.jsonl"), format!("{header}\n")).unwrap();
    std::fs::write(dir.join("complete.jsonl"), &text).unwrap();
    let mut solved = 0;
    let list = cobot::episode::list_with(&dir, &mut |level| {
        solved += 1;
        cobot::episode::bounded_par(level)
    })
    .unwrap();
    assert_eq!(list.len(), 2);
    assert_eq!(solved, 1, "only the complete episode's level is solved");
    let incomplete = list.iter().find(|(p, _)| p.ends_with("header-only.jsonl")).unwrap().1.as_ref().unwrap();
    assert_eq!((incomplete.t_star, incomplete.c, incomplete.complete), (None, None, false));
}

#[test]
fn bidi_marks_and_line_separators_are_escaped() {
    for c in ['\u{200e}', '\u{200f}', '\u{061c}', '\u{2028}', '\u{2029}'] {
        let shown = cobot::printable::printable(&format!("salad{c}")).into_owned();
        assert_eq!(shown, format!("salad\\u{{{:x}}}", c as u32));
    }
}
