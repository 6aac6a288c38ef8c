//! Animation sampling (contract: "Time"): the value of one glTF animation
//! sampler at a time t, in seconds. Pure math on plain arrays; reading the
//! samplers from a file is `load::animation`'s job.
//!
//! - STEP: the value of the last keyframe at or before t.
//! - LINEAR: linear interpolation between the two keyframes around t; for
//!   rotations a normalized spherical interpolation along the shorter arc
//!   (q and −q are the same rotation: the one nearer the start is taken).
//! - CUBICSPLINE: glTF's cubic Hermite spline. Each keyframe k stores an
//!   in-tangent a_k, a value v_k and an out-tangent b_k; with
//!   td = t_{k+1} − t_k and s = (t − t_k) / td,
//!   p(s) = (2s³ − 3s² + 1)·v_k + (s³ − 2s² + s)·td·b_k +
//!   (−2s³ + 3s²)·v_{k+1} + (s³ − s²)·td·a_{k+1};
//!   rotations are normalized afterwards.
//!
//! Before the first keyframe the first value holds, after the last the
//! last (clamped, never extrapolated).
use glam::Quat;

/// How a sampler interpolates between its keyframes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    Step,
    Linear,
    CubicSpline,
}

/// One sampler: keyframe times (seconds, non-decreasing) and `width`
/// floats per value (3 for translation and scale, 4 for a rotation as
/// x, y, z, w, the target count for morph weights). For CUBICSPLINE each
/// keyframe holds three values: in-tangent, value, out-tangent.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampler {
    pub interpolation: Interpolation,
    pub times: Vec<f32>,
    pub values: Vec<f32>,
    pub width: usize,
}

impl Sampler {
    /// A sampler, checked: at least one keyframe, finite non-decreasing
    /// times, and `times.len() · width` values (three times as many for
    /// CUBICSPLINE). The error says what is wrong.
    pub fn try_new(
        interpolation: Interpolation,
        times: Vec<f32>,
        values: Vec<f32>,
        width: usize,
    ) -> Result<Sampler, String> {
        if times.is_empty() {
            return Err("it has no keyframes".into());
        }
        if let Some(t) = times.iter().find(|t| !t.is_finite()) {
            return Err(format!("keyframe time {t} is not finite"));
        }
        if let Some(k) = times.windows(2).position(|w| w[1] < w[0]) {
            return Err(format!("keyframe times decrease ({} after {})", times[k + 1], times[k]));
        }
        let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
        if width == 0 || values.len() != times.len() * per_key * width {
            return Err(format!(
                "{} keyframes need {} output values of {width} component(s), got {} floats",
                times.len(),
                times.len() * per_key,
                values.len()
            ));
        }
        Ok(Sampler { interpolation, times, values, width })
    }

    /// The value at time `t` (seconds), `width` floats, component-wise
    /// (translation, scale, morph weights).
    #[must_use]
    pub fn sample(&self, t: f32) -> Vec<f32> {
        match self.segment(t) {
            Segment::At(k) => self.value(k).to_vec(),
            Segment::Between(k, s) => match self.interpolation {
                Interpolation::Step => self.value(k).to_vec(),
                Interpolation::Linear => {
                    self.value(k).iter().zip(self.value(k + 1)).map(|(a, b)| a + (b - a) * s).collect()
                }
                Interpolation::CubicSpline => self.hermite(k, s),
            },
        }
    }

    /// The value at time `t` as a unit rotation quaternion (`width` 4,
    /// x, y, z, w). A value of zero length is the identity.
    #[must_use]
    pub fn sample_rotation(&self, t: f32) -> Quat {
        let q = |k: usize| quat(self.value(k));
        match self.segment(t) {
            Segment::At(k) => normalized(q(k)),
            Segment::Between(k, s) => match self.interpolation {
                Interpolation::Step => normalized(q(k)),
                Interpolation::Linear => slerp_shorter(normalized(q(k)), normalized(q(k + 1)), s),
                Interpolation::CubicSpline => normalized(quat(&self.hermite(k, s))),
            },
        }
    }

    /// Where `t` falls: on (or clamped to) keyframe k, or at fraction
    /// s ∈ (0, 1) between keyframes k and k + 1.
    fn segment(&self, t: f32) -> Segment {
        let last = self.times.len() - 1;
        if t.is_nan() || t <= self.times[0] {
            return Segment::At(0);
        }
        if t >= self.times[last] {
            return Segment::At(last);
        }
        // The last keyframe at or before t; t < times[last], so k < last
        // and times[k] <= t < times[k + 1] (the interval is not empty).
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let s = (t - t0) / (t1 - t0);
        if s <= 0.0 { Segment::At(k) } else { Segment::Between(k, s.min(1.0)) }
    }

