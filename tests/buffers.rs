//! Storage buffers (issue 13, item 1): a histogram built with atomics by a compute pass and drawn by a fragment pass
//! that reads the buffer, checked against counts made on the CPU from the pattern the first pass writes; buffers
//! zeroed every frame unless persistent; culling through buffers; the plan printout; and every refusal as a
//! rendered, located diagnostic on both the RON and the WGSL side.

mod support;

use pipewright::graph::CompileOptions;
use pipewright::{Renderer, load};

/// Bins of the histogram.
const BINS: u32 = 16;

struct Fixture(support::Project);

impl std::ops::Deref for Fixture {
    type Target = support::Project;

    fn deref(&self) -> &support::Project {
        &self.0
    }
}

impl Fixture {
    fn new(edits: &[(&str, &str)], shader_edits: &[(&str, &str)]) -> Self {
        let fixture = Self(support::Project::new(&[]));
        fixture.write("pattern.wgsl", PATTERN);
        fixture.write("count.wgsl", &edited(COUNT, shader_edits));
        fixture.write("draw.wgsl", DRAW);
        fixture.write("pipeline.ron", &edited(PIPELINE, edits));
        fixture
    }

    /// The histogram after `frames` frames at 23×11, from the buffer and from the drawn texture.
    fn histogram(&self, frames: u32) -> (Vec<u32>, Vec<f32>) {
        let gpu = support::gpu();
        let pipeline = load(&self.path()).expect("load");
        let compiled = pipeline.compile(&CompileOptions::new(23, 11)).unwrap_or_else(|e| panic!("compile: {e}"));
        let plan = compiled.plan.clone();
        let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).expect("renderer");
        renderer.render(gpu, frames, false).expect("render");
        let id = plan.buffers.iter().position(|b| b.name == "hist").expect("hist");
        let words = renderer.executor.read_buffer(gpu, pipewright::graph::BufferId(id)).expect("read buffer");
        let drawn = renderer.read_output(gpu).expect("read output");
        (words, drawn.texels.iter().map(|t| t[0]).collect())
    }
}

fn edited(text: &str, edits: &[(&str, &str)]) -> String {
    let mut text = text.to_owned();
    for (from, to) in edits {
        assert!(text.contains(from), "`{from}` is not in the fixture");
        text = text.replacen(from, to, 1);
    }
    text
}

/// Red `(x + 3 y) mod 16` per pixel: a value with a known count per bin.
const PATTERN: &str = "@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let xy = vec2<u32>(p.xy);
    return vec4<f32>(f32((xy.x + 3u * xy.y) % 16u), 0.0, 0.0, 1.0);
}
";

/// One atomic increment per texel, into the bin of its red value.
const COUNT: &str = "@group(0) @binding(0) var values: texture_2d<f32>;
@group(0) @binding(1) var<storage, read_write> hist: array<atomic<u32>, 16>;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(values);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let bin = u32(textureLoad(values, id.xy, 0).r);
    atomicAdd(&hist[bin], 1u);
}
";

/// Pixel x of the 16×1 output shows bin x's count (a fragment pass reading the buffer).
const DRAW: &str = "@group(0) @binding(0) var<storage, read> hist: array<u32, 16>;

@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(f32(hist[u32(p.x)]), 0.0, 0.0, 1.0);
}
";

const PIPELINE: &str = r#"(
    textures: {
        "values": (format: R32Float),
        "drawn": (format: R32Float, size: Absolute(16, 1)),
    },
    buffers: {
        "hist": (element: U32, length: 16),
    },
    passes: [
        Fullscreen(name: "pattern", shader: "pattern.wgsl", writes: ["values"]),
        Compute(name: "count", shader: "count.wgsl", reads: ["values"], writes: ["hist"], dispatch: PerPixel("values")),
        Fullscreen(name: "draw", shader: "draw.wgsl", reads: ["hist"], writes: ["drawn"]),
    ],
    output: "drawn",
)
"#;

/// The counts of [`PATTERN`] at 23×11, made on the CPU.
fn expected_counts() -> Vec<u32> {
    let mut counts = vec![0; BINS as usize];
    for y in 0..11u32 {
        for x in 0..23u32 {
            counts[((x + 3 * y) % BINS) as usize] += 1;
        }
    }
    counts
}

#[test]
fn a_compute_histogram_counts_every_texel_and_a_fragment_pass_reads_it() {
    let (words, drawn) = Fixture::new(&[], &[]).histogram(1);
    let expected = expected_counts();
    assert_eq!(expected.iter().sum::<u32>(), 23 * 11, "the CPU reference counts every texel");
    assert_eq!(words, expected, "the buffer");
    let drawn: Vec<u32> = drawn.iter().map(|v| *v as u32).collect();
    assert_eq!(drawn, expected, "the texture the fragment pass drew from the buffer");
}

#[test]
fn a_buffer_is_zeroed_every_frame_unless_persistent() {
    let (words, _) = Fixture::new(&[], &[]).histogram(3);
    assert_eq!(words, expected_counts(), "three frames of a non-persistent buffer count one frame's texels");
    let persistent = Fixture::new(&[("length: 16)", "length: 16, persistent: true)")], &[]);
    let (words, _) = persistent.histogram(3);
    let tripled: Vec<u32> = expected_counts().iter().map(|c| c * 3).collect();
    assert_eq!(words, tripled, "a persistent buffer accumulates over frames");
}

