//! Lights: the ÷683 and raw mappings, kinds and their attenuation, node
//! placement, spot cones, range, `extras` on the light and on its node
//! (the node wins), refusals, and the headlight.
mod common;

use common::{Gltf, defaults, triangle};
use glam::Vec3;
use serde_json::{Value, json};
use strahl_scene::{LightKind, LightUnits, Lightsource, LoadOptions, Scene};

/// A triangle and one node holding `light`, with `node` merged into the
/// light node's JSON.
fn scene_with_light(light: Value, node: Value) -> Gltf {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    let l = g.light(light);
    let mut n = json!({ "extensions": { "KHR_lights_punctual": { "light": l } } });
    for (k, v) in node.as_object().unwrap() {
        n[k] = v.clone();
    }
    let ln = g.node(n);
    let mn = g.node(json!({ "mesh": mesh }));
    g.scene(&[mn, ln]);
    g
}

fn only_light(scene: &Scene) -> &Lightsource {
    assert_eq!(scene.lights().len(), 1, "{:?}", scene.lights());
    &scene.lights()[0]
}

#[test]
fn photometric_divides_by_683_and_raw_does_not() {
    let g = scene_with_light(
        json!({ "type": "point", "color": [1.0, 0.5, 0.0], "intensity": 683.0, "name": "Lamp" }),
        json!({ "translation": [1, 2, 3] }),
    );
    let scene = g.load_default();
    let l = only_light(&scene);
    assert_eq!(l.name, "Lamp");
    assert_eq!(l.kind, LightKind::Point { position: Vec3::new(1.0, 2.0, 3.0) });
    assert_close!(l.diffuse, Vec3::new(1.0, 0.5, 0.0));
    assert_eq!(l.specular, l.diffuse);
    assert_eq!(l.ambient, Vec3::ZERO);
    assert_eq!((l.const_att, l.lin_att, l.quad_att), (0.0, 0.0, 1.0));
    assert_eq!(l.range, None);
    let raw = g.load(&LoadOptions { light_units: LightUnits::Raw, ..defaults() }).unwrap();
    assert_close!(only_light(&raw).diffuse, Vec3::new(683.0, 341.5, 0.0));
    // No headlight when the scene has a light.
    assert!(scene.warnings().iter().all(|w| !w.contains("headlight")));
}

#[test]
fn blender_watts_map_back() {
    // Blender "Standard": a 1000 W point light becomes 683 · 1000 / (4π) cd.
    let cd = 683.0 * 1000.0 / (4.0 * std::f32::consts::PI);
    let g = scene_with_light(json!({ "type": "point", "intensity": cd }), json!({}));
    assert_close!(only_light(&g.load_default()).diffuse, Vec3::splat(1000.0 / (4.0 * std::f32::consts::PI)));
}

#[test]
fn spot_and_directional_point_down_the_node_minus_z() {
    let s = std::f32::consts::FRAC_1_SQRT_2;
    // Rotation −90° about X: local −Z becomes world −Y. Scale must not leak
    // into the direction.
    let node = json!({ "translation": [0, 5, 0], "rotation": [-s, 0.0, 0.0, s], "scale": [3, 3, 3] });
    let g = scene_with_light(
        json!({ "type": "spot", "intensity": 683, "spot": { "innerConeAngle": 0.2, "outerConeAngle": 0.4 }, "range": 12.5 }),
        node.clone(),
    );
    let scene = g.load_default();
    let l = only_light(&scene);
    let LightKind::Spot { position, direction, inner_cone, outer_cone } = l.kind else { panic!("{:?}", l.kind) };
    assert_close!(position, Vec3::new(0.0, 5.0, 0.0));
    assert_close!(direction, Vec3::NEG_Y);
    assert!((direction.length() - 1.0).abs() < 1e-6);
    assert_eq!((inner_cone, outer_cone), (0.2, 0.4));
    assert_eq!((l.const_att, l.lin_att, l.quad_att), (0.0, 0.0, 1.0));
    assert_eq!(l.range, Some(12.5));

    let g = scene_with_light(json!({ "type": "directional", "intensity": 683 }), node);
    let scene = g.load_default();
    let l = only_light(&scene);
    let LightKind::Directional { direction } = l.kind else { panic!("{:?}", l.kind) };
    assert_close!(direction, Vec3::NEG_Y);
    assert_eq!((l.const_att, l.lin_att, l.quad_att), (0.0, 0.0, 0.0));
    assert_close!(l.diffuse, Vec3::ONE);
}

