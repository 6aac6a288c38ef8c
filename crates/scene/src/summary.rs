//! What a loaded scene holds, for people (`Display`) and scripts
//! (`Serialize`): counts, every mapped light, material and camera, and the
//! warnings. `strahl info` prints this.
use std::fmt;

use glam::{Vec2, Vec3};
use serde::Serialize;

use crate::{Filter, LightKind, Projection, Scene, TextureRef, Wrap};

#[derive(Clone, Debug, Serialize)]
pub struct SceneSummary {
    pub counts: Counts,
    pub lights: Vec<LightSummary>,
    pub materials: Vec<MaterialSummary>,
    pub textures: Vec<TextureSummary>,
    pub cameras: Vec<CameraSummary>,
    /// Index into `cameras` of the active one.
    pub active_camera: usize,
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Counts {
    pub nodes: usize,
    pub meshes: usize,
    /// Instances expanded from EXT_mesh_gpu_instancing.
    pub instances: usize,
    /// World-space (baked) triangles: meshes drawn once.
    pub triangles: usize,
    /// Meshes drawn more than once, held once in object space.
    pub instanced_meshes: usize,
    /// Their triangles, each counted once (what memory holds).
    pub unique_instanced_triangles: usize,
    /// Draws of those meshes (the scene's instances).
    pub instance_draws: usize,
    /// Triangles the instances draw (each instance counts its mesh).
    pub instanced_triangles: u64,
    pub materials: usize,
    pub textures: usize,
    pub lights: usize,
    pub cameras: usize,
}

/// A [`crate::Lightsource`] as mapped; world space, linear RGB, radians.
#[derive(Clone, Debug, Serialize)]
pub struct LightSummary {
    pub name: String,
    /// "point", "spot" or "directional".
    pub kind: &'static str,
    pub position: Option<[f32; 3]>,
    pub direction: Option<[f32; 3]>,
    pub ambient: [f32; 3],
    pub diffuse: [f32; 3],
    pub specular: [f32; 3],
    pub const_att: f32,
    pub lin_att: f32,
    pub quad_att: f32,
    pub inner_cone: Option<f32>,
    pub outer_cone: Option<f32>,
    pub range: Option<f32>,
}

/// A [`crate::Material`] as mapped.
#[derive(Clone, Debug, Serialize)]
pub struct MaterialSummary {
    pub name: String,
    /// The glTF material model: "metallic-roughness",
    /// "specular-glossiness" or "unlit".
    pub model: &'static str,
    /// Specular-glossiness: specularFactor (F0).
    pub specular_factor: Option<[f32; 3]>,
    /// "OPAQUE", "MASK (cutoff c)" or "BLEND".
    pub alpha_mode: String,
    /// baseColorFactor.a (diffuseFactor.a).
    pub alpha: f32,
    pub base_color: [f32; 3],
    pub metallic: f32,
    pub ambient: [f32; 3],
    pub diffuse: [f32; 3],
    pub specular: [f32; 3],
    pub shininess: f32,
    /// Which of "ambient", "diffuse", "specular" came from `extras`.
    pub overridden: Vec<&'static str>,
    pub texture: Option<TextureRefSummary>,
    pub emissive: [f32; 3],
    pub emissive_texture: Option<TextureRefSummary>,
}

#[derive(Clone, Debug, Serialize)]
pub struct TextureRefSummary {
    /// Index into `textures`.
    pub texture: u32,
    pub wrap_s: &'static str,
    pub wrap_t: &'static str,
    pub mag_filter: &'static str,
    /// uv' = [[a, b, tx], [c, d, ty]] · (u, v, 1): the KHR_texture_transform
    /// as rows.
    pub transform: [[f32; 3]; 2],
}

#[derive(Clone, Debug, Serialize)]
pub struct TextureSummary {
    pub name: String,
    pub width: u32,
    pub height: u32,
}

#[derive(Clone, Debug, Serialize)]
pub struct CameraSummary {
    pub name: String,
    pub active: bool,
    pub automatic: bool,
    /// "perspective" or "orthographic".
    pub projection: &'static str,
    pub yfov_degrees: Option<f32>,
    pub aspect_ratio: Option<f32>,
    pub xmag: Option<f32>,
    pub ymag: Option<f32>,
    /// World space: the camera's origin and the direction it looks in
    /// (its −Z, normalized).
    pub position: [f32; 3],
    pub direction: [f32; 3],
}

/// Everything `strahl info` reports about a loaded scene.
#[must_use]
pub fn summary(scene: &Scene) -> SceneSummary {
    let a3 = |v: Vec3| v.to_array();
    SceneSummary {
        counts: Counts {
            nodes: scene.stats().nodes,
            meshes: scene.stats().meshes,
            instances: scene.stats().instances,
            triangles: scene.triangle_count(),
            instanced_meshes: scene.meshes().len(),
            unique_instanced_triangles: scene.unique_instanced_triangle_count(),
            instance_draws: scene.instances().len(),
            instanced_triangles: scene.instanced_triangle_count(),
            materials: scene.materials().len(),
            textures: scene.textures().len(),
            lights: scene.lights().len(),
            cameras: scene.cameras().len(),
        },
        lights: scene
            .lights()
            .iter()
            .map(|l| {
                let (kind, direction, cones) = match l.kind {
                    LightKind::Point { .. } => ("point", None, None),
                    LightKind::Spot { direction, inner_cone, outer_cone, .. } => {
                        ("spot", Some(a3(direction)), Some((inner_cone, outer_cone)))
                    }
                    LightKind::Directional { direction } => ("directional", Some(a3(direction)), None),
                };
                LightSummary {
                    name: l.name.clone(),
                    kind,
                    position: l.position().map(a3),
                    direction,
                    ambient: a3(l.ambient),
                    diffuse: a3(l.diffuse),
                    specular: a3(l.specular),
                    const_att: l.const_att,
                    lin_att: l.lin_att,
                    quad_att: l.quad_att,
                    inner_cone: cones.map(|c| c.0),
                    outer_cone: cones.map(|c| c.1),
                    range: l.range,
                }
            })
            .collect(),
        materials: scene
            .materials()
            .iter()
            .map(|m| MaterialSummary {
                name: m.name.clone(),
                model: m.model.label(),
                specular_factor: match m.model {
                    crate::MaterialModel::SpecularGlossiness { f0 } => Some(a3(f0)),
                    _ => None,
                },
                alpha_mode: m.alpha_mode.label(),
                alpha: m.alpha,
                base_color: a3(m.base_color),
                metallic: m.metallic,
                ambient: a3(m.ambient),
                diffuse: a3(m.diffuse),
                specular: a3(m.specular),
                shininess: m.shininess,
                // An overridden shininess shows as one that differs from the roughness mapping.
                overridden: [
                    ("ambient", m.ambient_override),
                    ("diffuse", m.diffuse_override),
                    ("specular", m.specular_override),
                    ("shininess", m.shininess != m.pbr_shininess),
                ]
                .into_iter()
                .filter_map(|(k, on)| on.then_some(k))
                .collect(),
                texture: m.texture.as_ref().map(texture_ref),
                emissive: a3(m.emissive),
                emissive_texture: m.emissive_texture.as_ref().map(texture_ref),
            })
            .collect(),
        textures: scene
            .textures()
            .iter()
            .map(|t| TextureSummary { name: t.name.clone(), width: t.width, height: t.height })
            .collect(),
        cameras: scene
            .cameras()
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let (projection, yfov, aspect, xmag, ymag) = match c.projection {
                    Projection::Perspective { yfov, aspect_ratio } => {
                        ("perspective", Some(yfov.to_degrees()), aspect_ratio, None, None)
                    }
                    Projection::Orthographic { xmag, ymag } => ("orthographic", None, None, Some(xmag), Some(ymag)),
                };
                CameraSummary {
                    name: c.name.clone(),
                    active: i == scene.camera_index(),
                    automatic: c.automatic,
                    projection,
                    yfov_degrees: yfov,
                    aspect_ratio: aspect,
                    xmag,
                    ymag,
                    position: a3(c.position()),
                    direction: a3(c.world_from_camera.transform_vector3(Vec3::NEG_Z).normalize_or_zero()),
                }
            })
            .collect(),
        active_camera: scene.camera_index(),
        warnings: scene.warnings().to_vec(),
    }
}

