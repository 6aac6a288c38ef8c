//! `--tile K/N` (contract, Tiles): band K of N renders rows ⌊K·H/N⌋ to
//! ⌊(K+1)·H/N⌋ − 1, written as an EXR whose data window is that band.
use std::ops::Range;

use crate::output::{Output, OutputFormat};
use crate::settings::usage;

/// Band `index` of `count` equal bands of rows, top first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub index: u32,
    pub count: u32,
}

impl std::fmt::Display for Tile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// "K/N" with 0 ≤ K < N (clap value parser: the message becomes a
/// one-line usage error).
pub fn parse_tile(s: &str) -> Result<Tile, String> {
    let (k, n) = s.split_once('/').ok_or_else(|| format!("expected K/N (e.g. 3/8), got {s:?}"))?;
    let number = |part: &str| {
        part.trim().parse::<u32>().map_err(|_| format!("{part:?} is not a whole number ≥ 0 (expected K/N)"))
    };
    let (index, count) = (number(k)?, number(n)?);
    if count == 0 {
        return Err("N must be at least 1 (K/N with 0 ≤ K < N)".to_string());
    }
    if index >= count {
        return Err(format!("K must be less than N (K/N with 0 ≤ K < N, got {index}/{count})"));
    }
    Ok(Tile { index, count })
}

impl Tile {
    /// The rows of band K in an image `height` rows high; may be empty
    /// when N > height.
    pub fn rows(self, height: u32) -> Range<u32> {
        let edge = |k: u32| (k as u64 * height as u64 / self.count as u64) as u32;
        edge(self.index)..edge(self.index + 1)
    }

    /// [`rows`](Self::rows), refusing an empty band (a usage error).
    pub fn try_rows(self, height: u32) -> anyhow::Result<Range<u32>> {
        let rows = self.rows(height);
        if rows.is_empty() {
            return Err(usage(format!(
                "--tile {self}: the image is {height} rows high, so band {} has no rows (use at most {height} tiles)",
                self.index
            )));
        }
        Ok(rows)
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse() {
        assert_eq!(parse_tile("3/8"), Ok(Tile { index: 3, count: 8 }));
        assert_eq!(parse_tile("0/1"), Ok(Tile { index: 0, count: 1 }));
        for bad in ["8/8", "9/8", "0/0", "3", "a/8", "3/b", "-1/8", "3/8/2", ""] {
            assert!(parse_tile(bad).is_err(), "{bad} accepted");
        }
    }

    #[test]
    fn bands_cover_every_row_once() {
        for (height, count) in [(48, 8), (17, 5), (7, 7), (1000, 3), (65_535, 977)] {
            let mut next = 0;
            for index in 0..count {
                let rows = Tile { index, count }.rows(height);
                assert_eq!(rows.start, next, "{index}/{count} of {height}");
                assert!(!rows.is_empty());
                next = rows.end;
            }
            assert_eq!(next, height);
        }
        assert_eq!(Tile { index: 2, count: 5 }.rows(17), 6..10);
        assert!(Tile { index: 0, count: 3 }.try_rows(2).is_err());
    }
}
