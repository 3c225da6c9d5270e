//! Every class of user mistake gives a rendered message naming file, line and column, with the offending line shown,
//! and never a panic. These run without a GPU: they stop at `check`/`plan`.

mod support;

use std::path::Path;

use pipewright::graph::CompileOptions;

/// A scratch project: a pipeline file and shaders in a temporary directory.
struct Fixture(support::Project);

impl std::ops::Deref for Fixture {
    type Target = support::Project;

    fn deref(&self) -> &support::Project {
        &self.0
    }
}

impl Fixture {
    fn new() -> Self {
        Self(support::Project::new(&[]))
    }

    /// Loads and compiles `pipeline.ron`; returns the rendered error (panics if it compiled).
    fn error(&self, size: (u32, u32)) -> String {
        match compile(&self.path(), size) {
            Ok(()) => panic!("expected an error, the pipeline compiled"),
            Err(text) => {
                println!("{text}");
                text
            }
        }
    }
}

fn compile(path: &Path, size: (u32, u32)) -> Result<(), String> {
    let pipeline = pipewright::load(path).map_err(|e| e.to_string())?;
    pipeline.compile(&CompileOptions::new(size.0, size.1)).map(|_| ()).map_err(|e| e.to_string())
}

const GOOD_SHADER: &str = "struct P { gain: f32 }
@group(0) @binding(0) var<uniform> params: P;
@group(0) @binding(1) var src: texture_2d<f32>;
@fragment
fn main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(src, vec2<i32>(frag.xy), 0) * params.gain;
}
";

const GEN_SHADER: &str = "@fragment
fn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(uv, 0.0, 1.0);
}
";

/// A two-pass pipeline: `gen` writes `a`, `scale` reads `a` (as `src`) and writes `b`.
fn two_pass(textures: &str, uniforms: &str, scale_pass_extra: &str) -> String {
    format!(
        r#"(
    textures: {{
{textures}
    }},
    uniforms: {{
{uniforms}
    }},
    passes: [
        Fullscreen(name: "gen", shader: "gen.wgsl", writes: ["a"]),
        Fullscreen(name: "scale", shader: "scale.wgsl", reads: ["a"], writes: ["b"], bind: {{"src": "a"}}{scale_pass_extra}),
    ],
    output: "b",
)
"#
    )
}

const TEXTURES: &str = r#"        "a": (format: Rgba8Unorm),
        "b": (format: Rgba8Unorm),"#;
const UNIFORMS: &str = r#"        "gain": F32(value: 1.0, min: 0.0, max: 2.0),"#;

fn good_fixture() -> Fixture {
    let f = Fixture::new();
    f.write("gen.wgsl", GEN_SHADER);
    f.write("scale.wgsl", GOOD_SHADER);
    f.write("pipeline.ron", &two_pass(TEXTURES, UNIFORMS, ""));
    f
}

#[test]
fn the_fixture_itself_compiles() {
    let f = good_fixture();
    compile(&f.path(), (64, 64)).expect("fixture compiles");
}

#[test]
fn malformed_ron_points_at_the_line() {
    let f = good_fixture();
    f.write("pipeline.ron", "(\n    textures: {\n        \"a\": (format: Rgba8Unorm\n    },\n)\n");
    let text = f.error((64, 64));
    assert!(text.contains("error: invalid RON"), "{text}");
    assert!(text.contains("pipeline.ron:4:"), "line 4 is where the missing `)` shows: {text}");
    assert!(text.contains("    },"), "shows the offending line: {text}");
}

#[test]
fn unknown_field_is_an_error_with_its_position() {
    let f = good_fixture();
    f.write("pipeline.ron", &two_pass(TEXTURES, UNIFORMS, ", repaet: 3"));
    let text = f.error((64, 64));
    assert!(text.contains("repaet"), "{text}");
    assert!(text.contains("pipeline.ron:11:"), "{text}");
    assert!(text.contains("unknown field"), "{text}");
}

