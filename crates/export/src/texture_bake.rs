//! Textures as both targets read them: linear float RGB EXR, each texel
//! decoded exactly as strahl decodes it (`--texture-decode`) and multiplied
//! by a constant colour (the part of the material a target's texture must
//! carry), so that the target filters the same linear values strahl does.
use glam::Vec3;
use strahl_scene::TextureDecode;
use strahl_scene::{Sampler, Texture, Wrap};

use crate::ExportError;

/// How one texture axis is laid out in the written image so that the
/// target can read it with plain REPEAT:
/// * `Mirror`: the texture and its mirror image side by side (twice as
///   wide), read at half the coordinate: the same texel-space position, so
///   nearest and bilinear lookups (seams included) give a mirrored lookup;
/// * `Clamp`: the texture's clamped extension over whole tiles
///   `first_tile .. first_tile + tiles` (the mesh's coordinate range and one
///   tile more on each side, so that the target's wrap-around never reaches
///   a texel the mesh reads), read at (u − first_tile) / tiles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AxisUnroll {
    #[default]
    None,
    Mirror,
    Clamp {
        first_tile: i32,
        tiles: u32,
    },
}

/// Largest side of an unrolled image; a CLAMP_TO_EDGE range that needs more
/// is not unrolled (the caller warns).
pub const MAX_UNROLLED_SIDE: u64 = 16384;

impl AxisUnroll {
    /// The layout for `wrap` on an axis of `n` texels read at coordinates
    /// `coords` (after the texture transform); `None` when a clamped range
    /// is too long to unroll.
    pub fn for_wrap(wrap: Wrap, n: u32, coords: impl Iterator<Item = f32>) -> Option<AxisUnroll> {
        match wrap {
            Wrap::Repeat => Some(AxisUnroll::None),
            Wrap::MirroredRepeat => Some(AxisUnroll::Mirror),
            Wrap::ClampToEdge => {
                let (lo, hi) =
                    coords.filter(|c| c.is_finite()).fold((0.0f32, 1.0f32), |(lo, hi), c| (lo.min(c), hi.max(c)));
                let first = lo.floor() as i64 - 1;
                let last = hi.ceil() as i64 + 1;
                let tiles = (last - first) as u64;
                (tiles * n as u64 <= MAX_UNROLLED_SIDE)
                    .then_some(AxisUnroll::Clamp { first_tile: first as i32, tiles: tiles as u32 })
            }
        }
    }

    fn size(self, n: usize) -> usize {
        match self {
            AxisUnroll::None => n,
            AxisUnroll::Mirror => 2 * n,
            AxisUnroll::Clamp { tiles, .. } => tiles as usize * n,
        }
    }

    /// The source texel of texel `k` of the written image.
    fn source(self, k: usize, n: usize) -> usize {
        match self {
            AxisUnroll::None => k,
            AxisUnroll::Mirror => {
                if k >= n {
                    2 * n - 1 - k
                } else {
                    k
                }
            }
            AxisUnroll::Clamp { first_tile, .. } => {
                (k as i64 + first_tile as i64 * n as i64).clamp(0, n as i64 - 1) as usize
            }
        }
    }

    /// The coordinate in the written image of coordinate `u` of the texture.
    pub fn map(self, u: f32) -> f32 {
        match self {
            AxisUnroll::None => u,
            AxisUnroll::Mirror => 0.5 * u,
            AxisUnroll::Clamp { first_tile, tiles } => ((u as f64 - first_tile as f64) / tiles as f64) as f32,
        }
    }
}

/// Both axes' layouts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Unroll {
    pub s: AxisUnroll,
    pub t: AxisUnroll,
}

impl Unroll {
    pub fn map_uv(self, uv: glam::Vec2) -> glam::Vec2 {
        glam::Vec2::new(self.s.map(uv.x), self.t.map(uv.y))
    }
}

