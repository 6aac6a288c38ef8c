//! `--tile K/N` (contract, Tiles): the band is strahl-shade's [`Tile`];
//! here only what the command line adds to it.
pub use strahl_shade::Tile;

use crate::output::{Output, OutputFormat};
use crate::settings::usage;

/// "K/N" with 0 ≤ K < N (clap value parser: the message becomes a
/// one-line usage error).
pub fn parse_tile(s: &str) -> Result<Tile, String> {
    s.parse()
}

/// A band can only be stored as EXR (PNG has no data window).
pub fn check_outputs(tile: Tile, outputs: &[Output]) -> anyhow::Result<()> {
    match outputs.iter().find(|o| o.format != OutputFormat::Exr) {
        Some(o) => Err(usage(format!(
            "{}: --tile {tile} writes a band that `strahl merge` joins, which needs an .exr output",
            o.path.display()
        ))),
        None => Ok(()),
    }
}