#[test]
fn culling_follows_buffers_and_the_plan_lists_them() {
    let fixture = Fixture::new(&[], &[]);
    let pipeline = load(&fixture.path()).expect("load");
    let plan = pipeline.compile(&CompileOptions::new(23, 11)).expect("compile").plan;
    let names: Vec<&str> = plan.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["pattern", "count", "draw"], "the pass that only writes a buffer the output needs is kept");
    let printed = plan.to_string();
    assert!(
        printed.contains("hist") && printed.contains("zeroed every frame"),
        "the plan lists the buffer:\n{printed}"
    );
    // Each pass's line names the buffers it writes and reads, after its textures.
    assert!(printed.contains("reads [values] writes [hist (buffer)]"), "`count` writes the buffer:\n{printed}");
    assert!(printed.contains("reads [hist (buffer)] writes [drawn]"), "`draw` reads it:\n{printed}");
    // Drawing something else: nothing needs the histogram, so `count` is culled and the buffer not allocated.
    let plan = pipeline.compile(&CompileOptions::new(23, 11).showing("values")).expect("compile").plan;
    let names: Vec<&str> = plan.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["pattern"]);
    assert!(!plan.buffers[0].used, "an unread buffer is not allocated");
}

// ---------------------------------------------------------------------------------------------------------------
// Refusals

fn error(edits: &[(&str, &str)], shader_edits: &[(&str, &str)]) -> String {
    support::compile_error(&Fixture::new(edits, shader_edits).path(), (23, 11))
}

fn assert_both_sides(error: &str, message: &str, ron: &str, wgsl: &str) {
    assert!(error.contains(message), "message `{message}` missing from:\n{error}");
    assert!(error.contains("pipeline.ron:"), "the RON side is not located:\n{error}");
    assert!(error.contains(ron), "RON snippet `{ron}` missing from:\n{error}");
    assert!(error.contains(wgsl), "WGSL snippet `{wgsl}` missing from:\n{error}");
}

#[test]
fn an_element_type_other_than_the_files_is_refused_on_both_sides() {
    let e = error(&[("element: U32", "element: F32")], &[]);
    assert_both_sides(
        &e,
        "buffer `hist` holds F32 elements; the shader declares u32",
        "writes: [\"hist\"]",
        "count.wgsl:",
    );
}

#[test]
fn a_fixed_length_other_than_the_files_is_refused() {
    let e = error(&[], &[("array<atomic<u32>, 16>", "array<atomic<u32>, 8>")]);
    assert_both_sides(&e, "buffer `hist` has 16 elements; the shader's array has 8", "writes", "array<atomic<u32>, 8>");
}

#[test]
fn a_buffer_the_shader_writes_must_be_in_writes() {
    let e = error(
        &[(r#"writes: ["hist"]"#, r#"writes: []"#), (r#"reads: ["values"], "#, r#"reads: ["values", "hist"], "#)],
        &[],
    );
    assert_both_sides(
        &e,
        "shader writes buffer `hist`, which pass `count` does not list in `writes`",
        "writes",
        "count.wgsl:",
    );
}

#[test]
fn a_raster_pass_cannot_write_a_buffer() {
    let fixture =
        Fixture::new(&[(r#"reads: ["hist"], writes: ["drawn"]"#, r#"reads: [], writes: ["drawn", "hist"]"#)], &[]);
    fixture.write("draw.wgsl", &DRAW.replace("var<storage, read>", "var<storage, read_write>"));
    let e = support::compile_error(&fixture.path(), (23, 11));
    assert_both_sides(
        &e,
        "pass `draw` is a Fullscreen pass: its storage buffers are read-only",
        "writes",
        "draw.wgsl:",
    );
}

#[test]
fn a_buffer_the_file_does_not_declare_is_refused_with_a_suggestion() {
    let e = error(
        &[],
        &[("var<storage, read_write> hist:", "var<storage, read_write> hits:"), ("&hist[bin]", "&hits[bin]")],
    );
    assert!(e.contains("unknown buffer `hits`") || e.contains("buffer `hits`"), "{e}");
    assert!(e.contains("hist"), "no suggestion of `hist`:\n{e}");
    assert!(e.contains("count.wgsl:"), "the WGSL side is not located:\n{e}");
}

#[test]
fn a_listed_buffer_the_shader_never_declares_is_refused() {
    let e = error(
        &[
            (r#"reads: ["hist"], writes: ["drawn"]"#, r#"reads: ["hist", "hist2"], writes: ["drawn"]"#),
            (
                "\"hist\": (element: U32, length: 16),",
                "\"hist\": (element: U32, length: 16), \"hist2\": (element: U32, length: 4),",
            ),
        ],
        &[],
    );
    assert!(
        e.contains("pass `draw` lists buffer `hist2`, but its shader declares no storage array of that name"),
        "{e}"
    );
    assert!(e.contains("pipeline.ron:"), "{e}");
}

#[test]
fn a_buffer_named_like_a_texture_and_an_empty_buffer_are_refused() {
    let e = error(
        &[(
            "\"hist\": (element: U32, length: 16),",
            "\"hist\": (element: U32, length: 16), \"values\": (element: F32, length: 4),",
        )],
        &[],
    );
    assert!(e.contains("`values` names both a texture and a buffer"), "{e}");
    let e = error(&[("length: 16", "length: 0")], &[]);
    assert!(e.contains("buffer `hist`: 0 elements of 4 bytes; 1 ..= 134217728 bytes are allowed"), "{e}");
    assert!(e.contains("length: 0"), "not located at the length:\n{e}");
}
