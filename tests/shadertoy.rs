//! Shadertoy as pasted (issue 24, item 6): a raw `mainImage` file against the same shader through the docs'
//! template, alpha forced to 1, channel wrap and `iChannelResolution`, a Buffer A feedback project against a CPU
//! sum, the located errors of a raw paste (line and column of the user's file, naga's `mat2(vec4)` with its
//! rewrite), `check`/`render` on a `.glsl` file, and live mode loading one.

mod support;

use std::path::Path;
use std::process::Command;

use pipewright::TextureData;
use pipewright::{CompileOptions, Renderer};

/// Not square and odd, so a swapped axis or a flipped row shows.
const SIZE: (u32, u32) = (37, 21);

/// Renders `path` for `frames` frames starting at `time` (1/60 s a frame), returning the output and, when asked,
/// the final version of one more texture.
fn render(path: &Path, frames: u32, time: f32, texture: Option<&str>) -> (TextureData, Option<TextureData>) {
    render_at(path, SIZE, frames, time, texture)
}

/// [`render`] at `size`.
fn render_at(
    path: &Path,
    size: (u32, u32),
    frames: u32,
    time: f32,
    texture: Option<&str>,
) -> (TextureData, Option<TextureData>) {
    let gpu = support::gpu();
    let pipeline = pipewright::load(path).unwrap_or_else(|e| panic!("{e}"));
    let mut options = CompileOptions::new(size.0, size.1);
    if let Some(name) = texture {
        options = options.retaining([name]);
    }
    let compiled = pipeline.compile(&options).unwrap_or_else(|e| panic!("{e}"));
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.executor.time = time;
    renderer.frame_seconds = 1.0 / 60.0;
    renderer.render(gpu, frames, false).unwrap_or_else(|e| panic!("{e}"));
    let extra = texture.map(|name| renderer.read_texture(gpu, name).unwrap_or_else(|e| panic!("{e}")));
    (renderer.read_output(gpu).unwrap_or_else(|e| panic!("{e}")), extra)
}

/// The bytes of an `Rgba8Unorm` texture (read back as exact multiples of 1/255).
fn rgba8(data: &TextureData) -> Vec<[u8; 4]> {
    assert_eq!(data.format, pipewright::spec::Format::Rgba8Unorm);
    data.texels.iter().map(|t| t.map(|v| (v * 255.0).round() as u8)).collect()
}

fn rgba32(data: &TextureData) -> Vec<[f32; 4]> {
    assert_eq!(data.format, pipewright::spec::Format::Rgba32Float);
    data.texels.clone()
}

/// A `mainImage` that uses the inputs a paste uses most: the resolution, the time, the pixel position.
const TOY: &str = "// a comment first, as pasted
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    float r = length(uv - 0.5 - 0.2 * vec2(cos(iTime), sin(iTime)));
    fragColor = vec4(uv, 0.5 + 0.5 * sin(20.0 * r), 1.0);
}
";

/// The docs' template (docs/pipeline-format.md, "GLSL shaders") with its `mainImage` replaced by `body`.
fn template_around(body: &str) -> String {
    let docs = std::fs::read_to_string(support::root().join("docs/pipeline-format.md")).expect("pipeline-format.md");
    let start = docs.find("```glsl\n#version 450").expect("the template block") + "```glsl\n".len();
    let block = &docs[start..start + docs[start..].find("```").expect("its end")];
    let (head, rest) = block.split_at(block.find("void mainImage").expect("the template's mainImage"));
    let main = &rest[rest.find("void main()").expect("the template's main")..];
    format!("{head}{body}\n{main}")
}

const TEMPLATE_PIPELINE: &str = r#"(
    textures: {
        "channel0": (format: Rgba8Unorm, size: Absolute(4, 4), init: Constant((1.0, 1.0, 1.0, 1.0))),
        "out": (format: Rgba8Unorm),
    },
    passes: [Fullscreen(name: "toy", shader: "toy.frag", reads: ["channel0"], writes: ["out"])],
    output: "out",
)
"#;

