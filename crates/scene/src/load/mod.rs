//! glTF → [`Scene`]: reads the file, then walks the chosen scene and maps
//! what it finds by the contract (sections Input, Camera, Lights,
//! Materials). Each step lives in its own module.
mod accessor;
mod animation;
mod budget;
mod buffers;
mod camera;
mod geometry;
mod instancing;
mod lights;
mod materials;
mod morph;
mod plan;
mod pose;
mod primitive;
mod skin;
mod source;
mod textures;
mod uri;
mod walk;
mod warnings;

use std::borrow::Cow;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

pub use budget::{BYTES_PER_INSTANCE, BYTES_PER_TRIANGLE, default_max_memory, human_bytes, parse_bytes};
pub use camera::{AUTOMATIC_YFOV_DEGREES, automatic_camera};
pub use source::{IGNORED_EXTENSIONS, SUPPORTED_EXTENSIONS};
pub use textures::{MAX_IMAGE_BYTES, MAX_IMAGE_SIDE, khr_texture_transform};

use crate::{Instance, LightUnits, Lightsource, LoadError, Scene, SceneParts, SceneStats, Texture};
use warnings::Warnings;

/// What to load from a file.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// `--scene N`; `None`: the file's default scene, else scene 0.
    pub scene: Option<usize>,
    /// `--camera NAME|INDEX`; `None`: the first camera node, depth first.
    pub camera: Option<CameraSelect>,
    pub light_units: LightUnits,
    /// Add the headlight when the scene has no light (`--no-headlight` clears it).
    pub headlight: bool,
    /// Refuse, before decoding any geometry, a scene whose triangles would
    /// take more than this many bytes ([`BYTES_PER_TRIANGLE`] each, counted
    /// from the accessors), with its animation keys, morph targets, skins
    /// and posed copies (counted from their accessors before they are
    /// read) and its decoded textures (from each image's header, before
    /// its pixels are decoded). `None`: no limit.
    pub max_memory: Option<u64>,
    /// Directories besides the scene file's own directory tree that
    /// external buffers and images may be read from (`--allow-path`). A
    /// URI that resolves (after `..` and symbolic links) anywhere else is
    /// an error that names it.
    pub allow_paths: Vec<std::path::PathBuf>,
    /// The time rendered, in seconds (`--time`, or `--frame` / `--fps`): the
    /// file's animations are applied at it. `None`: nothing is animated,
    /// nodes are as stored.
    pub time: Option<f32>,
    /// `--animation NAME|INDEX`: only this animation is applied; `None`: all.
    pub animation: Option<AnimationSelect>,
    /// Keep every primitive's TEXCOORD_0 (the `uv` pass reads it); off, only
    /// the sets that textures read are kept.
    pub texcoord0: bool,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AnimationSelect {
    /// Index into the file's animations.
    Index(usize),
    /// The animation's name.
    Name(String),
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CameraSelect {
    /// Index into [`Scene::cameras`] (depth-first order).
    Index(usize),
    /// The glTF camera's name or the name of the node that holds it.
    Name(String),
}

/// A string of digits is an index, anything else a name (`--camera`,
/// `--animation`, and Python's `camera=`, `animation=`).
fn index_or_name(s: &str) -> Result<usize, String> {
    s.parse::<usize>().map_err(|_| s.to_owned())
}

impl std::str::FromStr for CameraSelect {
    type Err = std::convert::Infallible;

    /// A string of digits is an index, anything else a name.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(index_or_name(s).map_or_else(CameraSelect::Name, CameraSelect::Index))
    }
}

impl std::str::FromStr for AnimationSelect {
    type Err = std::convert::Infallible;

    /// A string of digits is an index, anything else a name.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(index_or_name(s).map_or_else(AnimationSelect::Name, AnimationSelect::Index))
    }
}

