//! Numbers out (issue 23): textures of every kind of format (Rgba32Float, Rg16Float, R32Uint), a mip level, a texture
//! as one pass leaves it and storage buffers saved as EXR and NPY, from the library and from `render`, read back with
//! independent readers (the `exr` crate's reader; an NPY parser written here from NumPy's format description) and
//! compared bit for bit with `Executor::read` / `read_level_bytes` / `read_buffer`; and every refusal as a clear
//! error, located on the command line where it is about an argument.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use half::f16;
use pipewright::gpu::{TexelBytes, TextureData};
use pipewright::graph::{BufferId, CompileOptions};
use pipewright::{Renderer, load};

const SIZE: (u32, u32) = (37, 21);

/// Four targets of four formats, with values whose bits matter: u32 above 2^24 (which an f32 cannot hold), f16 and
/// f32 fractions that no decimal round trip would keep.
const MAKE: &str = "struct Out {
    @location(0) wide: vec4<f32>,
    @location(1) half: vec4<f32>,
    @location(2) counts: vec4<u32>,
    @location(3) pyramid: vec4<f32>,
}
@fragment
fn main(@builtin(position) p: vec4<f32>) -> Out {
    let xy = vec2<u32>(p.xy);
    let i = xy.x + 97u * xy.y;
    var o: Out;
    o.wide = vec4<f32>(f32(i) * 0.1 + 0.001, -f32(xy.x) / 3.0, sin(f32(i)) * 1000000.0, 1.0 / (f32(xy.y) + 0.7));
    o.half = vec4<f32>(f32(xy.x) / 7.0 - 2.0, f32(xy.y) * 1000.3, 0.0, 1.0);
    o.counts = vec4<u32>(i * 2654435761u + 16777217u, 0u, 0u, 1u);
    o.pyramid = vec4<f32>(f32(i) / 9.0, 0.0, 0.0, 1.0);
    return o;
}
";

/// `wide` again, changed: its version after `make` differs from its final one.
const BRIGHTEN: &str = "@group(0) @binding(0) var wide: texture_2d<f32>;
@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(wide, vec2<u32>(p.xy), 0) * 2.0 + vec4<f32>(1.0);
}
";

/// One level down: the nearest texel of the larger level, plus a third.
const DOWN: &str = "@group(0) @binding(0) var pyramid: texture_2d<f32>;
@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let big = textureDimensions(pyramid);
    let at = min(vec2<u32>(p.xy) * 2u, big - vec2<u32>(1u));
    return vec4<f32>(textureLoad(pyramid, at, 0).r + 1.0 / 3.0, 0.0, 0.0, 1.0);
}
";

/// Two buffers: vec4 floats from `wide`'s first row, and negative integers.
const FILL: &str = "@group(0) @binding(0) var wide: texture_2d<f32>;
@group(0) @binding(1) var<storage, read_write> sums: array<vec4<f32>, 8>;
@group(0) @binding(2) var<storage, read_write> ids: array<i32, 8>;
@compute @workgroup_size(8, 1, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    sums[id.x] = textureLoad(wide, vec2<u32>(id.x, 0u), 0) * 1.5;
    ids[id.x] = -i32(id.x) * 1000003 - 7;
}
";

/// Reads everything, so nothing is culled.
const FINAL: &str = "@group(0) @binding(0) var wide: texture_2d<f32>;
@group(0) @binding(1) var half: texture_2d<f32>;
@group(0) @binding(2) var counts: texture_2d<u32>;
@group(0) @binding(3) var pyramid: texture_2d<f32>;
@group(0) @binding(4) var<storage, read> sums: array<vec4<f32>, 8>;
@group(0) @binding(5) var<storage, read> ids: array<i32, 8>;
@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let xy = vec2<u32>(p.xy);
    let a = textureLoad(wide, xy, 0).x + textureLoad(half, xy, 0).x + f32(textureLoad(counts, xy, 0).x & 255u)
        + textureLoad(pyramid, xy / 4u, 2).x + sums[xy.x % 8u].x + f32(ids[xy.y % 8u]);
    return vec4<f32>(fract(a * 0.001), 0.5, 0.25, 1.0);
}
";

