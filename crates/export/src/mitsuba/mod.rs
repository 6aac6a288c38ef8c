//! Mitsuba 3: NAME.xml, NAME_meshM.ply (world space), NAME_texM.exr and
//! NAME_spotL.exr. `mitsuba NAME.xml` (or `mi.render(mi.load_file(…))`)
//! renders it with any variant; the tests use `scalar_rgb`.
//!
//! The mapping (checked by real renders in tests/export.rs):
//! * sensor: `perspective`, fov_axis y, fov = yfov, to_world = the camera's
//!   world matrix × diag(−1, 1, −1) (Mitsuba looks down +Z with +X to the
//!   left of the image); spp 1 is a stratified sampler without jitter (the
//!   pixel centre), more a jittered stratified one, box filter, rgba float32
//!   film;
//! * materials: `twosided` `diffuse` with reflectance π·O_d (Mitsuba's
//!   diffuse BSDF is reflectance / π), times the texture;
//! * lights: `point` intensity I_d / c2, `directional` irradiance I_d / c0
//!   (or I_d), `spot` with t² as its projected texture;
//! * integrator `direct`, one emitter sample and no BSDF sample per hit: one
//!   shadow ray per hit, as strahl (exactly so with one light).
mod camera;
mod lights;
mod materials;
mod mesh;

use std::fmt::Write as _;

use glam::Vec3;

use crate::numbers::pov3;
use crate::scene_view::SceneView;
use crate::warnings::Warnings;
use crate::{ExportError, ExportOptions, ExportedFile, ExportedFiles};

pub fn write(view: &SceneView, options: &ExportOptions) -> Result<ExportedFiles, ExportError> {
    let mut warnings = Warnings::default();
    let mut files = Vec::new();
    let name = &options.name;
    let settings = &options.settings;
    let (lo, hi) = view.bounds();
    let camera = view.camera();
    let reach = (hi - lo).length() + (camera.position() - (lo + hi) * 0.5).length();

    let mut xml = String::new();
    let _ = writeln!(xml, "<!-- Written by strahl export for Mitsuba 3: mitsuba {name}.xml -o {name}.exr -->");
    let _ = writeln!(xml, "<scene version=\"3.0.0\">");
    let _ = writeln!(
        xml,
        "  <integrator type=\"direct\">\n    <integer name=\"emitter_samples\" value=\"1\"/>\n    <integer name=\"bsdf_samples\" value=\"0\"/>\n  </integrator>"
    );
    camera::write_sensor(&mut xml, view, options, reach, &mut warnings);

    // Things with no Mitsuba form.
    let ambient = settings.ambient + view.lights().iter().map(|l| l.ambient).sum::<Vec3>();
    if ambient.max_element() > 0.0 && view.materials().iter().any(|m| m.ambient.max_element() > 0.0) {
        warnings.add(format!("ambient light {}", pov3(ambient)), "Mitsuba has no ambient term; not written");
    }
    if settings.background.max_element() > 0.0 {
        warnings.add(
            format!("background {}", pov3(settings.background)),
            "a Mitsuba environment would light the scene; not written (background black)",
        );
    }

    lights::write_lights(&mut xml, &mut files, view, options, &mut warnings)?;

    // Materials and meshes.
    for group in view.groups() {
        let unroll = materials::write_material(&mut xml, &mut files, view, &group, options, &mut warnings)?;
        mesh::write_mesh(&mut xml, &mut files, view, &group, name, unroll);
    }
    let _ = writeln!(xml, "</scene>");
    files.push(ExportedFile { name: format!("{name}.xml"), bytes: xml.into_bytes() });
    Ok(ExportedFiles { files, warnings: warnings.into_vec() })
}
