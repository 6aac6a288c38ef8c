//! Texture lookups as the contract says (Shading step 7): (0, 0) is the
//! top-left of the image, s to the right, t down; texel centers at
//! ((i + 0.5)/width, (j + 0.5)/height); each texel is decoded to linear
//! before bilinear filtering. Only the magnification filter is used (no
//! mipmaps), whatever minFilter says.
use glam::{Vec2, Vec3};
use strahl_scene::{Filter, Texture, TextureRef, Wrap};

use crate::TextureDecode;

/// An 8-bit → linear lookup table.
#[derive(Clone, Debug)]
pub struct TexelDecode([f32; 256]);

impl TexelDecode {
    pub fn new(decode: TextureDecode) -> Self {
        TexelDecode(decode.table())
    }

    fn texel(&self, texture: &Texture, x: u32, y: u32) -> Vec3 {
        let [r, g, b] = texture.texels[(y * texture.width + x) as usize];
        Vec3::new(self.0[r as usize], self.0[g as usize], self.0[b as usize])
    }

    /// The linear RGB value of `texture` at `uv` (before the texture
    /// transform is applied — that is done here). Non-finite coordinates
    /// read the texel at (0, 0).
    pub fn sample(&self, texture: &Texture, tex_ref: &TextureRef, uv: Vec2) -> Vec3 {
        filtered(texture, tex_ref, uv, |x, y| self.texel(texture, x, y))
    }
}

/// The texture's alpha at `uv` (value / 255, no sRGB decode), filtered
/// and wrapped exactly like [`TexelDecode::sample`]'s color; 1 for a
/// texture without alpha.
pub fn sample_alpha(texture: &Texture, tex_ref: &TextureRef, uv: Vec2) -> f32 {
    if texture.alpha.is_empty() {
        return 1.0;
    }
    let at = |x: u32, y: u32| Vec3::splat(texture.alpha[(y * texture.width + x) as usize] as f32 / 255.0);
    filtered(texture, tex_ref, uv, at).x
}

/// The magnification filter and wrap modes over `texel(x, y)`.
#[inline(always)]
fn filtered(texture: &Texture, tex_ref: &TextureRef, uv: Vec2, texel: impl Fn(u32, u32) -> Vec3) -> Vec3 {
    let uv = tex_ref.transform_uv(uv);
    let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
    let sampler = tex_ref.sampler;
    let (w, h) = (texture.width, texture.height);
    let x = into_range(uv.x as f64 * w as f64, w, sampler.wrap_s);
    let y = into_range(uv.y as f64 * h as f64, h, sampler.wrap_t);
    match sampler.mag_filter {
        Filter::Nearest => {
            let xi = wrap(x.floor() as i64, w, sampler.wrap_s);
            let yi = wrap(y.floor() as i64, h, sampler.wrap_t);
            texel(xi, yi)
        }
        Filter::Linear => {
            let (x, y) = (x - 0.5, y - 0.5);
            let (x0, y0) = (x.floor(), y.floor());
            let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
            let (x0, y0) = (x0 as i64, y0 as i64);
            let xa = wrap(x0, w, sampler.wrap_s);
            let xb = wrap(x0 + 1, w, sampler.wrap_s);
            let ya = wrap(y0, h, sampler.wrap_t);
            let yb = wrap(y0 + 1, h, sampler.wrap_t);
            let top = texel(xa, ya).lerp(texel(xb, ya), fx);
            let bottom = texel(xa, yb).lerp(texel(xb, yb), fx);
            top.lerp(bottom, fy)
        }
    }
}

/// Moves a texel-space coordinate by whole periods (2n covers both REPEAT
/// and MIRRORED_REPEAT), or clamps it just outside the image, so that huge
/// coordinates (1e30 is finite) cannot overflow the integer texel index.
fn into_range(x: f64, n: u32, mode: Wrap) -> f64 {
    let n = n as f64;
    match mode {
        Wrap::Repeat | Wrap::MirroredRepeat => x.rem_euclid(2.0 * n),
        Wrap::ClampToEdge => x.clamp(-1.0, n + 1.0),
    }
}

