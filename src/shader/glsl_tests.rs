//! Unit tests of the GLSL front: reflection of a fragment and a compute module, and located errors through
//! `#include`. Expected offsets are std140's (worked out by hand below), positions are byte counts of the text.

use naga::ShaderStage;

use super::*;
use crate::diag::Sources;

/// A fragment module with a uniform block, sampled and unsigned textures, a sampler, an input and two outputs.
const FRAGMENT: &str = "#version 450
layout(set = 0, binding = 0) uniform Params {
    float gain;
    vec3 tint;
    vec2 offset;
    uint count;
};
layout(set = 0, binding = 1) uniform texture2D src;
layout(set = 1, binding = 3) uniform utexture2D ids;
layout(set = 0, binding = 2) uniform sampler linear_clamp;
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 colour;
layout(location = 1) out uint id;
void main() {
    ivec2 c = ivec2(gl_FragCoord.xy);
    colour = texelFetch(src, c, 0) * gain + vec4(tint, float(count));
    colour += vec4(uv + offset, 0.0, 0.0);
    colour.y += textureLod(sampler2D(src, linear_clamp), uv, 0.0).y;
    id = texelFetch(ids, c, 0).x;
}
";

fn load(
    files: &[(&str, &str)],
    root: &str,
    stages: PassStages,
) -> (tempfile::TempDir, Sources, Result<Shader, ShaderError>) {
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("write shader");
    }
    let sources = Sources::new();
    let shader = load_shader_for(&sources, &dir.path().join(root), None, stages);
    (dir, sources, shader)
}

/// The error rendered as the user sees it (no colour).
fn rendered(sources: &Sources, error: ShaderError) -> String {
    error.into_report(sources).render()
}

#[test]
fn a_fragment_module_reflects_like_wgsl() {
    let (_dir, _sources, shader) = load(&[("m.frag", FRAGMENT)], "m.frag", PassStages::Compute);
    let shader = shader.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(shader.language, Language::Glsl(ShaderStage::Fragment), "`.frag` is a fragment shader in any pass");
    let interface = &shader.interface;

    // std140: float at 0; vec3 aligns to 16 → 16 (ends at 28); vec2 aligns to 8 → 32 (ends at 40); uint at 40
    // (ends at 44); a block rounds up to 16 → 48. The nameless block is named by its block name.
    let [block] = interface.uniforms.as_slice() else { panic!("one uniform block: {:?}", interface.uniforms) };
    assert_eq!((block.name.as_str(), block.slot, block.size), ("Params", Slot { group: 0, binding: 0 }, 48));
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
    // A member's span is its name in the block (`vec3 tint;` is line 4).
    let tint = &block.members[1];
    assert_eq!(&FRAGMENT[tint.span.clone()], "tint");

    let textures: Vec<(&str, Slot, TextureKind)> =
        interface.textures.iter().map(|t| (t.name.as_str(), t.slot, t.kind)).collect();
    assert_eq!(
        textures,
        [
            ("src", Slot { group: 0, binding: 1 }, TextureKind::Float),
            ("ids", Slot { group: 1, binding: 3 }, TextureKind::Uint)
        ]
    );
    let src = &interface.textures[0];
    assert!(FRAGMENT[src.span.clone()].contains("src"), "span {:?} → {:?}", src.span, &FRAGMENT[src.span.clone()]);
    let samplers: Vec<(&str, u32, bool)> =
        interface.samplers.iter().map(|s| (s.name.as_str(), s.slot.binding, s.comparison)).collect();
    assert_eq!(samplers, [("linear_clamp", 2, false)]);
    assert_eq!(interface.sampled_with, [("src".to_owned(), "linear_clamp".to_owned())]);

    let [fragment] = interface.entry(ShaderStage::Fragment)[..] else { panic!("{:?}", interface.entry_points) };
    assert_eq!(fragment.name, "main");
    assert_eq!(&FRAGMENT[fragment.span.clone()], "void main");
    let outputs: Vec<(&str, u32, ValueType)> =
        fragment.outputs.iter().map(|o| (o.name.as_str(), o.location, o.ty.clone())).collect();
    assert_eq!(outputs, [("colour", 0, ValueType::Vec4F), ("id", 1, ValueType::U32)]);
    let inputs: Vec<(&str, u32)> = fragment.inputs.iter().map(|i| (i.name.as_str(), i.location)).collect();
    assert_eq!(inputs, [("uv", 0)], "gl_FragCoord is a built-in, not a location input");
    assert!(interface.unsupported.is_empty(), "{:?}", interface.unsupported);
}