#[test]
fn a_raw_paste_renders_byte_identically_to_the_template() {
    let project = support::Project::new(&[("pipeline.ron", TEMPLATE_PIPELINE), ("raw.glsl", TOY)]);
    project.write("toy.frag", &template_around(TOY));
    for time in [0.0, 1.25] {
        let (template, _) = render(&project.path(), 1, time, None);
        let (raw, _) = render(&project.dir().join("raw.glsl"), 1, time, None);
        let (template, raw) = (rgba8(&template), rgba8(&raw));
        let differing = template.iter().zip(&raw).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "at time {time}: {differing} of {} pixels differ", raw.len());
        // Not a trivial image: the time moves it.
        let distinct: std::collections::BTreeSet<[u8; 4]> = raw.iter().copied().collect();
        assert!(distinct.len() > 100, "{} distinct colours", distinct.len());
    }
    let (at0, _) = render(&project.dir().join("raw.glsl"), 1, 0.0, None);
    let (at1, _) = render(&project.dir().join("raw.glsl"), 1, 1.25, None);
    assert_ne!(rgba8(&at0), rgba8(&at1), "iTime reaches the paste");
}

/// Shadertoy shows alpha 1 whatever `mainImage` writes; the colour is kept, with the origin at the bottom left.
#[test]
fn alpha_is_forced_to_one_and_rows_count_from_the_bottom() {
    let shader = "void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(fragCoord / iResolution.xy, 0.0, 0.0);
}
";
    let project = support::Project::new(&[("clear.glsl", shader)]);
    let (out, _) = render(&project.dir().join("clear.glsl"), 1, 0.0, None);
    let texels = rgba8(&out);
    for (i, texel) in texels.iter().enumerate() {
        let (x, y) = (i as u32 % SIZE.0, i as u32 / SIZE.0);
        let u = (x as f32 + 0.5) / SIZE.0 as f32;
        let v = (SIZE.1 as f32 - (y as f32 + 0.5)) / SIZE.1 as f32; // row 0 is the top: Shadertoy's highest y
        let expected = [(u * 255.0).round() as i32, (v * 255.0).round() as i32, 0, 255];
        let got = texel.map(i32::from);
        let close = got.iter().zip(&expected).all(|(g, e)| (g - e).abs() <= 1);
        assert!(close, "pixel ({x}, {y}): {got:?}, expected {expected:?}");
    }
}

/// A 4×1 image whose texels are 10, 60, 110, 160 in red.
fn write_ramp(dir: &Path) {
    let mut image = image::RgbaImage::new(4, 1);
    for (x, red) in [10u8, 60, 110, 160].into_iter().enumerate() {
        image.put_pixel(x as u32, 0, image::Rgba([red, 0, 0, 255]));
    }
    image.save(dir.join("ramp.png")).expect("write ramp.png");
}

/// At u = 1.375 a repeating channel reads texel 1 (60) and a clamping one the last texel (160); nearest filtering.
#[test]
fn channels_repeat_by_default_and_clamp_when_asked() {
    let pipeline = r#"(
    textures: {
        "ramp": (format: Rgba8Unorm, init: Image(path: "ramp.png")),
        "out": (format: Rgba8Unorm),
    },
    passes: [Shadertoy(name: "toy", shader: "wrap.glsl", writes: ["out"], channels: [
        (texture: "ramp", filter: Nearest),
        (texture: "ramp", filter: Nearest, wrap: Clamp),
    ])],
    output: "out",
)
"#;
    let shader = "void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 at = vec2(1.375, 0.5);
    fragColor = vec4(texture(iChannel0, at).r, texture(iChannel1, at).r, 0.0, 1.0);
}
";
    let project = support::Project::new(&[("pipeline.ron", pipeline), ("wrap.glsl", shader)]);
    write_ramp(project.dir());
    let (out, _) = render(&project.path(), 1, 0.0, None);
    for texel in rgba8(&out) {
        assert_eq!(texel, [60, 160, 0, 255]);
    }
}

