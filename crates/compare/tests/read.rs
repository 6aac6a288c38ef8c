//! Reading EXR (half/float/uint, scanline/tiled, RGB/RGBA/Y, layers) and PNG.

mod common;

use std::path::Path;

use common::{samples, write_exr_channels};
use exr::prelude::*;
use strahl_compare::{
    CompareError, CompareOptions, LinearImage, ReadOptions, read_image, read_image_with, srgb_to_linear,
};

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// Distinct values, some above 1 and some negative (linear EXR is not clamped).
fn pattern(w: usize, h: usize) -> LinearImage {
    LinearImage::from_fn(w, h, |x, y| [x as f32 * 0.37 - 1.0, y as f32 * 1.25 + 0.001, (x * y) as f32 / 7.0])
}

fn alpha_of(w: usize, h: usize) -> Vec<f32> {
    (0..w * h).map(|i| (i % 5) as f32 / 4.0).collect()
}

fn rgb_channels(img: &LinearImage, half: bool) -> Vec<(&'static str, FlatSamples)> {
    vec![("R", samples(img, 0, half)), ("G", samples(img, 1, half)), ("B", samples(img, 2, half))]
}

#[test]
fn exr_float_rgb_scanline() {
    let dir = tmp();
    let path = dir.path().join("rgb.exr");
    let img = pattern(13, 7);
    write_exr_channels(&path, 13, 7, rgb_channels(&img, false), Blocks::ScanLines);
    let (got, info) = read_image_with(&path, &ReadOptions::default()).unwrap();
    assert_eq!(got, img);
    assert_eq!(info.channels, ["R:float", "G:float", "B:float"]);
    assert_eq!(info.layer, None);
}

#[test]
fn exr_half_rgba_rounds_like_half() {
    let dir = tmp();
    let path = dir.path().join("rgba_half.exr");
    let img = pattern(9, 11);
    let alpha = alpha_of(9, 11);
    let mut ch = rgb_channels(&img, true);
    ch.push(("A", FlatSamples::F16(alpha.iter().map(|&a| f16::from_f32(a)).collect())));
    write_exr_channels(&path, 9, 11, ch, Blocks::ScanLines);
    let got = read_image(&path).unwrap();
    for (g, w) in got.rgb.iter().zip(&img.rgb) {
        for c in 0..3 {
            assert_eq!(g[c], f16::from_f32(w[c]).to_f32());
        }
    }
    assert_eq!(got.alpha.unwrap(), alpha, "0, .25, .5, .75, 1 are exact in half");
}

#[test]
fn exr_tiled_rgba_with_partial_tiles() {
    let dir = tmp();
    let path = dir.path().join("tiled.exr");
    let (w, h) = (37, 21); // not a multiple of the 16 × 16 tiles
    let mut img = pattern(w, h);
    img.alpha = Some(alpha_of(w, h));
    let mut ch = rgb_channels(&img, false);
    ch.push(("A", FlatSamples::F32(img.alpha.clone().unwrap())));
    write_exr_channels(&path, w, h, ch, Blocks::Tiles(Vec2(16, 16)));
    assert_eq!(read_image(&path).unwrap(), img);
}

#[test]
fn exr_rows_are_top_first_whatever_the_line_order() {
    let dir = tmp();
    let path = dir.path().join("decreasing.exr");
    let img = pattern(6, 5);
    let list: Vec<AnyChannel<FlatSamples>> =
        rgb_channels(&img, false).into_iter().map(|(n, s)| AnyChannel::new(n, s)).collect();
    let layer = Layer::new(
        (6, 5),
        LayerAttributes::default(),
        Encoding {
            compression: Compression::Uncompressed,
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Decreasing,
        },
        AnyChannels::sort(SmallVec::from_vec(list)),
    );
    Image::from_layer(layer).write().to_file(&path).unwrap();
    assert_eq!(read_image(&path).unwrap(), img);
}

#[test]
fn exr_y_only_is_grey() {
    let dir = tmp();
    let path = dir.path().join("y.exr");
    let y: Vec<f32> = (0..20).map(|i| i as f32 * 0.5).collect();
    write_exr_channels(&path, 5, 4, vec![("Y", FlatSamples::F32(y.clone()))], Blocks::ScanLines);
    let got = read_image(&path).unwrap();
    assert_eq!(got.rgb, y.iter().map(|&v| [v, v, v]).collect::<Vec<_>>());
    assert_eq!(got.alpha, None);
}

#[test]
fn exr_uint_channels_are_converted() {
    let dir = tmp();
    let path = dir.path().join("uint.exr");
    let v: Vec<u32> = (0..12).collect();
    let ch = vec![
        ("R", FlatSamples::U32(v.clone())),
        ("G", FlatSamples::U32(v.iter().map(|x| x * 2).collect())),
        ("B", FlatSamples::U32(v.iter().map(|x| x * 3).collect())),
    ];
    write_exr_channels(&path, 4, 3, ch, Blocks::ScanLines);
    let (got, info) = read_image_with(&path, &ReadOptions::default()).unwrap();
    assert_eq!(got.rgb[5], [5.0, 10.0, 15.0]);
    assert_eq!(info.channels[0], "R:uint");
}

