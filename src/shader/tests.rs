//! Unit tests of the naga front: reflection of a small module and the `#include` source map. Expected offsets and
//! positions are worked out by hand from the WGSL below (WGSL's alignment rules, byte counts of the text).

use std::path::Path;

use naga::ShaderStage;

use super::*;
use crate::diag::Sources;

/// A module with one of everything the reflection reads.
const MODULE: &str = "struct Params {
    gain: f32,
    tint: vec3<f32>,
    offset: vec2<f32>,
    count: u32,
}
@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var src: texture_2d<f32>;
@group(1) @binding(3) var ids: texture_2d<u32>;
@group(0) @binding(2) var linear_clamp: sampler;
@group(0) @binding(4) var shadow: sampler_comparison;
@group(0) @binding(5) var depth_in: texture_depth_2d;

struct Out {
    @location(0) colour: vec4<f32>,
    @location(1) id: u32,
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>, @location(0) uv: vec2<f32>) -> Out {
    let c = vec2<i32>(frag.xy);
    var out: Out;
    out.colour = textureLoad(src, c, 0) * params.gain + vec4<f32>(params.tint, f32(params.count));
    out.colour += vec4<f32>(uv + params.offset, textureLoad(depth_in, c, 0), 0.0);
    out.colour.x += textureSampleCompare(depth_in, shadow, uv, 0.5);
    out.colour.y += textureSampleLevel(src, linear_clamp, uv, 0.0).y;
    out.id = textureLoad(ids, c, 0).x;
    return out;
}
";

fn load(files: &[(&str, &str)], root: &str) -> (tempfile::TempDir, Sources, Result<Shader, ShaderError>) {
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("write shader");
    }
    let sources = Sources::new();
    let shader = load_shader(&sources, &dir.path().join(root), None);
    (dir, sources, shader)
}

#[test]
fn reflection_reads_uniform_offsets_bindings_and_outputs() {
    let (_dir, _sources, shader) = load(&[("m.wgsl", MODULE)], "m.wgsl");
    let shader = shader.unwrap_or_else(|e| panic!("{e}"));
    let interface = &shader.interface;

    // WGSL layout: f32 at 0 (size 4); vec3<f32> aligns to 16 → 16 (size 12, ends at 28); vec2<f32> aligns to 8 →
    // 32 (ends at 40); u32 at 40 (ends at 44); the struct aligns to 16 (its largest member alignment) → size 48.
    let [block] = interface.uniforms.as_slice() else { panic!("one uniform block: {:?}", interface.uniforms) };
    assert_eq!((block.name.as_str(), block.slot, block.size), ("params", Slot { group: 0, binding: 0 }, 48));
    let members: Vec<(&str, u32, ValueType)> =
        block.members.iter().map(|m| (m.name.as_str(), m.offset, m.ty.clone())).collect();
    assert_eq!(
        members,
        [
            ("gain", 0, ValueType::F32),
            ("tint", 16, ValueType::Vec3F),
            ("offset", 32, ValueType::Vec2F),
            ("count", 40, ValueType::U32)
        ]
    );

    let textures: Vec<(&str, Slot, TextureKind)> =
        interface.textures.iter().map(|t| (t.name.as_str(), t.slot, t.kind)).collect();
    assert_eq!(
        textures,
        [
            ("src", Slot { group: 0, binding: 1 }, TextureKind::Float),
            ("ids", Slot { group: 1, binding: 3 }, TextureKind::Uint),
            ("depth_in", Slot { group: 0, binding: 5 }, TextureKind::Depth),
        ]
    );
    let samplers: Vec<(&str, u32, bool)> =
        interface.samplers.iter().map(|s| (s.name.as_str(), s.slot.binding, s.comparison)).collect();
    assert_eq!(samplers, [("linear_clamp", 2, false), ("shadow", 4, true)]);
    // The span of a global points at its declaration in the text.
    let src = &interface.textures[0];
    assert!(MODULE[src.span.clone()].contains("src"), "span {:?} → {:?}", src.span, &MODULE[src.span.clone()]);

    let fragment = interface.entry(ShaderStage::Fragment);
    assert_eq!(fragment.len(), 1);
    assert!(interface.entry(ShaderStage::Vertex).is_empty());
    let outputs: Vec<(&str, u32, ValueType)> =
        fragment[0].outputs.iter().map(|o| (o.name.as_str(), o.location, o.ty.clone())).collect();
    assert_eq!(outputs, [("colour", 0, ValueType::Vec4F), ("id", 1, ValueType::U32)]);
    let inputs: Vec<(&str, u32)> = fragment[0].inputs.iter().map(|i| (i.name.as_str(), i.location)).collect();
    assert_eq!(inputs, [("uv", 0)], "the @builtin position is not a @location input");
    assert!(interface.unsupported.is_empty(), "{:?}", interface.unsupported);
}

