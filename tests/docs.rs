//! The README stays a page a newcomer reads in minutes, and every document
//! it points to is there.

mod common;

use std::collections::BTreeSet;

fn readme() -> String {
    std::fs::read_to_string(common::manifest_dir().join("README.md")).expect("README.md")
}

/// Every `assets/NAME.md` the text names.
fn assets_named(text: &str) -> BTreeSet<String> {
    text.match_indices("assets/")
        .filter_map(|(at, _)| {
            let name: String = text[at + 7..].chars().take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')).collect();
            name.strip_suffix('.').unwrap_or(&name).ends_with(".md").then(|| name.trim_end_matches('.').to_string())
        })
        .collect()
}

#[test]
fn the_readme_is_short() {
    let lines = readme().lines().count();
    assert!(lines <= 260, "README.md has {lines} lines: keep it a page (at most about 250); move detail to assets/*.md");
}

#[test]
fn every_document_the_readme_names_exists() {
    let named = assets_named(&readme());
    for name in &named {
        assert!(common::manifest_dir().join("assets").join(name).is_file(), "README.md names assets/{name}, which does not exist");
    }
}