const PIPELINE: &str = r#"(
    textures: {
        "wide": (format: Rgba32Float),
        "half": (format: Rg16Float),
        "counts": (format: R32Uint),
        "pyramid": (format: R32Float, mips: Full),
        "out": (format: Rgba8Unorm),
    },
    buffers: {
        "sums": (element: Vec4, length: 8),
        "ids": (element: I32, length: 8),
    },
    passes: [
        Fullscreen(name: "make", shader: "make.wgsl", writes: ["wide", "half", "counts", "pyramid"]),
        Fullscreen(name: "brighten", shader: "brighten.wgsl", reads: ["wide"], writes: ["wide"]),
        Fullscreen(name: "spare", shader: "brighten.wgsl", reads: ["wide"], writes: ["wide"], enabled: false),
        Fullscreen(name: "down", shader: "down.wgsl", reads: ["pyramid"], writes: ["pyramid"], mip: Down),
        Compute(name: "fill", shader: "fill.wgsl", reads: ["wide"], writes: ["sums", "ids"], dispatch: Groups(1, 1, 1)),
        Fullscreen(name: "final", shader: "final.wgsl", reads: ["wide", "half", "counts", "pyramid", "sums", "ids"],
                   writes: ["out"]),
    ],
    output: "out",
)
"#;

fn project() -> support::Project {
    support::Project::new(&[
        ("make.wgsl", MAKE),
        ("brighten.wgsl", BRIGHTEN),
        ("down.wgsl", DOWN),
        ("fill.wgsl", FILL),
        ("final.wgsl", FINAL),
        ("pipeline.ron", PIPELINE),
    ])
}

/// What the library reads after one frame: each texture request decoded and as bytes, and each buffer's words.
struct Reads {
    textures: Vec<(&'static str, TextureData, TexelBytes)>,
    buffers: Vec<(&'static str, pipewright::texture_data::BufferData)>,
}

/// The texture requests the tests save, and what each is.
const TEXTURES: [&str; 5] = ["wide", "half", "counts", "pyramid#2", "wide@make"];

fn library_reads(pipeline_path: &Path) -> Reads {
    let gpu = support::gpu();
    let pipeline = load(pipeline_path).expect("load");
    let options = CompileOptions::new(SIZE.0, SIZE.1).retaining(["wide", "half", "counts", "pyramid"]);
    let compiled = pipeline.compile(&options).unwrap_or_else(|e| panic!("compile: {e}"));
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).expect("renderer");
    renderer.render(gpu, 1, false).expect("render");
    let executor = &renderer.executor;
    let plan = executor.plan();
    let mut textures = Vec::new();
    for (request, name, level) in
        [("wide", "wide", 0), ("half", "half", 0), ("counts", "counts", 0), ("pyramid#2", "pyramid", 2)]
    {
        let id = plan.texture_by_name(name).expect("texture");
        let decoded = executor.read_level(gpu, id, level).expect("read");
        let bytes = executor.read_level_bytes(gpu, id, level).expect("read bytes");
        textures.push((request, decoded, bytes));
    }
    // `wide@make` the way a single `--texture wide@make` reads it: a plan that stops after `make`.
    let shown = pipeline.compile(&CompileOptions::new(SIZE.0, SIZE.1).showing("wide@make")).expect("compile");
    let mut probe = Renderer::new(gpu, &pipeline, shown.plan).expect("renderer");
    probe.render(gpu, 1, false).expect("render");
    textures.push((
        "wide@make",
        probe.read_output(gpu).expect("read"),
        probe.executor.read_output_bytes(gpu).expect("bytes"),
    ));
    let mut buffers = Vec::new();
    for name in ["sums", "ids"] {
        let id = BufferId(plan.buffers.iter().position(|b| b.name == name).expect("buffer"));
        buffers.push((name, executor.read_buffer_data(gpu, id).expect("read buffer")));
        assert_eq!(buffers.last().map(|b| b.1.words.clone()), Some(executor.read_buffer(gpu, id).expect("words")));
    }
    Reads { textures, buffers }
}

// ---------------------------------------------------------------------------------------------------------------
// An NPY reader written from NumPy's format description (format.rst): magic, version, header length, a Python
// dict literal, the data.

struct Npy {
    descr: String,
    shape: Vec<usize>,
    data: Vec<u8>,
}

fn read_npy(path: &Path) -> Npy {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..6], b"\x93NUMPY", "{}: magic", path.display());
    let (length, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        _ => (u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize, 12),
    };
    let header = std::str::from_utf8(&bytes[start..start + length]).expect("ASCII header");
    assert_eq!((start + length) % 64, 0, "the data is aligned");
    let field = |key: &str| -> &str {
        let at = header.find(&format!("'{key}':")).unwrap_or_else(|| panic!("no {key} in {header}"));
        header[at + key.len() + 3..].trim_start()
    };
    let descr = field("descr").trim_start_matches('\'').split('\'').next().expect("descr").to_owned();
    assert!(field("fortran_order").starts_with("False"), "{header}");
    let shape_text = field("shape");
    let inner = &shape_text[1..shape_text.find(')').expect("shape tuple")];
    let shape = inner.split(',').map(str::trim).filter(|s| !s.is_empty()).map(|s| s.parse().expect("axis")).collect();
    Npy { descr, shape, data: bytes[start + length..].to_vec() }
}

