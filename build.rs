//! Sets `COBOT_VERSION`, the code version every episode and study row
//! records: the package version, with the git commit when it is known
//! (`0.1.0+g1a2b3c4d5e6f`). `COBOT_GIT_HASH` in the build's environment
//! names the commit (a build from a source archive); otherwise git is asked.
//! Without git, or outside a checkout, it is the package version alone.
//!
//! A build with nothing changed must not run this again: cargo treats a
//! watched file that does not exist as changed, so only files that exist
//! are named (`.git/packed-refs` is absent in a checkout whose refs are not
//! packed; in a git worktree `.git` is a file and git resolves the paths).

use std::path::PathBuf;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    (out.status.success() && !text.trim().is_empty()).then(|| text.trim().to_string())
}

/// A commit as the version's build metadata: hex digits only, 12 of them.
fn commit(hash: &str) -> Option<String> {
    let hash: String = hash.trim().chars().take(12).collect();
    (hash.len() >= 7 && hash.chars().all(|c| c.is_ascii_hexdigit())).then_some(hash)
}

/// Whether the package is a checkout's top (not a directory copied into some
/// other repository, whose commits say nothing about this code).
fn own_checkout() -> bool {
    let top = git(&["rev-parse", "--show-toplevel"]).and_then(|t| std::fs::canonicalize(t).ok());
    let here = std::env::var("CARGO_MANIFEST_DIR").ok().and_then(|d| std::fs::canonicalize(d).ok());
    top.is_some() && top == here
}

/// The files whose change moves HEAD, those that exist: HEAD itself, the
/// branch's loose ref or else the packed refs that hold it, and HEAD's
/// reflog (a commit on a branch held only in packed refs writes a loose ref
/// that did not exist before, and appends to the reflog).
fn head_files() -> Vec<PathBuf> {
    let path = |name: &str| git(&["rev-parse", "--git-path", name]).map(PathBuf::from);
    let mut files = vec![path("HEAD"), path("logs/HEAD")];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        let loose = path(&branch).filter(|p| p.is_file());
        files.push(loose.or_else(|| path("packed-refs")));
    }
    files.into_iter().flatten().filter(|p| p.is_file()).collect()
}

fn main() {
    println!("cargo:rerun-if-env-changed=COBOT_GIT_HASH");
    println!("cargo:rerun-if-changed=build.rs");
    let from_env = std::env::var("COBOT_GIT_HASH").ok().filter(|h| !h.trim().is_empty());
    let hash = match from_env {
        Some(h) => commit(&h),
        None if own_checkout() => {
            for file in head_files() {
                println!("cargo:rerun-if-changed={}", file.display());
            }
            git(&["rev-parse", "HEAD"]).and_then(|h| commit(&h))
        }
        None => None,
    };
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    match hash {
        Some(h) => println!("cargo:rustc-env=COBOT_VERSION={version}+g{h}"),
        None => println!("cargo:rustc-env=COBOT_VERSION={version}"),
    }
}
