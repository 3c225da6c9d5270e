//! Image textures (`init: Image(path: .., srgb: ..)`): the texels on the GPU are the file's, decoded to [0, 1] (and
//! from sRGB to linear when asked, checked against the standard's formula written out here); the texture takes the
//! image's size; a missing, corrupt or sized image is a located error in the pipeline file; and live mode watches
//! the image and shows an edit of it.

mod support;

use std::path::{Path, PathBuf};
use std::time::Instant;

use pipewright::graph::CompileOptions;

/// The test image: 3×2 RGBA8, every texel different, alpha included.
const PIXELS: [[u8; 4]; 6] =
    [[255, 0, 0, 255], [0, 128, 0, 200], [0, 0, 64, 100], [10, 20, 30, 40], [250, 240, 230, 220], [1, 2, 3, 4]];

fn write_png(path: &Path, pixels: &[[u8; 4]; 6]) {
    let image = image::RgbaImage::from_fn(3, 2, |x, y| image::Rgba(pixels[(y * 3 + x) as usize]));
    image.save(path).expect("write png");
}

const COPY_SHADER: &str = "@group(0) @binding(0) var img: texture_2d<f32>;
@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(img));
    return textureLoad(img, min(vec2<i32>(frag.xy), size - 1), 0);
}
";

/// A project whose pipeline copies the image texture `img` into the output.
fn project(init: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    write_png(&dir.path().join("img.png"), &PIXELS);
    std::fs::write(dir.path().join("copy.wgsl"), COPY_SHADER).expect("write");
    let pipeline = format!(
        "(\n    textures: {{\n        \"img\": (format: Rgba32Float, {init}),\n        \"final\": (format: Rgba8Unorm),\n    }},\n    passes: [\n        Fullscreen(name: \"copy\", shader: \"copy.wgsl\", reads: [\"img\"], writes: [\"final\"]),\n    ],\n    output: \"final\",\n)\n"
    );
    let path = dir.path().join("pipeline.ron");
    std::fs::write(&path, pipeline).expect("write");
    (dir, path)
}

/// The image texture's texels as the GPU holds them, with the plan's size of it (output 8×8).
fn image_texels(path: &Path) -> ((u32, u32), Vec<[f32; 4]>) {
    let gpu = support::gpu();
    let pipeline = pipewright::load(path).unwrap_or_else(|e| panic!("{e}"));
    let options = CompileOptions::new(8, 8).retaining([String::from("img")]);
    let plan = pipeline.compile(&options).unwrap_or_else(|e| panic!("{e}")).plan;
    let id = plan.texture_by_name("img").expect("img is planned");
    let size = plan.textures[id.0].size;
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
    (size, renderer.executor.read(gpu, id).unwrap_or_else(|e| panic!("{e}")).texels)
}

/// IEC 61966-2-1's decoding, written out independently of the runner's.
fn srgb_decoded(v: u8) -> f32 {
    let c = f64::from(v) / 255.0;
    (if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }) as f32
}

#[test]
fn an_image_texture_holds_the_files_texels_at_the_files_size() {
    let (_dir, path) = project("init: Image(path: \"img.png\")");
    let (size, texels) = image_texels(&path);
    assert_eq!(size, (3, 2), "the texture takes the image's size, not the output's");
    let expected: Vec<[f32; 4]> = PIXELS.iter().map(|p| p.map(|v| f32::from(v) / 255.0)).collect();
    assert_eq!(texels, expected);
}

#[test]
fn srgb_true_decodes_colour_to_linear_and_leaves_alpha() {
    let (_dir, path) = project("init: Image(path: \"img.png\", srgb: true)");
    let (_, texels) = image_texels(&path);
    for (texel, pixel) in texels.iter().zip(PIXELS) {
        for c in 0..3 {
            assert!((texel[c] - srgb_decoded(pixel[c])).abs() < 1e-6, "{texel:?} against {pixel:?}");
        }
        assert_eq!(texel[3], f32::from(pixel[3]) / 255.0, "alpha is not decoded");
    }
    assert!(texels[1][1] < 0.25, "128 decodes to about 0.216, not 0.502: {:?}", texels[1]);
}

