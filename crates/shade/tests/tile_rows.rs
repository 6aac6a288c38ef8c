//! Contract, Tiles: a band of rows is bit-identical to those rows of the
//! whole render (pixels are independent, each seeded by its coordinates).

use std::sync::atomic::AtomicBool;

use strahl_scene::{LoadOptions, load};
use strahl_shade::{Pass, Prepared, RenderOptions, RenderRequest, RenderSettings, Tile, render};

#[test]
fn bands_equal_the_rows_of_the_whole_render() {
    let path = strahl_compare::refcases_dir().join("spheres_flat_smooth/scene.gltf");
    let options = LoadOptions { texcoord0: true, ..LoadOptions::default() };
    let prepared = Prepared::new(load(&path, &options).unwrap());
    let whole_settings = RenderSettings { width: 23, height: 17, spp: 4, ..RenderSettings::default() };
    let go = |tile: Option<Tile>| {
        let options =
            RenderOptions { tile, passes: Pass::ALL.to_vec(), ..RenderOptions::from_settings(&whole_settings) };
        let request = RenderRequest::new(prepared.scene(), &options).unwrap();
        render(&prepared, &request, &|_, _| {}, &AtomicBool::new(false)).unwrap()
    };
    let whole = go(None).film;
    assert!(whole.pixels.iter().any(|p| p[0] > 0.0), "the test scene renders something");
    let w = whole.width as usize;
    // 17 rows in 5 bands: 3, 3, 4, 3, 4 rows (⌊K·H/N⌋ boundaries), and a 1-row band.
    let bands = (0..5).map(|k| Tile { index: k, count: 5 }).chain([Tile { index: 16, count: 17 }]);
    for tile in bands {
        let rows = tile.rows(17);
        let done = go(Some(tile));
        let band = &done.film;
        assert_eq!((band.width, band.height), (23, rows.len() as u32));
        assert_eq!(done.rays.camera, 23 * rows.len() as u64 * 4);
        let expected = &whole.pixels[rows.start as usize * w..rows.end as usize * w];
        let same_bits = band.pixels.iter().zip(expected).all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits));
        assert!(same_bits && band.pixels.len() == expected.len(), "rows {rows:?} differ from the whole render");
        for (p, q) in band.passes.iter().zip(&whole.passes) {
            let n = p.channels.len();
            let expected = &q.values[rows.start as usize * w * n..rows.end as usize * w * n];
            assert!(
                p.values.iter().map(|v| v.to_bits()).eq(expected.iter().map(|v| v.to_bits())),
                "{} rows {rows:?}",
                p.name
            );
        }
    }
}
