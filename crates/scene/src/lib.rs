//! # strahl-scene
//!
//! Loads a glTF 2.0 file into a [`Scene`]: plain, render-ready data in world
//! space. No `gltf` type leaves this crate; tests (and other front ends) can
//! build a [`Scene`] by hand.
//!
//! The mapping rules are those of `SCENE_CONTRACT.md` (sections Input,
//! Camera, Lights, Materials); each is implemented in one documented function.

mod camera;
mod light;
mod load;
mod material;
mod scene;
mod texture;

pub use camera::{Camera, Projection};
pub use light::{LightKind, LightUnits, Lightsource};
pub use load::{load, CameraSelect, LoadError, LoadOptions};
pub use material::{Material, Phong};
pub use scene::{Scene, SceneStats};
pub use texture::{Filter, Sampler, Texture, TextureRef, Wrap};