fn load_error(path: &Path) -> String {
    pipewright::diag::set_color_mode(pipewright::diag::ColorMode::Never);
    match pipewright::load(path) {
        Ok(_) => panic!("the pipeline must not load"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_missing_corrupt_or_sized_image_is_an_error_at_the_texture() {
    let (dir, path) = project("init: Image(path: \"nowhere.png\")");
    let text = load_error(&path);
    assert!(text.contains("texture `img`") && text.contains("nowhere.png"), "{text}");
    assert!(text.contains("pipeline.ron:3:"), "at the texture's line: {text}");
    assert!(text.contains("this image"), "{text}");

    std::fs::write(dir.path().join("bad.png"), b"\x89PNG\r\n\x1a\nnot really").expect("write");
    let pipeline = std::fs::read_to_string(&path).expect("read").replace("nowhere.png", "bad.png");
    std::fs::write(&path, pipeline).expect("write");
    let text = load_error(&path);
    assert!(text.contains("cannot decode") && text.contains("bad.png"), "{text}");
    assert!(text.contains("pipeline.ron:3:"), "{text}");

    let (_dir2, sized) = project("size: Absolute(4, 4), init: Image(path: \"img.png\")");
    let text = load_error(&sized);
    assert!(text.contains("takes its size from its image"), "{text}");
    assert!(text.contains("pipeline.ron:3:"), "{text}");
    drop(dir);
}

#[test]
fn live_mode_watches_the_image_and_shows_an_edit() {
    let gpu = support::gpu();
    let (dir, path) = project("init: Image(path: \"img.png\")");
    let image = dir.path().join("img.png");
    let mut session = pipewright::live::LiveSession::open(gpu, &path, (3, 2)).unwrap_or_else(|e| panic!("{e}"));
    let canonical = |p: &Path| std::fs::canonicalize(p).expect("canonical");
    let watched: Vec<PathBuf> = session.watched_files().iter().map(|p| canonical(p)).collect();
    assert!(watched.contains(&canonical(&image)), "the image is watched: {watched:?}");
    let render = |session: &mut pipewright::live::LiveSession| {
        session.executor_mut().render(gpu, false).unwrap_or_else(|e| panic!("{e}"));
        session.executor().read_output(gpu).unwrap_or_else(|e| panic!("{e}")).texels
    };
    let before = render(&mut session);
    let mut edited = PIXELS;
    edited[0] = [0, 0, 255, 255];
    write_png(&image, &edited);
    assert!(session.reload(gpu, std::slice::from_ref(&image), Instant::now()).ok, "{:?}", session.error);
    let after = render(&mut session);
    assert_ne!(before[0], after[0], "the edited texel shows");
    assert_eq!(after[0], [0.0, 0.0, 1.0, 1.0]);
    assert_eq!(before[1..], after[1..], "the other texels are as before");

    // A broken image keeps the last good pipeline; fixing it recovers.
    std::fs::write(&image, b"broken").expect("write");
    assert!(!session.reload(gpu, std::slice::from_ref(&image), Instant::now()).ok);
    assert_eq!(render(&mut session), after, "the last good pipeline keeps rendering");
    write_png(&image, &PIXELS);
    assert!(session.reload(gpu, std::slice::from_ref(&image), Instant::now()).ok, "{:?}", session.error);
    assert_eq!(render(&mut session), before, "fixing the image recovers");
}

/// An image past the side limit is refused at its texture before its texels are decoded (a PNG header claiming
/// 9000×2 is enough: the decoder's limits stop it).
#[test]
fn an_image_past_the_side_limit_is_refused() {
    let (dir, path) = project("init: Image(path: \"wide.png\")");
    let wide = image::RgbaImage::new(pipewright::spec::image::MAX_IMAGE_SIDE + 1, 1);
    wide.save(dir.path().join("wide.png")).expect("write png");
    let text = load_error(&path);
    assert!(text.contains("texture `img`") && text.contains("wide.png"), "{text}");
    assert!(text.contains("pipeline.ron:3:"), "{text}");
}
