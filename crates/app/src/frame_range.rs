//! `--frames A-B[:STEP]` for `farm slurm`: the frames A, A+STEP, … ≤ B,
//! which are also Slurm's `--array=A-B:STEP` indices.

/// Frames `first ..= last` every `step`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    pub first: u32,
    pub last: u32,
    pub step: u32,
}

impl std::fmt::Display for FrameRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}-{}", self.first, self.last)?;
        if self.step != 1 {
            write!(f, ":{}", self.step)?;
        }
        Ok(())
    }
}

/// "A-B" or "A-B:STEP" with 0 ≤ A ≤ B and STEP ≥ 1 (also "A": one frame).
pub fn parse_frame_range(s: &str) -> Result<FrameRange, String> {
    let (range, step) = match s.split_once(':') {
        Some((r, st)) => (
            r,
            st.trim()
                .parse::<u32>()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| format!("{st:?} is not a step ≥ 1 (expected A-B[:STEP], e.g. 1-240:2)"))?,
        ),
        None => (s, 1),
    };
    let number = |part: &str| {
        part.trim().parse::<u32>().map_err(|_| format!("{part:?} is not a frame number ≥ 0 (expected A-B[:STEP])"))
    };
    let (first, last) = match range.split_once('-') {
        Some((a, b)) => (number(a)?, number(b)?),
        None => (number(range)?, number(range)?),
    };
    if first > last {
        return Err(format!("the range {first}-{last} runs backwards (expected A-B with A ≤ B)"));
    }
    Ok(FrameRange { first, last, step })
}

impl FrameRange {
    /// The frames, in order.
    pub fn frames(self) -> impl Iterator<Item = u32> {
        (self.first..=self.last).step_by(self.step as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse() {
        assert_eq!(parse_frame_range("1-12"), Ok(FrameRange { first: 1, last: 12, step: 1 }));
        assert_eq!(parse_frame_range("0-10:3").unwrap().frames().collect::<Vec<_>>(), [0, 3, 6, 9]);
        assert_eq!(parse_frame_range("7").unwrap().frames().collect::<Vec<_>>(), [7]);
        for bad in ["12-1", "1-12:0", "a-3", "1-", "-3", "1-3:x", "1.5-3"] {
            assert!(parse_frame_range(bad).is_err(), "{bad} accepted");
        }
        assert_eq!(parse_frame_range("1-9:2").unwrap().to_string(), "1-9:2");
    }
}
