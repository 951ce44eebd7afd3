//! A decision every frame: `--deadline-ms` on the command line and in the
//! episode header, and the deadline kept on an injected clock.

use std::process::{Command, Output};

use cobot::episode::Episode;
use serde_json::Value;

fn cobot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cobot")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("cobot-deadline-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_deadline_that_is_not_a_positive_number_is_refused_with_status_2() {
    for bad in ["0", "nan", "-1", "-0.5", "inf", "abc", ""] {
        for command in [&["sim", "01-first-salad"][..], &["bench", "--per-n", "1"], &["play", "01-first-salad"]] {
            let mut args = command.to_vec();
            let flag = format!("--deadline-ms={bad}");
            args.push(&flag);
            let o = cobot(&args);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
            let first = stderr(&o).lines().next().unwrap_or_default().to_string();
            assert!(first.starts_with("error: invalid value") && first.contains("is not a deadline"), "{args:?}: {first}");
        }
    }
}

#[test]
fn the_episode_header_records_the_deadline() {
    let dir = scratch("header");
    let file = dir.join("e.jsonl");
    let o = cobot(&["sim", "01-first-salad", "--model", "joint", "--deadline-ms", "7.5", "--record", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&file).unwrap();
    let header: Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(header["model_params"]["deadline_ms"].as_f64(), Some(7.5), "{header}");
    let o = cobot(&["replay", file.to_str().unwrap(), "--check"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn episodes_written_before_the_deadline_load_with_the_default() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample-03-split-the-work.jsonl");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(!text.lines().next().unwrap().contains("deadline_ms"), "the sample predates the deadline");
    let episode: Episode = cobot::episode::load(&path).unwrap();
    assert_eq!(episode.header.model_params.deadline_ms, cobot::ai::deadline::DEFAULT_DEADLINE_MS);
}
