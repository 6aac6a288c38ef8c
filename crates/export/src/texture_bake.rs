//! Textures as both targets read them: linear float RGB EXR, each texel
//! decoded exactly as strahl decodes it (`--texture-decode`) and multiplied
//! by a constant colour (the part of the material a target's texture must
//! carry), so that the target filters the same linear values strahl does.
use glam::Vec3;
use strahl_scene::Texture;
use strahl_shade::TextureDecode;

use crate::ExportError;

/// Axes that are unrolled: a MIRRORED_REPEAT axis becomes an image twice as
/// wide (or high) holding the texture and its mirror image, read with plain
/// REPEAT at half the coordinate: the same texel-space position, so nearest
/// and bilinear lookups (seams included) give what a mirrored lookup gives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Unroll {
    pub mirror_s: bool,
    pub mirror_t: bool,
}

impl Unroll {
    /// The factor the texture coordinates are multiplied by.
    pub fn uv_scale(self) -> glam::Vec2 {
        glam::Vec2::new(if self.mirror_s { 0.5 } else { 1.0 }, if self.mirror_t { 0.5 } else { 1.0 })
    }
}

/// Every 8-bit channel value → linear, exactly as strahl's lookup table.
pub fn decode_table(decode: TextureDecode) -> [f32; 256] {
    match decode {
        TextureDecode::Srgb => strahl_image::srgb::decode_table_8bit(),
        TextureDecode::Raw => std::array::from_fn(|i| i as f32 / 255.0),
    }
}

/// `texture` decoded, times `factor`, unrolled as asked, as EXR bytes.
pub fn bake(texture: &Texture, decode: TextureDecode, factor: Vec3, unroll: Unroll) -> Result<Vec<u8>, ExportError> {
    let (w, h) = (texture.width as usize, texture.height as usize);
    let out_w = if unroll.mirror_s { 2 * w } else { w };
    let out_h = if unroll.mirror_t { 2 * h } else { h };
    let mirror = |k: usize, n: usize| if k >= n { 2 * n - 1 - k } else { k };
    let table = decode_table(decode);
    encode_exr(out_w, out_h, &texture.name, |x, y| {
        let [r, g, b] = texture.texels[mirror(y, h) * w + mirror(x, w)];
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
    fn decode_matches_the_renderer() {
        let table = strahl_shade::TexelDecode::new(TextureDecode::Srgb);
        let tex = Texture { name: "t".into(), width: 1, height: 1, texels: vec![[200, 10, 0]] };
        let r =
            strahl_scene::TextureRef { texture: 0, sampler: Default::default(), transform: glam::Affine2::IDENTITY };
        let v = table.sample(&tex, &r, glam::Vec2::splat(0.5));
        let d = decode_table(TextureDecode::Srgb);
        assert_eq!(v, Vec3::new(d[200], d[10], d[0]));
        assert_eq!(decode_table(TextureDecode::Raw)[51], 0.2);
    }

    #[test]
    fn mirrored_unroll_reads_back_mirrored() {
        let tex = Texture { name: "t".into(), width: 2, height: 1, texels: vec![[255, 0, 0], [0, 255, 0]] };
        let bytes = bake(&tex, TextureDecode::Raw, Vec3::ONE, Unroll { mirror_s: true, mirror_t: false }).unwrap();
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
}