/// An animation is chosen only to be applied at a time: `Err` ("needs a
/// time: give {give}", for the caller to put the option's name before)
/// where one is chosen without a time.
pub fn check_animation_time(has_animation: bool, has_time: bool, give: &str) -> Result<(), String> {
    if has_animation && !has_time {
        return Err(format!("needs a time: give {give}"));
    }
    Ok(())
}

/// Loads the scene that `options` selects from a `.gltf` or `.glb` file
/// (the content decides which, not the extension). External buffers and
/// images are read relative to the file's directory, and only from inside
/// its directory tree or [`LoadOptions::allow_paths`].
pub fn load(path: &Path, options: &LoadOptions) -> Result<Scene, LoadError> {
    let bytes = std::fs::read(path).map_err(|error| LoadError::Io { path: path.to_owned(), error })?;
    let base = path.parent().unwrap_or(Path::new("."));
    load_bytes(&bytes, path, base, options)
}

/// A scene file read, parsed and decoded once, to load scenes from it
/// several times (one per frame of an animation): the JSON is parsed when
/// it is read; the buffers are read and the images decoded at the first
/// [`SceneFile::load`] and kept (for as long as the same
/// [`LoadOptions::allow_paths`] are given). Every scene loaded from it
/// holds the same decoded textures (the same `Arc`s), and is what [`load`]
/// gives with the same options.
pub struct SceneFile {
    path: PathBuf,
    bytes: Vec<u8>,
    root: gltf::json::Root,
    /// Where the GLB `BIN` chunk lies in `bytes`.
    bin: Option<Range<usize>>,
    /// The parse's warnings, given again with every scene.
    parse_warnings: Warnings,
    cache: Mutex<Option<FileCache>>,
}

/// What a [`SceneFile`] keeps from its first load.
struct FileCache {
    /// The `allow_paths` the buffers were read under.
    allow_paths: Vec<PathBuf>,
    buffers: Vec<StoredBuffer>,
    textures: DecodedTextures,
}

/// A buffer of a [`SceneFile`]: a range of its bytes (the BIN chunk) or an
/// external file's (or `data:` URI's) bytes.
enum StoredBuffer {
    Bin(Range<usize>),
    Owned(Vec<u8>),
}

/// The decoded images of a file, one result per image slot, made once.
type DecodedTextures = OnceLock<Vec<Result<Arc<Texture>, textures::TextureError>>>;

impl SceneFile {
    /// Reads and parses the file (an unreadable file or an invalid document
    /// is the error [`load`] gives).
    pub fn read(path: &Path) -> Result<SceneFile, LoadError> {
        let bytes = std::fs::read(path).map_err(|error| LoadError::Io { path: path.to_owned(), error })?;
        let mut parse_warnings = Warnings::default();
        let source = source::parse(&bytes, path, &mut parse_warnings)?;
        let bin = source.bin.and_then(|b| range_in(&bytes, b));
        let root = source.root;
        Ok(SceneFile { path: path.to_owned(), bytes, root, bin, parse_warnings, cache: Mutex::new(None) })
    }

    /// The scene `options` selects, as [`load`] gives it.
    pub fn load(&self, options: &LoadOptions) -> Result<Scene, LoadError> {
        let fail = |m: String| LoadError::invalid(&self.path, m);
        let base = self.path.parent().unwrap_or(Path::new("."));
        let files = uri::Files { base, allowed: &options.allow_paths };
        // A poisoned lock only means an earlier load panicked: its cache is
        // whole or absent, never half made.
        let mut cache = self.cache.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if cache.as_ref().is_none_or(|c| c.allow_paths != options.allow_paths) {
            let bin = self.bin.clone().map(|r| &self.bytes[r]);
            let buffers = buffers::load(&self.root, bin, &files).map_err(fail)?;
            let buffers = buffers
                .into_iter()
                .map(|b| match b {
                    Cow::Borrowed(b) => match range_in(&self.bytes, b) {
                        Some(r) => StoredBuffer::Bin(r),
                        None => StoredBuffer::Owned(b.to_vec()),
                    },
                    Cow::Owned(v) => StoredBuffer::Owned(v),
                })
                .collect();
            *cache =
                Some(FileCache { allow_paths: options.allow_paths.clone(), buffers, textures: DecodedTextures::new() });
        }
        let Some(cache) = cache.as_ref() else { unreachable!("filled above") };
        let buffers: Vec<Cow<'_, [u8]>> = cache
            .buffers
            .iter()
            .map(|b| match b {
                StoredBuffer::Bin(r) => Cow::Borrowed(&self.bytes[r.clone()]),
                StoredBuffer::Owned(v) => Cow::Borrowed(v.as_slice()),
            })
            .collect();
        let document = Document { root: &self.root, buffers: &buffers, path: &self.path, files };
        build(&document, self.parse_warnings.clone(), options, &cache.textures)
    }
}