fn texture_ref(t: &TextureRef) -> TextureRefSummary {
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => "repeat",
        Wrap::ClampToEdge => "clamp_to_edge",
        Wrap::MirroredRepeat => "mirrored_repeat",
    };
    let m = t.transform;
    let row = |r: usize| {
        let c = [m.matrix2.x_axis, m.matrix2.y_axis, m.translation];
        let get = |v: Vec2| if r == 0 { v.x } else { v.y };
        [get(c[0]), get(c[1]), get(c[2])]
    };
    TextureRefSummary {
        texture: t.texture,
        wrap_s: wrap(t.sampler.wrap_s),
        wrap_t: wrap(t.sampler.wrap_t),
        mag_filter: match t.sampler.mag_filter {
            Filter::Nearest => "nearest",
            Filter::Linear => "linear",
        },
        transform: [row(0), row(1)],
    }
}

/// Numbers as people read them: short, no trailing zeros.
struct Num(f32);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if v == 0.0 {
            return f.write_str("0");
        }
        let a = v.abs();
        if !(1e-4..1e6).contains(&a) {
            return write!(f, "{v:.4e}");
        }
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        f.write_str(s)
    }
}

struct V3([f32; 3]);

impl fmt::Display for V3 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {}, {})", Num(self.0[0]), Num(self.0[1]), Num(self.0[2]))
    }
}