impl Npy {
    fn word(&self, i: usize) -> u32 {
        u32::from_le_bytes([self.data[4 * i], self.data[4 * i + 1], self.data[4 * i + 2], self.data[4 * i + 3]])
    }

    fn half(&self, i: usize) -> f16 {
        f16::from_le_bytes([self.data[2 * i], self.data[2 * i + 1]])
    }
}

/// The texel words of `bytes` (formats of 4-byte channels).
fn words(bytes: &TexelBytes) -> Vec<u32> {
    bytes.bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect()
}

/// Checks an NPY file against a texture as read: dtype and shape from the format, every value's bits.
fn check_npy_texture(path: &Path, read: &TextureData, bytes: &TexelBytes) {
    let npy = read_npy(path);
    let channels = read.format.channels() as usize;
    assert_eq!(npy.shape, [read.height as usize, read.width as usize, channels], "{}", path.display());
    let raw = words(bytes);
    for (i, texel) in read.texels.iter().enumerate() {
        for (c, value) in texel[..channels].iter().enumerate() {
            let at = i * channels + c;
            match npy.descr.as_str() {
                "<f4" => assert_eq!(npy.word(at), value.to_bits(), "{} sample {at}", path.display()),
                "<f2" => assert_eq!(npy.half(at).to_f32().to_bits(), value.to_bits(), "{} sample {at}", path.display()),
                "<u4" => {
                    assert_eq!(npy.word(at), raw[at], "{} sample {at}: the stored word", path.display());
                    assert_eq!((npy.word(at) as f32).to_bits(), value.to_bits(), "{} sample {at}", path.display());
                }
                other => panic!("{}: unexpected dtype {other}", path.display()),
            }
        }
    }
}

/// Checks an EXR file against a texture as read: channel names R, G, B, A (as many as the format has), each at
/// the format's precision, every value's bits.
fn check_exr_texture(path: &Path, read: &TextureData, bytes: &TexelBytes) {
    use exr::prelude::FlatSamples;
    let channels = support::read_exr(path);
    let count = read.format.channels() as usize;
    let mut names: Vec<&str> = channels.iter().map(|(n, _)| n.as_str()).collect();
    names.sort();
    let mut expected = ["R", "G", "B", "A"][..count].to_vec();
    expected.sort();
    assert_eq!(names, expected, "{}", path.display());
    let raw = words(bytes);
    for (c, name) in ["R", "G", "B", "A"][..count].iter().enumerate() {
        let (_, samples) = channels.iter().find(|(n, _)| n == name).expect("channel");
        for (i, texel) in read.texels.iter().enumerate() {
            let value = texel[c];
            match samples {
                FlatSamples::F32(v) => assert_eq!(v[i].to_bits(), value.to_bits(), "{} {name} {i}", path.display()),
                FlatSamples::F16(v) => {
                    assert_eq!(v[i].to_f32().to_bits(), value.to_bits(), "{} {name} {i}", path.display())
                }
                FlatSamples::U32(v) => {
                    assert_eq!(v[i], raw[i * count + c], "{} {name} {i}: the stored word", path.display());
                    assert_eq!((v[i] as f32).to_bits(), value.to_bits(), "{} {name} {i}", path.display());
                }
            }
        }
        let kind = match samples {
            FlatSamples::F16(_) => "f16",
            FlatSamples::F32(_) => "f32",
            FlatSamples::U32(_) => "u32",
        };
        let wanted = match read.format {
            pipewright::spec::Format::Rg16Float => "f16",
            pipewright::spec::Format::R32Uint => "u32",
            _ => "f32",
        };
        assert_eq!(kind, wanted, "{} {name}: stored at the format's precision", path.display());
    }
}