/// `iChannelResolution[n]` is the size of what channel n reads: an image's, a buffer's (the output's); a Buffer
/// keeps every channel of what it writes.
#[test]
fn i_channel_resolution_is_each_channel_s_size() {
    let project_file = r#"Shadertoy(
    buffers: [(name: "A", shader: "sizes.glsl", channels: [(image: "ramp.png"), None, (buffer: "A")])],
    image: (shader: "show.glsl", channels: [(buffer: "A")]),
)
"#;
    let sizes = "void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = vec4(iChannelResolution[0].xy, iChannelResolution[2].xy);
}
";
    let show = "void mainImage(out vec4 o, in vec2 p) { o = texture(iChannel0, p / iResolution.xy) / 64.0; }\n";
    let project = support::Project::new(&[("toy.ron", project_file), ("sizes.glsl", sizes), ("show.glsl", show)]);
    write_ramp(project.dir());
    let (_, a) = render(&project.dir().join("toy.ron"), 1, 0.0, Some("A"));
    let a = rgba32(&a.expect("A"));
    assert_eq!(a.len(), (SIZE.0 * SIZE.1) as usize);
    for texel in a {
        assert_eq!(texel, [4.0, 1.0, SIZE.0 as f32, SIZE.1 as f32]);
    }
}

const COUNTER: &str = "// Buffer A: adds 1/255 to its own last value every frame; g is the row, b the frame.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec4 last = texelFetch(iChannel0, ivec2(fragCoord), 0);
    fragColor = vec4(last.r + 1.0 / 255.0, fragCoord.y / iResolution.y, float(iFrame), 1.0);
}
";

const SHOW: &str = "void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    fragColor = texture(iChannel0, fragCoord / iResolution.xy);
}
";

const FEEDBACK: &str = r#"// Buffer A reads its own last frame; the Image shows Buffer A.
Shadertoy(
    buffers: [(name: "A", shader: "counter.glsl", channels: [(buffer: "A")])],
    image: (shader: "show.glsl", channels: [(buffer: "A")]),
)
"#;

/// After N frames Buffer A holds the f32 sum of N steps of 1/255 (summed on the CPU in the same order), its rows
/// stored bottom first (g = the row's Shadertoy y), and the Image shows it upright.
#[test]
fn a_buffer_a_feedback_counter_matches_the_cpu_sum() {
    let project = support::Project::new(&[("toy.ron", FEEDBACK), ("counter.glsl", COUNTER), ("show.glsl", SHOW)]);
    for frames in [1u32, 10] {
        let (out, a) = render(&project.dir().join("toy.ron"), frames, 0.0, Some("A"));
        let mut sum = 0.0f32;
        for _ in 0..frames {
            sum += 1.0 / 255.0;
        }
        let a = rgba32(&a.expect("A"));
        for (i, texel) in a.iter().enumerate() {
            let row = (i as u32 / SIZE.0) as f32;
            let expected = [sum, (row + 0.5) / SIZE.1 as f32, (frames - 1) as f32, 1.0];
            assert_eq!(*texel, expected, "A at texel {i} after {frames} frames");
        }
        for (i, texel) in rgba8(&out).iter().enumerate() {
            let row = (i as u32 / SIZE.0) as f32;
            let g = (SIZE.1 as f32 - row - 0.5) / SIZE.1 as f32;
            // g of a row centre may fall on a half step of 1/255 (17.5/21): its rounding is the driver's, within 1.
            let g_step = (f32::from(texel[1]) - g * 255.0).abs();
            assert_eq!(texel[0], (sum * 255.0).round() as u8, "image pixel {i} after {frames} frames");
            assert!(g_step <= 0.5 + 1e-3, "image pixel {i}: g {} for {}", texel[1], g * 255.0);
        }
    }
}

/// An unknown name on line 4 of the paste is located there, not in the wrapper's lines.
#[test]
fn an_error_in_a_raw_paste_points_at_the_user_s_line_and_column() {
    let shader = "// line 1\n\nvoid mainImage(out vec4 fragColor, in vec2 fragCoord) {\n    fragColor = vec4(undefinedThing);\n}\n";
    let project = support::Project::new(&[("bad.glsl", shader)]);
    let text = support::compile_error(&project.dir().join("bad.glsl"), SIZE);
    assert!(text.contains("bad.glsl:4:22"), "line 4, column 22: {text}");
    assert!(text.contains("fragColor = vec4(undefinedThing);"), "the user's line as the snippet: {text}");
    assert!(!text.contains("Shadertoy wrapper"), "nothing points into the wrapper: {text}");
}

