//! The single factor that best maps TEST onto REFERENCE, and the unit mismatch it
//! may reveal: two renderers that disagree by exactly 683 or π usually disagree
//! about units, not about light transport.

use crate::LinearImage;

/// Least-squares k minimising Σ (k·test − ref)² over R, G, B of the pixels where
/// `mask` is true (all pixels without a mask), skipping non-finite values:
/// k = Σ t·r / Σ t². `None` when the test is black there.
#[must_use]
pub fn fit_scale(test: &LinearImage, reference: &LinearImage, mask: Option<&[bool]>) -> Option<f64> {
    let (mut tr, mut tt) = (0.0f64, 0.0f64);
    for i in 0..test.len().min(reference.len()) {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        let (t, r) = (test.rgb[i], reference.rgb[i]);
        for c in 0..3 {
            let (t, r) = (t[c] as f64, r[c] as f64);
            if t.is_finite() && r.is_finite() {
                tr += t * r;
                tt += t * t;
            }
        }
    }
    (tt > 0.0 && (tr / tt).is_finite()).then(|| tr / tt)
}

/// A known factor between light units.
struct Anchor {
    /// TEST / REFERENCE.
    ratio: f64,
    label: &'static str,
    why: &'static str,
}

const ANCHORS: &[Anchor] = &[
    Anchor {
        ratio: 683.0,
        label: "683×",
        why: "do the two disagree on light units (683 lm/W), as when TEST is rendered with `--light-units raw` and REFERENCE with photometric units?",
    },
    Anchor {
        ratio: 1.0 / 683.0,
        label: "1/683 of",
        why: "do the two disagree on light units (683 lm/W), as when REFERENCE is rendered with raw units and TEST with photometric ones?",
    },
    Anchor {
        ratio: std::f64::consts::PI,
        label: "π×",
        why: "does REFERENCE divide the diffuse term or the light intensity by π and TEST not?",
    },
    Anchor {
        ratio: 1.0 / std::f64::consts::PI,
        label: "1/π of",
        why: "does TEST divide the diffuse term or the light intensity by π and REFERENCE not?",
    },
    Anchor {
        ratio: 4.0 * std::f64::consts::PI,
        label: "4π×",
        why: "does TEST take a light's power (W or lm) as its intensity (per steradian), or REFERENCE divide an intensity by 4π?",
    },
    Anchor {
        ratio: 1.0 / (4.0 * std::f64::consts::PI),
        label: "1/(4π) of",
        why: "does REFERENCE take a light's power (W or lm) as its intensity (per steradian), or TEST divide an intensity by 4π?",
    },
];

/// How close (relative) the ratio must be to an anchor.
pub const HINT_TOLERANCE: f64 = 0.02;

/// One sentence when TEST/REFERENCE = 1/k is within 2 % of 683, 1/683, π, 1/π,
/// 4π or 1/(4π), e.g. "TEST is 683× REFERENCE (ratio 683.0000): do the two
/// disagree on light units (683 lm/W), …?". `None` otherwise.
#[must_use]
pub fn unit_hint(k: f64) -> Option<String> {
    if !(k.is_finite() && k > 0.0) {
        return None;
    }
    let ratio = 1.0 / k;
    ANCHORS
        .iter()
        .find(|a| (ratio / a.ratio - 1.0).abs() <= HINT_TOLERANCE)
        .map(|a| format!("TEST is {} REFERENCE (ratio {}): {}", a.label, fmt_ratio(ratio), a.why))
}

fn fmt_ratio(r: f64) -> String {
    if r >= 1.0 { format!("{r:.4}") } else { format!("1/{:.4}", 1.0 / r) }
}