fn check_npy_buffer(path: &Path, buffer: &pipewright::texture_data::BufferData) {
    let npy = read_npy(path);
    let (descr, shape) = match buffer.element {
        pipewright::spec::Element::Vec4 => ("<f4", vec![8, 4]),
        pipewright::spec::Element::I32 => ("<i4", vec![8]),
        other => panic!("unexpected element {other:?}"),
    };
    assert_eq!((npy.descr.as_str(), npy.shape.clone()), (descr, shape), "{}", path.display());
    let stored: Vec<u32> = (0..buffer.words.len()).map(|i| npy.word(i)).collect();
    assert_eq!(stored, buffer.words, "{}: every word", path.display());
    assert_eq!(npy.data.len(), buffer.words.len() * 4, "{}: nothing after the data", path.display());
}

/// The reads are worth checking: u32 values an f32 cannot hold, f16 values that are not integers, a mip level of its
/// own size, and a capture that differs from the texture's final version.
fn check_the_reads_are_demanding(reads: &Reads) {
    let find = |name: &str| reads.textures.iter().find(|t| t.0 == name).expect("read");
    let counts = &find("counts").2;
    assert!(words(counts).iter().any(|w| (*w as f32) as u32 != *w), "some count is above 2^24");
    assert_eq!((find("pyramid#2").1.width, find("pyramid#2").1.height), (9, 5), "level 2 of 37×21");
    assert_ne!(find("wide@make").1.texels, find("wide").1.texels, "`brighten` changes `wide` after `make`");
    for (name, decoded, bytes) in &reads.textures {
        assert_eq!(bytes.decode().texels.len(), decoded.texels.len(), "{name}");
        let same = bytes
            .decode()
            .texels
            .iter()
            .flatten()
            .zip(decoded.texels.iter().flatten())
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{name}: the bytes decode to what `read` gives");
    }
    assert!(
        reads
            .buffers
            .iter()
            .any(|(_, b)| b.element == pipewright::spec::Element::I32 && b.words.iter().any(|w| (*w as i32) < 0))
    );
}

#[test]
fn the_library_saves_textures_levels_and_buffers_bit_for_bit() {
    let project = project();
    let reads = library_reads(&project.path());
    check_the_reads_are_demanding(&reads);
    let out = project.dir().join("library");
    for (name, decoded, bytes) in &reads.textures {
        let stem = name.replace(['#', '@'], "_");
        let npy = out.join(format!("{stem}.npy"));
        let exr = out.join(format!("{stem}.exr"));
        pipewright::output::save_texture(bytes, &npy, false).unwrap_or_else(|e| panic!("{e}"));
        pipewright::output::save_texture(bytes, &exr, false).unwrap_or_else(|e| panic!("{e}"));
        check_npy_texture(&npy, decoded, bytes);
        check_exr_texture(&exr, decoded, bytes);
    }
    for (name, buffer) in &reads.buffers {
        let npy = out.join(format!("{name}.npy"));
        pipewright::output::save_buffer(buffer, &npy).unwrap_or_else(|e| panic!("{e}"));
        check_npy_buffer(&npy, buffer);
        // JSON: shortest round-trip numbers; every float parses back to the same bits.
        let json = out.join(format!("{name}.json"));
        pipewright::output::save_buffer(buffer, &json).unwrap_or_else(|e| panic!("{e}"));
        let parsed: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).expect("read")).expect("JSON");
        let flat: Vec<&serde_json::Value> = match parsed["values"].as_array().expect("values") {
            values if buffer.components() > 1 => values.iter().flat_map(|v| v.as_array().expect("vector")).collect(),
            values => values.iter().collect(),
        };
        let words: Vec<u32> = flat
            .iter()
            .map(|v| match buffer.element {
                pipewright::spec::Element::I32 => v.as_i64().expect("int") as i32 as u32,
                _ => (v.as_f64().expect("number") as f32).to_bits(),
            })
            .collect();
        assert_eq!(words, buffer.words, "{}", json.display());
    }
}