#[test]
fn unknown_texture_says_did_you_mean() {
    let f = good_fixture();
    let ron =
        two_pass(TEXTURES, UNIFORMS, "").replace(r#"reads: ["a"], writes: ["b"]"#, r#"reads: ["a"], writes: ["bb"]"#);
    f.write("pipeline.ron", &ron);
    let text = f.error((64, 64));
    assert!(text.contains("error: unknown texture `bb`"), "{text}");
    assert!(text.contains("pipeline.ron:11:"), "{text}");
    assert!(text.contains("help: did you mean `b`?"), "{text}");
}

#[test]
fn shader_syntax_error_is_rendered_at_its_line() {
    let f = good_fixture();
    f.write("scale.wgsl", &GOOD_SHADER.replace("return textureLoad", "return textureLoad(("));
    let text = f.error((64, 64));
    assert!(text.contains("error: WGSL parse error"), "{text}");
    assert!(text.contains("scale.wgsl:6:"), "{text}");
    assert!(text.contains("return textureLoad(("), "shows the line: {text}");
}

#[test]
fn shader_validation_error_is_rendered() {
    let f = good_fixture();
    // Parses, but returns a vec3 where the signature says vec4.
    f.write("scale.wgsl", &GOOD_SHADER.replace("0) * params.gain;", "0).xyz * params.gain;"));
    let text = f.error((64, 64));
    assert!(text.contains("error: WGSL"), "{text}");
    assert!(text.contains("scale.wgsl:"), "{text}");
}

#[test]
fn included_file_errors_point_into_the_included_file() {
    let f = good_fixture();
    f.write("lib/helpers.wgsl", "fn helper() -> f32 {\n    return 1.0\n}\n");
    f.write("scale.wgsl", &format!("#include \"lib/helpers.wgsl\"\n{GOOD_SHADER}"));
    let text = f.error((64, 64));
    assert!(text.contains("helpers.wgsl:2:") || text.contains("helpers.wgsl:3:"), "{text}");
    assert!(!text.contains("scale.wgsl:2:"), "not the including file: {text}");
}

#[test]
fn include_cycles_are_reported() {
    let f = good_fixture();
    f.write("x.wgsl", "#include \"y.wgsl\"\n");
    f.write("y.wgsl", "#include \"x.wgsl\"\n");
    f.write("scale.wgsl", &format!("#include \"x.wgsl\"\n{GOOD_SHADER}"));
    let text = f.error((64, 64));
    assert!(text.contains("#include cycle"), "{text}");
    assert!(text.contains("y.wgsl:1:"), "{text}");
}

#[test]
fn uniform_type_mismatch_names_both_sides() {
    let f = good_fixture();
    f.write("pipeline.ron", &two_pass(TEXTURES, r#"        "gain": U32(value: 1),"#, ""));
    let text = f.error((64, 64));
    assert!(text.contains("error: uniform `gain` is declared u32 in the pipeline but f32 in the shader"), "{text}");
    assert!(text.contains("pipeline.ron:7:"), "RON side: {text}");
    assert!(text.contains("scale.wgsl:1:"), "WGSL side: {text}");
}

#[test]
fn unknown_uniform_member_is_an_error() {
    let f = good_fixture();
    f.write("pipeline.ron", &two_pass(TEXTURES, r#"        "gian": F32(value: 1.0),"#, ""));
    let text = f.error((64, 64));
    assert!(text.contains("error: unknown uniform `gain`"), "{text}");
    assert!(text.contains("scale.wgsl:1:"), "{text}");
}

#[test]
fn texture_the_pass_does_not_list_names_both_sides() {
    let f = good_fixture();
    let ron = two_pass(TEXTURES, UNIFORMS, "")
        .replace(r#"reads: ["a"], writes: ["b"], bind: {"src": "a"}"#, r#"writes: ["b"], bind: {"src": "a"}"#);
    f.write("pipeline.ron", &ron);
    let text = f.error((64, 64));
    assert!(text.contains("shader reads texture `a`, which pass `scale` does not list in `reads`"), "{text}");
    assert!(text.contains("scale.wgsl:3:"), "{text}");
}

#[test]
fn wrong_sample_type_is_an_error() {
    let f = good_fixture();
    f.write(
        "scale.wgsl",
        &GOOD_SHADER.replace("texture_2d<f32>", "texture_2d<u32>").replace("* params.gain", "").replace(
            "return textureLoad(src, vec2<i32>(frag.xy), 0)",
            "return vec4<f32>(textureLoad(src, vec2<i32>(frag.xy), 0)) * params.gain",
        ),
    );
    let text = f.error((64, 64));
    assert!(text.contains("which a `texture_2d<u32>` cannot read"), "{text}");
    assert!(text.contains("help: declare it as `texture_2d<f32>`"), "{text}");
}

#[test]
fn missing_shader_file_names_the_ron_line() {
    let f = good_fixture();
    f.write("pipeline.ron", &two_pass(TEXTURES, UNIFORMS, "").replace("\"scale.wgsl\"", "\"nope.wgsl\""));
    let text = f.error((64, 64));
    assert!(text.contains("cannot read"), "{text}");
    assert!(text.contains("nope.wgsl"), "{text}");
    assert!(text.contains("pipeline.ron:11:"), "{text}");
}

#[test]
fn missing_pipeline_file_is_an_error() {
    let text = compile(Path::new("does/not/exist.ron"), (64, 64)).expect_err("missing file");
    assert!(text.contains("cannot read does/not/exist.ron"), "{text}");
}

#[test]
fn unrenderable_format_is_refused() {
    // Rgb9e5Ufloat never renders; Rg11b10Ufloat only with an optional wgpu feature the runner does not request.
    for format in ["Rgb9e5Ufloat", "Rg11b10Ufloat"] {
        let f = good_fixture();
        f.write(
            "pipeline.ron",
            &two_pass(
                &format!("        \"a\": (format: Rgba8Unorm),\n        \"b\": (format: {format}),"),
                UNIFORMS,
                "",
            ),
        );
        let text = f.error((64, 64));
        assert!(text.contains(&format!("texture `b` has format {format}, which cannot be rendered to")), "{text}");
    }
}

#[test]
fn depth_texture_as_colour_target_is_refused() {
    let f = good_fixture();
    f.write(
        "pipeline.ron",
        &two_pass(
            r#"        "a": (format: Rgba8Unorm),
        "b": (format: Depth32Float),"#,
            UNIFORMS,
            "",
        ),
    );
    let text = f.error((64, 64));
    assert!(text.contains("which cannot be rendered to"), "{text}");
    assert!(text.contains("depth texture is written through a scene pass's `depth` field"), "{text}");
}

#[test]
fn absurd_sizes_are_refused_not_attempted() {
    let f = good_fixture();
    f.write(
        "pipeline.ron",
        &two_pass(
            r#"        "a": (format: Rgba8Unorm, size: Absolute(100000, 100000)),
        "b": (format: Rgba8Unorm),"#,
            UNIFORMS,
            "",
        ),
    );
    let text = f.error((64, 64));
    assert!(text.contains("texture `a` would be 100000×100000 pixels"), "{text}");

    let f = good_fixture();
    let text = f.error((100000, 100000));
    assert!(text.contains("output size 100000×100000 is outside"), "{text}");
}

#[test]
fn absurd_repeat_is_refused() {
    let f = good_fixture();
    f.write("pipeline.ron", &two_pass(TEXTURES, UNIFORMS, ", repeat: 1000000000"));
    let text = f.error((64, 64));
    assert!(text.contains("repeat 1000000000 is outside 1..=1024"), "{text}");
}

#[test]
fn reading_before_writing_names_the_writer() {
    let f = good_fixture();
    let ron = two_pass(TEXTURES, UNIFORMS, "");
    // Swap the two passes: `scale` now reads `a` before `gen` writes it.
    let lines: Vec<&str> = ron.lines().collect();
    let generator = lines.iter().position(|l| l.contains("name: \"gen\"")).expect("gen line");
    let mut swapped: Vec<&str> = lines.clone();
    swapped.swap(generator, generator + 1);
    f.write("pipeline.ron", &swapped.join("\n"));
    let text = f.error((64, 64));
    assert!(text.contains("pass `scale` reads `a` before anything wrote it this frame"), "{text}");
    assert!(text.contains("`gen` writes it, but later: move that pass before `scale`"), "{text}");
}

#[test]
fn output_of_unknown_texture_is_an_error() {
    let f = good_fixture();
    f.write("pipeline.ron", &two_pass(TEXTURES, UNIFORMS, "").replace("output: \"b\"", "output: \"c\""));
    let text = f.error((64, 64));
    assert!(text.contains("unknown texture `c`"), "{text}");
}

/// `text` with every open string, line comment and bracket closed: a half-written file as an editor with
/// auto-closing brackets would save it, so that most prefixes parse and reach the compiler.
fn auto_closed(text: &str) -> String {
    let (mut stack, mut in_string, mut escaped, mut in_comment) = (Vec::new(), false, false, false);
    let mut previous = '\0';
    for c in text.chars() {
        if in_comment {
            in_comment = c != '\n';
        } else if in_string {
            (escaped, in_string) = (c == '\\' && !escaped, escaped || c != '"');
        } else {
            match c {
                '"' => in_string = true,
                '/' if previous == '/' => in_comment = true,
                '(' => stack.push(')'),
                '[' => stack.push(']'),
                '{' => stack.push('}'),
                ')' | ']' | '}' => {
                    stack.pop();
                }
                _ => {}
            }
        }
        previous = c;
    }
    let mut closed = text.to_owned();
    if in_string {
        closed.push('"');
    }
    if in_comment {
        closed.push('\n');
    }
    closed.extend(stack.iter().rev());
    closed
}

/// Every prefix of a real pipeline file, as saved and with its brackets auto-closed, is some half-written file an
/// editor might save: none may panic. The fixture has the shaders, scene and meshes the file names, so prefixes get
/// past loading into the compiler (and the compiler's own checks), not only into the RON parser.
#[test]
fn truncated_pipeline_files_never_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let original = std::fs::read_to_string(root.join("pipelines/ssao_toon.ron")).expect("default pipeline");
    let f = Fixture::new();
    for dir in ["shaders", "assets/scenes"] {
        for entry in std::fs::read_dir(root.join(dir)).expect("read dir") {
            let path = entry.expect("entry").path();
            if path.is_file() {
                let text = std::fs::read_to_string(&path).expect("read file");
                f.write(&format!("{dir}/{}", path.file_name().expect("name").to_string_lossy()), &text);
            }
        }
    }
    let path = f.write("pipelines/pipeline.ron", &original);
    let compiled = |text: &str| {
        std::fs::write(&path, text).expect("write prefix");
        let outcome = std::panic::catch_unwind(|| {
            let pipeline = pipewright::load(&path).map_err(|e| e.to_string())?;
            pipeline.compile(&CompileOptions::new(32, 32)).map(|_| ()).map_err(|e| format!("compile: {e}"))
        });
        outcome.unwrap_or_else(|_| panic!("panicked on:\n{text}"))
    };
    compiled(&original).unwrap_or_else(|e| panic!("the whole file must compile in the fixture: {e}"));
    // `passes` and `output` are required and come last in the file, so no prefix of it has them: the same file with
    // them moved to the front (field order is free in RON) gives prefixes that load and reach the compiler.
    let passes = original.find("\n    passes: [").expect("a passes list") + 1;
    let end = original.rfind(')').expect("closing parenthesis");
    let open = original.find("\n(\n").expect("opening parenthesis") + 3;
    let reordered = format!("{}{}{}{}", &original[..open], &original[passes..end], &original[open..passes], ")\n");
    compiled(&reordered).unwrap_or_else(|e| panic!("the reordered file must compile: {e}\n{reordered}"));
    let step = (original.len() / 97).max(1);
    for end in (0..original.len()).step_by(step).filter(|end| original.is_char_boundary(*end)) {
        let _ = compiled(&original[..end]);
        let _ = compiled(&auto_closed(&original[..end]));
    }
    // Cut after each line of the reordered file and auto-closed: a file saved between two edits.
    let (mut tried, mut loaded, mut planned) = (0, 0, 0);
    let line_ends = reordered.match_indices('\n').map(|(i, _)| i + 1);
    for end in line_ends.filter(|end| *end > open) {
        tried += 1;
        match compiled(&auto_closed(&reordered[..end])) {
            Ok(()) => (loaded, planned) = (loaded + 1, planned + 1),
            Err(e) if e.starts_with("compile: ") => loaded += 1,
            Err(_) => {}
        }
    }
    println!(
        "{tried} files cut after a line of the passes list or later: {loaded} reached the compiler, {planned} planned"
    );
    assert!(loaded * 2 >= tried, "only {loaded} of {tried} cut files reached the compiler");
}

#[test]
fn retaining_an_unknown_texture_says_did_you_mean() {
    let f = good_fixture();
    let pipeline = pipewright::load(&f.path()).unwrap_or_else(|e| panic!("{e}"));
    let text = match pipeline.compile(&CompileOptions::new(64, 64).retaining(["bb"])) {
        Ok(_) => panic!("retaining a texture the file does not have must be an error"),
        Err(e) => e.to_string(),
    };
    println!("{text}");
    assert!(text.contains("error: unknown texture `bb`"), "{text}");
    assert!(text.contains("help: did you mean `b`?"), "{text}");
    assert!(text.contains("pipeline.ron:2:"), "points at the file's textures: {text}");
}

/// An OBJ error renders as a snippet of the OBJ file at its line and column (the file registered in the scene's
/// `Sources`), with the scene's `mesh` as the second label, not as plain text hung on the scene.
#[test]
fn an_obj_error_is_a_snippet_of_the_obj_line() {
    let fixture = Fixture::new();
    let obj = fixture.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\no Tri\nf 1 2 7\n");
    let scene = fixture.write(
        "scene.ron",
        &format!(
            "(\n    camera: (eye: (2.0, 2.0, 2.0), target: (0.0, 0.0, 0.0), fov_y_degrees: 45.0),\n    light: \
             (towards_light: (0.5, 1.0, 0.4)),\n    objects: [(mesh: Obj(path: \"{}\"))],\n)\n",
            obj.display()
        ),
    );
    pipewright::diag::set_color_mode(pipewright::diag::ColorMode::Never);
    let sources = pipewright::diag::Sources::new();
    let source = pipewright::spec::load_scene_file(&sources, &scene, None).unwrap_or_else(|e| panic!("{e}"));
    let needs = pipewright::mesh::AttributeNeeds { normals: false, uvs: false };
    let error = match pipewright::scene::build_scene(&source, needs, &sources) {
        Ok(_) => panic!("face index 7 of 3 vertices must not load"),
        Err(report) => report.render(),
    };
    println!("{error}");
    assert!(error.contains("error: face index 7 is past the 3 vertices"), "the OBJ's message: {error}");
    assert!(error.contains("bad.obj:6:7"), "the OBJ's file:line:col: {error}");
    assert!(error.contains("6 │ f 1 2 7"), "the OBJ line itself: {error}");
    assert!(error.contains("scene.ron:4:"), "the scene's mesh as the second label: {error}");
    assert!(error.contains("the mesh this scene loads"), "{error}");
}

const SAMPLING_SHADER: &str = "@group(0) @binding(0) var src: texture_2d<f32>;
@group(0) @binding(1) var linear_clamp: sampler;
@group(0) @binding(2) var nearest_clamp: sampler;
@fragment
fn main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return textureSample(src, linear_clamp, uv);
}
";

/// What wgpu refuses at pipeline creation (a filtering sampler used with a non-filterable texture), `check` refuses
/// first, on both sides; the same texture sampled with a nearest sampler (declared beside it) is fine.
#[test]
fn a_filtering_sampler_on_r32float_is_refused_on_both_sides() {
    let f = good_fixture();
    let textures = "        \"a\": (format: R32Float),\n        \"b\": (format: Rgba8Unorm),";
    f.write("pipeline.ron", &two_pass(textures, "", ""));
    f.write("scale.wgsl", SAMPLING_SHADER);
    let text = f.error((64, 64));
    assert!(
        text.contains("pass `scale` samples `a` (R32Float, not filterable) with the filtering sampler `linear_clamp`"),
        "{text}"
    );
    assert!(text.contains("pipeline.ron:3:23"), "the format in the file: {text}");
    assert!(text.contains("scale.wgsl:1:"), "the texture in the shader: {text}");
    f.write(
        "scale.wgsl",
        &SAMPLING_SHADER.replace("textureSample(src, linear_clamp", "textureSample(src, nearest_clamp"),
    );
    compile(&f.path(), (64, 64)).expect("a nearest sampler filters nothing");
}

/// A fullscreen pass draws the runner's triangle: a shader's own @vertex would be silently ignored, so it is refused.
#[test]
fn a_fullscreen_shader_with_its_own_vertex_stage_is_refused() {
    let f = good_fixture();
    let with_vertex = format!(
        "{GEN_SHADER}@vertex\nfn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {{\n    return \
         vec4<f32>(0.0);\n}}\n"
    );
    f.write("gen.wgsl", &with_vertex);
    let text = f.error((64, 64));
    assert!(text.contains("a Fullscreen pass runs the runner's vertex stage, not the shader's own"), "{text}");
    assert!(text.contains("gen.wgsl:6:1"), "the `fn vs`: {text}");
    assert!(text.contains("pipeline.ron:10:"), "the pass's shader: {text}");
    assert!(text.contains("@vertex `vs` would be ignored"), "{text}");
}

#[test]
fn a_pass_value_for_no_member_says_did_you_mean() {
    let f = good_fixture();
    f.write("pipeline.ron", &two_pass(TEXTURES, UNIFORMS, r#", set: {"gainn": F32(2.0)}"#));
    let text = f.error((64, 64));
    assert!(text.contains("error: unknown uniform member `gainn`"), "{text}");
    assert!(text.contains("pipeline.ron:11:"), "the key in `set`: {text}");
    assert!(text.contains("help: did you mean `gain`?"), "{text}");
}

#[test]
fn a_pass_value_of_the_wrong_type_names_both_sides() {
    let f = good_fixture();
    f.write("pipeline.ron", &two_pass(TEXTURES, UNIFORMS, r#", set: {"gain": Vec2((1.0, 0.0))}"#));
    let text = f.error((64, 64));
    assert!(text.contains("pass `scale` sets `gain` to a vec2<f32>, but the shader declares it f32"), "{text}");
    assert!(text.contains("pipeline.ron:11:") && text.contains("scale.wgsl:1:12"), "{text}");
}

#[test]
fn a_pass_cannot_set_a_built_in() {
    let f = good_fixture();
    f.write("pipeline.ron", &two_pass(TEXTURES, UNIFORMS, r#", set: {"time": F32(1.0)}"#));
    let text = f.error((64, 64));
    assert!(text.contains("pass `scale` sets `time`, a built-in the runner fills"), "{text}");
    assert!(text.contains("pipeline.ron:11:"), "{text}");
}