    /// The value (not a tangent) of keyframe k.
    fn value(&self, k: usize) -> &[f32] {
        let w = self.width;
        let i = if self.interpolation == Interpolation::CubicSpline { 3 * k + 1 } else { k };
        &self.values[i * w..(i + 1) * w]
    }

    /// CUBICSPLINE between keyframes k and k + 1 at fraction s.
    fn hermite(&self, k: usize, s: f32) -> Vec<f32> {
        let w = self.width;
        let element = |i: usize| &self.values[i * w..(i + 1) * w];
        let td = self.times[k + 1] - self.times[k];
        let (v0, b0) = (element(3 * k + 1), element(3 * k + 2));
        let (a1, v1) = (element(3 * (k + 1)), element(3 * (k + 1) + 1));
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        (0..w).map(|c| h00 * v0[c] + h10 * td * b0[c] + h01 * v1[c] + h11 * td * a1[c]).collect()
    }
}

enum Segment {
    At(usize),
    Between(usize, f32),
}

fn quat(v: &[f32]) -> Quat {
    Quat::from_xyzw(v[0], v[1], v[2], v[3])
}

fn normalized(q: Quat) -> Quat {
    let len = q.length();
    if len.is_finite() && len > 0.0 { q / len } else { Quat::IDENTITY }
}