fn pipewright_cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pipewright")).args(args).env_remove("NO_COLOR").output().expect("run pipewright")
}

fn render_out_dir(pipeline: &Path, dir: &Path, format: &str) -> String {
    let (pipeline, dir) = (pipeline.to_string_lossy().into_owned(), dir.to_string_lossy().into_owned());
    let mut args = vec!["render", &pipeline, "--size", "37x21", "--out-dir", &dir, "--format", format];
    for texture in TEXTURES {
        args.extend(["--texture", texture]);
    }
    args.extend(["--buffer", "sums", "--buffer", "ids"]);
    let output = pipewright_cli(&args);
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(output.status.success(), "{args:?}: {stdout}\n{}", String::from_utf8_lossy(&output.stderr));
    stdout
}

#[test]
fn render_writes_every_intermediate_of_one_frame_into_a_directory() {
    let project = project();
    let reads = library_reads(&project.path());
    check_the_reads_are_demanding(&reads);
    let names = ["wide", "half", "counts", "pyramid-level2", "wide-after-make"];
    for format in ["npy", "exr"] {
        let dir = project.dir().join(format!("out-{format}"));
        let stdout = render_out_dir(&project.path(), &dir, format);
        for ((_, decoded, bytes), name) in reads.textures.iter().zip(names) {
            let path: PathBuf = dir.join(format!("{name}.{format}"));
            assert!(stdout.contains(&path.display().to_string()), "{stdout}");
            match format {
                "npy" => check_npy_texture(&path, decoded, bytes),
                _ => check_exr_texture(&path, decoded, bytes),
            }
        }
        for (name, buffer) in &reads.buffers {
            check_npy_buffer(&dir.join(format!("{name}.npy")), buffer);
        }
    }
}

