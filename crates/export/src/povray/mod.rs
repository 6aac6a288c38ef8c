//! POV-Ray 3.7: NAME.pov (settings, camera, lights, materials), NAME.inc
//! (the meshes, world space), NAME_texM.exr (textures), NAME.ini (size,
//! sampling, EXR output). `povray NAME.ini` in the directory renders it.
//!
//! How the contract's terms become POV-Ray's (checked by real renders in
//! tests/export.rs):
//! * ambient: POV-Ray computes pigment × finish.ambient × `ambient_light`,
//!   so `ambient_light` = the global ambient + Σ lights' I_a and
//!   finish.ambient = O_a / pigment;
//! * diffuse: pigment × finish.diffuse (one number) × light colour × n·l, so
//!   pigment = O_d / max(O_d), diffuse = max(O_d), brilliance 1;
//! * specular: finish.phong (one number, not multiplied by the pigment) ×
//!   light colour × max(0, r·a)^phong_size: exact for grey O_s and I_s = I_d;
//! * attenuation: fade_distance / fade_power ([`crate::pov_fade`]);
//! * textures: an EXR image map of texel × pigment, uv_mapping with
//!   (s, t) → (s, 1 − t) because POV-Ray's v runs up.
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
    let size = (hi - lo).length().max(1e-6);
    let any_specular_light = view.lights().iter().any(|l| l.specular.max_element() > 0.0);

    let mut pov = String::new();
    let _ = writeln!(
        pov,
        "// Written by strahl export for POV-Ray 3.7: render with `povray {name}.ini` in this directory."
    );
    let _ = writeln!(pov, "#version 3.7;");
    let ambient_light = settings.ambient + view.lights().iter().map(|l| l.ambient).sum::<Vec3>();
    let _ = writeln!(pov, "global_settings {{ assumed_gamma 1.0 ambient_light rgb {} }}", pov3(ambient_light));
    // A black background with transmit 1 gives alpha 0 where a ray hits
    // nothing, as strahl's EXR; POV-Ray premultiplies, so a coloured one must
    // stay opaque to keep its colour.
    let b = settings.background;
    if b.max_element() > 0.0 {
        warnings.add(
            format!("background {}", pov3(b)),
            "POV-Ray writes a coloured background with alpha 1 (strahl: 0); colour kept",
        );
        let _ = writeln!(pov, "background {{ rgb {} }}", pov3(b));
    } else {
        let _ = writeln!(pov, "background {{ rgbt <0, 0, 0, 1> }}");
    }
    camera::write_camera(&mut pov, view, settings.width, settings.height, &mut warnings);
    lights::write_lights(&mut pov, view, (lo, hi), size, any_specular_light, &mut warnings);

    let groups = view.groups();
    let unrolls = materials::write_materials(
        &mut pov,
        &mut files,
        view,
        &groups,
        options,
        ambient_light,
        any_specular_light,
        &mut warnings,
    )?;
    let inc = mesh::write_inc(name, view, &groups, &unrolls);
    let _ = writeln!(pov, "#include \"{name}.inc\"");

    if settings.spp > 1 {
        warnings.add(
            format!("{} samples per pixel", settings.spp),
            "POV-Ray's antialiasing (method 1, threshold 0, a grid of ⌈√spp⌉² jittered samples) instead of strahl's strata",
        );
    }
    let ini = ini_file(name, settings);
    files.push(ExportedFile { name: format!("{name}.inc"), bytes: inc.into_bytes() });
    files.push(ExportedFile { name: format!("{name}.ini"), bytes: ini.into_bytes() });
    files.push(ExportedFile { name: format!("{name}.pov"), bytes: pov.into_bytes() });
    Ok(ExportedFiles { files, warnings: warnings.into_vec() })
}

fn ini_file(name: &str, settings: &strahl_scene::RenderSettings) -> String {
    let mut ini = String::new();
    let _ = writeln!(ini, "; Written by strahl export: `povray {name}.ini` renders {name}.pov to {name}.exr (linear).");
    let _ = writeln!(ini, "Input_File_Name={name}.pov");
    let _ = writeln!(ini, "Output_File_Name={name}.exr");
    let _ = writeln!(ini, "Output_File_Type=E");
    let _ = writeln!(ini, "Output_Alpha=On");
    let _ = writeln!(ini, "Width={}", settings.width);
    let _ = writeln!(ini, "Height={}", settings.height);
    let _ = writeln!(ini, "Display=Off");
    if settings.spp <= 1 {
        let _ = writeln!(ini, "Antialias=Off");
    } else {
        let depth = (settings.spp as f64).sqrt().ceil() as u32;
        let _ = writeln!(
            ini,
            "Antialias=On\nSampling_Method=1\nAntialias_Threshold=0\nAntialias_Depth={}\nJitter=On",
            depth.clamp(1, 9)
        );
    }
    ini
}
