//! The targets of issue 25 item 9: GLSL shaders, compute passes with storage declarations (a compute shader against
//! a pipeline that binds storage textures and buffers), image headers (PNG, JPEG and Radiance HDR files a texture's
//! `init: Image(..)` names) and live scripts. Each is one function from the mutated input to an outcome, with the
//! same rules as the first four targets (no panic, a bound on time, every error located).

use pipewright::diag::Sources;
use pipewright::graph::{CompileOptions, ShaderCache};

use super::{Outcome, Workspace, class, located};

/// A compute pass that stores into a texture and one that adds into a storage buffer, each reading the case's shader.
const COMPUTE_PIPELINE: &str = r#"(
    textures: {
        "values": (format: R32Float, init: Constant((1.0, 0.0, 0.0, 1.0))),
        "ao": (format: R32Float, persistent: true),
        "drawn": (format: R32Float, size: Absolute(16, 1)),
    },
    buffers: { "hist": (element: U32, length: 16) },
    passes: [
        Compute(name: "case", shader: "../shaders/case_compute.wgsl", reads: ["values"], writes: ["ao", "hist"],
                bind: {"ao_out": "ao"}, dispatch: PerPixel("values")),
        Fullscreen(name: "draw", shader: "../shaders/case_draw.wgsl", reads: ["hist", "ao"], writes: ["drawn"]),
    ],
    output: "drawn",
)"#;

const DRAW: &str = "@group(0) @binding(0) var<storage, read> hist: array<u32, 16>;\n\
@group(0) @binding(1) var ao: texture_2d<f32>;\n@fragment\nfn main(@builtin(position) p: vec4<f32>) -> \
@location(0) vec4<f32> {\n    return vec4<f32>(f32(hist[u32(p.x)]) + textureLoad(ao, vec2<u32>(0u), 0).r, 0.0, 0.0, \
1.0);\n}\n";

/// A comment block heading each compute seed: like the repository's shaders, most bytes of a seed are prose, so that
/// many mutations leave a shader that still compiles and the checks after parsing are reached.
const PROSE: &str = "// A compute pass of the fuzzer: it reads `values`, counts into `hist` and stores into `ao`\n\
// through `ao_out`; one invocation per texel of `values`, in workgroups of 64 invocations. The pipeline binds\n\
// the storage texture as `ao` (R32Float) and the buffer as `hist` (16 u32); a later pass draws both.\n";

/// The compute seeds, each headed by [`PROSE`].
pub fn compute_seeds() -> Vec<Vec<u8>> {
    COMPUTE_SEEDS.iter().map(|s| format!("{PROSE}{s}").into_bytes()).collect()
}

/// Seeds of the compute target: storage textures, storage buffers, atomics, workgroup sizes.
const COMPUTE_SEEDS: [&str; 2] = [
    "@group(0) @binding(0) var values: texture_2d<f32>;\n\
@group(0) @binding(1) var<storage, read_write> hist: array<atomic<u32>, 16>;\n\
@group(0) @binding(2) var ao_out: texture_storage_2d<r32float, write>;\n\
@compute @workgroup_size(8, 8, 1)\nfn main(@builtin(global_invocation_id) id: vec3<u32>) {\n\
    let size = textureDimensions(values);\n    if (id.x >= size.x || id.y >= size.y) {\n        return;\n    }\n\
    let v = textureLoad(values, id.xy, 0).r;\n    atomicAdd(&hist[u32(v) % 16u], 1u);\n\
    textureStore(ao_out, id.xy, vec4<f32>(v, 0.0, 0.0, 1.0));\n}\n",
    "@group(1) @binding(3) var<storage, read_write> hist: array<u32>;\n\
@group(0) @binding(0) var values: texture_2d<f32>;\n@group(0) @binding(5) var ao_out: texture_storage_2d<r32float, \
read_write>;\nvar<workgroup> tile: array<f32, 64>;\n@compute @workgroup_size(64)\n\
fn main(@builtin(local_invocation_index) i: u32, @builtin(global_invocation_id) id: vec3<u32>) {\n\
    tile[i] = textureLoad(values, id.xy, 0).r;\n    workgroupBarrier();\n    hist[i % 16u] = u32(tile[63u - i]);\n\
    textureStore(ao_out, id.xy, vec4<f32>(textureLoad(ao_out, id.xy).r + tile[i]));\n}\n",
];

/// Seeds of the script target: every kind of step.
pub const SCRIPT_SEEDS: [&str; 2] = [
    "frames 3 # warm up\ncopy a.wgsl b.wgsl\nwrite a b\nrecreate a b\nempty-then a b\ndelete b\ntruncate b\n\
wait-reload 2.5\nexpect ok\nexpect error\nexpect-frame headless\nexpect-frame changed\nmark-memory\n\
expect-memory 64 32\nquit\n",
    "clock pause\nclock step\nmark-clock\nexpect-clock moved 0.0166\nexpect-clock at 0\nexpect-clock wall\n\
sleep 0.5\npointer 10 20\nmark-runs\nexpect-runs 3\nexpect-unedited\nmark-cpu\nprint-cpu\nscreenshot s.png\n\
save-output o.png\nlose-device\nclock reset\n",
];

