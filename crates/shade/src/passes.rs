//! The passes (contract, Passes): the terms of the image written beside
//! the beauty, and where each term sits in a sample's value vector.
//!
//! A render with passes carries, per sample, one flat vector of
//! [`PassLayout::channel_count`] floats (the layers in order, each layer's
//! channels in order). Shading fills a hit's vector; BLEND layers add
//! theirs with the beauty's weights; a pixel averages its samples' vectors
//! as it averages their colors. Layers that the texture modulates
//! (ambient, diffuse, specular, shadowed, the lights) are summed
//! unmodulated and multiplied by T once, as the beauty is (Shading 7).
use glam::{Vec2, Vec3};

/// One pass of `--aov`. The order of [`Pass::ALL`] is the order of the
/// layers in a film (and of the names in messages).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Pass {
    /// T · I_a · O_a: the beauty's ambient term.
    Ambient,
    /// T · Σ over visible lights of f_att · I_d · O_d · (n·l).
    Diffuse,
    /// T · Σ over visible lights of f_att · I_s · O_s · max(0, r·a)^s.
    Specular,
    /// The emissive term (and an unlit material's color, which is neither
    /// lit nor shadowed).
    Emission,
    /// T · Σ over lights with n·l > 0 whose shadow ray is blocked of
    /// f_att · (diffuse + specular): the light that shadows take away.
    Shadowed,
    /// Per light, in scene order: its diffuse + specular, T-modulated,
    /// where visible (layers `light0`, `light1`, …).
    Lights,
    /// World-space shading normal after the flip toward the viewer.
    Normal,
    /// Distance from the camera ray's origin to the hit, world units.
    Depth,
    /// World-space hit point.
    Position,
    /// Interpolated TEXCOORD_0 (0 where the mesh has none).
    Uv,
}

impl Pass {
    /// Every pass, in layer order.
    pub const ALL: [Pass; 10] = [
        Pass::Ambient,
        Pass::Diffuse,
        Pass::Specular,
        Pass::Emission,
        Pass::Shadowed,
        Pass::Lights,
        Pass::Normal,
        Pass::Depth,
        Pass::Position,
        Pass::Uv,
    ];

    /// The name `--aov` takes (and the layer name, but for `lights`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Pass::Ambient => "ambient",
            Pass::Diffuse => "diffuse",
            Pass::Specular => "specular",
            Pass::Emission => "emission",
            Pass::Shadowed => "shadowed",
            Pass::Lights => "lights",
            Pass::Normal => "normal",
            Pass::Depth => "depth",
            Pass::Position => "position",
            Pass::Uv => "uv",
        }
    }

    /// The channels of each of its layers, as EXR names them after the dot.
    #[must_use]
    pub fn channels(self) -> &'static [&'static str] {
        match self {
            Pass::Normal | Pass::Position => &["X", "Y", "Z"],
            Pass::Depth => &["Z"],
            Pass::Uv => &["U", "V"],
            _ => &["R", "G", "B"],
        }
    }

    /// Whether the texture color multiplies it (Shading 7).
    fn modulated(self) -> bool {
        matches!(self, Pass::Ambient | Pass::Diffuse | Pass::Specular | Pass::Shadowed | Pass::Lights)
    }

    /// The pass named `name` (exact, lower case).
    pub fn try_from_name(name: &str) -> Option<Pass> {
        Pass::ALL.into_iter().find(|p| p.name() == name)
    }

    /// A comma-separated list (`--aov`): names from [`Pass::ALL`], or `all`
    /// for every pass. Errs on an empty list, an unknown name (the message
    /// lists the valid ones) or a name given twice. The result is in layer
    /// order, whatever order the list had.
    pub fn try_parse_list(list: &str) -> Result<Vec<Pass>, String> {
        let mut passes = Vec::new();
        for word in list.split(',').map(str::trim) {
            if word == "all" {
                if !passes.is_empty() || list.split(',').count() > 1 {
                    return Err("`all` stands alone: it already names every pass".to_string());
                }
                return Ok(Pass::ALL.to_vec());
            }
            let Some(pass) = Pass::try_from_name(word) else {
                return Err(format!("unknown pass {word:?}: the passes are {}, or all", Pass::names()));
            };
            if passes.contains(&pass) {
                return Err(format!("the pass {word:?} is given twice"));
            }
            passes.push(pass);
        }
        passes.sort();
        Ok(passes)
    }

    /// Every pass name, comma-separated (for messages and help).
    #[must_use]
    pub fn names() -> String {
        Pass::ALL.map(Pass::name).join(", ")
    }
}