/// Maps an integer texel index onto 0..n by the wrap mode.
fn wrap(i: i64, n: u32, mode: Wrap) -> u32 {
    let n = n as i64;
    let k = match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let k = i.rem_euclid(2 * n);
            if k >= n { 2 * n - 1 - k } else { k }
        }
    };
    k as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Affine2;
    use strahl_scene::Sampler;

    /// 4 × 2 texels with distinct red values 0, 10, …, 70 (raw decode keeps
    /// them as /255).
    fn strip() -> Texture {
        Texture {
            name: "t".into(),
            width: 4,
            height: 2,
            texels: (0..8).map(|i| [i as u8 * 10, 0, 255]).collect(),
            alpha: Vec::new(),
        }
    }

    fn tex_ref(wrap_s: Wrap, filter: Filter) -> TextureRef {
        TextureRef {
            texture: 0,
            sampler: Sampler { wrap_s, wrap_t: Wrap::ClampToEdge, mag_filter: filter },
            transform: Affine2::IDENTITY,
        }
    }

    fn red(decode: &TexelDecode, r: &TextureRef, s: f32, t: f32) -> f32 {
        decode.sample(&strip(), r, Vec2::new(s, t)).x * 255.0
    }

    #[test]
    fn nearest_reads_top_left_first() {
        let d = TexelDecode::new(TextureDecode::Raw);
        let r = tex_ref(Wrap::Repeat, Filter::Nearest);
        assert!((red(&d, &r, 0.1, 0.1) - 0.0).abs() < 1e-4);
        assert!((red(&d, &r, 0.9, 0.1) - 30.0).abs() < 1e-4);
        assert!((red(&d, &r, 0.1, 0.9) - 40.0).abs() < 1e-4, "t grows downward");
    }

    #[test]
    fn wrap_modes() {
        let d = TexelDecode::new(TextureDecode::Raw);
        // s = -0.1 is texel column -1; 1.1 is column 4.
        let rep = tex_ref(Wrap::Repeat, Filter::Nearest);
        assert!((red(&d, &rep, -0.1, 0.1) - 30.0).abs() < 1e-4);
        assert!((red(&d, &rep, 1.1, 0.1) - 0.0).abs() < 1e-4);
        let clamp = tex_ref(Wrap::ClampToEdge, Filter::Nearest);
        assert!((red(&d, &clamp, -0.1, 0.1) - 0.0).abs() < 1e-4);
        assert!((red(&d, &clamp, 1.6, 0.1) - 30.0).abs() < 1e-4);
        let mirror = tex_ref(Wrap::MirroredRepeat, Filter::Nearest);
        assert!((red(&d, &mirror, -0.1, 0.1) - 0.0).abs() < 1e-4);
        assert!((red(&d, &mirror, -0.3, 0.1) - 10.0).abs() < 1e-4);
        assert!((red(&d, &mirror, 1.1, 0.1) - 30.0).abs() < 1e-4);
        assert!((red(&d, &mirror, 1.3, 0.1) - 20.0).abs() < 1e-4);
        assert!((red(&d, &mirror, 2.1, 0.1) - 0.0).abs() < 1e-4);
    }

    #[test]
    fn bilinear_at_and_between_texel_centers() {
        let d = TexelDecode::new(TextureDecode::Raw);
        let r = tex_ref(Wrap::ClampToEdge, Filter::Linear);
        // Texel centers in s: 0.125, 0.375, 0.625, 0.875; row 0 center t = 0.25.
        assert!((red(&d, &r, 0.375, 0.25) - 10.0).abs() < 1e-3);
        assert!((red(&d, &r, 0.5, 0.25) - 15.0).abs() < 1e-3);
        assert!((red(&d, &r, 0.4375, 0.25) - 12.5).abs() < 1e-3);
        // Halfway between the rows: average of 10 and 50.
        assert!((red(&d, &r, 0.375, 0.5) - 30.0).abs() < 1e-3);
        // Repeat blends the last column with the first across the border.
        let rep = tex_ref(Wrap::Repeat, Filter::Linear);
        assert!((red(&d, &rep, 0.0, 0.25) - 15.0).abs() < 1e-3);
    }

    #[test]
    fn bilinear_filters_after_srgb_decode() {
        let t = Texture {
            name: "bw".into(),
            width: 2,
            height: 1,
            texels: vec![[0, 0, 0], [255, 255, 255]],
            alpha: Vec::new(),
        };
        let r = tex_ref(Wrap::ClampToEdge, Filter::Linear);
        let mid = TexelDecode::new(TextureDecode::Srgb).sample(&t, &r, Vec2::new(0.5, 0.5));
        assert!((mid.x - 0.5).abs() < 1e-6, "linear average of black and white is 0.5, got {}", mid.x);
    }

    #[test]
    fn alpha_is_filtered_like_color_without_decode() {
        let mut t = strip();
        t.alpha = (0..8).map(|i| i as u8 * 10).collect();
        let raw = TexelDecode::new(TextureDecode::Raw);
        for filter in [Filter::Nearest, Filter::Linear] {
            let r = tex_ref(Wrap::Repeat, filter);
            for (s, t_) in [(0.1, 0.1), (0.5, 0.25), (0.4375, 0.6), (0.0, 0.25), (-0.3, 0.9)] {
                let a = sample_alpha(&t, &r, Vec2::new(s, t_)) * 255.0;
                assert!((a - red(&raw, &r, s, t_)).abs() < 1e-3, "{filter:?} ({s}, {t_}): {a}");
            }
        }
        assert_eq!(sample_alpha(&strip(), &tex_ref(Wrap::Repeat, Filter::Linear), Vec2::ZERO), 1.0);
    }

    #[test]
    fn srgb_decode_known_values() {
        let d = TexelDecode::new(TextureDecode::Srgb);
        assert_eq!(d.0[0], 0.0);
        assert!((d.0[255] - 1.0).abs() < 1e-6);
        assert!((d.0[128] - 0.215_860_5).abs() < 1e-5);
        assert!((d.0[10] - 10.0 / 255.0 / 12.92).abs() < 1e-7);
        assert_eq!(TexelDecode::new(TextureDecode::Raw).0[51], 0.2);
    }

    /// Found by the render fuzzer: a finite but huge texture coordinate
    /// overflowed the texel index.
    #[test]
    fn huge_coordinates_read_a_texel() {
        let d = TexelDecode::new(TextureDecode::Raw);
        for wrap in [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge] {
            for filter in [Filter::Nearest, Filter::Linear] {
                let r = tex_ref(wrap, filter);
                for s in [1e30f32, -1e30, f32::MAX, f32::MIN, 3.0e9] {
                    let v = red(&d, &r, s, 1e20);
                    assert!((0.0..=70.0).contains(&v), "{wrap:?} {filter:?} s = {s}: {v}");
                }
            }
        }
        // Clamping keeps the edge texel however far out.
        assert!((red(&d, &tex_ref(Wrap::ClampToEdge, Filter::Nearest), 1e30, 0.1) - 30.0).abs() < 1e-4);
    }

    #[test]
    fn texture_transform_is_applied() {
        let d = TexelDecode::new(TextureDecode::Raw);
        let mut r = tex_ref(Wrap::Repeat, Filter::Nearest);
        r.transform = Affine2::from_translation(Vec2::new(0.25, 0.0));
        assert!((red(&d, &r, 0.1, 0.1) - 10.0).abs() < 1e-4);
    }
}