#[test]
fn spot_defaults_and_inner_equal_outer() {
    let g = scene_with_light(json!({ "type": "spot", "spot": {} }), json!({}));
    let scene = g.load_default();
    let LightKind::Spot { inner_cone, outer_cone, .. } = only_light(&scene).kind else { panic!() };
    assert_eq!((inner_cone, outer_cone), (0.0, std::f32::consts::FRAC_PI_4));
    // inner = outer (as Blender writes it) is legal.
    let g = scene_with_light(
        json!({ "type": "spot", "spot": { "innerConeAngle": 0.3, "outerConeAngle": 0.3 } }),
        json!({}),
    );
    let scene = g.load_default();
    let LightKind::Spot { inner_cone, outer_cone, .. } = only_light(&scene).kind else { panic!() };
    assert_eq!(inner_cone, outer_cone);
}

#[test]
fn invalid_lights_are_errors_naming_them() {
    for (light, what) in [
        (
            json!({ "type": "spot", "name": "S", "spot": { "innerConeAngle": 0.5, "outerConeAngle": 0.3 } }),
            "innerConeAngle",
        ),
        (json!({ "type": "spot", "name": "S", "spot": { "outerConeAngle": 2.0 } }), "cone"),
        (json!({ "type": "point", "name": "S", "intensity": -1.0 }), "intensity"),
        (json!({ "type": "point", "name": "S", "range": 0.0 }), "range"),
        (json!({ "type": "point", "name": "S", "color": [1, -1, 0] }), "color"),
    ] {
        let e = scene_with_light(light, json!({})).load(&defaults()).unwrap_err().to_string();
        assert!(e.starts_with("test.gltf: ") && e.contains("'S'") && e.contains(what), "{e}");
    }
}

#[test]
fn extras_on_light_and_node_override_and_the_node_wins() {
    let g = scene_with_light(
        json!({ "type": "point", "intensity": 683, "name": "L",
                "extras": { "diffuse": [1, 0, 0], "constAtt": 0.5, "ambient": [0.1, 0.1, 0.1] } }),
        json!({ "name": "LampNode", "extras": { "diffuse": [0, 1, 0], "linAtt": 0.25 } }),
    );
    let scene = g.load_default();
    let l = only_light(&scene);
    assert_eq!(l.diffuse, Vec3::new(0.0, 1.0, 0.0)); // node wins
    assert_eq!(l.ambient, Vec3::splat(0.1)); // from the light
    assert_close!(l.specular, Vec3::ONE); // mapped, not overridden
    assert_eq!((l.const_att, l.lin_att, l.quad_att), (0.5, 0.25, 1.0));
}

#[test]
fn extras_with_wrong_types_on_lights_and_nodes_are_errors() {
    let g = scene_with_light(json!({ "type": "point", "name": "L", "extras": { "quadAtt": "lots" } }), json!({}));
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("light 0 'L'") && e.contains("\"quadAtt\""), "{e}");
    let g =
        scene_with_light(json!({ "type": "point", "name": "L" }), json!({ "name": "N", "extras": { "specular": 3 } }));
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("node 0 'N'") && e.contains("\"specular\""), "{e}");
}

#[test]
fn light_name_falls_back_to_the_node_name() {
    let g = scene_with_light(json!({ "type": "point" }), json!({ "name": "FromNode" }));
    assert_eq!(only_light(&g.load_default()).name, "FromNode");
}

#[test]
fn no_light_adds_a_headlight_at_the_camera_with_a_warning() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    g.push("cameras", json!({ "type": "perspective", "perspective": { "yfov": 0.7, "znear": 0.1 } }));
    let c = g.node(json!({ "camera": 0, "translation": [0, 1, 9] }));
    let m = g.node(json!({ "mesh": mesh }));
    g.scene(&[m, c]);
    let scene = g.load_default();
    let l = only_light(&scene);
    assert_eq!(*l, Lightsource::headlight(Vec3::new(0.0, 1.0, 9.0)));
    assert_eq!((l.const_att, l.lin_att, l.quad_att), (0.0, 0.0, 0.0));
    assert_eq!((l.diffuse, l.specular, l.ambient), (Vec3::ONE, Vec3::ONE, Vec3::ZERO));
    assert_eq!(scene.warnings().iter().filter(|w| w.contains("headlight")).count(), 1, "{:?}", scene.warnings());

    let off = g.load(&LoadOptions { headlight: false, ..Default::default() }).unwrap();
    assert!(off.lights().is_empty());
    assert!(off.warnings().iter().all(|w| !w.contains("headlight")));
}

#[test]
fn light_objects_not_placed_by_a_node_are_not_lights() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    g.light(json!({ "type": "point" }));
    let m = g.node(json!({ "mesh": mesh }));
    g.scene(&[m]);
    let scene = g.load(&LoadOptions::default()).unwrap();
    assert!(scene.lights().is_empty());
}
