//! The real `cobot bench` binary: formats, the CSV columns, and figures that
//! do not depend on the number of threads.

use serde_json::Value;

mod common;
use common::cobot;

fn ok(args: &[&str]) -> String {
    let o = cobot(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).expect("UTF-8 output")
}

const HEADER: &str = "n,ai,human,levels,mean_c,ci95_c,mean_c_bsr,success_rate,mean_steps,decision_p50_us,decision_p99_us,episode_ai_ms,collision_rate,standoffs,median_c_bsr,h_idle,r_idle,c_act,action_accuracy,goal_accuracy,belief_on_actual";

/// The CSV rows without the three timing columns.
fn figures(csv: &str) -> Vec<String> {
    csv.lines().skip(1).map(|l| l.split(',').take(9).collect::<Vec<_>>().join(",")).collect()
}

#[test]
fn the_csv_has_exactly_the_issue_columns_and_a_row_per_n_and_pairing() {
    let csv = ok(&["bench", "--per-n", "2", "--items", "2..3", "--format", "csv"]);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(HEADER));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // n = 2, 3 and all, times the thesis's five columns and our skipping variant.
    assert_eq!(rows.len(), 3 * 6, "{csv}");
    assert!(rows.iter().all(|r| r.len() == 21));
    for r in &rows {
        let rate: f64 = r[12].parse().unwrap();
        let standoffs: f64 = r[13].parse().unwrap();
        assert!((0.0..=1.0).contains(&rate) && standoffs >= 0.0, "{r:?}");
    }
    assert_eq!(rows.iter().filter(|r| r[0] == "all").count(), 6);
    assert!(rows.iter().any(|r| r[1] == "static-skip" && r[2] == "static-skip"));
    assert!(rows.iter().any(|r| r[1] == "static" && r[2] == "none"));
    assert!(rows.iter().any(|r| r[1] == "joint" && r[2] == "goal"));
    for r in &rows {
        let levels: usize = r[3].parse().unwrap();
        assert_eq!(levels, if r[0] == "all" { 4 } else { 2 });
        let c: f64 = r[4].parse().unwrap();
        assert!(c > 0.0 && c <= 1.0, "{r:?}");
    }
}

#[test]
fn the_interval_of_c_is_students_t_not_1_96() {
    // One level per n: the n rows are each level's C, and the "all" row's
    // interval over two levels is t(1) = 12.706 standard errors, |C1 - C2| / 2.
    let csv = ok(&["bench", "--matrix", "--models", "replan,goal", "--per-n", "1", "--items", "2..3", "--format", "csv", "--seed", "3"]);
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let c = |n: &str, ai: &str, h: &str| -> f64 { rows.iter().find(|r| (r[0], r[1], r[2]) == (n, ai, h)).unwrap()[4].parse().unwrap() };
    let mut spread = 0;
    for all in rows.iter().filter(|r| r[0] == "all") {
        let (c2, c3) = (c("2", all[1], all[2]), c("3", all[1], all[2]));
        let ci: f64 = all[5].parse().unwrap();
        assert!((ci - 12.706205 * (c2 - c3).abs() / 2.0).abs() < 1e-3, "{all:?}: C {c2} and {c3}");
        spread += usize::from((c2 - c3).abs() > 0.01);
    }
    assert!(spread > 0, "some pairing differs between the two levels: {csv}");
}

#[test]
fn figures_other_than_times_do_not_depend_on_threads() {
    let base = ["bench", "--per-n", "3", "--items", "2..4", "--format", "csv", "--seed", "9"];
    let one = ok(&[&base[..], &["--threads", "1"]].concat());
    let two = ok(&[&base[..], &["--threads", "2"]].concat());
    assert_eq!(figures(&one), figures(&two));
    let again = ok(&[&base[..], &["--threads", "2"]].concat());
    assert_eq!(figures(&two), figures(&again));
    let other_seed = ok(&["bench", "--per-n", "3", "--items", "2..4", "--format", "csv", "--seed", "10"]);
    assert_ne!(figures(&two), figures(&other_seed), "the seed chooses the levels");
}

#[test]
fn the_matrix_plays_every_model_with_every_human() {
    let csv = ok(&["bench", "--matrix", "--per-n", "1", "--items", "2..2", "--format", "csv"]);
    let all: Vec<(String, String)> = csv
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("all,"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[1].to_string(), f[2].to_string())
        })
        .collect();
    for m in cobot::ai::ModelKind::ALL {
        for h in cobot::human::HumanKind::ALL {
            assert!(all.contains(&(m.name().to_string(), h.name().to_string())), "{} + {} missing", m.name(), h.name());
        }
    }
}

#[test]
fn table_md_and_json_formats() {
    let args = ["bench", "--per-n", "1", "--items", "2..3"];
    let table = ok(&args);
    assert!(table.contains("Table 6.1") && table.contains("Table 6.2"), "{table}");
    assert!(table.contains("(0.67)"), "the thesis's value beside ours: {table}");
    let md = ok(&[&args[..], &["--format", "md"]].concat());
    assert!(md.lines().any(|l| l.starts_with("| n=2")), "{md}");
    let json: Value = serde_json::from_str(ok(&[&args[..], &["--format", "json"]].concat()).trim()).unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3 * 6);
    assert!(rows.iter().any(|r| r["n"] == "all"));
    assert!(rows.iter().any(|r| r["n"] == 2));
    assert!(json["thesis"].as_array().unwrap().iter().any(|t| t["c"] == 0.87));
}

