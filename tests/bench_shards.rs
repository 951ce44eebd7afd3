//! `cobot bench --shard I/N --raw FILE`, `--merge FILE...` (issue 23 §4)
//! and `--episodes-per-level` (issue 26 item 8), through the real binary.

mod common;
use common::{cobot_in, scratch, stderr, stdout};
use std::path::Path;

/// A small matrix with the deadline off (no decision falls back on the
/// clock, so every figure but the times depends on the levels and seeds).
const MATRIX: [&str; 12] =
    ["bench", "--matrix", "--models", "replan,goal", "--per-n", "2", "--items", "2..3", "--seed", "5", "--deadline-ms", "1000000"];

fn ok(dir: &Path, args: &[&str]) -> String {
    let o = cobot_in(dir, args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stdout(&o)
}

fn refused(dir: &Path, args: &[&str], why: &str) {
    let o = cobot_in(dir, args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stdout(&o));
    assert!(stderr(&o).contains(why), "{args:?}: {}", stderr(&o));
}

/// Three shards' raw files, and the unsharded run's output and raw file.
fn sharded(dir: &Path, base: &[&str], format: &[&str]) -> (String, String) {
    let whole = ok(dir, &[base, format, &["--raw", "all.csv"]].concat());
    for i in 1..=3 {
        ok(dir, &[base, &["--shard", &format!("{i}/3"), "--raw", &format!("s{i}.csv"), "--format", "csv"]].concat());
    }
    let merged = ok(dir, &[&["bench", "--merge", "s2.csv", "s1.csv", "s3.csv"][..], format].concat());
    (whole, merged)
}

/// The output without the summary line and the measured decision times
/// (Table 6.2, whose column widths follow its times, and the CSV's
/// `time_cells`).
fn untimed(out: &str, time_cells: &[usize]) -> Vec<String> {
    let mut in_times = false;
    out.lines()
        .filter(|l| {
            in_times = (in_times || l.starts_with("Table 6.2")) && !l.starts_with("Fluency");
            !in_times && !l.starts_with("cobot bench")
        })
        .map(|l| l.split(',').enumerate().filter(|(i, _)| !time_cells.contains(i)).map(|(_, c)| c).collect::<Vec<_>>().join(","))
        .collect()
}

#[test]
fn three_shards_merged_print_the_tables_of_the_unsharded_run() {
    let dir = scratch("three-shards");
    // The paired comparison has no times: byte for byte.
    let compare = ["bench", "--compare", "replan,goal", "--per-n", "2", "--items", "2..3", "--seed", "5", "--deadline-ms", "1000000"];
    let (whole, merged) = sharded(&dir, &compare, &["--format", "md"]);
    let body = |s: &str| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&whole), body(&merged));
    assert!(merged.contains("| fickle"), "{merged}");
    // The matrix: every column but the three measured times.
    for f in ["all.csv", "s1.csv", "s2.csv", "s3.csv"] {
        std::fs::remove_file(dir.join(f)).unwrap();
    }
    let (whole, merged) = sharded(&dir, &MATRIX, &["--format", "csv"]);
    assert_eq!(untimed(&whole, &[9, 10, 11]), untimed(&merged, &[9, 10, 11]));
    assert_eq!(whole.lines().count(), 1 + 3 * 2 * cobot::human::HumanKind::ALL.len(), "{whole}");
    // Merging the unsharded run's own raw file gives its output exactly, times too.
    assert_eq!(ok(&dir, &["bench", "--merge", "all.csv", "--format", "csv"]), whole);
}

#[test]
fn the_thesis_tables_and_their_second_rule_merge_too() {
    let dir = scratch("thesis-shards");
    let base = ["bench", "--per-n", "1", "--items", "2..4", "--seed", "8"];
    let (whole, merged) = sharded(&dir, &base, &[]);
    assert_eq!(whole.matches("Table 6.1").count(), 2, "{whole}");
    assert_eq!(untimed(&whole, &[]), untimed(&merged, &[]));
    let again = ok(&dir, &["bench", "--merge", "all.csv"]);
    assert_eq!(whole.lines().skip(1).collect::<Vec<_>>(), again.lines().skip(1).collect::<Vec<_>>());
}

#[test]
fn shards_are_validated() {
    let dir = scratch("shard-args");
    let small = ["bench", "--per-n", "1", "--items", "2..3"];
    for (bad, why) in
        [("0/3", "numbered from 1"), ("4/3", "does not exist"), ("1/0", "0 shards"), ("x", "expected I/N"), ("2/x", "not a number")]
    {
        refused(&dir, &[&small[..], &["--shard", bad]].concat(), why);
    }
    refused(&dir, &[&small[..], &["--shard", "3/3"]].concat(), "has only 2 levels");
    // Every level in exactly one shard: 2 levels over 2 shards, one each.
    for i in 1..=2 {
        let csv = ok(&dir, &[&small[..], &["--shard", &format!("{i}/2"), "--format", "csv"]].concat());
        assert!(csv.lines().skip(1).all(|l| l.split(',').nth(3) == Some("1")), "{csv}");
    }
}

