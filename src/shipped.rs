//! The levels shipped in `levels/`, embedded in the binary so that a level's
//! name works from any directory. A test keeps this list equal to the files.

use crate::level::{Level, LevelError};

/// One shipped level: its file name in `levels/` and its text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShippedLevel {
    /// File name, e.g. `01-first-salad.toml`.
    pub file: &'static str,
    pub text: &'static str,
}

impl ShippedLevel {
    /// The file name without `.toml`, e.g. `01-first-salad`.
    pub fn stem(&self) -> &'static str {
        self.file.strip_suffix(".toml").unwrap_or(self.file)
    }
}

macro_rules! shipped {
    ($($file:literal),* $(,)?) => {
        &[$(ShippedLevel { file: $file, text: include_str!(concat!("../levels/", $file)) }),*]
    };
}

/// Every shipped level, in play order (file-name order).
pub const LEVELS: &[ShippedLevel] = shipped![
    "01-first-salad.toml",
    "02-thesis-example.toml",
    "03-split-the-work.toml",
    "04-human-corner.toml",
    "05-kitchen-counter.toml",
    "06-narrow-corridor.toml",
    "07-garden-salad.toml",
    "08-two-goals.toml",
    "09-seven-veg.toml",
    "10-full-plate.toml",
    "11-pantry.toml",
    "12-big-kitchen.toml",
    "13-banquet.toml",
    "14-doorway.toml",
    "15-two-ends.toml",
    "16-two-doors.toml",
];

/// The shipped level named by its file name (`01-first-salad.toml`), its
/// stem (`01-first-salad`), optionally prefixed by `levels/`, its number
/// (`6` or `06`), or a part of its name that only it has (`banquet`), since
/// that is what a person types after reading `cobot levels`.
pub fn find(name: &str) -> Option<&'static ShippedLevel> {
    let name = name.strip_prefix("levels/").unwrap_or(name);
    if let Some(exact) = LEVELS.iter().find(|l| l.file == name || l.stem() == name) {
        return Some(exact);
    }
    if let Ok(number) = name.parse::<usize>() {
        let prefix = format!("{number:02}-");
        return LEVELS.iter().find(|l| l.file.starts_with(&prefix));
    }
    match candidates(name)[..] {
        [only] => Some(only),
        _ => None,
    }
}

/// The shipped levels whose stem contains `name`, ignoring case: what a
/// name that is not exact could have meant.
pub fn candidates(name: &str) -> Vec<&'static ShippedLevel> {
    let name = name.to_lowercase();
    if name.is_empty() {
        return Vec::new();
    }
    LEVELS.iter().filter(|l| l.stem().to_lowercase().contains(&name)).collect()
}

/// Parses a shipped level; errors name it as `levels/<file>`.
pub fn load(level: &ShippedLevel) -> Result<Level, LevelError> {
    Level::parse(level.text, &format!("levels/{}", level.file))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_level_is_found_by_its_number_or_a_part_of_its_name_only_it_has() {
        assert_eq!(find("02").map(|l| l.stem()), Some("02-thesis-example"));
        assert_eq!(find("6").map(|l| l.stem()), Some("06-narrow-corridor"));
        assert_eq!(find("levels/13-banquet.toml").map(|l| l.stem()), Some("13-banquet"));
        assert_eq!(find("Banquet").map(|l| l.stem()), Some("13-banquet"));
        assert_eq!(find("99"), None);
        // "two" is in three names: ambiguous, so not found, but suggested.
        assert_eq!(find("two"), None);
        let two: Vec<_> = candidates("two").iter().map(|l| l.stem()).collect();
        assert_eq!(two, ["08-two-goals", "15-two-ends", "16-two-doors"]);
        assert!(find("").is_none());
    }

    #[test]
    fn every_item_of_a_shipped_level_has_a_name() {
        // Letters with no built-in name and no legend entry are shown as
        // themselves: the side panel of 15-two-ends read "a a  d d  e e".
        for l in LEVELS {
            let level = load(l).expect("a shipped level loads");
            for item in &level.items {
                assert_ne!(item.name, item.letter.to_string(), "{}: '{}' has no name (give it one in [legend])", l.file, item.letter);
            }
        }
    }

    #[test]
    fn the_embedded_list_is_the_levels_directory() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/levels");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .expect("levels/ exists")
            .map(|e| e.expect("readable entry").file_name().to_string_lossy().into_owned())
            .filter(|f| f.ends_with(".toml"))
            .collect();
        files.sort();
        let embedded: Vec<&str> = LEVELS.iter().map(|l| l.file).collect();
        assert_eq!(embedded, files, "src/shipped.rs must list every file of levels/, in file-name order");
    }

    #[test]
    fn every_shipped_level_loads() {
        for l in LEVELS {
            let level = load(l).unwrap_or_else(|e| panic!("{e}"));
            assert!(!level.description.is_empty(), "{} has no description", l.file);
        }
    }

    #[test]
    fn find_takes_a_stem_a_file_name_or_a_levels_path() {
        assert_eq!(find("01-first-salad").map(|l| l.file), Some("01-first-salad.toml"));
        assert_eq!(find("01-first-salad.toml").map(|l| l.file), Some("01-first-salad.toml"));
        assert_eq!(find("levels/02-thesis-example").map(|l| l.file), Some("02-thesis-example.toml"));
        assert_eq!(find("no-such-level"), None);
        assert_eq!(find(""), None);
    }
}
