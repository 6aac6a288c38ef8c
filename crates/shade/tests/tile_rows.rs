//! Contract, Tiles: a band of rows is bit-identical to those rows of the
//! whole render (pixels are independent, each seeded by its coordinates).
use std::path::Path;

use strahl_scene::{LoadOptions, load};
use strahl_shade::{RenderSettings, build_accel, render, render_rows};

#[test]
fn bands_equal_the_rows_of_the_whole_render() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/refcases/spheres_flat_smooth/scene.gltf");
    let scene = load(&path, &LoadOptions::default()).unwrap();
    let bvh = build_accel(&scene);
    let whole_settings = RenderSettings { width: 23, height: 17, spp: 4, ..RenderSettings::default() };
    let (whole, _) = render(&scene, &bvh, &whole_settings, &|_, _| {});
    assert!(whole.pixels.iter().any(|p| p[0] > 0.0), "the test scene renders something");
    let w = whole.width as usize;
    // 17 rows in 5 bands: 3, 3, 4, 3, 4 rows (⌊K·H/N⌋ boundaries), and a 1-row band.
    for rows in [0..3, 3..6, 6..10, 10..13, 13..17, 16..17] {
        let (band, counts) = render_rows(&scene, &bvh, &whole_settings, rows.clone(), &|_, _| {});
        assert_eq!((band.width, band.height), (23, rows.len() as u32));
        assert_eq!(counts.camera, 23 * rows.len() as u64 * 4);
        let expected = &whole.pixels[rows.start as usize * w..rows.end as usize * w];
        let same_bits = band.pixels.iter().zip(expected).all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits));
        assert!(same_bits && band.pixels.len() == expected.len(), "rows {rows:?} differ from the whole render");
    }
}
