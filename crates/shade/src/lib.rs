//! # strahl-shade
//!
//! The contract's shading, exactly: Phong's illumination model (ambient +
//! diffuse + specular over the point, spot and directional lights that see
//! the hit point), smooth normals interpolated with the hit's barycentrics,
//! hard shadows by one shadow ray per light, GL_MODULATE textures, emission
//! and background — rendered in parallel into a linear [`Film`].
//!
//! * Everything is world space and linear RGB.
//! * [`render`] gives the same bits for any number of threads: every pixel's
//!   samples are seeded from the pixel's coordinates, and each pixel is
//!   computed by exactly one thread.

mod camera_rays;
mod film;
mod lighting;
mod render;
mod sampling;
mod settings;
mod texture_sample;

pub use camera_rays::CameraRays;
pub use film::Film;
pub use lighting::{LightSample, attenuation, light_factor, phong_terms, range_window, spot_falloff};
pub use render::{RayCounts, Renderer, build_accel, placements, render};
pub use sampling::pixel_samples;
pub use settings::{RenderSettings, TextureDecode};
pub use texture_sample::TexelDecode;