/// Every axis whose wrap mode is not REPEAT unrolled for texture `size`
/// (width, height) read at `coords` (after the texture transform), and for
/// each axis whether it had to stay as it is (a clamped range too long).
pub fn unroll_all(sampler: Sampler, size: (u32, u32), coords: &[glam::Vec2]) -> (Unroll, [bool; 2]) {
    let s = AxisUnroll::for_wrap(sampler.wrap_s, size.0, coords.iter().map(|c| c.x));
    let t = AxisUnroll::for_wrap(sampler.wrap_t, size.1, coords.iter().map(|c| c.y));
    (Unroll { s: s.unwrap_or_default(), t: t.unwrap_or_default() }, [s.is_none(), t.is_none()])
}

/// `texture` decoded, times `factor`, unrolled as asked, as EXR bytes.
pub fn bake(texture: &Texture, decode: TextureDecode, factor: Vec3, unroll: Unroll) -> Result<Vec<u8>, ExportError> {
    let (w, h) = (texture.width as usize, texture.height as usize);
    let table = decode.table();
    encode_exr(unroll.s.size(w), unroll.t.size(h), &texture.name, |x, y| {
        let [r, g, b] = texture.texels[unroll.t.source(y, h) * w + unroll.s.source(x, w)];
        let v = Vec3::new(table[r as usize], table[g as usize], table[b as usize]) * factor;
        v.to_array()
    })
}

/// A float32 RGB EXR of `width × height`, row 0 at the top.
pub fn encode_exr(
    width: usize,
    height: usize,
    what: &str,
    pixel: impl Fn(usize, usize) -> [f32; 3] + Sync,
) -> Result<Vec<u8>, ExportError> {
    use exr::prelude::*;
    let encoding =
        Encoding { compression: Compression::ZIP16, blocks: Blocks::ScanLines, line_order: LineOrder::Increasing };
    let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
        let [r, g, b] = pixel(p.x(), p.y());
        (r, g, b)
    });
    let mut bytes = Vec::new();
    Image::from_encoded_channels((width, height), encoding, channels)
        .write()
        .to_buffered(std::io::Cursor::new(&mut bytes))
        .map_err(|e| ExportError::Encode { what: format!("texture {what:?}"), message: e.to_string() })?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirrored_unroll_reads_back_mirrored() {
        let tex = Texture {
            name: "t".into(),
            width: 2,
            height: 1,
            texels: vec![[255, 0, 0], [0, 255, 0]],
            alpha: Vec::new(),
        };
        let bytes =
            bake(&tex, TextureDecode::Raw, Vec3::ONE, Unroll { s: AxisUnroll::Mirror, t: AxisUnroll::None }).unwrap();
        let path = std::env::temp_dir().join(format!("strahl-export-bake-{}.exr", std::process::id()));
        std::fs::write(&path, &bytes).unwrap();
        let image = exr::prelude::read_first_rgba_layer_from_file(
            &path,
            |res, _| vec![[0.0f32; 3]; res.width() * res.height()],
            |px: &mut Vec<[f32; 3]>, pos, (r, g, b, _a): (f32, f32, f32, f32)| px[pos.y() * 4 + pos.x()] = [r, g, b],
        );
        let _ = std::fs::remove_file(&path);
        let image = image.unwrap();
        let px = &image.layer_data.channel_data.pixels;
        assert_eq!(px, &vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]);
    }

    #[test]
    fn clamped_axis_covers_the_range_with_a_tile_to_spare() {
        let a = AxisUnroll::for_wrap(Wrap::ClampToEdge, 4, [-0.25, 1.25].into_iter()).unwrap();
        assert_eq!(a, AxisUnroll::Clamp { first_tile: -2, tiles: 5 });
        // Texel 0 of the image is source texel clamp(0 − 8) = 0; texel 12 is 3.
        assert_eq!((a.source(0, 4), a.source(9, 4), a.source(12, 4)), (0, 1, 3));
        // u = 0.375 (source texel 1) lands on written texel 9 of 20.
        assert!((a.map(0.375) * 20.0 - 9.5).abs() < 1e-5);
        assert_eq!(AxisUnroll::for_wrap(Wrap::ClampToEdge, 4096, [0.0, 10.0].into_iter()), None);
    }
}
