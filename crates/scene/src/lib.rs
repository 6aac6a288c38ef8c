//! # strahl-scene
//!
//! Loads a glTF 2.0 file into a [`Scene`]: plain, render-ready data in world
//! space. No `gltf` type leaves this crate; tests (and other front ends) can
//! build a [`Scene`] by hand.
//!
//! The mapping rules are those of `SCENE_CONTRACT.md` (sections Input,
//! Camera, Lights, Materials); each is implemented in one documented
//! function: [`Material::from_pbr`] and [`MaterialOverrides::apply`],
//! [`Lightsource::from_punctual`] and [`LightOverrides::apply`],
//! [`automatic_camera`], [`khr_texture_transform`]; section Time:
//! [`animation::Sampler`] (interpolation and clamping).
//! Loading never prints: problems that do not stop it are collected in
//! [`Scene::warnings`].
//!
//! ```
//! use std::path::Path;
//! use strahl_scene::{LoadOptions, load_bytes};
//! // One triangle (positions as a base64 data URI), no camera, no light.
//! let gltf = br#"{
//!   "asset": {"version": "2.0"},
//!   "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
//!   "bufferViews": [{"buffer": 0, "byteLength": 36}],
//!   "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
//!                  "min": [0, 0, 0], "max": [1, 1, 0]}],
//!   "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
//!   "nodes": [{"mesh": 0}],
//!   "scenes": [{"nodes": [0]}]
//! }"#;
//! let options = LoadOptions { headlight: true, ..Default::default() };
//! let scene = load_bytes(gltf, Path::new("triangle.gltf"), Path::new("."), &options).unwrap();
//! assert_eq!(scene.triangle_count(), 1);
//! // No light in the file: a headlight at the automatic camera, with a warning.
//! assert_eq!(scene.lights().len(), 1);
//! assert!(scene.warnings().iter().any(|w| w.contains("headlight")));
//! ```
//!
//! ## The Scene API
//! A [`Scene`] is checked once when it is made ([`Scene::try_new`] from
//! [`SceneParts`]; errors are [`SceneError`]) and read through accessors:
//! [`Scene::triangles`] (world-space [`Triangles`], struct of arrays:
//! positions, normals, base/emissive uvs, colors, COLOR_0 alphas, material ids; optional
//! arrays empty when unused), [`Scene::positions`], [`Scene::meshes`]
//! (instanced meshes, object space), [`Scene::instances`] ([`Instance`]:
//! mesh index, object-to-world, its inverse and normal matrix),
//! [`Scene::materials`], [`Scene::textures`], [`Scene::lights`],
//! [`Scene::cameras`], [`Scene::active_camera`], [`Scene::warnings`],
//! [`Scene::stats`]. [`Scene::into_parts`] gives the parts back to change;
//! [`Scene::to_baked`] bakes every instance into world space.
//! A glTF mesh drawn more than once (several nodes, or
//! EXT_mesh_gpu_instancing) is held once with one instance per draw; a mesh
//! drawn once is baked into the world-space triangles (`load/plan.rs`).

pub mod animation;
mod bake;
mod camera;
mod error;
mod extras;
mod instance;
mod light;
mod load;
mod material;
mod render_settings;
mod scene;
mod summary;
mod texture;
mod triangles;

pub use camera::{Camera, Projection};
pub use error::LoadError;
pub use extras::{LIGHT_KEYS, MATERIAL_KEYS};
pub use instance::Instance;
pub use light::{LUMINOUS_EFFICACY, LightKind, LightOverrides, LightUnits, Lightsource};
pub use load::{
    AUTOMATIC_YFOV_DEGREES, AnimationSelect, BYTES_PER_INSTANCE, BYTES_PER_TRIANGLE, CameraSelect, IGNORED_EXTENSIONS,
    LoadOptions, MAX_IMAGE_BYTES, MAX_IMAGE_SIDE, SUPPORTED_EXTENSIONS, SceneFile, automatic_camera,
    check_animation_time, default_max_memory, human_bytes, khr_texture_transform, load, load_bytes, parse_bytes,
};
pub use material::{AlphaMode, MAX_SHININESS, Material, MaterialModel, MaterialOverrides, Phong};
pub use render_settings::{RenderSettings, TextureDecode};
pub use scene::{Scene, SceneError, SceneParts, SceneStats};
pub use summary::{
    CameraSummary, Counts, LightSummary, MaterialSummary, SceneSummary, TextureRefSummary, TextureSummary, summary,
};
pub use texture::{Filter, Sampler, Texture, TextureRef, Wrap};
pub use triangles::Triangles;
