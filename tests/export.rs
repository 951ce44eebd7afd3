//! `cobot export DIR --out OUTDIR` (issue 23 §3): tidy CSV that Python's
//! `csv` module loads with no options, every row from a file that
//! `replay --check` accepts, the columns those of assets/EPISODES.md.

mod common;
use common::{cobot, manifest_dir, scratch, stderr};
use std::path::Path;
use std::process::Command;

/// A directory of episodes: the three samples, one recorded by `sim` in a
/// subdirectory, and a file that is not an episode.
fn episodes(dir: &Path) {
    let eps = dir.join("eps");
    std::fs::create_dir_all(eps.join("sub")).unwrap();
    for f in ["sample-02-thesis-example.jsonl", "sample-03-split-the-work.jsonl", "sample-05-kitchen-counter.jsonl"] {
        std::fs::copy(manifest_dir().join("assets").join(f), eps.join(f)).unwrap();
    }
    let rec = eps.join("sub").join("fickle.jsonl");
    let o = cobot(&["sim", "03-split-the-work", "--model", "bayes", "--human", "fickle", "--record", rec.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(eps.join("broken.jsonl"), "{\"kind\":\"header\"}\n").unwrap();
}

/// Python's csv module, no options: per file its header and row count,
/// each column's kinds of value, and per episode file its steps.
const PYTHON: &str = r#"
import csv, json, sys
out = {}
for name in ["episodes.csv", "steps.csv"]:
    with open(sys.argv[1] + "/" + name, newline="") as f:
        rows = list(csv.DictReader(f))
        f.seek(0)
        header = next(csv.reader(f))
    def kind(v):
        if v == "": return None
        if v in ("true", "false"): return "bool"
        try: int(v); return "int"
        except ValueError: pass
        try: float(v); return "float"
        except ValueError: return "str"
    kinds = {c: sorted({k for k in (kind(r[c]) for r in rows) if k}) for c in header}
    out[name] = {"header": header, "rows": len(rows), "kinds": kinds}
with open(sys.argv[1] + "/steps.csv", newline="") as f:
    steps = {}
    for r in csv.DictReader(f):
        steps[r["file"]] = steps.get(r["file"], 0) + 1
with open(sys.argv[1] + "/episodes.csv", newline="") as f:
    out["T"] = {r["file"]: (int(r["T"]), steps.get(r["file"], 0)) for r in csv.DictReader(f)}
print(json.dumps(out))
"#;

fn python(out: &Path) -> serde_json::Value {
    let o = Command::new("python3").args(["-c", PYTHON, out.to_str().unwrap()]).output().expect("python3 runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The column names of a table of the export section of EPISODES.md.
fn documented(table: &str) -> Vec<String> {
    let doc = std::fs::read_to_string(manifest_dir().join("assets/EPISODES.md")).unwrap();
    let section = doc.split(&format!("### `{table}`")).nth(1).expect("the export section documents the file");
    let section = section.split("\n#").next().unwrap();
    section
        .lines()
        .filter(|l| l.starts_with("| `"))
        .flat_map(|l| l.split('|').nth(1).unwrap().split(',').map(|c| c.trim().trim_matches('`').to_string()).collect::<Vec<_>>())
        .collect()
}

#[test]
fn export_writes_tidy_tables_python_loads_with_no_options() {
    let dir = scratch("tidy");
    episodes(&dir);
    let out = dir.join("tables");
    let o = cobot(&["export", dir.join("eps").to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "a file was skipped: {}", stderr(&o));
    assert!(stderr(&o).contains("broken.jsonl"), "{}", stderr(&o));
    let py = python(&out);
    assert_eq!(py["episodes.csv"]["rows"], 4, "{py}");
    for table in ["episodes.csv", "steps.csv"] {
        let header: Vec<String> = serde_json::from_value(py[table]["header"].clone()).unwrap();
        assert_eq!(header, documented(table), "{table}: the header is the documented columns, in order");
        for (column, kinds) in py[table]["kinds"].as_object().unwrap() {
            let kinds: Vec<String> = serde_json::from_value(kinds.clone()).unwrap();
            let consistent = kinds.len() <= 1 || kinds == ["float", "int"];
            assert!(consistent, "{table}: {column} mixes {kinds:?}");
        }
    }
    // One steps row per step of each episode, and T as replay --check finds it.
    let t = py["T"].as_object().unwrap();
    assert_eq!(t.len(), 4);
    let total: u64 = t.values().map(|v| v[1].as_u64().unwrap()).sum();
    assert_eq!(py["steps.csv"]["rows"].as_u64().unwrap(), total);
    for (file, v) in t {
        assert_eq!(v[0], v[1], "{file}: T and its steps rows");
        let check = cobot(&["replay", file, "--check"]);
        assert!(check.status.success(), "{file}");
        let text = String::from_utf8_lossy(&check.stdout).to_string();
        assert!(text.contains(&format!("T = {} ", v[0])), "{file}: {text}");
    }
    let steps = std::fs::read_to_string(out.join("steps.csv")).unwrap();
    assert!(steps.contains(",interact,") && steps.contains("picks up") && steps.contains("delivers"), "{steps}");
}

#[test]
fn export_never_overwrites_nor_writes_among_the_episodes() {
    let dir = scratch("refusals");
    episodes(&dir);
    std::fs::remove_file(dir.join("eps/broken.jsonl")).unwrap();
    let (eps, out) = (dir.join("eps"), dir.join("out"));
    let export = |extra: &[&str]| cobot(&[&["export", eps.to_str().unwrap(), "--out", out.to_str().unwrap()][..], extra].concat());
    assert_eq!(export(&[]).status.code(), Some(0), "every file valid: exit 0");
    std::fs::write(out.join("steps.csv"), "mine").unwrap();
    let o = export(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(out.join("steps.csv")).unwrap(), "mine", "nothing lost");
    assert!(export(&["--force"]).status.success());
    assert_ne!(std::fs::read_to_string(out.join("steps.csv")).unwrap(), "mine");
    for inside in [eps.clone(), eps.join("tables"), eps.join("sub")] {
        let o = cobot(&["export", eps.to_str().unwrap(), "--out", inside.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", inside.display());
        assert!(stderr(&o).contains("inside"), "{}", stderr(&o));
    }
    assert!(!eps.join("tables").exists() && !eps.join("episodes.csv").exists() && !eps.join("sub/episodes.csv").exists());
    let o = cobot(&["export", dir.join("missing").to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}
