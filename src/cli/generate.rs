//! `cobot gen`: a random valid level.

use std::path::PathBuf;

use cobot::generate::{GenParams, generate};

use super::{CliError, CliResult};

/// Write a random valid level; the same seed gives the same file.
///
/// The thesis's problem set (section 6.1) is `--size 5x5` with 2 to 8 items.
///
/// Example: cobot gen --items 6 --size 5x5 --seed 7 --out levels/my-kitchen.toml
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Number of items (1 to 16).
    #[arg(long)]
    pub items: usize,
    /// Grid size as WxH.
    #[arg(long, default_value = "5x5", value_parser = parse_size)]
    pub size: (u8, u8),
    /// Number of walls.
    #[arg(long, default_value_t = 0)]
    pub walls: usize,
    /// Seed of the generator.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the level here instead of standard output (never overwrites).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Parses `WxH`, e.g. `5x5`.
pub fn parse_size(s: &str) -> Result<(u8, u8), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("size '{s}' is not WxH (e.g. 5x5)"))?;
    let w: u8 = w.trim().parse().map_err(|_| format!("width '{w}' is not a number"))?;
    let h: u8 = h.trim().parse().map_err(|_| format!("height '{h}' is not a number"))?;
    if w == 0 || h == 0 {
        return Err("width and height must be at least 1".into());
    }
    Ok((w, h))
}

pub fn run(args: Args) -> CliResult {
    let (width, height) = args.size;
    let level = generate(GenParams { width, height, items: args.items, walls: args.walls, seed: args.seed })
        .map_err(|e| CliError::Input(e.message))?;
    let text = level.to_toml();
    match args.out {
        None => print!("{text}"),
        Some(path) => {
            use std::io::Write;
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
                .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
            f.write_all(text.as_bytes())?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}
