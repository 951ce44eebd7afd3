//! Episodes through the real binary: `sim --record`, `replay [--check]`,
//! `episodes`, and the samples shipped in `assets/`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{scratch, stderr, stdout};

fn cobot(args: &[&str], data_home: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cobot"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("XDG_DATA_HOME", data_home)
        .env("HOME", data_home)
        .output()
        .expect("runs cobot")
}

fn samples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "jsonl"))
        .collect();
    v.sort();
    v
}

#[test]
fn the_sample_episodes_replay_with_check() {
    let home = scratch("samples");
    let samples = samples();
    assert!(samples.len() >= 2, "assets/ ships sample episodes: {samples:?}");
    for s in &samples {
        let o = cobot(&["replay", s.to_str().unwrap(), "--check"], &home);
        assert!(o.status.success(), "{}: {}", s.display(), stderr(&o));
        let out = stdout(&o);
        assert!(out.contains("every recorded state matches"), "{out}");
        assert!(out.contains("T* = ") && out.contains("C = ") && out.contains("outcome "), "{out}");
        // Without --check: the step table and the outcome.
        let o = cobot(&["replay", s.to_str().unwrap(), "--table"], &home);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = stdout(&o);
        assert!(out.contains("T=0 ") && out.contains("outcome "), "{out}");
    }
}

#[test]
fn a_tampered_or_missing_file_fails_with_the_line() {
    let home = scratch("tampered");
    let sample = &samples()[0];
    let text = std::fs::read_to_string(sample).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut v: serde_json::Value = serde_json::from_str(&lines[3]).unwrap();
    v["human"] = if v["human"] == "Wait" { "Interact".into() } else { "Wait".into() };
    lines[3] = serde_json::to_string(&v).unwrap();
    let bad = home.join("bad.jsonl");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let o = cobot(&["replay", bad.to_str().unwrap(), "--check"], &home);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("bad.jsonl:4: step t=2") && err.contains("re-simulated"), "{err}");
    let o = cobot(&["replay", home.join("nope.jsonl").to_str().unwrap(), "--check"], &home);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nope.jsonl: no such episode file"), "{}", stderr(&o));
}

#[test]
fn a_cut_file_replays_as_incomplete() {
    let home = scratch("cut");
    let sample = &samples()[0];
    let bytes = std::fs::read(sample).unwrap();
    let cut = home.join("cut.jsonl");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let o = cobot(&["replay", cut.to_str().unwrap(), "--check"], &home);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("incomplete (the last line"), "{}", stdout(&o));
}

/// The file's lines with what differs between two runs of the same seed
/// (the start time, the measured decision times) blanked.
fn masked(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            for key in ["start_time", "decision_us"] {
                if v.get(key).is_some() {
                    v[key] = serde_json::Value::Null;
                }
            }
            v
        })
        .collect()
}

#[test]
fn sim_record_writes_a_file_that_checks_and_lists() {
    let home = scratch("sim_record");
    let a = home.join("a.jsonl");
    let b = home.join("b.jsonl");
    for f in [&a, &b] {
        let o = cobot(
            &["sim", "03-split-the-work", "--model", "goal", "--human", "boltzmann", "--seed", "4", "--record", f.to_str().unwrap()],
            &home,
        );
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("episode recorded in"), "{}", stderr(&o));
    }
    assert_eq!(masked(&a), masked(&b), "the same seed records the same episode");
    // Never overwrites.
    let o = cobot(&["sim", "03-split-the-work", "--record", a.to_str().unwrap()], &home);
    assert_ne!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("already exists"), "{}", stderr(&o));
    assert_eq!(masked(&a), masked(&b));

    // --record without a file: the episodes directory, named after the level.
    let dir = home.join("eps");
    let o = cobot(&["sim", "02-thesis-example", "--record", "--episodes", dir.to_str().unwrap()], &home);
    assert!(o.status.success(), "{}", stderr(&o));
    let files: Vec<String> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(files.len(), 1);
    assert!(files[0].starts_with("02-thesis-example-") && files[0].ends_with(".jsonl"), "{files:?}");
    let o = cobot(&["replay", dir.join(&files[0]).to_str().unwrap(), "--check"], &home);
    assert!(o.status.success(), "{}", stderr(&o));

    // Without --episodes: under $XDG_DATA_HOME.
    let o = cobot(&["sim", "01-first-salad", "--record"], &home);
    assert!(o.status.success(), "{}", stderr(&o));
    let default_dir = home.join("cobot").join("episodes");
    assert_eq!(std::fs::read_dir(&default_dir).unwrap().count(), 1);
    let o = cobot(&["episodes", "--json"], &home);
    assert!(o.status.success(), "{}", stderr(&o));
    let list: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(list.as_array().unwrap().len(), 1);
    assert_eq!(list[0]["outcome"], "success");
}