/// Two parts (multi-part EXR): "diffuse" and "beauty".
fn write_two_parts(path: &Path, first: &str, second: &str) -> (LinearImage, LinearImage) {
    let a = pattern(8, 6);
    let b = a.scaled(2.0);
    let layer = |name: &str, img: &LinearImage| {
        let list: Vec<AnyChannel<FlatSamples>> =
            rgb_channels(img, false).into_iter().map(|(n, s)| AnyChannel::new(n, s)).collect();
        Layer::new(
            (8, 6),
            LayerAttributes::named(name),
            Encoding::FAST_LOSSLESS,
            AnyChannels::sort(SmallVec::from_vec(list)),
        )
    };
    let image = Image::from_layers(
        ImageAttributes::new(IntegerBounds::from_dimensions((8, 6))),
        SmallVec::from_vec(vec![layer(first, &a), layer(second, &b)]),
    );
    image.write().to_file(path).unwrap();
    (a, b)
}

#[test]
fn exr_multi_part_picks_beauty_or_the_named_layer() {
    let dir = tmp();
    let path = dir.path().join("parts.exr");
    let (diffuse, beauty) = write_two_parts(&path, "diffuse", "beauty");
    let (got, info) = read_image_with(&path, &ReadOptions::default()).unwrap();
    assert_eq!(got, beauty);
    assert_eq!(info.layer.as_deref(), Some("beauty"));
    assert_eq!(info.layers, ["diffuse", "beauty"]);

    let named = ReadOptions { layer: Some("diffuse".into()) };
    assert_eq!(read_image_with(&path, &named).unwrap().0, diffuse);

    let missing = ReadOptions { layer: Some("albedo".into()) };
    let err = read_image_with(&path, &missing).unwrap_err();
    assert!(matches!(&err, CompareError::NoSuchLayer { available, .. } if available.len() == 2), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("parts.exr") && msg.contains("diffuse") && msg.contains("beauty"), "{msg}");
}

#[test]
fn exr_several_rgb_layers_without_beauty_take_the_first() {
    let dir = tmp();
    let path = dir.path().join("parts.exr");
    let (first, _) = write_two_parts(&path, "left", "right");
    let (got, info) = read_image_with(&path, &ReadOptions::default()).unwrap();
    assert_eq!(got, first);
    assert_eq!(info.layer.as_deref(), Some("left"));
}

#[test]
fn exr_blender_style_channel_prefixes() {
    let dir = tmp();
    let path = dir.path().join("blender.exr");
    let img = pattern(5, 5);
    let other = img.scaled(0.5);
    let z = FlatSamples::F32(vec![3.0; 25]);
    let ch = vec![
        ("ViewLayer.DiffCol.R", samples(&other, 0, true)),
        ("ViewLayer.DiffCol.G", samples(&other, 1, true)),
        ("ViewLayer.DiffCol.B", samples(&other, 2, true)),
        ("ViewLayer.Combined.R", samples(&img, 0, false)),
        ("ViewLayer.Combined.G", samples(&img, 1, false)),
        ("ViewLayer.Combined.B", samples(&img, 2, false)),
        ("ViewLayer.Combined.A", FlatSamples::F32(vec![1.0; 25])),
        ("ViewLayer.Depth.Z", z),
    ];
    write_exr_channels(&path, 5, 5, ch, Blocks::ScanLines);
    let (got, info) = read_image_with(&path, &ReadOptions::default()).unwrap();
    assert_eq!(got.rgb, img.rgb);
    assert_eq!(got.alpha, Some(vec![1.0; 25]));
    assert_eq!(info.layer.as_deref(), Some("ViewLayer.Combined"));
    assert!(info.layers.contains(&"ViewLayer.DiffCol".to_string()));
}

#[test]
fn exr_two_combined_layers_are_ambiguous() {
    let dir = tmp();
    let path = dir.path().join("two_views.exr");
    let img = pattern(4, 4);
    let mut ch = Vec::new();
    for view in ["Left", "Right"] {
        for (c, name) in ["R", "G", "B"].iter().enumerate() {
            let n: &'static str = Box::leak(format!("{view}.Combined.{name}").into_boxed_str());
            ch.push((n, samples(&img, c, false)));
        }
    }
    write_exr_channels(&path, 4, 4, ch, Blocks::ScanLines);
    let err = read_image(&path).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, CompareError::AmbiguousLayers { .. }), "{msg}");
    assert!(msg.contains("two_views.exr") && msg.contains("Left.Combined") && msg.contains("Right.Combined"), "{msg}");
    let pick = ReadOptions { layer: Some("Right.Combined".into()) };
    assert_eq!(read_image_with(&path, &pick).unwrap().0.rgb, img.rgb);
}

