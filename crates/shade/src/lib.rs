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
//!
//! One way through: a [`Prepared`] scene (the scene, its BVH and its row
//! renderer, chosen once), a checked [`RenderRequest`] (size, sampling,
//! colors, band, passes, memory), and one [`render`] call that fills a
//! [`Film`] with the beauty and the requested [`Pass`]es.
//!
//! ```
//! use std::sync::atomic::AtomicBool;
//! use strahl_scene::{Scene, SceneParts, automatic_camera};
//! use strahl_shade::{Pass, Prepared, RenderOptions, RenderRequest, render};
//!
//! // A scene with a camera and nothing else: every ray misses and returns
//! // the background.
//! let parts = SceneParts { cameras: vec![automatic_camera(None)], ..SceneParts::default() };
//! let scene = Scene::try_new(parts).unwrap();
//! let prepared = Prepared::new(scene);
//! let options = RenderOptions {
//!     width: Some(4),
//!     height: Some(3),
//!     background: glam::Vec3::new(0.25, 0.5, 1.0),
//!     passes: vec![Pass::Depth],
//!     ..RenderOptions::default()
//! };
//! let request = RenderRequest::new(prepared.scene(), &options).unwrap();
//! let done = render(&prepared, &request, &|_, _| {}, &AtomicBool::new(false)).unwrap();
//! assert_eq!(done.film.pixels[0], [0.25, 0.5, 1.0, 0.0]);
//! assert_eq!(done.film.pass("depth").unwrap().values, [0.0; 12]);
//! ```

mod alpha;
mod camera_rays;
mod color;
mod film;
mod hit_columns;
mod image_size;
#[cfg(target_arch = "x86_64")]
mod lanes;
mod layers;
mod lighting;
mod passes;
mod prepared;
mod render;
mod request;
mod row;
mod sampling;
mod settings_record;
mod texture_sample;

pub use alpha::{MAX_LAYERS, alpha_at};
pub use camera_rays::CameraRays;
pub use color::{check_color, parse_color};
pub use film::Film;
pub use image_size::{
    BYTES_PER_PASS_CHANNEL, BYTES_PER_PIXEL, DEFAULT_ASPECT, DEFAULT_WIDTH, MAX_SIDE, check_framebuffer, image_size,
};
pub use lighting::{LightSample, attenuation, light_factor, phong_parts, phong_terms, range_window, spot_falloff};
pub use passes::{Pass, PassImage, PassLayer, PassLayout};
pub use prepared::{Prepared, Reuse, RowPath};
pub use render::{Cancelled, RayCounts, Rendered, render, scratch_bytes_per_thread};
pub use request::{MAX_SPP, RenderOptions, RenderRequest, RequestError, Tile};
pub use sampling::pixel_samples;
pub use settings_record::{SETTINGS_ATTRIBUTE, record_differences, settings_record};
pub use strahl_scene::{RenderSettings, TextureDecode};
pub use texture_sample::{TexelDecode, sample_alpha};
