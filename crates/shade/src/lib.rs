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

mod alpha;
mod camera_rays;
mod color;
mod film;
mod image_size;
mod lighting;
mod packet_row;
mod render;
mod sampling;
mod settings;
mod texture_sample;

pub use alpha::{MAX_LAYERS, alpha_at};
pub use camera_rays::CameraRays;
pub use color::{check_color, parse_color};
pub use film::Film;
pub use image_size::{BYTES_PER_PIXEL, DEFAULT_ASPECT, DEFAULT_WIDTH, MAX_SIDE, check_framebuffer, image_size};
pub use lighting::{LightSample, attenuation, light_factor, phong_terms, range_window, spot_falloff};
pub use render::{
    RayCounts, RowPath, build_accel, placements, render, render_cancellable, render_rows, render_with,
    scratch_bytes_per_thread,
};
pub use sampling::pixel_samples;
pub use settings::{RenderSettings, TextureDecode};
pub use texture_sample::{TexelDecode, sample_alpha};
