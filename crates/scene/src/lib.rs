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
//! [`automatic_camera`], [`khr_texture_transform`].
//! Loading never prints: problems that do not stop it are collected in
//! [`Scene::warnings`].

mod bake;
mod camera;
mod error;
mod extras;
mod instance;
mod light;
mod load;
mod material;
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
    AUTOMATIC_YFOV_DEGREES, BYTES_PER_INSTANCE, BYTES_PER_TRIANGLE, CameraSelect, IGNORED_EXTENSIONS, LoadOptions,
    MAX_IMAGE_BYTES, MAX_IMAGE_SIDE, SUPPORTED_EXTENSIONS, automatic_camera, human_bytes, khr_texture_transform, load,
    load_bytes,
};
pub use material::{Material, MaterialOverrides, Phong};
pub use scene::{Scene, SceneError, SceneParts, SceneStats};
pub use summary::{
    CameraSummary, Counts, LightSummary, MaterialSummary, SceneSummary, TextureRefSummary, TextureSummary, summary,
};
pub use texture::{Filter, Sampler, Texture, TextureRef, Wrap};
pub use triangles::Triangles;