#[test]
fn a_merge_refuses_what_is_not_one_run() {
    let dir = scratch("merge-refusals");
    let small = ["bench", "--per-n", "1", "--items", "2..3", "--format", "csv"];
    ok(&dir, &[&small[..], &["--seed", "1", "--shard", "1/2", "--raw", "a1.csv"]].concat());
    ok(&dir, &[&small[..], &["--seed", "1", "--shard", "2/2", "--raw", "a2.csv"]].concat());
    ok(&dir, &[&small[..], &["--seed", "2", "--shard", "2/2", "--raw", "b2.csv"]].concat());
    refused(&dir, &["bench", "--merge", "a1.csv", "b2.csv"], "different settings");
    refused(&dir, &["bench", "--merge", "a1.csv"], "shard 2/2 missing");
    refused(&dir, &["bench", "--merge", "a1.csv", "a2.csv", "a2.csv"], "shard 2/2 twice");
    refused(&dir, &["bench", "--merge", "a1.csv", "a2.csv", "--seed", "3"], "settings from the raw files");
    std::fs::write(dir.join("other.csv"), "n,ai\n2,goal\n").unwrap();
    refused(&dir, &["bench", "--merge", "a1.csv", "other.csv"], "not a raw file");
    let forged = std::fs::read_to_string(dir.join("a2.csv")).unwrap().replace("0.1.0", "9.9.9");
    std::fs::write(dir.join("forged.csv"), forged).unwrap();
    refused(&dir, &["bench", "--merge", "a1.csv", "forged.csv"], "written by cobot 9.9.9");
    // --raw never replaces a file without --force, and refuses before playing.
    let before = std::fs::read(dir.join("a1.csv")).unwrap();
    refused(&dir, &[&small[..], &["--seed", "1", "--shard", "1/2", "--raw", "a1.csv"]].concat(), "exists");
    assert_eq!(std::fs::read(dir.join("a1.csv")).unwrap(), before);
    ok(&dir, &[&small[..], &["--seed", "1", "--shard", "1/2", "--raw", "a1.csv", "--force"]].concat());
    assert!(ok(&dir, &["bench", "--merge", "a1.csv", "a2.csv", "--format", "csv"]).starts_with("n,ai,human"));
}

/// The raw rows as (level, ai, human, episode, C).
fn raw_c(path: &Path) -> Vec<(usize, String, String, usize, f64)> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (level, ai, human, episode, c) = (col("level"), col("ai"), col("human"), col("episode"), col("c"));
    r.records()
        .map(|x| {
            let x = x.unwrap();
            (x[level].parse().unwrap(), x[ai].to_string(), x[human].to_string(), x[episode].parse().unwrap(), x[c].parse().unwrap())
        })
        .collect()
}

#[test]
fn stochastic_humans_play_several_episodes_per_level_nested_in_the_levels() {
    let dir = scratch("episodes-per-level");
    let base = ["bench", "--matrix", "--models", "goal", "--humans", "greedy,fickle,random", "--per-n", "3", "--items", "2..2"];
    let csv = ok(&dir, &[&base[..], &["--episodes-per-level", "4", "--format", "csv", "--raw", "k4.csv"]].concat());
    let rows = raw_c(&dir.join("k4.csv"));
    let count = |h: &str| rows.iter().filter(|r| r.2 == h).count();
    assert_eq!((count("greedy"), count("fickle"), count("random")), (3, 12, 12), "deterministic humans play once");
    for human in ["fickle", "random"] {
        // The mean and its interval are over the 3 levels' means, not the 12 episodes.
        let means: Vec<f64> = (0..3)
            .map(|l| {
                let cs: Vec<f64> = rows.iter().filter(|r| r.0 == l && r.2 == human).map(|r| r.4).collect();
                cs.iter().sum::<f64>() / cs.len() as f64
            })
            .collect();
        let m = means.iter().sum::<f64>() / 3.0;
        let sd = (means.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 2.0).sqrt();
        let row: Vec<&str> = csv.lines().find(|l| l.starts_with(&format!("all,goal,{human},"))).unwrap().split(',').collect();
        assert_eq!(row[3], "3", "levels: {row:?}");
        let (mean_c, ci): (f64, f64) = (row[4].parse().unwrap(), row[5].parse().unwrap());
        assert!((mean_c - m).abs() < 1e-4, "{row:?} vs {m}");
        // t(2) 97.5% = 4.302653.
        assert!((ci - 4.302653 * sd / 3f64.sqrt()).abs() < 1e-4, "{row:?} vs sd {sd}");
    }
    // Episode 0 is the one-episode benchmark's episode: the same seed.
    ok(&dir, &[&base[..], &["--episodes-per-level", "1", "--format", "csv", "--raw", "k1.csv"]].concat());
    let one = raw_c(&dir.join("k1.csv"));
    assert_eq!(one.len(), 9);
    for r in &one {
        assert!(rows.contains(r), "{r:?} is episode 0 of the K = 4 run");
    }
    refused(&dir, &[&base[..], &["--episodes-per-level", "0"]].concat(), "episodes-per-level");
}