const COMPUTE: &str = "#version 450
layout(local_size_x = 8, local_size_y = 4) in;
layout(set = 0, binding = 0, rgba16f) uniform writeonly image2D dst;
layout(set = 0, binding = 1) uniform texture2D src;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    imageStore(dst, p, texelFetch(src, p, 0));
}
";

#[test]
fn a_glsl_file_takes_the_compute_stage_of_a_compute_pass() {
    let (_dir, _sources, shader) = load(&[("c.glsl", COMPUTE)], "c.glsl", PassStages::Compute);
    let shader = shader.unwrap_or_else(|e| panic!("{e}"));
    let [compute] = shader.interface.entry(ShaderStage::Compute)[..] else { panic!("one compute entry point") };
    assert_eq!(compute.workgroup_size, [8, 4, 1]);
    assert_eq!(&COMPUTE[compute.workgroup_span.clone()], "layout(local_size_x = 8, local_size_y = 4)");
    let [storage] = shader.interface.storage_textures.as_slice() else { panic!("one storage texture") };
    assert_eq!(
        (storage.name.as_str(), storage.slot.binding, storage.format, storage.access),
        ("dst", 0, Some(crate::spec::Format::Rgba16Float), StorageAccess::Write)
    );
    assert_eq!(shader.interface.textures.len(), 1);
}

/// `main.frag` includes `lib.glsl` on line 2; lib's line 3 lacks a `;`. naga's span (the token after the missing
/// `;`, `return` on lib's line 4) maps back into lib.glsl, not into the expanded text.
#[test]
fn a_syntax_error_in_an_include_is_located_in_the_included_file() {
    let lib = "// lib.glsl\nfloat helper() {\n    float x = 0.5\n    return x;\n}\n";
    let main = "#version 450\n#include \"lib.glsl\"\nlayout(location = 0) out vec4 colour;\nvoid main() { colour = vec4(helper()); }\n";
    let (_dir, sources, shader) = load(&[("main.frag", main), ("lib.glsl", lib)], "main.frag", PassStages::Fragment);
    let error = shader.expect_err("a missing `;`");
    let ShaderError::Parse { language: "GLSL", labels, .. } = &error else { panic!("a GLSL parse error: {error:?}") };
    let (span, _) = &labels[0];
    assert!(sources.path(span.file).ends_with("lib.glsl"), "{:?}", sources.path(span.file));
    assert_eq!(sources.line_column(span.file, span.range.start), (4, 5), "`return` on lib's line 4, column 5");
    let text = rendered(&sources, error);
    assert!(text.contains("GLSL parse error"), "{text}");
    assert!(text.contains("lib.glsl:4:5"), "{text}");
    assert!(text.contains("    return x;"), "the snippet is lib's line: {text}");
}

#[test]
fn a_combined_sampler_is_refused_with_the_separate_declarations_as_help() {
    let text = "#version 450\n// uniform sampler2D in a comment is not a declaration\nlayout(set = 0, binding = 0) uniform sampler2D tex;\nlayout(location = 0) in vec2 uv;\nlayout(location = 0) out vec4 colour;\nvoid main() { colour = texture(tex, uv); }\n";
    let (_dir, sources, shader) = load(&[("s.frag", text)], "s.frag", PassStages::Fragment);
    let rendered = rendered(&sources, shader.expect_err("sampler2D is refused"));
    assert!(rendered.contains("combined image sampler `sampler2D` is not supported"), "{rendered}");
    assert!(rendered.contains("s.frag:3:38"), "the type on line 3: {rendered}");
    assert!(rendered.contains("uniform texture2D NAME") && rendered.contains("uniform sampler SAMPLER"), "{rendered}");

    // A shadow sampler is a depth texture and a comparison sampler.
    let text = text.replace("uniform sampler2D tex;", "uniform sampler2DShadow tex;");
    let (_dir, sources, shader) = load(&[("s.frag", &text)], "s.frag", PassStages::Fragment);
    let rendered = self::rendered(&sources, shader.expect_err("sampler2DShadow is refused"));
    assert!(rendered.contains("combined image sampler `sampler2DShadow`"), "{rendered}");
    assert!(
        rendered.contains("uniform texture2D NAME;") && rendered.contains("uniform samplerShadow SAMPLER;"),
        "{rendered}"
    );
}