/// Seeds of the image target: small PNG, JPEG and HDR files made here.
pub fn image_seeds() -> Vec<Vec<u8>> {
    let rgb = image::RgbImage::from_fn(5, 3, |x, y| image::Rgb([x as u8 * 50, y as u8 * 80, 200]));
    let mut seeds = Vec::new();
    for format in [image::ImageFormat::Png, image::ImageFormat::Jpeg] {
        let mut bytes = std::io::Cursor::new(Vec::new());
        rgb.write_to(&mut bytes, format).expect("encode a seed image");
        seeds.push(bytes.into_inner());
    }
    let hdr = image::Rgb32FImage::from_fn(4, 2, |x, _| image::Rgb([x as f32 * 3.5, 0.25, 100.0]));
    let mut bytes = std::io::Cursor::new(Vec::new());
    image::DynamicImage::ImageRgb32F(hdr).write_to(&mut bytes, image::ImageFormat::Hdr).expect("encode HDR");
    seeds.push(bytes.into_inner());
    seeds
}

/// A `load` or `compile` error of a pipeline case: located, or a broken rule.
fn file_error(error: pipewright::Error) -> Result<Outcome, String> {
    match error {
        pipewright::Error::File(report) => located(&report).map(Outcome::Error),
        other => Err(format!("not a file error: {other}")),
    }
}

/// GLSL: the input as a `.frag` or `.comp` file (by its length), loaded as a pass runs it.
pub fn glsl(workspace: &Workspace, input: &[u8]) -> Result<Outcome, String> {
    let name = if input.len().is_multiple_of(2) { "shaders/case.frag" } else { "shaders/case.comp" };
    let path = workspace.path(name);
    std::fs::write(&path, input).map_err(|e| e.to_string())?;
    let sources = Sources::new();
    match pipewright::shader::load_shader(&sources, &path, None) {
        Ok(_) => Ok(Outcome::Ok { warnings: 0 }),
        Err(error) => located(&error.into_report(&sources)).map(Outcome::Error),
    }
}

/// Compute and storage: the input as the compute shader of [`COMPUTE_PIPELINE`], compiled (checks of the
/// workgroup, dispatch, storage textures and buffers, the frame's work).
pub fn compute(workspace: &Workspace, input: &[u8]) -> Result<Outcome, String> {
    std::fs::write(workspace.path("shaders/case_compute.wgsl"), input).map_err(|e| e.to_string())?;
    std::fs::write(workspace.path("shaders/case_draw.wgsl"), DRAW).map_err(|e| e.to_string())?;
    let path = workspace.path("pipelines/case_compute.ron");
    std::fs::write(&path, COMPUTE_PIPELINE).map_err(|e| e.to_string())?;
    let pipeline = match pipewright::load(&path) {
        Ok(pipeline) => pipeline,
        Err(error) => return file_error(error),
    };
    match pipeline.compile_with_cache(&CompileOptions::new(64, 48), &mut ShaderCache::default()) {
        Ok(compiled) => Ok(Outcome::Ok { warnings: compiled.warnings.len() }),
        Err(error) => file_error(error),
    }
}

/// Image headers: the input as the PNG, JPEG or HDR file (the extension by its first byte, the decoder by its
/// content) a texture starts with, loaded with its pipeline.
pub fn image(workspace: &Workspace, input: &[u8]) -> Result<Outcome, String> {
    let extension = match input.first() {
        Some(0x89) => "png",
        Some(0xff) => "jpg",
        _ => "hdr",
    };
    std::fs::write(workspace.path(&format!("pipelines/case_image.{extension}")), input).map_err(|e| e.to_string())?;
    let text = format!(
        "(textures: {{ \"img\": (format: Rgba16Float, init: Image(path: \"case_image.{extension}\", srgb: true)) }},\n \
         passes: [], output: \"img\")\n"
    );
    let path = workspace.path("pipelines/case_image.ron");
    std::fs::write(&path, text).map_err(|e| e.to_string())?;
    match pipewright::load(&path) {
        Ok(_) => Ok(Outcome::Ok { warnings: 0 }),
        Err(error) => file_error(error),
    }
}

/// Live scripts: parsed as `run --script` reads them; an error names a line of the script.
pub fn script(workspace: &Workspace, input: &[u8]) -> Result<Outcome, String> {
    let path = workspace.path("case_script.txt");
    std::fs::write(&path, input).map_err(|e| e.to_string())?;
    let lines = String::from_utf8_lossy(input).lines().count();
    match pipewright::live::script::read(&path) {
        Ok(_) => Ok(Outcome::Ok { warnings: 0 }),
        Err(pipewright::Error::Script { line: Some(line), file: Some(_), reason }) => {
            if line == 0 || line > lines {
                return Err(format!("script line {line} outside a {lines}-line script: {reason}"));
            }
            Ok(Outcome::Error(class(&reason)))
        }
        Err(pipewright::Error::Read(error)) => Ok(Outcome::Error(class(&error.to_string()))),
        Err(other) => Err(format!("a script error without its line: {other}")),
    }
}

/// A GLSL compute seed (the `.frag` seeds are the repository's).
pub const GLSL_COMPUTE_SEED: &str = "#version 450\nlayout(local_size_x = 8, local_size_y = 8) in;\n\
layout(set = 0, binding = 0, rgba16f) uniform writeonly image2D img;\n\
layout(set = 0, binding = 1) uniform Block { vec2 resolution; float time; };\n\
void main() {\n    ivec2 p = ivec2(gl_GlobalInvocationID.xy);\n    if (any(greaterThanEqual(p, imageSize(img)))) {\n\
        return;\n    }\n    imageStore(img, p, vec4(vec2(p) / resolution, sin(time), 1.0));\n}\n";
