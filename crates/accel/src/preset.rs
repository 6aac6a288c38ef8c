//! Build presets: how much time to spend for faster queries later.
use obvhs::ploc::{PlocSearchDistance, SortPrecision};

/// Build presets: how much time to spend for faster queries later.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BuildQuality {
    /// PLOC with the smallest search radius, no reinsertion: the fastest
    /// build, trees about 15–20% slower to trace than `Balanced`.
    Fast,
    /// PLOC with a search radius of 2 and a little reinsertion: within
    /// ~5% of `High` in ray speed (on a 1M-triangle heightfield) for
    /// about 60% of its build time.
    #[default]
    Balanced,
    /// Large triangles pre-split into several boxes, PLOC search radius
    /// 14, more reinsertion, 128-bit Morton codes.
    High,
}

impl BuildQuality {
    /// All presets, for tests and benchmarks.
    pub const ALL: [BuildQuality; 3] = [BuildQuality::Fast, BuildQuality::Balanced, BuildQuality::High];

    pub(crate) fn params(self) -> Params {
        match self {
            BuildQuality::Fast => Params {
                pre_split: false,
                search: PlocSearchDistance::Minimum,
                search_depth_threshold: 0,
                reinsertion: 0.0,
                sort: SortPrecision::U64,
            },
            BuildQuality::Balanced => Params {
                pre_split: false,
                search: PlocSearchDistance::VeryLow,
                search_depth_threshold: 0,
                reinsertion: 0.02,
                sort: SortPrecision::U64,
            },
            BuildQuality::High => Params {
                pre_split: true,
                search: PlocSearchDistance::Medium,
                search_depth_threshold: 2,
                reinsertion: 0.1,
                sort: SortPrecision::U128,
            },
        }
    }
}

pub(crate) struct Params {
    pub pre_split: bool,
    pub search: PlocSearchDistance,
    pub search_depth_threshold: usize,
    pub reinsertion: f32,
    pub sort: SortPrecision,
}