/// Spherical interpolation from unit `a` to unit `b` along the shorter arc,
/// normalized; nearly equal rotations fall back to a normalized lerp (the
/// slerp weights lose precision there).
#[must_use]
pub fn slerp_shorter(a: Quat, b: Quat, s: f32) -> Quat {
    let mut dot = a.dot(b);
    let b = if dot < 0.0 {
        dot = -dot;
        -b
    } else {
        b
    };
    if dot > 0.9995 {
        return normalized(a + (b - a) * s);
    }
    let theta = dot.min(1.0).acos();
    let sin = theta.sin();
    let wa = ((1.0 - s) * theta).sin() / sin;
    let wb = (s * theta).sin() / sin;
    normalized(a * wa + b * wb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    fn close(a: &[f32], b: &[f32]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-5)
    }

    fn linear3() -> Sampler {
        Sampler::try_new(Interpolation::Linear, vec![1.0, 3.0], vec![0.0, 10.0, -2.0, 4.0, 20.0, 2.0], 3).unwrap()
    }

    #[test]
    fn linear_interpolates_between_keys() {
        let s = linear3();
        assert!(close(&s.sample(2.0), &[2.0, 15.0, 0.0]));
        assert!(close(&s.sample(1.5), &[1.0, 12.5, -1.0]));
        assert!(close(&s.sample(3.0), &[4.0, 20.0, 2.0]));
    }

    #[test]
    fn clamped_before_first_and_after_last_key() {
        let s = linear3();
        assert_eq!(s.sample(-100.0), vec![0.0, 10.0, -2.0]);
        assert_eq!(s.sample(0.999), vec![0.0, 10.0, -2.0]);
        assert_eq!(s.sample(3.5), vec![4.0, 20.0, 2.0]);
        assert_eq!(s.sample(f32::INFINITY), vec![4.0, 20.0, 2.0]);
        // A single keyframe holds everywhere.
        let one = Sampler::try_new(Interpolation::CubicSpline, vec![2.0], vec![9.0, 1.0, 9.0], 1).unwrap();
        assert_eq!(one.sample(0.0), vec![1.0]);
        assert_eq!(one.sample(5.0), vec![1.0]);
    }

    #[test]
    fn step_holds_the_previous_key() {
        let s = Sampler::try_new(Interpolation::Step, vec![0.0, 1.0, 2.0], vec![5.0, 7.0, 9.0], 1).unwrap();
        assert_eq!(s.sample(0.0), vec![5.0]);
        assert_eq!(s.sample(0.999), vec![5.0]);
        assert_eq!(s.sample(1.0), vec![7.0]);
        assert_eq!(s.sample(1.5), vec![7.0]);
        assert_eq!(s.sample(2.5), vec![9.0]);
    }

    #[test]
    fn cubic_spline_is_the_hermite_form_with_scaled_tangents() {
        // Keys at t = 0 (v 0, out-tangent 1) and t = 2 (in-tangent 3, v 1).
        // td = 2, s = 0.5: h00 = 0.5, h10 = 0.125, h01 = 0.5, h11 = −0.125:
        // p = 0.5·0 + 0.125·2·1 + 0.5·1 − 0.125·2·3 = 0.25 + 0.5 − 0.75 = 0.
        let s = Sampler::try_new(Interpolation::CubicSpline, vec![0.0, 2.0], vec![7.0, 0.0, 1.0, 3.0, 1.0, 7.0], 1)
            .unwrap();
        assert!(close(&s.sample(1.0), &[0.0]));
        // s = 0.25: h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = −0.046875:
        // p = 0.140625·2 + 0.15625 − 0.046875·2·3 = 0.15625.
        assert!(close(&s.sample(0.5), &[0.15625]));
        assert!(close(&s.sample(0.0), &[0.0]));
        assert!(close(&s.sample(2.0), &[1.0]));
        // The unused tangents (first in, last out) never matter.
        assert!(close(&s.sample(-1.0), &[0.0]));
        assert!(close(&s.sample(3.0), &[1.0]));
    }

    #[test]
    fn cubic_spline_with_zero_tangents_is_smoothstep() {
        let s = Sampler::try_new(Interpolation::CubicSpline, vec![0.0, 1.0], vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0], 1)
            .unwrap();
        for x in [0.1f32, 0.3, 0.5, 0.9] {
            assert!(close(&s.sample(x), &[3.0 * x * x - 2.0 * x * x * x]));
        }
    }

    fn about_z(angle: f32) -> [f32; 4] {
        Quat::from_rotation_z(angle).to_array()
    }

    #[test]
    fn rotation_slerps_at_constant_angular_speed() {
        let values = [about_z(0.0), about_z(FRAC_PI_2)].concat();
        let s = Sampler::try_new(Interpolation::Linear, vec![0.0, 1.0], values, 4).unwrap();
        let q = s.sample_rotation(1.0 / 3.0);
        assert!(q.angle_between(Quat::from_rotation_z(FRAC_PI_2 / 3.0)) < 1e-5);
        assert!((q.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn rotation_takes_the_shorter_arc_across_a_sign_flip() {
        // The second key is −(rotation by 60° about z): the same rotation as
        // +60°, so halfway is 30°, not a long way round.
        let end: Vec<f32> = about_z(60f32.to_radians()).iter().map(|c| -c).collect();
        let values = [about_z(0.0).to_vec(), end].concat();
        let s = Sampler::try_new(Interpolation::Linear, vec![0.0, 1.0], values, 4).unwrap();
        let q = s.sample_rotation(0.5);
        assert!(q.angle_between(Quat::from_rotation_z(30f32.to_radians())) < 1e-5, "{q}");
        // 170° → −170° about z is a 20° step through 180°.
        let values = [about_z(170f32.to_radians()), about_z(-170f32.to_radians())].concat();
        let s = Sampler::try_new(Interpolation::Linear, vec![0.0, 1.0], values, 4).unwrap();
        let q = s.sample_rotation(0.5);
        assert!(q.angle_between(Quat::from_rotation_z(std::f32::consts::PI)) < 1e-4, "{q}");
    }

    #[test]
    fn rotation_keys_are_normalized() {
        let values = vec![0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0];
        let s = Sampler::try_new(Interpolation::Step, vec![0.0, 1.0], values, 4).unwrap();
        assert_eq!(s.sample_rotation(0.5), Quat::IDENTITY);
        assert_eq!(s.sample_rotation(1.5), Quat::IDENTITY); // zero length: identity
    }

    #[test]
    fn bad_samplers_are_refused() {
        assert!(Sampler::try_new(Interpolation::Linear, vec![], vec![], 1).is_err());
        assert!(Sampler::try_new(Interpolation::Linear, vec![1.0, 0.0], vec![0.0, 1.0], 1).is_err());
        assert!(Sampler::try_new(Interpolation::Linear, vec![f32::NAN], vec![0.0], 1).is_err());
        assert!(Sampler::try_new(Interpolation::Linear, vec![0.0, 1.0], vec![0.0; 3], 1).is_err());
        assert!(Sampler::try_new(Interpolation::CubicSpline, vec![0.0, 1.0], vec![0.0; 2], 1).is_err());
    }
}