#[test]
fn storage_arrays_are_reflected_and_a_storage_struct_is_reported_unsupported_not_dropped() {
    let text = "@group(0) @binding(0) var<storage, read> data: array<f32>;
@group(0) @binding(1) var<storage, read> fixed: array<vec4<f32>, 3>;
struct Pair { a: f32, b: f32 }
@group(0) @binding(2) var<storage, read> pair: Pair;
@fragment
fn fs_main() -> @location(0) vec4<f32> { return vec4<f32>(data[0]) + fixed[1] + vec4<f32>(pair.a); }
";
    let (_dir, _sources, shader) = load(&[("s.wgsl", text)], "s.wgsl");
    let shader = shader.unwrap_or_else(|e| panic!("{e}"));
    let buffers: Vec<(&str, ValueType, Option<u32>, u32, bool)> = shader
        .interface
        .storage_buffers
        .iter()
        .map(|b| (b.name.as_str(), b.element.clone(), b.length, b.stride, b.writable))
        .collect();
    assert_eq!(buffers, [("data", ValueType::F32, None, 4, false), ("fixed", ValueType::Vec4F, Some(3), 16, false)]);
    let names: Vec<&str> = shader.interface.unsupported.iter().map(|(name, _, _)| name.as_str()).collect();
    assert_eq!(names, ["pair"]);
}

/// `main.wgsl` includes `lib.wgsl` on its second line. The expanded text is main's line 1, lib's text, a blank
/// line in place of the directive, then main's remaining lines; spans map back into the file each piece came from.
#[test]
fn include_source_map_points_into_each_file() {
    let lib = "fn helper() -> f32 {\n    return 0.5;\n}\n";
    let main = "// main\n#include \"lib.wgsl\"\n@fragment\nfn fs_main() -> @location(0) vec4<f32> { return vec4<f32>(helper()); }\n";
    let (dir, sources, shader) = load(&[("main.wgsl", main), ("lib.wgsl", lib)], "main.wgsl");
    let shader = shader.unwrap_or_else(|e| panic!("{e}"));
    let text = &shader.source.text;
    assert_eq!(text, &format!("// main\n{lib}\n@fragment\n{}", main.lines().nth(3).expect("line 4").to_owned() + "\n"));
    let path_of = |span: &Span| sources.path(span.file);
    let canonical = |p: &Path| std::fs::canonicalize(p).expect("canonical");

    // `return` in lib.wgsl: byte 25 of lib ("fn helper() -> f32 {\n" is 21 bytes, then 4 spaces); in the expanded
    // text it sits after main's first line (8 bytes).
    let at = text.find("return 0.5").expect("lib text pasted in");
    assert_eq!(at, 8 + 25);
    let span = shader.span(at..at + 6);
    assert_eq!(canonical(&path_of(&span)), canonical(&dir.path().join("lib.wgsl")));
    assert_eq!(span.range, 25..31);

    // `@fragment` is line 3 of main.wgsl: byte 8 + 20 (`#include "lib.wgsl"` and its newline) = 28.
    let at = text.find("@fragment").expect("main text");
    let span = shader.span(at..at + 9);
    assert_eq!(canonical(&path_of(&span)), canonical(&dir.path().join("main.wgsl")));
    assert_eq!(span.range, 28..37);
    assert_eq!(shader.source.files.len(), 2, "root first, then the include: {:?}", shader.source.files);
}

#[test]
fn an_include_cycle_names_the_chain() {
    let a = "#include \"b.wgsl\"\n";
    let b = "#include \"a.wgsl\"\n";
    let (_dir, _sources, shader) = load(&[("a.wgsl", a), ("b.wgsl", b)], "a.wgsl");
    match shader {
        Err(ShaderError::Include(IncludeError::Cycle { chain, .. })) => assert_eq!(chain, "a.wgsl → b.wgsl → a.wgsl"),
        other => panic!("expected an include cycle, got {other:?}"),
    }
}