#[test]
fn shipped_levels_and_bad_input() {
    let dir = std::env::temp_dir().join(format!("cobot-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["01-first-salad.toml", "02-thesis-example.toml"] {
        std::fs::copy(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("levels").join(f), dir.join(f)).unwrap();
    }
    let csv = ok(&["bench", "--levels", dir.to_str().unwrap(), "--format", "csv"]);
    assert!(csv.lines().any(|l| l.starts_with("2,static,none,2,")), "{csv}");
    std::fs::write(dir.join("03-broken.toml"), "name = \"x\"\nmap = \"\"\"\nRH\n\"\"\"\n").unwrap();
    let o = cobot(&["bench", "--levels", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("03-broken.toml"));
    let o = cobot(&["bench", "--items", "5..2"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn compare_pairs_two_models_by_level_with_every_human() {
    let csv = ok(&["bench", "--per-n", "2", "--items", "2..3", "--compare", "replan,goal", "--format", "csv"]);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("a,b,human,levels,mean_c_a,mean_c_b,diff,ci95_low,ci95_high,t,p,p_holm,better,same,worse"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), cobot::human::HumanKind::ALL.len(), "one row per simulated human: {csv}");
    for r in &rows {
        assert_eq!((r[0], r[1], r[3]), ("replan", "goal", "4"), "{r:?}");
        let (a, b, d): (f64, f64, f64) = (r[4].parse().unwrap(), r[5].parse().unwrap(), r[6].parse().unwrap());
        assert!((a - b - d).abs() < 1e-3, "the mean difference is the difference of the means: {r:?}");
        let counts: usize = r[12..15].iter().map(|c| c.parse::<usize>().unwrap()).sum();
        assert_eq!(counts, 4);
    }
    // Holm over the humans: the k-th smallest p of m times m - k + 1, step-down, at most 1.
    let mut ps: Vec<(f64, f64)> =
        rows.iter().filter(|r| !r[10].is_empty()).map(|r| (r[10].parse().unwrap(), r[11].parse().unwrap())).collect();
    assert!(rows.iter().all(|r| r[10].is_empty() == r[11].is_empty()), "{csv}");
    ps.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut running: f64 = 0.0;
    for (k, (p, adjusted)) in ps.iter().enumerate() {
        running = running.max(((ps.len() - k) as f64 * p).min(1.0));
        assert!((adjusted - running).abs() < 1e-3 && *adjusted >= *p, "{csv}");
    }
    for bad in [&["--compare", "goal"][..], &["--compare", "goal,goal"][..]] {
        let o = cobot(&[&["bench", "--per-n", "1", "--items", "2..2"][..], bad].concat());
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn plain_bench_prints_the_thesis_tables_under_both_rules_with_fluency() {
    let out = ok(&["bench", "--per-n", "2", "--items", "2..3"]);
    assert_eq!(out.matches("Table 6.1").count(), 2, "{out}");
    assert_eq!(out.matches("Fluency and prediction").count(), 2, "{out}");
    assert!(out.contains("collisions = \"none\""), "{out}");
    let one = ok(&["bench", "--per-n", "2", "--items", "2..3", "--collisions", "none"]);
    assert_eq!(one.matches("Table 6.1").count(), 1, "a rule given: that rule only");
}

#[test]
fn analyze_reproduces_the_bench_figures_of_the_same_episodes() {
    // bayes with the greedy human is deterministic, so `sim` plays the very
    // episode `bench --levels` plays (the matrix's conflict rules and yield
    // humans are sim's defaults). Issue 11: within ±0.01.
    let dir = tempfile::tempdir().unwrap();
    for level in ["03-split-the-work", "05-kitchen-counter", "10-full-plate"] {
        let only = dir.path().join(level);
        std::fs::create_dir(&only).unwrap();
        std::fs::copy(format!("levels/{level}.toml"), only.join("l.toml")).unwrap();
        let csv = ok(&["bench", "--levels", only.to_str().unwrap(), "--models", "bayes", "--humans", "greedy", "--format", "json"]);
        let bench: Value = serde_json::from_str(&csv).unwrap();
        let row = bench["rows"].as_array().unwrap().iter().find(|r| r["n"] == "all").unwrap().clone();
        let file = dir.path().join(format!("{level}.jsonl"));
        ok(&["sim", &format!("levels/{level}.toml"), "--model", "bayes", "--human", "greedy", "--record", file.to_str().unwrap()]);
        let analyzed: Value = serde_json::from_str(&ok(&["analyze", file.to_str().unwrap(), "--json"])).unwrap();
        for key in ["h_idle", "r_idle", "c_act", "collision_rate", "action_accuracy", "goal_accuracy", "belief_on_actual"] {
            let (a, b) = (analyzed[key].as_f64(), row[key].as_f64());
            assert!(a.is_some() && b.is_some(), "{level} {key}: analyze {a:?}, bench {b:?}");
            assert!((a.unwrap() - b.unwrap()).abs() <= 0.01, "{level} {key}: analyze {a:?}, bench {b:?}");
        }
        assert_eq!(analyzed["steps"].as_f64(), row["mean_steps"].as_f64(), "{level}: the same episode");
    }
}
