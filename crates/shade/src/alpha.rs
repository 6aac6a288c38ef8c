//! Alpha at a hit and the MASK / BLEND rules (contract, Alpha): α =
//! baseColorFactor.a × the base color texture's alpha (filtered like its
//! color) × COLOR_0's alpha. Only asked about triangles of MASK and BLEND
//! materials, once per candidate hit.
use glam::{Vec2, Vec3};
use strahl_accel::{AnyHit, Hit};
use strahl_scene::{AlphaMode, Scene};

use crate::texture_sample::sample_alpha;

/// Camera rays composite at most this many BLEND layers; the last is taken
/// as opaque. Shadow rays cross at most this many BLEND surfaces (past
/// that the light counts as blocked).
pub const MAX_LAYERS: usize = 64;

/// α at `hit` on a triangle of material `material`, in [0, 1] for
/// factors and alphas in [0, 1].
pub fn alpha_at(scene: &Scene, hit: &Hit) -> f32 {
    let t = hit.triangle as usize;
    let material = &scene.materials()[scene.triangles().material_ids[t] as usize];
    let w = Vec3::new(1.0 - hit.u - hit.v, hit.u, hit.v);
    let mut alpha = material.alpha;
    if let Some(c) = scene.triangles().color_alphas.get(t) {
        alpha *= c[0] * w.x + c[1] * w.y + c[2] * w.z;
    }
    if let Some(tex) = &material.texture {
        let texture = &scene.textures()[tex.texture as usize];
        if !texture.alpha.is_empty() {
            let uv = scene.triangles().base_uvs.get(t).map_or(Vec2::ZERO, |uv| uv[0] * w.x + uv[1] * w.y + uv[2] * w.z);
            alpha *= sample_alpha(texture, tex, uv);
        }
    }
    alpha
}

/// The filter for a camera or shadow ray's nearest hit: a MASK hit below
/// its cutoff is no hit; every other hit counts (a BLEND hit is handled by
/// the caller once it is the nearest).
pub fn mask_accepts(scene: &Scene, hit: &Hit) -> bool {
    match scene.materials()[scene.triangles().material_ids[hit.triangle as usize] as usize].alpha_mode {
        AlphaMode::Mask { cutoff } => alpha_at(scene, hit) >= cutoff,
        AlphaMode::Opaque | AlphaMode::Blend => true,
    }
}

/// The judge for a shadow ray in a scene without BLEND materials: a MASK
/// hit blocks where α ≥ cutoff.
pub fn mask_blocks(scene: &Scene, hit: &Hit) -> AnyHit {
    if mask_accepts(scene, hit) { AnyHit::Block } else { AnyHit::Pass }
}

/// Whether the triangle's material is BLEND.
pub fn is_blend(scene: &Scene, triangle: u32) -> bool {
    scene.materials()[scene.triangles().material_ids[triangle as usize] as usize].alpha_mode == AlphaMode::Blend
}