/// Where `part` (a slice of `whole`) lies in `whole`.
fn range_in(whole: &[u8], part: &[u8]) -> Option<Range<usize>> {
    let start = (part.as_ptr() as usize).checked_sub(whole.as_ptr() as usize)?;
    let end = start.checked_add(part.len())?;
    (end <= whole.len()).then_some(start..end)
}

/// Loads from the bytes of a `.gltf` or `.glb` file; `path` names it in
/// messages and `base` is where its relative URIs point (and the directory
/// tree they must stay in, besides [`LoadOptions::allow_paths`]).
pub fn load_bytes(bytes: &[u8], path: &Path, base: &Path, options: &LoadOptions) -> Result<Scene, LoadError> {
    let fail = |m: String| LoadError::invalid(path, m);
    let mut warnings = Warnings::default();
    let source = source::parse(bytes, path, &mut warnings)?;
    let files = uri::Files { base, allowed: &options.allow_paths };
    let buffers = buffers::load(&source.root, source.bin, &files).map_err(fail)?;
    let document = Document { root: &source.root, buffers: &buffers, path, files };
    build(&document, warnings, options, &DecodedTextures::new())
}

/// A parsed file with its buffers, ready to build scenes from.
struct Document<'a> {
    root: &'a gltf::json::Root,
    buffers: &'a accessor::Buffers<'a>,
    path: &'a Path,
    files: uri::Files<'a>,
}