/// Runs `render` on the fixture with `args` and returns stderr; it must fail with exit code 1 and no panic.
fn refused(project: &support::Project, args: &[&str]) -> String {
    let pipeline = project.path().to_string_lossy().into_owned();
    let mut all = vec!["render", pipeline.as_str(), "--size", "37x21", "--color", "never"];
    all.extend(args);
    let output = pipewright_cli(&all);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(1), "{all:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

#[test]
fn every_refusal_says_what_to_do_and_where() {
    let project = project();
    let out = |name: &str| project.dir().join(name).to_string_lossy().into_owned();
    let (npy, tiff, png, exr) = (out("x.npy"), out("x.tiff"), out("x.png"), out("x.exr"));
    let dir = out("dir");

    let buffer_as_texture = refused(&project, &["--texture", "sums", "-o", &npy]);
    assert!(buffer_as_texture.contains("`sums` is a storage buffer (Vec4 × 8), not a texture"), "{buffer_as_texture}");
    assert!(buffer_as_texture.contains("command line:1:"), "located on the command line: {buffer_as_texture}");
    assert!(buffer_as_texture.contains("--buffer sums -o sums.npy"), "{buffer_as_texture}");
    assert!(!buffer_as_texture.contains("pipeline.ron:"), "not in the file: {buffer_as_texture}");

    let texture_as_buffer = refused(&project, &["--buffer", "wide", "-o", &npy]);
    assert!(
        texture_as_buffer.contains("`wide` is a texture (Rgba32Float), not a storage buffer"),
        "{texture_as_buffer}"
    );
    assert!(texture_as_buffer.contains("--texture wide -o wide.exr"), "{texture_as_buffer}");

    let extension = refused(&project, &["-o", &tiff]);
    assert!(extension.contains("the texture file must end in .png or .exr or .npy"), "{extension}");
    let buffer_extension = refused(&project, &["--buffer", "sums", "-o", &exr]);
    assert!(buffer_extension.contains("the buffer file must end in .npy or .json or .csv"), "{buffer_extension}");

    let png16 = refused(&project, &["--texture", "half", "--png16", "-o", &png]);
    assert!(png16.contains("--png16 writes the unorm formats") && png16.contains("Rg16Float"), "{png16}");
    assert!(!std::path::Path::new(&png).exists(), "refused before anything is written");

    let two = refused(&project, &["--texture", "wide", "--texture", "half", "-o", &npy]);
    assert!(two.contains("names one file") && two.contains("--out-dir"), "{two}");

    let pass = refused(&project, &["--texture", "wide@brighen", "--out-dir", &dir]);
    assert!(pass.contains("no pass `brighen`") && pass.contains("did you mean `brighten`"), "{pass}");
    let level = refused(&project, &["--texture", "pyramid#9", "--out-dir", &dir]);
    assert!(level.contains("level 9 was asked for") && level.contains("levels are 0..=5"), "{level}");
    let culled = refused(&project, &["--texture", "wide@spare", "--out-dir", &dir]);
    assert!(culled.contains("pass `spare` does not run in this frame (disabled)"), "{culled}");
    assert!(culled.contains("command line:1:"), "{culled}");
    assert!(!Path::new(&dir).exists(), "nothing was written for a refused request");
}

#[test]
fn a_sixteen_bit_png_keeps_every_step_of_a_unorm_texture() {
    let project = project();
    let png = project.dir().join("out16.png");
    let pipeline = project.path().to_string_lossy().into_owned();
    let output = pipewright_cli(&["render", &pipeline, "--size", "37x21", "--png16", "-o", &png.to_string_lossy()]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let image = image::open(&png).expect("a PNG").into_rgba16();
    // The output (Rgba8Unorm) as read: each byte b is stored as b · 257.
    let gpu = support::gpu();
    let read = pipewright::render_file(gpu, &project.path(), SIZE, &[]).expect("render");
    let stored: Vec<u16> = image.into_raw();
    let expected: Vec<u16> = read.texels.iter().flatten().map(|v| (v * 255.0).round() as u16 * 257).collect();
    assert_eq!(stored, expected);
}

/// `reference -o X.bin|X.exr|X.npy`: the same four channels in each, bit for bit, named in the EXR.
#[test]
fn the_reference_writes_the_same_values_as_bin_exr_and_npy() {
    use exr::prelude::FlatSamples;
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = support::root().join("assets/scenes/default.ron").to_string_lossy().into_owned();
    let mut values = Vec::new();
    for extension in ["bin", "exr", "npy"] {
        let out = dir.path().join(format!("ref.{extension}")).to_string_lossy().into_owned();
        let output = pipewright_cli(&["reference", &scene, "-o", &out, "--size", "16x9", "--spp", "4"]);
        assert!(output.status.success(), "{extension}: {}", String::from_utf8_lossy(&output.stderr));
        let path = Path::new(&out);
        let bits: Vec<u32> = match extension {
            "bin" => {
                support::FloatBuffer::load(path).expect("a PWF32 file").values.iter().map(|v| v.to_bits()).collect()
            }
            "npy" => {
                let npy = read_npy(path);
                assert_eq!((npy.descr.as_str(), npy.shape.clone()), ("<f4", vec![9, 16, 4]));
                (0..9 * 16 * 4).map(|i| npy.word(i)).collect()
            }
            _ => {
                let channels = support::read_exr(path);
                let plane = |name: &str| match &channels.iter().find(|(n, _)| n == name).expect(name).1 {
                    FlatSamples::F32(v) => v.clone(),
                    _ => panic!("{name} is not f32"),
                };
                let planes = ["ao", "depth", "coverage", "std_error"].map(plane);
                (0..9 * 16).flat_map(|i| planes.iter().map(move |p| p[i].to_bits()).collect::<Vec<_>>()).collect()
            }
        };
        values.push(bits);
    }
    assert_eq!(values[0].len(), 9 * 16 * 4);
    assert!(values[0].iter().any(|b| f32::from_bits(*b) > 0.0 && f32::from_bits(*b) < 1.0), "some AO is partial");
    assert_eq!(values[1], values[0], "EXR = PWF32");
    assert_eq!(values[2], values[0], "NPY = PWF32");
}
