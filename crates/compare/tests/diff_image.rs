//! The false-colour diff PNG: colours follow the error, the colour bar is
//! there, and writing leaves no partial file behind.

mod common;

use strahl_compare::{
    CompareError, DiffOptions, IGNORED_COLOUR, LinearImage, NAN_COLOUR, diff_image, read_image, write_diff_png,
    write_diff_png_with,
};

/// A row of pixels whose errors are 0, 1e-4, 1e-3, 1e-2, 1e-1, 1, NaN.
fn error_row() -> (LinearImage, LinearImage) {
    let errors = [0.0f32, 1e-4, 1e-3, 1e-2, 1e-1, 1.0, f32::NAN];
    let reference = LinearImage::new(errors.len(), 1);
    let test = LinearImage::from_fn(errors.len(), 1, |x, _| [0.0, errors[x], 0.0]);
    (test, reference)
}

fn brightness(c: [u8; 3]) -> u32 {
    c.iter().map(|&v| v as u32).sum()
}

#[test]
fn colours_grow_with_the_error() {
    let (test, reference) = error_row();
    let img = diff_image(&test, &reference, &DiffOptions::default()).unwrap();
    let px: Vec<[u8; 3]> = (0..7).map(|x| img.get(x, 0)).collect();
    assert_eq!(px[0], px[1], "1e-4 is the bottom of the scale, as dark as 0");
    for k in 1..5 {
        assert!(brightness(px[k + 1]) > brightness(px[k]), "error 1e{} not brighter: {:?}", k as i32 - 3, px);
    }
    assert_eq!(px[5], [252, 255, 164], "an error of 1 is the top colour");
    assert_eq!(px[6], NAN_COLOUR);
}

#[test]
fn exposure_moves_the_scale() {
    let (test, reference) = error_row();
    let plain = diff_image(&test, &reference, &DiffOptions::default()).unwrap();
    let darker = diff_image(&test, &reference, &DiffOptions { exposure: -2.0, ..Default::default() }).unwrap();
    let brighter = diff_image(&test, &reference, &DiffOptions { exposure: 2.0, ..Default::default() }).unwrap();
    // At −2 EV the top is an error of 4, so 1 is no longer the brightest colour.
    assert!(brightness(darker.get(5, 0)) < brightness(plain.get(5, 0)));
    assert!(brightness(brighter.get(3, 0)) > brightness(plain.get(3, 0)));
}

#[test]
fn ignored_pixels_are_grey() {
    let (test, reference) = error_row();
    let mut ignored = vec![false; 7];
    ignored[5] = true;
    let img = diff_image(&test, &reference, &DiffOptions { exposure: 0.0, ignored: Some(ignored) }).unwrap();
    assert_eq!(img.get(5, 0), IGNORED_COLOUR);
}

#[test]
fn the_png_has_the_image_and_a_labelled_colour_bar() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("diff.png");
    let reference = common::gradient(200, 50);
    let mut test = reference.clone();
    test.rgb[25 * 200 + 100][0] += 0.5;
    write_diff_png(&test, &reference, &path).unwrap();

    let png = image::open(&path).unwrap().to_rgb8();
    assert_eq!(png.width(), 200);
    assert!(png.height() > 50 + 15, "room for the colour bar: {}", png.height());
    assert!(png.get_pixel(100, 25).0 != png.get_pixel(0, 0).0);
    // The bar's left end is the bottom colour, its right end the top colour.
    let bar_y = 50 + 4 + 5;
    assert_eq!(png.get_pixel(8, bar_y).0, [0, 0, 4]);
    assert_eq!(png.get_pixel(191, bar_y).0, [252, 255, 164]);
    // Labels below it.
    let label_pixels = (bar_y..png.height())
        .flat_map(|y| (0..200).map(move |x| (x, y)))
        .filter(|&(x, y)| png.get_pixel(x, y).0 == [230, 230, 230])
        .count();
    assert!(label_pixels > 40, "{label_pixels} label pixels");
    // Only the PNG is left in the folder: no temporary file.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, ["diff.png"]);
    // The PNG reads back as an image (an 8-bit sRGB file).
    assert_eq!(read_image(&path).unwrap().width, 200);
}

#[test]
fn small_images_get_a_wide_enough_canvas() {
    let (test, reference) = error_row();
    let img = diff_image(&test, &reference, &DiffOptions::default()).unwrap();
    assert_eq!(img.width, 160);
}

#[test]
fn a_failed_write_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (test, reference) = error_row();
    let path = dir.path().join("no_such_folder").join("diff.png");
    let err = write_diff_png(&test, &reference, &path).unwrap_err();
    assert!(matches!(err, CompareError::Io { .. }));
    assert!(err.to_string().contains("diff.png"), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);

    // Sizes that differ: an error before anything is written, an old file stays.
    let existing = dir.path().join("old.png");
    std::fs::write(&existing, b"old").unwrap();
    let other = LinearImage::new(3, 3);
    assert!(write_diff_png_with(&test, &other, &existing, &DiffOptions::default()).is_err());
    assert_eq!(std::fs::read(&existing).unwrap(), b"old");
    // A successful write replaces it.
    write_diff_png(&test, &reference, &existing).unwrap();
    assert!(image::open(&existing).is_ok());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}