#[test]
fn episodes_lists_newest_first_and_flags_bad_files() {
    let home = scratch("list");
    let dir = home.join("eps");
    std::fs::create_dir_all(&dir).unwrap();
    // The samples, given start times in an order unlike their names.
    let times = ["2026-01-02T10:00:00Z", "2026-03-01T09:00:00+02:00", "2025-12-31T23:59:59Z"];
    let samples = samples();
    for (k, s) in samples.iter().enumerate() {
        let text = std::fs::read_to_string(s).unwrap();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut h: serde_json::Value = serde_json::from_str(&lines[0]).unwrap();
        h["start_time"] = times[k % times.len()].into();
        lines[0] = serde_json::to_string(&h).unwrap();
        std::fs::write(dir.join(format!("ep{k}.jsonl")), lines.join("\n") + "\n").unwrap();
    }
    let o = cobot(&["episodes", dir.to_str().unwrap(), "--json"], &home);
    assert!(o.status.success(), "{}", stderr(&o));
    let list: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let got: Vec<&str> = list.as_array().unwrap().iter().map(|e| e["start_time"].as_str().unwrap()).collect();
    let mut expected: Vec<&str> = times.iter().take(samples.len()).copied().collect();
    expected.sort_by_key(|t| std::cmp::Reverse(cobot::episode::Timestamp::parse(t).unwrap().instant()));
    assert_eq!(got, expected);
    for e in list.as_array().unwrap() {
        for key in ["level", "models", "human", "outcome", "T", "T*", "C", "file"] {
            assert!(e.get(key).is_some(), "{key} in {e}");
        }
    }
    let o = cobot(&["episodes", dir.to_str().unwrap()], &home);
    assert!(o.status.success());
    let table = stdout(&o);
    assert!(table.starts_with("date ") && table.contains("ep0.jsonl"), "{table}");

    std::fs::write(dir.join("broken.jsonl"), "not an episode\n").unwrap();
    let o = cobot(&["episodes", dir.to_str().unwrap()], &home);
    assert_eq!(o.status.code(), Some(2));
    assert!(stdout(&o).contains("INVALID broken.jsonl"), "{}", stdout(&o));
    assert!(stderr(&o).contains("1 of"), "{}", stderr(&o));

    let o = cobot(&["episodes", home.join("nowhere").to_str().unwrap()], &home);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no such directory"), "{}", stderr(&o));
}

