//! `build.rs`: a second build with nothing changed runs nothing (cargo
//! reruns a build script whose watched file is missing, so it must name only
//! files that exist), with loose refs, with packed refs and in a git
//! worktree; and a commit still rebuilds, so the version follows HEAD.
//! The build script is cobot's own, in a tiny crate of its own (no
//! dependencies, its own target directory): seconds, not a cobot build.

mod common;

use std::path::Path;
use std::process::Command;

fn run(dir: &Path, program: &str, args: &[&str]) -> String {
    let out = Command::new(program)
        .args(args)
        .current_dir(dir)
        .env_remove("COBOT_GIT_HASH")
        .env_remove("GIT_DIR")
        .env_remove("GIT_WORK_TREE")
        .env_remove("GIT_INDEX_FILE")
        .output()
        .unwrap_or_else(|e| panic!("{program} runs: {e}"));
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{program} {args:?} in {} failed:\n{text}", dir.display());
    text
}

fn git(dir: &Path, args: &[&str]) -> String {
    run(dir, "git", args)
}

/// `cargo build -v` of the probe crate in `dir`: its output.
fn build(dir: &Path, target: &Path) -> String {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    run(dir, &cargo, &["build", "-v", "--offline", "--target-dir", &target.display().to_string()])
}

/// Builds twice: the first may rebuild, the second must be fresh.
fn second_build_is_a_no_op(dir: &Path, target: &Path, case: &str) -> String {
    let first = build(dir, target);
    let second = build(dir, target);
    assert!(
        second.contains("Fresh probe") && !second.contains("Compiling probe") && !second.contains("Dirty probe"),
        "{case}: the second build with nothing changed was not a no-op:\n{second}"
    );
    first
}

#[test]
fn a_second_build_with_nothing_changed_runs_nothing() {
    if Command::new("git").arg("--version").output().is_err() {
        eprintln!("git is not installed: build.rs falls back to the package version, nothing to test");
        return;
    }
    let root = common::scratch("probe");
    let (repo, target) = (root.join("repo"), root.join("target"));
    std::fs::create_dir_all(repo.join("src")).unwrap();
    std::fs::copy(common::manifest_dir().join("build.rs"), repo.join("build.rs")).unwrap();
    std::fs::write(repo.join("Cargo.toml"), "[package]\nname = \"probe\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n[workspace]\n")
        .unwrap();
    std::fs::write(repo.join("src/lib.rs"), "pub const VERSION: &str = env!(\"COBOT_VERSION\");\n").unwrap();
    std::fs::write(repo.join(".gitignore"), "Cargo.lock\n").unwrap();
    git(&repo, &["init", "-q", "-b", "main"]);
    for (key, value) in [("user.name", "probe"), ("user.email", "probe@example.org"), ("commit.gpgsign", "false")] {
        git(&repo, &["config", key, value]);
    }
    git(&repo, &["add", "-A"]);
    git(&repo, &["commit", "-q", "-m", "probe"]);

    // Loose refs only: no packed-refs file, the case the old build.rs rebuilt every time.
    assert!(!repo.join(".git/packed-refs").exists());
    second_build_is_a_no_op(&repo, &target, "loose refs");

    // Packed refs only: the branch's loose ref is gone.
    git(&repo, &["pack-refs", "--all"]);
    assert!(repo.join(".git/packed-refs").exists() && !repo.join(".git/refs/heads/main").exists());
    second_build_is_a_no_op(&repo, &target, "packed refs");

    // A commit on a branch held only in packed refs still rebuilds.
    git(&repo, &["commit", "-q", "--allow-empty", "-m", "moved"]);
    let after_commit = second_build_is_a_no_op(&repo, &target, "after a commit");
    assert!(after_commit.contains("Compiling probe"), "a commit did not rebuild, the version would be stale:\n{after_commit}");

    // A git worktree, where `.git` is a file.
    git(&repo, &["worktree", "add", "-q", "-b", "other", "../wt"]);
    let worktree = root.join("wt");
    assert!(worktree.join(".git").is_file());
    second_build_is_a_no_op(&worktree, &target, "a git worktree");
}
