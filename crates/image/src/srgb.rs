//! The sRGB transfer curves (IEC 61966-2-1), in `f64` so that every user
//! (an 8-bit table, a 16-bit sample, an output pixel) rounds once, at the end.

/// Decoding (the EOTF): an encoded value in [0, 1] → linear light.
/// Values outside [0, 1] follow the same formula (not clamped).
#[must_use]
pub fn srgb_to_linear(v: f64) -> f64 {
    if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
}

/// Encoding (the inverse EOTF): linear light → an encoded value; not
/// clamped (clamp first for an 8-bit output).
#[must_use]
pub fn linear_to_srgb(v: f64) -> f64 {
    if v <= 0.003_130_8 { v * 12.92 } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }
}

/// The linear value of every 8-bit sRGB code, `table[i] = decode(i / 255)`.
#[must_use]
pub fn decode_table_8bit() -> [f32; 256] {
    std::array::from_fn(|i| srgb_to_linear(i as f64 / 255.0) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-15);
        assert!((srgb_to_linear(128.0 / 255.0) - 0.215_860_500_4).abs() < 1e-9);
        assert_eq!(srgb_to_linear(0.04), 0.04 / 12.92);
        assert!((linear_to_srgb(0.214_041_14) - 0.5).abs() < 1e-7);
    }

    #[test]
    fn curves_are_inverse() {
        for i in 0..=1000 {
            let v = i as f64 / 1000.0;
            assert!((linear_to_srgb(srgb_to_linear(v)) - v).abs() < 1e-12, "at {v}");
        }
    }
}