#[test]
fn kill_9_loses_at_most_the_step_in_flight() {
    let home = scratch("kill");
    let file = home.join("killed.jsonl");
    // A slow episode: the search model on the biggest level.
    let mut child = Command::new(env!("CARGO_BIN_EXE_cobot"))
        .args(["sim", "13-banquet", "--model", "mcts", "--human", "random", "--seed", "3", "--record", file.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("XDG_DATA_HOME", &home)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait for the header and four whole steps (or the end), two minutes at most.
    let finished = common::poll("the header and four steps", std::time::Duration::from_secs(120), || {
        let lines = std::fs::read(&file).map(|b| b.iter().filter(|&&c| c == b'\n').count()).unwrap_or(0);
        if lines >= 5 {
            return Some(false);
        }
        child.try_wait().unwrap().map(|_| true)
    });
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let ep = cobot::episode::load(&file).unwrap();
    assert!(ep.total_steps() >= 4 || finished, "{} steps", ep.total_steps());
    let o = cobot(&["replay", file.to_str().unwrap(), "--check"], &home);
    assert!(o.status.success(), "{}", stderr(&o));
    if !ep.is_complete() {
        assert!(stdout(&o).contains("incomplete"), "{}", stdout(&o));
    }
}

#[test]
fn analyze_prints_the_metrics_of_an_episode_as_json_with_the_issue_keys() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot"))
        .args(["analyze", "assets/sample-02-thesis-example.jsonl", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    let mut want = vec![
        "file",
        "steps",
        "h_idle",
        "r_idle",
        "c_act",
        "f_del",
        "handover_ms",
        "collision_rate",
        "action_accuracy",
        "goal_accuracy",
        "belief_on_actual",
    ];
    want.sort();
    let mut got = keys.clone();
    got.sort();
    assert_eq!(got, want);
    assert_eq!(v["steps"], 10);
    assert!(v["f_del"].is_null() && v["handover_ms"].is_null(), "a simulated episode has no times");
    // Several files: an array; a file that is not an episode: status 2.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot")).args(["analyze", "assets", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v.as_array().unwrap().len() >= 3, "every sample of assets/");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot")).args(["analyze", "Cargo.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn the_same_level_under_both_rules_is_two_levels_for_t_star_and_the_best_score() {
    // Issue 11: `--collisions none` keeps the level's text (and its
    // level_hash); T* (20 under block, 18 under none) and a person's best C
    // go by the text and the rule.
    let home = scratch("two_rules");
    let dir = home.join("episodes");
    for (rule, file) in [("block", "a.jsonl"), ("none", "b.jsonl")] {
        let path = dir.join(file);
        let out = cobot(
            &[
                "sim",
                "levels/05-kitchen-counter.toml",
                "--model",
                "joint",
                "--human",
                "joint",
                "--collisions",
                rule,
                "--record",
                path.to_str().unwrap(),
            ],
            &home,
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let out = cobot(&["episodes", dir.to_str().unwrap(), "--json"], &home);
    assert!(out.status.success(), "both files are valid: {}{}", stdout(&out), stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let mut got: Vec<(String, u64)> =
        v.as_array().unwrap().iter().map(|s| (s["collisions"].as_str().unwrap().to_string(), s["T*"].as_u64().unwrap())).collect();
    got.sort();
    assert_eq!(got, [("block".to_string(), 20), ("none".to_string(), 18)]);
    let table = stdout(&cobot(&["episodes", dir.to_str().unwrap()], &home));
    assert!(table.contains("Kitchen counter [none]"), "{table}");

    let level = cobot::Level::parse(&std::fs::read_to_string("levels/05-kitchen-counter.toml").unwrap(), "05").unwrap();
    let none = level.clone().with_collisions(cobot::world::Collisions::None, "05").unwrap();
    assert_eq!(cobot::level::level_hash(&level.source), cobot::level::level_hash(&none.source));
    assert_ne!(cobot::episode::level_key(&level), cobot::episode::level_key(&none));
    // A person's perfect game without collisions is no best score under block.
    let people = home.join("people");
    let solver = std::sync::Arc::new(cobot::solver::Solver::new(&none));
    let params = cobot::ai::ModelParams::default();
    let h = cobot::episode::Header::new(
        &none,
        None,
        cobot::ai::ModelKind::Joint,
        params,
        cobot::episode::HumanSpec::Person,
        1,
        "2026-12-14T02:00:00Z".into(),
    );
    let mut rec = cobot::episode::RecordingSession::create_in(&people, solver.clone(), h).unwrap();
    for a in solver.joint_optimum().steps {
        rec.step(a, &Default::default(), 1).unwrap();
    }
    rec.finish().unwrap();
    let best = cobot::episode::best_scores(&people);
    assert_eq!((best.get(&cobot::episode::level_key(&none)), best.get(&cobot::episode::level_key(&level))), (Some(&1.0), None));
}

/// `cobot replay NAME` takes the name `cobot episodes` prints: it looks in
/// the same episodes directory (the default one, or `--episodes DIR`), with
/// or without `.jsonl`; a name found nowhere gets an error naming every
/// place it looked.
#[test]
fn replay_takes_the_names_episodes_prints_and_says_where_it_looked() {
    let home = scratch("replay_by_name");
    let o = cobot(&["sim", "01-first-salad", "--record"], &home);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = cobot(&["episodes"], &home);
    assert!(o.status.success(), "{}", stderr(&o));
    let listing = stdout(&o);
    let name = listing.lines().nth(1).and_then(|l| l.split_whitespace().last()).unwrap_or_else(|| panic!("a listed file:\n{listing}"));
    assert!(name.ends_with(".jsonl") && !name.contains('/'), "episodes prints a bare name: {listing}");
    for arg in [name, name.trim_end_matches(".jsonl")] {
        let o = cobot(&["replay", arg, "--check"], &home);
        assert!(o.status.success(), "replay {arg} --check: {}", stderr(&o));
        assert!(stdout(&o).contains("outcome success"), "{}", stdout(&o));
    }
    let other = home.join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::rename(home.join("cobot").join("episodes").join(name), other.join(name)).unwrap();
    let o = cobot(&["replay", name, "--check", "--episodes", other.to_str().unwrap()], &home);
    assert!(o.status.success(), "replay {name} --episodes DIR: {}", stderr(&o));
    let o = cobot(&["replay", "no-such-episode", "--check"], &home);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    let dir = home.join("cobot").join("episodes");
    assert!(
        err.contains("no-such-episode: no such episode file") && err.contains(&dir.join("no-such-episode.jsonl").display().to_string()),
        "the error says where it looked: {err}"
    );
}
