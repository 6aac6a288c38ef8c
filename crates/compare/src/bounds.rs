//! `--fail-above METRIC=VALUE`: upper bounds on report numbers.

use std::fmt;
use std::str::FromStr;

use serde::Serialize;

use crate::CompareError;
use crate::metrics::Metrics;

/// Which pixel set and which image a bound looks at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scope {
    /// All pixels (less `--ignore-edges`): `rmse`.
    All,
    /// Covered pixels: `covered.rmse`.
    Covered,
    /// All pixels after the scale fit: `scaled.rmse`.
    ScaledAll,
    /// Covered pixels after the scale fit: `scaled.covered.rmse`.
    ScaledCovered,
}

/// An error metric that may be bounded from above.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MetricName {
    Mse,
    Rmse,
    RelMse,
    MeanAbs,
    MaxAbs,
    FracOver,
    Flip,
}

impl MetricName {
    /// Accepted names, with aliases.
    pub const NAMES: &'static str = "mse, rmse, rel_mse (relmse), mean_abs (mae), max_abs (max), frac_over, flip";

    fn parse(s: &str) -> Option<Self> {
        Some(match s.to_ascii_lowercase().replace('-', "_").as_str() {
            "mse" => MetricName::Mse,
            "rmse" => MetricName::Rmse,
            "rel_mse" | "relmse" => MetricName::RelMse,
            "mean_abs" | "mae" => MetricName::MeanAbs,
            "max_abs" | "max" => MetricName::MaxAbs,
            "frac_over" => MetricName::FracOver,
            "flip" => MetricName::Flip,
            _ => return None,
        })
    }

    /// The value in `m`; `None` for FLIP when it was not computed.
    #[must_use]
    pub fn value(self, m: &Metrics) -> Option<f64> {
        match self {
            MetricName::Mse => Some(m.mse),
            MetricName::Rmse => Some(m.rmse),
            MetricName::RelMse => Some(m.rel_mse),
            MetricName::MeanAbs => Some(m.mean_abs),
            MetricName::MaxAbs => Some(m.max_abs),
            MetricName::FracOver => Some(m.frac_over),
            MetricName::Flip => m.flip,
        }
    }
}

/// `[covered.|scaled.|scaled.covered.]METRIC=VALUE`: fail when the metric exceeds VALUE.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bound {
    /// The text it was parsed from.
    pub spec: String,
    pub scope: Scope,
    pub metric: MetricName,
    pub limit: f64,
}

impl FromStr for Bound {
    type Err = CompareError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |why: String| CompareError::InvalidArgument(format!("bad bound {s:?}: {why}"));
        let (name, value) = s.split_once('=').ok_or_else(|| bad("expected METRIC=VALUE".into()))?;
        let limit: f64 = value.trim().parse().map_err(|_| bad(format!("{value:?} is not a number")))?;
        if limit.is_nan() {
            return Err(bad("the limit is NaN".into()));
        }
        let name = name.trim();
        let (scope, metric) = if let Some(m) = name.strip_prefix("scaled.covered.") {
            (Scope::ScaledCovered, m)
        } else if let Some(m) = name.strip_prefix("scaled.") {
            (Scope::ScaledAll, m)
        } else if let Some(m) = name.strip_prefix("covered.") {
            (Scope::Covered, m)
        } else if let Some(m) = name.strip_prefix("all.") {
            (Scope::All, m)
        } else {
            (Scope::All, name)
        };
        let metric = MetricName::parse(metric).ok_or_else(|| {
            if metric.eq_ignore_ascii_case("psnr") {
                bad("PSNR grows as images agree; bound an error metric instead".into())
            } else {
                bad(format!(
                    "unknown metric {metric:?}; metrics: {}, optionally prefixed by covered., scaled. or scaled.covered.",
                    MetricName::NAMES
                ))
            }
        })?;
        Ok(Bound { spec: s.to_string(), scope, metric, limit })
    }
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.spec)
    }
}

/// A bound and what the comparison found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundCheck {
    pub bound: Bound,
    /// The metric's value; `None` when not available (no scale fit: black test).
    pub value: Option<f64>,
    /// True when the value is above the limit, NaN or not available.
    pub exceeded: bool,
}