/// The scene `options` selects from `document`; `warnings` holds the
/// parse's. The images are decoded into `images` unless it already holds
/// them (they depend on the document only).
fn build(
    document: &Document<'_>,
    mut warnings: Warnings,
    options: &LoadOptions,
    images: &DecodedTextures,
) -> Result<Scene, LoadError> {
    let Document { root, buffers, path, ref files } = *document;
    let fail = |m: String| LoadError::invalid(path, m);
    // Animation keys, morph targets, skins and posed copies, counted before
    // any of them is read (the triangles are counted after the walk).
    let v2 = budget::v2_bytes(root);
    if let Some(limit) = options.max_memory
        && v2.total() > limit
    {
        return Err(LoadError::OverMemoryLimit {
            path: path.to_owned(),
            message: format!(
                "its animations, morph targets and skins would need about {} (animation keys {}, morph targets {}, skins {}, posed copies {}), counted from its accessors, more than the memory limit of {} (--max-memory)",
                human_bytes(v2.total()),
                human_bytes(v2.animation),
                human_bytes(v2.morph),
                human_bytes(v2.skin),
                human_bytes(v2.posed),
                human_bytes(limit)
            ),
        });
    }
    let scene_index = select_scene(root, options.scene).map_err(fail)?;
    let poses =
        animation::poses_at(root, buffers, options.time, options.animation.as_ref(), &mut warnings).map_err(fail)?;
    let mut walked = walk::walk(root, scene_index, buffers, &poses, &mut warnings).map_err(fail)?;
    for d in &walked.draws {
        if d.mesh >= root.meshes.len() {
            return Err(fail(format!("mesh {} does not exist", d.mesh)));
        }
    }
    // The budget from the file's meshes (before posing, which changes
    // vertices, not counts).
    let json_non_opaque = |m: usize| {
        root.meshes[m].primitives.iter().any(|p| {
            p.material.and_then(|i| root.materials.get(i.value())).is_some_and(|mat| {
                !matches!(
                    mat.alpha_mode,
                    gltf::json::validation::Checked::Valid(gltf::json::material::AlphaMode::Opaque)
                        | gltf::json::validation::Checked::Invalid
                )
            })
        })
    };
    let plan = plan::plan(&walked.draws, root.meshes.len(), json_non_opaque);
    if let Some(limit) = options.max_memory {
        let need = budget::bytes(root, &plan);
        if need.bytes.saturating_add(v2.total()) > limit {
            return Err(LoadError::OverMemoryLimit {
                path: path.to_owned(),
                message: format!(
                    "the scene would need about {} for {} triangles ({} of them held once for {} instance(s)) and its animation, morph and skin data, counted from its accessors, more than the memory limit of {} (--max-memory)",
                    human_bytes(need.bytes.saturating_add(v2.total())),
                    need.triangles,
                    need.instanced_triangles,
                    plan.instances.len(),
                    human_bytes(limit)
                ),
            });
        }
    }

    let mut table = materials::map_all(root, &mut warnings).map_err(fail)?;
    // Decode only meshes that are drawn, each once however often drawn.
    let mut meshes: Vec<Vec<primitive::Primitive>> = (0..root.meshes.len()).map(|_| Vec::new()).collect();
    let mut decoded = vec![false; root.meshes.len()];
    let mut findings = primitive::Findings::default();
    for d in &walked.draws {
        if !decoded[d.mesh] {
            decoded[d.mesh] = true;
            meshes[d.mesh] =
                primitive::decode_mesh(root, buffers, d.mesh, options.texcoord0, &mut table, &mut findings)
                    .map_err(fail)?;
        }
    }
    report_findings(&findings, &mut warnings);
    pose::pose_draws(root, buffers, &mut walked.draws, &mut meshes, &walked.worlds, &poses, &mut warnings)
        .map_err(fail)?;
    // Posing may give draws meshes of their own: plan again.

    // Meshes with a MASK or BLEND material are baked even when drawn more
    // than once: the α test runs in the world-space BVH only.
    let non_opaque = |m: usize| {
        meshes[m].iter().any(|p| table.materials.get(p.material as usize).is_some_and(|mat| mat.is_non_opaque()))
    };
    let plan = plan::plan(&walked.draws, meshes.len(), non_opaque);

    // A missing or broken image is not worth losing the picture for: the
    // materials that use it are rendered untextured, with a warning.
    let mut textures = Vec::new();
    let mut slot_to_texture = Vec::new();
    // A file outside the allowed directories is an error, not a missing
    // texture: refusing it must not depend on whether it decodes.
    for &i in &table.images.images {
        if let Some(u) = root.images.get(i).and_then(|image| image.uri.as_deref()).filter(|u| !u.starts_with("data:")) {
            files.check_confined(u).map_err(|e| fail(format!("image {i}: {e}")))?;
        }
    }
    let memory_left = options
        .max_memory
        .map(|limit| limit.saturating_sub(budget::bytes(root, &plan).bytes).saturating_sub(v2.total()));
    // Decoded once per file (the first frame's limit decides; every frame
    // of a file has the same counts).
    let images = images.get_or_init(|| {
        textures::decode_all(root, buffers, files, &table.images, memory_left)
            .into_iter()
            .map(|t| t.map(Arc::new))
            .collect()
    });
    for result in images {
        match result {
            Ok(t) => {
                slot_to_texture.push(Some(textures.len() as u32));
                textures.push(Arc::clone(t));
            }
            Err(textures::TextureError::OverMemory(message)) => {
                return Err(LoadError::OverMemoryLimit { path: path.to_owned(), message: message.clone() });
            }
            Err(textures::TextureError::Broken(e)) => {
                slot_to_texture.push(None);
                warnings.push(format!("{e}; the materials that use it are rendered without it"));
            }
        }
    }
    for m in &mut table.materials {
        for slot in [&mut m.texture, &mut m.emissive_texture] {
            if let Some(t) = slot {
                match slot_to_texture.get(t.texture as usize).copied().flatten() {
                    Some(i) => t.texture = i,
                    None => *slot = None,
                }
            }
        }
    }
    // Baked: every primitive of every draw through its world matrix.
    let baked: Vec<(&primitive::Primitive, &glam::Mat4)> =
        plan.baked.iter().flat_map(|d| meshes[d.mesh].iter().map(move |p| (p, &d.world))).collect();
    let mut assembled = vec![geometry::assemble(&baked).map_err(fail)?];
    drop(baked);
    // Instanced: each mesh once, in object space.
    for &m in &plan.meshes {
        let jobs: Vec<_> = meshes[m].iter().map(|p| (p, &glam::Mat4::IDENTITY)).collect();
        assembled.push(geometry::assemble(&jobs).map_err(fail)?);
    }
    drop(meshes);
    let bad_normals: usize = assembled.iter().map(|a| a.bad_normals).sum();
    if bad_normals > 0 {
        warnings.push(format!(
            "{bad_normals} vertex normal(s) were not finite or zero; the triangle's geometric normal is used there"
        ));
    }
    let degenerate: usize = assembled
        .iter()
        .map(|a| a.triangles.positions.iter().filter(|t| t.iter().all(|p| p.is_finite()) && is_degenerate(t)).count())
        .sum();
    if degenerate > 0 {
        warnings.push(format!("{degenerate} degenerate (zero-area) triangle(s) can never be hit"));
    }
    if assembled.iter().all(|a| a.triangles.is_empty()) {
        warnings.push("the scene has no triangles: the image shows only the background");
    }
    let instances: Vec<Instance> = plan.instances.iter().map(|&(m, d)| Instance::new(m, d.world)).collect();
    let singular_draws = assembled[0].singular_draws + instances.iter().filter(|i| !i.is_invertible()).count();
    if singular_draws > 0 {
        warnings.push(format!(
            "{singular_draws} draw(s) have a singular world matrix; their triangles are shaded flat (instances: never hit)"
        ));
    }
    let mut assembled = assembled.into_iter().map(|a| a.triangles);
    let world_triangles = assembled.next().unwrap_or_default();
    let instanced_meshes: Vec<_> = assembled.collect();

    let mut lights = lights::map_all(root, &walked.lights, options.light_units, &mut warnings).map_err(fail)?;
    let named = camera::map_all(root, &walked.cameras, &mut warnings).map_err(fail)?;

    let mut parts = SceneParts {
        triangles: world_triangles,
        meshes: instanced_meshes,
        instances,
        materials: table.materials,
        textures,
        lights: Vec::new(),
        cameras: Vec::new(),
        camera: 0,
        warnings: Vec::new(),
        stats: SceneStats { nodes: walked.nodes, meshes: walked.meshes, instances: walked.instances },
        keeps_texcoord0: options.texcoord0,
    };

    if named.is_empty() {
        // The automatic camera is camera 0, and the only one.
        match &options.camera {
            None | Some(CameraSelect::Index(0)) => {}
            Some(CameraSelect::Index(i)) => {
                return Err(fail(format!(
                    "camera {i} does not exist: the scene has no cameras (0 is the automatic one)"
                )));
            }
            Some(CameraSelect::Name(n)) => {
                return Err(fail(format!("no camera is named '{n}': the scene has no cameras")));
            }
        }
        // Bounds through a scene checked so far (one placeholder camera).
        parts.cameras.push(automatic_camera(None));
        let unlit = Scene::try_new(parts).map_err(|e| fail(e.to_string()))?;
        let bounds = unlit.bounds();
        parts = unlit.into_parts();
        parts.cameras = vec![automatic_camera(bounds)];
        parts.camera = 0;
        warnings.push("the scene has no camera: an automatic camera frames the scene from +Z");
    } else {
        parts.camera = camera::select(&named, options.camera.as_ref()).map_err(fail)?;
        parts.cameras = named.into_iter().map(|c| c.camera).collect();
    }

    if lights.is_empty() && options.headlight {
        lights.push(Lightsource::headlight(parts.cameras[parts.camera].position()));
        warnings.push("the scene has no lights: a headlight was added at the camera");
    }
    parts.lights = lights;
    parts.warnings = warnings.into_vec();
    Scene::try_new(parts).map_err(|e| fail(e.to_string()))
}

