//! The Mitsuba sensor: camera transform, fov, clip planes, sampler, film.
use std::fmt::Write as _;

use glam::Vec3;
use strahl_scene::Projection;

use crate::ExportOptions;
use crate::numbers::{num, num64};
use crate::scene_view::SceneView;
use crate::warnings::Warnings;

pub(super) fn write_sensor(
    xml: &mut String,
    view: &SceneView,
    options: &ExportOptions,
    reach: f32,
    warnings: &mut Warnings,
) {
    let settings = &options.settings;
    let camera = view.camera();
    let m = camera.world_from_camera;
    let (x, y, z) = (Vec3::from(m.matrix3.x_axis), Vec3::from(m.matrix3.y_axis), Vec3::from(m.matrix3.z_axis));
    let (lx, ly, lz) = (x.length(), y.length(), z.length());
    let similar = (lx - ly).abs() <= 1e-5 * lx
        && (lx - lz).abs() <= 1e-5 * lx
        && x.dot(y).abs() <= 1e-5 * lx * ly
        && x.dot(z).abs() <= 1e-5 * lx * lz
        && y.dot(z).abs() <= 1e-5 * ly * lz;
    if !similar {
        warnings.add(
            "camera transform with non-uniform scale or shear",
            "Mitsuba's sensor takes a rigid transform; written with the axes normalized",
        );
    }
    // to_world = M (axes normalized) × diag(−1, 1, −1).
    let (cx, cy, cz) = (-x / lx, y / ly, -z / lz);
    let t = camera.position();
    let matrix = [cx.x, cy.x, cz.x, t.x, cx.y, cy.y, cz.y, t.y, cx.z, cy.z, cz.z, t.z, 0.0, 0.0, 0.0, 1.0];
    let matrix: Vec<String> = matrix.iter().map(|&v| num(v)).collect();
    let (kind, fov) = match camera.projection {
        Projection::Perspective { yfov, .. } => ("perspective", Some(yfov)),
        Projection::Orthographic { .. } => ("orthographic", None),
    };
    let _ = writeln!(xml, "  <sensor type=\"{kind}\">");
    if let Some(yfov) = fov {
        let _ = writeln!(
            xml,
            "    <string name=\"fov_axis\" value=\"y\"/>\n    <float name=\"fov\" value=\"{}\"/>",
            num64((yfov as f64).to_degrees())
        );
    }
    if let Projection::Orthographic { ymag, .. } = camera.projection {
        warnings.add(
            "orthographic camera",
            "written as Mitsuba's orthographic sensor scaled by ymag; its view has been seen to differ from strahl's: not a verified reference",
        );
        // Mitsuba's orthographic sensor spans [−1, 1] along y (aspect along x) in camera space.
        let matrix_scaled = [cx * ymag, cy * ymag, cz];
        let m = matrix_scaled;
        let values =
            [m[0].x, m[1].x, m[2].x, t.x, m[0].y, m[1].y, m[2].y, t.y, m[0].z, m[1].z, m[2].z, t.z, 0.0, 0.0, 0.0, 1.0];
        let values: Vec<String> = values.iter().map(|&v| num(v)).collect();
        let _ = writeln!(xml, "    <transform name=\"to_world\"><matrix value=\"{}\"/></transform>", values.join(" "));
    } else {
        let _ = writeln!(xml, "    <transform name=\"to_world\"><matrix value=\"{}\"/></transform>", matrix.join(" "));
    }
    let near = (reach * 1e-6).max(1e-7);
    let far = reach * 10.0 + 1.0;
    let _ = writeln!(
        xml,
        "    <float name=\"near_clip\" value=\"{}\"/>\n    <float name=\"far_clip\" value=\"{}\"/>",
        num(near),
        num(far)
    );
    if settings.spp == 1 {
        let _ = writeln!(
            xml,
            "    <sampler type=\"stratified\">\n      <integer name=\"sample_count\" value=\"1\"/>\n      <boolean name=\"jitter\" value=\"false\"/>\n    </sampler>"
        );
    } else {
        // Stratified and jittered, as strahl's own samples are: with
        // `independent`, Mitsuba's emitter choice adds noise that strahl's
        // image does not have. (Mitsuba rounds the count up to a square.)
        let _ = writeln!(
            xml,
            "    <sampler type=\"stratified\">\n      <integer name=\"sample_count\" value=\"{}\"/>\n      <boolean name=\"jitter\" value=\"true\"/>\n    </sampler>",
            settings.spp
        );
    }
    let _ = writeln!(
        xml,
        "    <film type=\"hdrfilm\">\n      <integer name=\"width\" value=\"{}\"/>\n      <integer name=\"height\" value=\"{}\"/>\n      <string name=\"pixel_format\" value=\"rgba\"/>\n      <string name=\"component_format\" value=\"float32\"/>\n      <rfilter type=\"box\"/>\n    </film>\n  </sensor>",
        settings.width, settings.height
    );
}