impl fmt::Display for TextureRefSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "texture {} (wrap {}/{}, mag {})", self.texture, self.wrap_s, self.wrap_t, self.mag_filter)?;
        let [[a, b, tx], [c, d, ty]] = self.transform;
        if [a, b, tx, c, d, ty] != [1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            write!(f, ", transform [[{}, {}, {}], [{}, {}, {}]]", Num(a), Num(b), Num(tx), Num(c), Num(d), Num(ty))?;
        }
        Ok(())
    }
}

impl fmt::Display for SceneSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.counts;
        writeln!(
            f,
            "nodes {}, meshes {}, instances {}, triangles {}, materials {}, textures {}, lights {}, cameras {}",
            c.nodes, c.meshes, c.instances, c.triangles, c.materials, c.textures, c.lights, c.cameras
        )?;
        if c.instance_draws > 0 {
            writeln!(
                f,
                "instanced: {} mesh(es) of {} unique triangles, drawn by {} instances as {} triangles",
                c.instanced_meshes, c.unique_instanced_triangles, c.instance_draws, c.instanced_triangles
            )?;
        }
        writeln!(f, "\nlights:")?;
        for (i, l) in self.lights.iter().enumerate() {
            write!(f, "  [{i}] {} '{}'", l.kind, l.name)?;
            if let Some(p) = l.position {
                write!(f, " at {}", V3(p))?;
            }
            if let Some(d) = l.direction {
                write!(f, " toward {}", V3(d))?;
            }
            writeln!(f)?;
            writeln!(f, "      ambient {}  diffuse {}  specular {}", V3(l.ambient), V3(l.diffuse), V3(l.specular))?;
            write!(f, "      c0 {}  c1 {}  c2 {}", Num(l.const_att), Num(l.lin_att), Num(l.quad_att))?;
            if let (Some(inner), Some(outer)) = (l.inner_cone, l.outer_cone) {
                write!(f, "  cone inner {}° outer {}°", Num(inner.to_degrees()), Num(outer.to_degrees()))?;
            }
            if let Some(r) = l.range {
                write!(f, "  range {}", Num(r))?;
            }
            writeln!(f)?;
        }
        writeln!(f, "\nmaterials:")?;
        for (i, m) in self.materials.iter().enumerate() {
            write!(f, "  [{i}] '{}'  {}  base color {}", m.name, m.model, V3(m.base_color))?;
            match m.specular_factor {
                Some(f0) => write!(f, "  specular factor {}", V3(f0))?,
                None if m.model == "metallic-roughness" => write!(f, "  metallic {}", Num(m.metallic))?,
                None => {}
            }
            if m.alpha_mode != "OPAQUE" {
                write!(f, "  alpha {} {}", m.alpha_mode, Num(m.alpha))?;
            }
            writeln!(f)?;
            write!(
                f,
                "      ambient {}  diffuse {}  specular {}  shininess {}",
                V3(m.ambient),
                V3(m.diffuse),
                V3(m.specular),
                Num(m.shininess)
            )?;
            if !m.overridden.is_empty() {
                write!(f, "  (from extras: {})", m.overridden.join(", "))?;
            }
            writeln!(f)?;
            if let Some(t) = &m.texture {
                writeln!(f, "      base color {t}")?;
            }
            if m.emissive != [0.0; 3] || m.emissive_texture.is_some() {
                write!(f, "      emissive {}", V3(m.emissive))?;
                if let Some(t) = &m.emissive_texture {
                    write!(f, " × {t}")?;
                }
                writeln!(f)?;
            }
        }
        if !self.textures.is_empty() {
            writeln!(f, "\ntextures:")?;
            for (i, t) in self.textures.iter().enumerate() {
                writeln!(f, "  [{i}] '{}' {}×{}", t.name, t.width, t.height)?;
            }
        }
        writeln!(f, "\ncameras:")?;
        for (i, cam) in self.cameras.iter().enumerate() {
            let mark = if cam.active { '*' } else { ' ' };
            write!(f, "{mark} [{i}] '{}' {}", cam.name, cam.projection)?;
            if let Some(y) = cam.yfov_degrees {
                write!(f, " yfov {}°", Num(y))?;
            }
            if let Some(a) = cam.aspect_ratio {
                write!(f, " aspect {}", Num(a))?;
            }
            if let (Some(x), Some(y)) = (cam.xmag, cam.ymag) {
                write!(f, " xmag {} ymag {}", Num(x), Num(y))?;
            }
            write!(f, " at {} looking {}", V3(cam.position), V3(cam.direction))?;
            if cam.automatic {
                write!(f, " (automatic)")?;
            }
            writeln!(f)?;
        }
        if !self.warnings.is_empty() {
            writeln!(f, "\nwarnings:")?;
            for w in &self.warnings {
                writeln!(f, "  {w}")?;
            }
        }
        Ok(())
    }
}