#[test]
fn a_glsl_shader_in_a_scene_pass_is_refused() {
    let (_dir, sources, shader) = load(&[("s.frag", FRAGMENT)], "s.frag", PassStages::VertexFragment);
    let rendered = rendered(&sources, shader.expect_err("GLSL Scene passes are refused"));
    assert!(rendered.contains("a GLSL shader cannot run in a Scene pass"), "{rendered}");
    assert!(rendered.contains("s.frag:1:1"), "located (no pipeline here: at the shader): {rendered}");
}

#[test]
fn the_wgsl_workgroup_span_is_the_attribute() {
    let text = "@group(0) @binding(0) var dst: texture_storage_2d<rgba8unorm, write>;\n@compute @workgroup_size(8, 8)\nfn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {\n    textureStore(dst, vec2<i32>(id.xy), vec4<f32>(1.0));\n}\n";
    let (_dir, _sources, shader) = load(&[("c.wgsl", text)], "c.wgsl", PassStages::Compute);
    let shader = shader.unwrap_or_else(|e| panic!("{e}"));
    let [compute] = shader.interface.entry(ShaderStage::Compute)[..] else { panic!("one compute entry point") };
    assert_eq!(&text[compute.workgroup_span.clone()], "@workgroup_size(8, 8)");
}

/// naga refuses a loose uniform without a binding itself; with one, it is a uniform global of no block, which binds
/// no member by name: reported unsupported (the graph checker turns that into an error naming both sides).
#[test]
fn a_loose_uniform_is_reported_unsupported_with_a_glsl_reason() {
    let text = "#version 450\nlayout(set = 0, binding = 3) uniform float exposure;\nlayout(location = 0) out vec4 colour;\nvoid main() { colour = vec4(exposure); }\n";
    let (_dir, _sources, shader) = load(&[("s.frag", text)], "s.frag", PassStages::Fragment);
    let shader = shader.unwrap_or_else(|e| panic!("{e}"));
    let [(name, reason, span)] = shader.interface.unsupported.as_slice() else { panic!("one unsupported global") };
    assert_eq!(name, "exposure");
    assert!(reason.contains("uniform Block {"), "{reason}");
    assert!(text[span.clone()].contains("exposure"), "{:?}", &text[span.clone()]);

    let text = text.replace("layout(set = 0, binding = 3) ", "");
    let (_dir, sources, shader) = load(&[("s.frag", &text)], "s.frag", PassStages::Fragment);
    let rendered = rendered(&sources, shader.expect_err("naga wants a binding"));
    assert!(rendered.contains("s.frag:2:15"), "{rendered}");
}

/// A GLSL `buffer` block is a struct around its array: not bound, reported under its block name.
#[test]
fn a_glsl_buffer_block_is_reported_unsupported_by_its_block_name() {
    let text = "#version 450\nlayout(local_size_x = 8) in;\nlayout(std430, set = 0, binding = 0) buffer Data { uint counts[]; };\nvoid main() { counts[gl_GlobalInvocationID.x] = 1u; }\n";
    let (_dir, _sources, shader) = load(&[("b.comp", text)], "b.comp", PassStages::Compute);
    let shader = shader.unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = shader.interface.unsupported.iter().map(|(name, _, _)| name.as_str()).collect();
    assert_eq!(names, ["Data"]);
    assert!(shader.interface.storage_buffers.is_empty());
}
