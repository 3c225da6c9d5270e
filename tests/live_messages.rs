//! What live mode says when a save is wrong (issue 28 item 8), tested as the text the panel and the terminal show.

mod live_support;
mod support;

use std::time::Instant;

use pipewright::live::LiveSession;

/// `Sphere(segments: oops)` used to say "data did not match any variant of untagged enum MeshSpec"; it says it is
/// not a mesh, lists what a mesh may be, and points at the object.
#[test]
fn a_mesh_that_matches_no_form_lists_the_forms_at_its_place() {
    let gpu = support::gpu();
    let dir = live_support::project_copy();
    let t = dir.path();
    let mut session = LiveSession::open(gpu, &t.join("pipelines/soak.ron"), (32, 18)).unwrap_or_else(|e| panic!("{e}"));
    let scene = t.join("assets/scenes/with_mesh.ron");
    let text = std::fs::read_to_string(&scene).expect("read");
    let at = text.find("mesh: Obj(path: \"../meshes/box.obj\")").expect("the box's mesh");
    let broken = text.replacen("mesh: Obj(path: \"../meshes/box.obj\")", "mesh: Sphere(segments: oops)", 1);
    std::fs::write(&scene, broken).expect("write");
    assert!(!session.reload(gpu, std::slice::from_ref(&scene), Instant::now()).ok);
    let error = session.error.clone().expect("an error");
    println!("{error}");
    assert!(!error.contains("untagged enum"), "serde's words are replaced: {error}");
    assert!(error.contains("this is not a mesh") && error.contains("Sphere(radius: R"), "{error}");
    let line = text[..at].lines().count();
    assert!(error.contains(&format!("with_mesh.ron:{line}:")), "located on the object's line {line}: {error}");
}

/// A pass that reads the texture `final`: `final` is a WGSL reserved word, so the shader names its global
/// otherwise (`final_tex`), which is no texture of the file. The message says what to write in `bind`, and why.
#[test]
fn a_shader_global_that_names_no_texture_is_told_which_bind_to_write() {
    let dir = tempfile::tempdir().expect("temp dir");
    let t = dir.path();
    std::fs::write(t.join("gen.wgsl"), "@fragment fn fs_main() -> @location(0) vec4<f32> { return vec4<f32>(0.5); }\n")
        .expect("write");
    std::fs::write(
        t.join("post.wgsl"),
        "@group(0) @binding(0) var final_tex: texture_2d<f32>;\n\
         @fragment fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {\n\
         return textureLoad(final_tex, vec2<i32>(p.xy), 0); }\n",
    )
    .expect("write");
    let pipeline = t.join("p.ron");
    std::fs::write(
        &pipeline,
        "(textures: { \"final\": (format: Rgba8Unorm), \"shown\": (format: Rgba8Unorm) }, passes: [\n\
         Fullscreen(name: \"gen\", shader: \"gen.wgsl\", writes: [\"final\"]),\n\
         Fullscreen(name: \"post\", shader: \"post.wgsl\", reads: [\"final\"], writes: [\"shown\"]),\n\
         ], output: \"shown\")",
    )
    .expect("write");
    let error = match LiveSession::open(support::gpu(), &pipeline, (16, 16)) {
        Ok(_) => panic!("a shader global that names no texture must not plan"),
        Err(error) => pipewright::live::session::render_error(&error).0,
    };
    println!("{error}");
    assert!(error.contains("write `bind: {\"final_tex\": \"final\"}` on pass `post`"), "{error}");
    assert!(error.contains("`final` is a reserved word in WGSL"), "{error}");
    assert!(error.contains("post.wgsl:1:"), "located at the global: {error}");
}