/// One layer of a render's passes: its name (`diffuse`, `light0`, …), its
/// channels, and where its values start in a sample's vector.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PassLayer {
    pub name: String,
    pub channels: &'static [&'static str],
    pub offset: usize,
    modulated: bool,
}

/// The layers of a render's passes and their offsets in a sample's value
/// vector (see the module docs). Empty without passes.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PassLayout {
    layers: Vec<PassLayer>,
    channel_count: usize,
    /// Offset of each pass's (first) layer, indexed like [`Pass::ALL`].
    offsets: [Option<usize>; 10],
}

impl PassLayout {
    /// The layout of `passes` for a scene with `light_count` lights (the
    /// `lights` pass has one layer per light, none without lights).
    #[must_use]
    pub fn new(passes: &[Pass], light_count: usize) -> PassLayout {
        let mut layout = PassLayout::default();
        let mut passes = passes.to_vec();
        passes.sort();
        passes.dedup();
        for pass in passes {
            layout.offsets[pass as usize] = Some(layout.channel_count);
            let names: Vec<String> = match pass {
                Pass::Lights => (0..light_count).map(|i| format!("light{i}")).collect(),
                p => vec![p.name().to_string()],
            };
            for name in names {
                let channels = pass.channels();
                layout.layers.push(PassLayer {
                    name,
                    channels,
                    offset: layout.channel_count,
                    modulated: pass.modulated(),
                });
                layout.channel_count += channels.len();
            }
        }
        layout
    }

    /// Floats per sample (0 without passes).
    #[must_use]
    pub fn channel_count(&self) -> usize {
        self.channel_count
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.channel_count == 0
    }

    #[must_use]
    pub fn layers(&self) -> &[PassLayer] {
        &self.layers
    }

    /// Where `pass` starts in a sample's vector, if the render has it.
    #[must_use]
    pub fn offset(&self, pass: Pass) -> Option<usize> {
        self.offsets[pass as usize]
    }
}

/// A hit's pass values being filled in: a view of its vector through the
/// layout. Every method is a no-op for a pass the render does not have.
pub(crate) struct HitPasses<'a> {
    pub layout: &'a PassLayout,
    pub values: &'a mut [f32],
}

impl HitPasses<'_> {
    fn put(&mut self, pass: Pass, index: usize, v: &[f32]) {
        if let Some(o) = self.layout.offsets[pass as usize] {
            let o = o + index * v.len();
            self.values[o..o + v.len()].copy_from_slice(v);
        }
    }

    fn add(&mut self, pass: Pass, index: usize, v: Vec3) {
        if let Some(o) = self.layout.offsets[pass as usize] {
            let o = o + index * 3;
            for (slot, x) in self.values[o..o + 3].iter_mut().zip(v.to_array()) {
                *slot += x;
            }
        }
    }

    /// Zeroes the vector and writes the geometric passes of a hit.
    pub fn begin(&mut self, normal: Vec3, depth: f32, position: Vec3, uv: Vec2) {
        self.values.fill(0.0);
        self.put(Pass::Normal, 0, &normal.to_array());
        self.put(Pass::Depth, 0, &[depth]);
        self.put(Pass::Position, 0, &position.to_array());
        self.put(Pass::Uv, 0, &uv.to_array());
    }

    pub fn ambient(&mut self, v: Vec3) {
        self.add(Pass::Ambient, 0, v);
    }

    /// Light `index`'s visible share: its diffuse and specular parts, each
    /// already attenuated and scaled by the fraction that reaches the hit.
    pub fn lit(&mut self, index: usize, diffuse: Vec3, specular: Vec3) {
        self.add(Pass::Diffuse, 0, diffuse);
        self.add(Pass::Specular, 0, specular);
        self.add(Pass::Lights, index, diffuse + specular);
    }

    /// What shadows take from a light (its blocked fraction).
    pub fn shadowed(&mut self, v: Vec3) {
        self.add(Pass::Shadowed, 0, v);
    }

    /// Step 7 for the passes: T multiplies the modulated layers, then the
    /// emission is set.
    pub fn finish(&mut self, texture: Option<Vec3>, emission: Vec3) {
        if let Some(t) = texture {
            for layer in self.layout.layers.iter().filter(|l| l.modulated) {
                for (slot, k) in self.values[layer.offset..layer.offset + 3].iter_mut().zip(t.to_array()) {
                    *slot *= k;
                }
            }
        }
        self.put(Pass::Emission, 0, &emission.to_array());
    }
}