#[test]
fn exr_without_blue_is_an_error_naming_the_file() {
    let dir = tmp();
    let path = dir.path().join("rg.exr");
    let img = pattern(3, 3);
    write_exr_channels(
        &path,
        3,
        3,
        vec![("R", samples(&img, 0, false)), ("G", samples(&img, 1, false))],
        Blocks::ScanLines,
    );
    let err = read_image(&path).unwrap_err();
    assert!(matches!(err, CompareError::MissingChannels { .. }));
    let msg = err.to_string();
    assert!(msg.contains("rg.exr") && msg.contains("R, G"), "{msg}");
}

#[test]
fn png_8_bit_decodes_srgb() {
    let dir = tmp();
    let path = dir.path().join("8.png");
    let mut png = image::RgbaImage::new(4, 1);
    png.put_pixel(0, 0, image::Rgba([0, 255, 128, 255]));
    png.put_pixel(1, 0, image::Rgba([10, 11, 188, 128]));
    png.put_pixel(2, 0, image::Rgba([255, 255, 255, 0]));
    png.put_pixel(3, 0, image::Rgba([1, 2, 3, 4]));
    png.save(&path).unwrap();
    let got = read_image(&path).unwrap();
    // Known points of the sRGB curve: 128 → 0.2158605, 188 → 0.5028865, 10 → 10/255/12.92.
    let p = got.rgb[0];
    assert_eq!((p[0], p[1]), (0.0, 1.0));
    assert!((p[2] - 0.215_860_5).abs() < 1e-6, "{}", p[2]);
    let q = got.rgb[1];
    assert!((q[0] - 10.0 / 255.0 / 12.92).abs() < 1e-7);
    assert!((q[2] - 0.502_886_5).abs() < 1e-6, "{}", q[2]);
    let a = got.alpha.unwrap();
    assert_eq!(a[..3], [1.0, 128.0 / 255.0, 0.0]);
}

#[test]
fn png_16_bit_rgb_and_grey() {
    let dir = tmp();
    let path = dir.path().join("16.png");
    let mut png: image::ImageBuffer<image::Rgb<u16>, Vec<u16>> = image::ImageBuffer::new(2, 1);
    png.put_pixel(0, 0, image::Rgb([0, 65535, 32768]));
    png.put_pixel(1, 0, image::Rgb([1000, 40000, 65534]));
    png.save(&path).unwrap();
    let (got, info) = read_image_with(&path, &ReadOptions::default()).unwrap();
    assert_eq!(info.channels, ["RGB:16-bit"]);
    let want = |v: u16| srgb_to_linear(v as f64 / 65535.0) as f32;
    assert_eq!(got.rgb[0], [0.0, 1.0, want(32768)]);
    assert_eq!(got.rgb[1], [want(1000), want(40000), want(65534)]);
    // 16 bits resolve what 8 bits cannot: 32768 is not 128 × 257.
    assert!((want(32768) - 0.214_048_2).abs() < 1e-6);

    let grey_path = dir.path().join("grey16.png");
    let grey: image::ImageBuffer<image::Luma<u16>, Vec<u16>> =
        image::ImageBuffer::from_raw(2, 1, vec![65535, 0]).unwrap();
    grey.save(&grey_path).unwrap();
    assert_eq!(read_image(&grey_path).unwrap().rgb, [[1.0; 3], [0.0; 3]]);
}

#[test]
fn not_an_image_and_missing_file_name_the_file() {
    let dir = tmp();
    let path = dir.path().join("notes.txt");
    std::fs::write(&path, "hello").unwrap();
    let err = read_image(&path).unwrap_err();
    assert!(matches!(err, CompareError::UnknownFormat { .. }));
    assert!(err.to_string().contains("notes.txt"));

    let gone = dir.path().join("gone.exr");
    let err = read_image(&gone).unwrap_err();
    assert!(matches!(err, CompareError::Io { .. }));
    assert!(err.to_string().contains("gone.exr"));

    let truncated = dir.path().join("cut.exr");
    let good = dir.path().join("good.exr");
    write_exr_channels(&good, 8, 8, rgb_channels(&pattern(8, 8), false), Blocks::ScanLines);
    let bytes = std::fs::read(&good).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let err = read_image(&truncated).unwrap_err();
    assert!(err.to_string().contains("cut.exr"), "{err}");
}

#[test]
fn different_sizes_are_an_error_naming_both_files() {
    let dir = tmp();
    let (a, b) = (dir.path().join("small.exr"), dir.path().join("large.exr"));
    write_exr_channels(&a, 4, 4, rgb_channels(&pattern(4, 4), false), Blocks::ScanLines);
    write_exr_channels(&b, 5, 4, rgb_channels(&pattern(5, 4), false), Blocks::ScanLines);
    let err = strahl_compare::compare_files(&a, &b, &CompareOptions::default()).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("small.exr") && msg.contains("large.exr") && msg.contains("4x4") && msg.contains("5x4"),
        "{msg}"
    );
}
