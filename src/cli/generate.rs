//! `cobot gen`: a random valid level.

use std::path::PathBuf;

use cobot::generate::{GenParams, Style, generate, generate_style};

use super::args::parse_size;
use super::{CliError, CliResult};

/// Write a random valid level; the same seed gives the same file.
///
/// The thesis's problem set (section 6.1) is `--size 5x5` with 2 to 8 items
/// (`--style open`, the default). The congested styles draw tight kitchens
/// (issue 9's benchmark): `corridor` (a one-cell corridor whose dead end is
/// the goal), `doorway` (two rooms joined by a one-cell door) and `pantry`
/// (a pantry behind a one-cell door holds some of the items); their size is
/// drawn from the seed between 7x4 and 9x5 unless `--size` is given.
///
/// Example: cobot gen --items 6 --size 5x5 --seed 7 --out levels/my-kitchen.toml
/// Example: cobot gen --style corridor --items 3 --seed 7
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Number of items (1 to 16).
    #[arg(long)]
    pub items: usize,
    /// The kind of kitchen.
    #[arg(long, value_enum, default_value_t = Style::Open)]
    pub style: Style,
    /// Grid size as WxH (open: default 5x5; congested: drawn from the seed).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u8, u8)>,
    /// Number of walls (open style only).
    #[arg(long, default_value_t = 0)]
    pub walls: usize,
    /// Seed of the generator.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the level here instead of standard output (never overwrites).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: Args) -> CliResult {
    let level = match args.style {
        Style::Open => {
            let (width, height) = args.size.unwrap_or((5, 5));
            generate(GenParams { width, height, items: args.items, walls: args.walls, seed: args.seed })
        }
        style if args.walls > 0 => {
            return Err(CliError::Input(format!("--walls is for the open style; a {style} kitchen has its own walls")));
        }
        style => generate_style(style, args.items, args.size, args.seed),
    }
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
                .map_err(|e| CliError::Input(format!("{}: cannot write: {e}", path.display())))?;
            f.write_all(text.as_bytes())?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}