/// One layer of a rendered film: `channels.len()` floats per pixel,
/// interleaved, row-major, row 0 on top (the film's rows).
#[derive(Clone, Debug, PartialEq)]
pub struct PassImage {
    /// The layer name (`diffuse`, `light0`, …): EXR channels are
    /// `name.CHANNEL`.
    pub name: String,
    pub channels: &'static [&'static str],
    pub values: Vec<f32>,
}

impl PassImage {
    /// The values of channel `c` (an index into `channels`), one per pixel.
    #[must_use]
    pub fn plane(&self, c: usize) -> Vec<f32> {
        self.values.iter().skip(c).step_by(self.channels.len()).copied().collect()
    }
}

/// Splits a film's interleaved per-pixel vectors into one image per layer.
pub(crate) fn split_layers(layout: &PassLayout, pixels: usize, values: &[f32]) -> Vec<PassImage> {
    let stride = layout.channel_count;
    layout
        .layers
        .iter()
        .map(|layer| {
            let n = layer.channels.len();
            let mut out = Vec::with_capacity(pixels * n);
            for p in 0..pixels {
                out.extend_from_slice(&values[p * stride + layer.offset..p * stride + layer.offset + n]);
            }
            PassImage { name: layer.name.clone(), channels: layer.channels, values: out }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse_in_layer_order() {
        assert_eq!(Pass::try_parse_list("specular,ambient").unwrap(), [Pass::Ambient, Pass::Specular]);
        assert_eq!(Pass::try_parse_list("all").unwrap(), Pass::ALL);
        assert_eq!(Pass::try_parse_list(" depth , uv").unwrap(), [Pass::Depth, Pass::Uv]);
    }

    #[test]
    fn bad_lists_say_what_is_wrong() {
        let e = Pass::try_parse_list("diffuse,glossy").unwrap_err();
        assert!(e.contains("\"glossy\"") && e.contains("ambient, diffuse") && e.contains("uv"), "{e}");
        assert!(Pass::try_parse_list("diffuse,diffuse").unwrap_err().contains("twice"));
        assert!(Pass::try_parse_list("").is_err());
        assert!(Pass::try_parse_list("all,depth").is_err());
    }

    #[test]
    fn layout_offsets_follow_the_layers() {
        let layout = PassLayout::new(&[Pass::Uv, Pass::Lights, Pass::Diffuse, Pass::Depth], 2);
        let names: Vec<&str> = layout.layers().iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names, ["diffuse", "light0", "light1", "depth", "uv"]);
        assert_eq!(layout.channel_count(), 3 + 3 + 3 + 1 + 2);
        assert_eq!(layout.offset(Pass::Lights), Some(3));
        assert_eq!(layout.offset(Pass::Uv), Some(10));
        assert_eq!(layout.offset(Pass::Normal), None);
        assert!(PassLayout::new(&[], 3).is_empty());
        assert!(PassLayout::new(&[Pass::Lights], 0).is_empty());
    }

    #[test]
    fn hit_passes_modulate_only_the_lit_terms() {
        let layout = PassLayout::new(&[Pass::Ambient, Pass::Lights, Pass::Emission, Pass::Normal], 2);
        let mut values = vec![9.0; layout.channel_count()];
        let mut h = HitPasses { layout: &layout, values: &mut values };
        h.begin(Vec3::Z, 1.0, Vec3::ONE, Vec2::ZERO);
        h.ambient(Vec3::splat(1.0));
        h.lit(1, Vec3::splat(2.0), Vec3::splat(0.5));
        h.finish(Some(Vec3::new(0.5, 1.0, 0.0)), Vec3::splat(3.0));
        // ambient, emission, light0, light1, normal: the layers in `Pass::ALL` order.
        assert_eq!(values, [0.5, 1.0, 0.0, 3.0, 3.0, 3.0, 0.0, 0.0, 0.0, 1.25, 2.5, 0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn split_gives_each_layer_its_channels() {
        let layout = PassLayout::new(&[Pass::Depth, Pass::Uv], 0);
        let values = [1.0, 10.0, 11.0, 2.0, 20.0, 21.0];
        let images = split_layers(&layout, 2, &values);
        assert_eq!(images[0].values, [1.0, 2.0]);
        assert_eq!(images[1].values, [10.0, 11.0, 20.0, 21.0]);
        assert_eq!(images[1].plane(1), [11.0, 21.0]);
    }
}
