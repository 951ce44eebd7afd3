//! The modules' imports have no cycles through the reporting layers: the
//! rules every agent obeys live in `world` and `level`, so the agents
//! (`agent`, `ai`) never import `metrics` (which measures them) and the
//! solver never imports `episode` (which records its figures). Read from
//! the `crate::` paths of the sources, so a new import fails here, naming
//! the file and line.

use std::path::Path;

/// Every `crate::MODULE` a source file names (in `use` lines and in paths),
/// with its line number; comments are skipped.
fn crate_refs(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let tail = &rest[at + "crate::".len()..];
            let name: String = tail.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            if !name.is_empty() {
                out.push((i + 1, name));
            }
            rest = tail;
        }
        // `use crate::{a, b::c}` names several modules.
        if let Some(group) = code.trim_start().strip_prefix("use crate::{") {
            for part in group.split(',') {
                let name: String = part.trim().chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                if !name.is_empty() {
                    out.push((i + 1, name));
                }
            }
        }
    }
    out
}

/// The `.rs` files under `src/DIR` (or the file `src/DIR.rs`).
fn sources(module: &str) -> Vec<std::path::PathBuf> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    let file = src.join(format!("{module}.rs"));
    if file.is_file() {
        out.push(file);
    }
    let mut stack = vec![src.join(module)];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Where a module of `from` imports one of `forbidden`: "file:line: crate::name".
fn violations(from: &[&str], forbidden: &[&str]) -> Vec<String> {
    let mut found = Vec::new();
    for module in from {
        let files = sources(module);
        assert!(!files.is_empty(), "no sources for module {module}");
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            for (line, name) in crate_refs(&text) {
                if forbidden.contains(&name.as_str()) {
                    found.push(format!("{}:{line}: crate::{name}", f.display()));
                }
            }
        }
    }
    found
}

#[test]
fn the_parser_finds_imports_in_every_form() {
    let text = "use crate::metrics::Collisions;\nuse crate::{episode::x, world};\n// crate::tui in a comment\nlet a = crate::metrics::move_failed(x);\n";
    let refs: Vec<String> = crate_refs(text).into_iter().map(|(l, n)| format!("{l}:{n}")).collect();
    assert_eq!(refs, ["1:metrics", "2:episode", "2:world", "4:metrics"]);
}

#[test]
fn agents_and_models_do_not_import_the_measures() {
    let found = violations(&["agent", "ai", "human"], &["metrics", "bench", "episode", "tui", "cli"]);
    assert!(found.is_empty(), "the step rules belong in world, not metrics:\n{}", found.join("\n"));
}

#[test]
fn the_solver_and_the_rules_do_not_import_the_episodes() {
    let found = violations(&["solver", "world", "level", "grid", "hash"], &["episode", "metrics", "session", "sim", "bench", "tui", "cli"]);
    assert!(found.is_empty(), "the level hash belongs in level, not episode:\n{}", found.join("\n"));
}

#[test]
fn the_core_looks_up_no_platform_directories() {
    // The command line finds the data and cache directories and passes paths in.
    let mut found = Vec::new();
    for module in ["episode", "solver", "session", "sim", "world", "level", "ai", "agent", "human", "metrics"] {
        for f in sources(module) {
            for (i, line) in std::fs::read_to_string(&f).unwrap().lines().enumerate() {
                if line.split("//").next().unwrap_or("").contains("directories::") {
                    found.push(format!("{}:{}", f.display(), i + 1));
                }
            }
        }
    }
    assert!(found.is_empty(), "platform directories looked up in the core:\n{}", found.join("\n"));
}
