//! Sets `COBOT_VERSION`, the code version every episode and study row
//! records: the package version, with the git commit when it is known
//! (`0.1.0+g1a2b3c4d5e6f`). `COBOT_GIT_HASH` in the build's environment
//! names the commit (a build from a source archive); otherwise git is asked.
//! Without git, or outside a checkout, it is the package version alone.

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

fn main() {
    println!("cargo:rerun-if-env-changed=COBOT_GIT_HASH");
    println!("cargo:rerun-if-changed=build.rs");
    let from_env = std::env::var("COBOT_GIT_HASH").ok().filter(|h| !h.trim().is_empty());
    let hash = match from_env {
        Some(h) => commit(&h),
        None => {
            // Built again when HEAD moves: HEAD itself, the branch it names, packed refs.
            for file in ["HEAD", "packed-refs"] {
                if let Some(p) = git(&["rev-parse", "--git-path", file]) {
                    println!("cargo:rerun-if-changed={}", PathBuf::from(p).display());
                }
            }
            if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"])
                && let Some(p) = git(&["rev-parse", "--git-path", &branch])
            {
                println!("cargo:rerun-if-changed={}", PathBuf::from(p).display());
            }
            // Only this package's own checkout (not a repository it was copied into).
            let top = git(&["rev-parse", "--show-toplevel"]).and_then(|t| std::fs::canonicalize(t).ok());
            let here = std::env::var("CARGO_MANIFEST_DIR").ok().and_then(|d| std::fs::canonicalize(d).ok());
            if top.is_some() && top == here { git(&["rev-parse", "HEAD"]).and_then(|h| commit(&h)) } else { None }
        }
    };
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    match hash {
        Some(h) => println!("cargo:rustc-env=COBOT_VERSION={version}+g{h}"),
        None => println!("cargo:rustc-env=COBOT_VERSION={version}"),
    }
}
