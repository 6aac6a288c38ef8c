//! Frame sequences (contract: "Time"): `--frames A-B[:STEP]`, and the run of
//! `#` in an output file name that becomes the frame number, zero-padded to
//! the run's length (`shot_####.exr` → `shot_0007.exr`).
use std::path::{Path, PathBuf};

/// `--frames A-B[:STEP]`: frames A, A + STEP, … up to B (inclusive).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    pub first: u32,
    pub last: u32,
    pub step: u32,
}

/// The most frames one `--frames` may name (a typo like 1-10000000000 is
/// refused rather than planned).
pub const MAX_FRAMES: u64 = 1_000_000;

impl FrameRange {
    /// The frame numbers, in order.
    pub fn frames(&self) -> Vec<u32> {
        (self.first..=self.last).step_by(self.step as usize).collect()
    }
}

/// "A-B" or "A-B:STEP" with whole numbers A ≤ B and STEP ≥ 1.
pub fn parse_frame_range(s: &str) -> Result<FrameRange, String> {
    let bad = |why: &str| format!("{s:?} is not a frame range A-B[:STEP] ({why})");
    let (range, step) = match s.split_once(':') {
        Some((r, st)) => (r, Some(st)),
        None => (s, None),
    };
    let (a, b) = range.split_once('-').ok_or_else(|| bad("no '-' between the first and last frame"))?;
    let number = |t: &str, name: &str| {
        t.trim().parse::<u32>().map_err(|_| bad(&format!("{name} must be a whole number ≥ 0, not {:?}", t.trim())))
    };
    let first = number(a, "the first frame")?;
    let last = number(b, "the last frame")?;
    let step = match step {
        Some(st) => number(st, "the step")?,
        None => 1,
    };
    if step == 0 {
        return Err(bad("the step must be at least 1"));
    }
    if first > last {
        return Err(bad("the first frame is after the last"));
    }
    if (last - first) as u64 / step as u64 + 1 > MAX_FRAMES {
        return Err(bad(&format!("more than {MAX_FRAMES} frames")));
    }
    Ok(FrameRange { first, last, step })
}

/// Whether the file name (not the directories) has a run of `#`.
/// `count` frames need a `#` run in every output name (the frame number
/// goes there); a usage error names the first output without one.
pub fn check_markers<'a>(outputs: impl IntoIterator<Item = &'a Path>, count: usize) -> anyhow::Result<()> {
    if count <= 1 {
        return Ok(());
    }
    match outputs.into_iter().find(|p| !has_frame_marker(p)) {
        Some(plain) => Err(crate::settings::usage(format!(
            "{}: {count} frames need a run of # in the output name for the frame number (e.g. shot_####.exr)",
            plain.display()
        ))),
        None => Ok(()),
    }
}

pub fn has_frame_marker(path: &Path) -> bool {
    path.file_name().is_some_and(|n| n.to_string_lossy().contains('#'))
}

/// `path` with every run of `#` in its file name replaced by `frame`,
/// zero-padded to the run's length (a longer number is written whole).
pub fn frame_path(path: &Path, frame: u32) -> PathBuf {
    let Some(name) = path.file_name().map(|n| n.to_string_lossy().into_owned()) else { return path.to_owned() };
    if !name.contains('#') {
        return path.to_owned();
    }
    let mut out = String::with_capacity(name.len() + 8);
    let mut chars = name.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '#' {
            let mut run = 1;
            while chars.peek() == Some(&'#') {
                chars.next();
                run += 1;
            }
            out.push_str(&format!("{frame:0run$}"));
        } else {
            out.push(c);
        }
    }
    path.with_file_name(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges() {
        assert_eq!(parse_frame_range("1-12"), Ok(FrameRange { first: 1, last: 12, step: 1 }));
        assert_eq!(parse_frame_range("0-10:5").unwrap().frames(), vec![0, 5, 10]);
        assert_eq!(parse_frame_range("1-12:5").unwrap().frames(), vec![1, 6, 11]);
        assert_eq!(parse_frame_range("7-7").unwrap().frames(), vec![7]);
        for bad in ["", "5", "1-", "-3", "a-b", "3-1", "1-5:0", "1-5:x", "1--5", "1-5:2:3", "0-4000000000"] {
            assert!(parse_frame_range(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn hash_runs_become_the_padded_frame() {
        assert_eq!(frame_path(Path::new("out/shot_####.exr"), 7), Path::new("out/shot_0007.exr"));
        assert_eq!(frame_path(Path::new("shot_#.png"), 12), Path::new("shot_12.png"));
        assert_eq!(frame_path(Path::new("a##_b###.exr"), 5), Path::new("a05_b005.exr"));
        assert_eq!(frame_path(Path::new("s_##.exr"), 12345), Path::new("s_12345.exr"));
        assert_eq!(frame_path(Path::new("plain.exr"), 3), Path::new("plain.exr"));
        // Only the file name is a pattern.
        assert_eq!(frame_path(Path::new("dir#/f_#.exr"), 3), Path::new("dir#/f_3.exr"));
        assert!(has_frame_marker(Path::new("x/a_#.exr")));
        assert!(!has_frame_marker(Path::new("x#/a.exr")));
    }
}