/// naga's GLSL front end cannot build a mat2 from one vec4: the error says so and shows the rewrite.
#[test]
fn mat2_of_a_vec4_is_refused_with_the_rewrite() {
    let shader = "void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec4 v = vec4(1.0, 0.0, 0.0, 1.0);
    mat2 m = mat2(v);
    fragColor = vec4(m * fragCoord, 0.0, 1.0);
}
";
    let project = support::Project::new(&[("m.glsl", shader)]);
    let text = support::compile_error(&project.dir().join("m.glsl"), SIZE);
    assert!(text.contains("m.glsl:3:"), "located on line 3: {text}");
    assert!(text.contains("write `mat2(v.x, v.y, v.z, v.w)`"), "the rewrite: {text}");
}

/// `check` and `render` take the paste (and a project) where they take a pipeline file; the same loader, so
/// `check` refuses what `render` would.
#[test]
fn check_and_render_take_a_paste_and_a_project() {
    let project = support::Project::new(&[
        ("toy.glsl", TOY),
        ("toy.ron", FEEDBACK),
        ("counter.glsl", COUNTER),
        ("show.glsl", SHOW),
        ("bad.glsl", "void mainImage(out vec4 c, in vec2 p) { c = nope; }\n"),
    ]);
    let bin = env!("CARGO_BIN_EXE_pipewright");
    let run = |args: &[&str]| Command::new(bin).args(args).current_dir(project.dir()).output().expect("run pipewright");
    for file in ["toy.glsl", "toy.ron"] {
        let checked = run(&["check", file]);
        assert!(checked.status.success(), "check {file}: {}", String::from_utf8_lossy(&checked.stderr));
        let out = format!("{file}.png");
        let rendered = run(&["render", file, "-o", &out, "--size", "16x8"]);
        assert!(rendered.status.success(), "render {file}: {}", String::from_utf8_lossy(&rendered.stderr));
        assert!(project.dir().join(&out).is_file(), "{out} written");
    }
    let checked = run(&["check", "bad.glsl"]);
    let stderr = String::from_utf8_lossy(&checked.stderr);
    assert!(!checked.status.success() && stderr.contains("bad.glsl:1:45"), "check refuses: {stderr}");
    let rendered = run(&["render", "bad.glsl", "-o", "bad.png"]);
    assert!(!rendered.status.success(), "render refuses too");
}

/// Live mode opens a paste through the same loader and renders what a headless render does.
#[test]
fn live_mode_opens_a_paste() {
    let project = support::Project::new(&[("toy.glsl", TOY)]);
    let path = project.dir().join("toy.glsl");
    let gpu = support::gpu();
    let mut session = pipewright::live::session::LiveSession::open(gpu, &path, SIZE).unwrap_or_else(|e| panic!("{e}"));
    session.run_frame(gpu, pipewright::gpu::TimingMode::Off).unwrap_or_else(|e| panic!("{e}"));
    let live = session.executor().read_output(gpu).unwrap_or_else(|e| panic!("{e}"));
    let (headless, _) = render(&path, 1, 0.0, None);
    assert_eq!(rgba8(&live), rgba8(&headless));
}

/// The shipped examples (`pipelines/shadertoy/`): the paste writes alpha 0 and shows opaque, and moves with time;
/// the project's Buffer A keeps its trail, so far more pixels are lit after 60 frames than after one.
#[test]
fn the_shipped_shadertoy_examples_run() {
    let dir = support::pipelines_dir().join("shadertoy");
    let (at0, _) = render(&dir.join("rings.glsl"), 1, 0.0, None);
    let (at1, _) = render(&dir.join("rings.glsl"), 1, 1.0, None);
    assert!(rgba8(&at0).iter().all(|t| t[3] == 255), "shown opaque");
    assert_ne!(rgba8(&at0), rgba8(&at1), "it moves");
    let lit = |frames| {
        let (out, _) = render_at(&dir.join("trail.ron"), (96, 54), frames, 0.0, None);
        rgba8(&out).iter().filter(|t| t[..3].iter().any(|c| *c > 8)).count()
    };
    let (one, many) = (lit(1), lit(60));
    assert!(one > 0 && many > 5 * one, "{one} lit pixels after 1 frame, {many} after 60");
}