fn is_degenerate([a, b, c]: &[glam::Vec3; 3]) -> bool {
    (*b - *a).cross(*c - *a) == glam::Vec3::ZERO
}

/// `--scene N`, else the file's default scene, else scene 0.
fn select_scene(root: &gltf::json::Root, wanted: Option<usize>) -> Result<usize, String> {
    let n = root.scenes.len();
    match wanted {
        Some(i) if i < n => Ok(i),
        Some(i) => Err(format!("scene {i} does not exist: the file has {n} scene(s), numbered from 0")),
        None if n == 0 => Err("the file has no scenes to render".into()),
        None => Ok(root.scene.map_or(0, |s| s.value()).min(n - 1)),
    }
}

fn report_findings(f: &primitive::Findings, warnings: &mut Warnings) {
    if f.points > 0 {
        warnings.push(format!("{} POINTS primitive(s) skipped: only triangles are rendered", f.points));
    }
    if f.lines > 0 {
        warnings
            .push(format!("{} LINES/LINE_LOOP/LINE_STRIP primitive(s) skipped: only triangles are rendered", f.lines));
    }
    if f.non_finite_positions > 0 {
        warnings.push(format!(
            "{} vertex position(s) are NaN or infinite; triangles using them are kept but cannot be hit",
            f.non_finite_positions
        ));
    }
    if f.non_finite_uvs > 0 {
        warnings.push(format!(
            "{} texture coordinate(s) are NaN or infinite; the texture is read at (0, 0) there",
            f.non_finite_uvs
        ));
    }
    if f.bad_colors > 0 {
        warnings.push(format!(
            "{} COLOR_0 component(s) are outside [0, 1] or NaN; clamped to [0, 1] (NaN: 1, no tint)",
            f.bad_colors
        ));
    }
    if f.dropped_indices > 0 {
        warnings.push(format!(
            "{} trailing TRIANGLES index(es) that do not make a whole triangle were ignored",
            f.dropped_indices
        ));
    }
    let shown = f.missing_uv_sets.len().min(3);
    for m in &f.missing_uv_sets[..shown] {
        warnings.push(m.clone());
    }
    if f.missing_uv_sets.len() > shown {
        warnings.push(format!(
            "… and {} more primitive(s) lack the texCoord set their texture reads",
            f.missing_uv_sets.len() - shown
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TextureDecode;

    #[test]
    fn the_option_words() {
        assert_eq!("raw".parse::<LightUnits>(), Ok(LightUnits::Raw));
        assert_eq!("watts".parse::<LightUnits>(), Err("must be 'photometric' or 'raw', not \"watts\"".into()));
        assert_eq!(LightUnits::Photometric.to_string(), "photometric");
        assert_eq!("srgb".parse::<TextureDecode>(), Ok(TextureDecode::Srgb));
        assert!("linear".parse::<TextureDecode>().is_err());
        assert_eq!("12".parse::<CameraSelect>(), Ok(CameraSelect::Index(12)));
        assert_eq!("Camera.001".parse::<CameraSelect>(), Ok(CameraSelect::Name("Camera.001".into())));
        assert_eq!("-1".parse::<AnimationSelect>(), Ok(AnimationSelect::Name("-1".into())));
        assert_eq!(check_animation_time(true, false, "--time"), Err("needs a time: give --time".into()));
        assert!(check_animation_time(true, true, "--time").is_ok() && check_animation_time(false, false, "").is_ok());
    }
}
