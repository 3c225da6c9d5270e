//! The examples of the documents are real: the complete example of `docs/pipeline-format.md` and every other pipeline
//! in README.md and docs/*.md pass `check` as written (saved as if in `pipelines/`, so `../` paths resolve there; no
//! error, no warning, the scene loads), scene blocks and fragments parse, GLSL and WGSL blocks validate; and the
//! format document's "Not supported (yet)" list still fails `check` with the messages it quotes.

mod support;

use pipewright::graph::CompileOptions;

/// The first ```ron block after the "## A complete example" heading.
fn example() -> String {
    let doc = std::fs::read_to_string(support::root().join("docs/pipeline-format.md")).expect("the format document");
    let section = &doc[doc.find("## A complete example").expect("the example's heading")..];
    let body = &section[section.find("```ron\n").expect("a ```ron block") + "```ron\n".len()..];
    body[..body.find("```").expect("the block's end")].to_owned()
}

#[test]
fn the_documented_example_passes_check() {
    let text = example();
    assert!(text.contains("Compute("), "the example shows a compute pass");
    let beside = support::pipelines_dir().join("example.ron");
    let copy = support::TempPipeline::new(&beside, "docs", &text);
    let pipeline = pipewright::load(&copy.path).unwrap_or_else(|e| panic!("the documented example: {e}"));
    let compiled = pipeline.compile(&CompileOptions::new(320, 180)).unwrap_or_else(|e| panic!("{e}"));
    let warnings: Vec<String> = compiled.warnings.iter().map(|w| w.message.clone()).collect();
    assert!(warnings.is_empty(), "the documented example has warnings: {warnings:?}");
    pipeline.load_scene(&compiled.plan).unwrap_or_else(|e| panic!("its scene: {e}"));
}

/// A fenced block of a document: where it starts, its language tag and its text.
struct Block {
    file: String,
    line: usize,
    lang: String,
    text: String,
}

/// Every fenced block of README.md and docs/*.md.
fn fenced_blocks() -> Vec<Block> {
    let root = support::root();
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<_> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    let mut blocks = Vec::new();
    for path in files {
        let text = std::fs::read_to_string(&path).expect("read a document");
        let name = path.strip_prefix(root).expect("under the root").display().to_string();
        let mut open: Option<Block> = None;
        for (index, line) in text.lines().enumerate() {
            match (&mut open, line.strip_prefix("```")) {
                (None, Some(lang)) => {
                    open = Some(Block {
                        file: name.clone(),
                        line: index + 1,
                        lang: lang.trim().into(),
                        text: String::new(),
                    })
                }
                (Some(_), Some(_)) => blocks.extend(open.take()),
                (Some(block), None) => {
                    block.text.push_str(line);
                    block.text.push('\n');
                }
                (None, None) => {}
            }
        }
        assert!(open.is_none(), "{name}: a fenced block is not closed");
    }
    blocks
}

/// The text without `//` comments (RON's line comments), trimmed.
fn without_comments(text: &str) -> String {
    text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n").trim().to_owned()
}

/// What a RON block of the documents is, and so how it is checked.
#[derive(Debug, PartialEq)]
enum RonBlock {
    /// A whole pipeline file: checked as if saved in `pipelines/`.
    Pipeline,
    /// A whole scene file: parsed as if saved in `assets/scenes/`.
    Scene,
    /// Fields out of a file (`textures: {..}, passes: [..]`): must parse as RON inside a struct.
    Fragment,
}

fn ron_kind(text: &str) -> RonBlock {
    let bare = without_comments(text);
    match bare.starts_with('(') {
        true if bare.contains("passes:") && bare.contains("output:") => RonBlock::Pipeline,
        true if bare.contains("objects:") => RonBlock::Scene,
        _ => RonBlock::Fragment,
    }
}

/// Checks one block; `Err` says why it fails.
fn check_block(block: &Block) -> Result<&'static str, String> {
    match block.lang.as_str() {
        "ron" => match ron_kind(&block.text) {
            RonBlock::Pipeline => {
                let beside = support::pipelines_dir().join(format!("docs-example-{}.ron", block.line));
                let copy = support::TempPipeline::new(&beside, "docs", &block.text);
                let pipeline = pipewright::load(&copy.path).map_err(|e| e.to_string())?;
                let compiled = pipeline.compile(&CompileOptions::new(320, 180)).map_err(|e| e.to_string())?;
                if let Some(warning) = compiled.warnings.first() {
                    return Err(format!("a warning: {}", warning.message));
                }
                pipeline.load_scene(&compiled.plan).map_err(|e| e.to_string())?;
                Ok("pipeline")
            }
            RonBlock::Scene => {
                // Parsed, not built: the meshes and images it names are the reader's.
                let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
                let path = dir.path().join("scene.ron");
                std::fs::write(&path, &block.text).map_err(|e| e.to_string())?;
                let sources = pipewright::diag::Sources::new();
                pipewright::spec::load_scene_file(&sources, &path, None).map_err(|e| e.to_string())?;
                Ok("scene")
            }
            RonBlock::Fragment => {
                ron::from_str::<ron::Value>(&format!("({})", block.text)).map_err(|e| e.to_string())?;
                Ok("fragment")
            }
        },
        "wgsl" => {
            let module = naga::front::wgsl::parse_str(&block.text).map_err(|e| e.emit_to_string(&block.text))?;
            validate(&module)?;
            Ok("wgsl")
        }
        "glsl" => {
            let options = naga::front::glsl::Options::from(naga::ShaderStage::Fragment);
            let module = naga::front::glsl::Frontend::default()
                .parse(&options, &block.text)
                .map_err(|e| e.emit_to_string(&block.text))?;
            validate(&module)?;
            Ok("glsl")
        }
        _ => Ok("not an example"),
    }
}

fn validate(module: &naga::Module) -> Result<(), String> {
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(module)
        .map(|_| ())
        .map_err(|e| format!("{e:?}"))
}

#[test]
fn every_pipeline_and_shader_example_in_the_readme_and_docs_is_checked() {
    let blocks = fenced_blocks();
    let mut failures = Vec::new();
    let mut counts = std::collections::BTreeMap::new();
    for block in &blocks {
        match check_block(block) {
            Ok(kind) => *counts.entry(kind).or_insert(0) += 1,
            Err(reason) => failures.push(format!("{}:{} (```{}): {reason}", block.file, block.line, block.lang)),
        }
    }
    assert!(failures.is_empty(), "examples that fail:\n{}", failures.join("\n\n"));
    // Not vacuous: the README's short example and the format's complete example are whole pipelines; the format
    // document has fragments, a scene and a GLSL shader.
    let readme =
        blocks.iter().filter(|b| b.file == "README.md" && b.lang == "ron" && ron_kind(&b.text) == RonBlock::Pipeline);
    assert_eq!(readme.count(), 1, "the README's short example is a whole pipeline");
    for (kind, at_least) in [("pipeline", 2), ("fragment", 2), ("scene", 1), ("glsl", 1)] {
        assert!(counts.get(kind).copied().unwrap_or(0) >= at_least, "{kind}: {counts:?}");
    }
}

#[test]
fn a_broken_example_is_caught() {
    // The checker itself fails where a reader's copy would: a pass naming a shader that does not exist.
    let text = without_comments(&example()).replace("../shaders/gbuffer.wgsl", "../shaders/gbuffer_missing.wgsl");
    let block = Block { file: "test".into(), line: 1, lang: "ron".into(), text };
    let error = check_block(&block).expect_err("a missing shader");
    assert!(error.contains("gbuffer_missing.wgsl"), "{error}");
    let fragment = Block { file: "test".into(), line: 1, lang: "ron".into(), text: "passes: [Compute(name: ]".into() };
    assert!(check_block(&fragment).is_err(), "a fragment that is not RON");
}

// ---------------------------------------------------------------------------------------------------------------
// "Not supported (yet)" in docs/pipeline-format.md: each row is written into a small pipeline here and must still
// fail `check` with the message the row quotes. A row without a case here, or a case without a row, fails.

const BASE_PIPELINE: &str = r#"(
    textures: { "c": (format: Rgba8Unorm) },
    passes: [ Fullscreen(name: "fill", shader: "fill.wgsl", writes: ["c"]) ],
    output: "c",
)
"#;

const FILL: &str = "@fragment\nfn main() -> @location(0) vec4<f32> { return vec4<f32>(1.0); }\n";

/// A case: the row's first cell, the edit to the base pipeline (`from` → `to`), and the shader it uses.
struct Unsupported {
    what: &'static str,
    from: &'static str,
    to: &'static str,
    shader: &'static str,
}

const UNSUPPORTED: &[Unsupported] = &[
    Unsupported {
        what: "Multisampling (MSAA)",
        from: "(format: Rgba8Unorm)",
        to: "(format: Rgba8Unorm, samples: 4)",
        shader: FILL,
    },
    Unsupported {
        what: "Cube-map arrays",
        from: "(format: Rgba8Unorm)",
        to: "(format: Rgba8Unorm, dimension: CubeArray(2))",
        shader: FILL,
    },
    Unsupported {
        what: "Stencil",
        from: r#""c": (format: Rgba8Unorm)"#,
        to: r#""c": (format: Rgba8Unorm), "ds": (format: Depth24PlusStencil8)"#,
        shader: FILL,
    },
    Unsupported {
        what: "Signed-integer and snorm formats",
        from: r#""c": (format: Rgba8Unorm)"#,
        to: r#""c": (format: Rgba8Unorm), "ids": (format: R32Sint)"#,
        shader: FILL,
    },
    Unsupported {
        what: "Block-compressed formats",
        from: r#""c": (format: Rgba8Unorm)"#,
        to: r#""c": (format: Rgba8Unorm), "t": (format: Bc7RgbaUnorm)"#,
        shader: FILL,
    },
    Unsupported {
        what: "Other blend modes (multiply, min, max, subtract)",
        from: r#"writes: ["c"])"#,
        to: r#"writes: ["c"], blend: Multiply)"#,
        shader: FILL,
    },
    Unsupported {
        what: "Indirect draws and dispatches",
        from: r#"Fullscreen(name: "fill", shader: "fill.wgsl", writes: ["c"])"#,
        to: r#"Compute(name: "fill", shader: "fill.wgsl", writes: ["c"], dispatch: Indirect("args"))"#,
        shader: FILL,
    },
    Unsupported {
        what: "Structs as storage-buffer elements",
        from: "    output:",
        to: "    buffers: { \"b\": (element: Struct, length: 4) },\n    output:",
        shader: FILL,
    },
    Unsupported {
        what: "Anisotropic filtering",
        from: "    output:",
        to: "    samplers: { \"aniso\": (filter: Linear, address: Repeat, anisotropy: 16) },\n    output:",
        shader: FILL,
    },
    Unsupported {
        what: "Push constants",
        from: "",
        to: "",
        shader: "struct K { gain: f32 }\nvar<push_constant> k: K;\n@fragment\nfn main() -> @location(0) vec4<f32> { return vec4<f32>(k.gain); }\n",
    },
    Unsupported {
        what: "Half floats in shaders",
        from: "",
        to: "",
        shader: "enable f16;\n@fragment\nfn main() -> @location(0) vec4<f32> { let h: f16 = 1.0h; return vec4<f32>(f32(h)); }\n",
    },
];

/// The rows of the "Not supported (yet)" table: first cell, and the message quoted in the last cell.
fn unsupported_rows() -> Vec<(String, String)> {
    let doc = std::fs::read_to_string(support::root().join("docs/pipeline-format.md")).expect("the format document");
    let section = &doc[doc.find("## Not supported (yet)").expect("the section")..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
    let mut rows = Vec::new();
    for line in section.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| looking for")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        let message = cells.last().expect("cells");
        let quoted = message.split("``").nth(1).unwrap_or_else(|| panic!("quote the message as `` text ``: {line}"));
        rows.push((cells[0].to_owned(), quoted.trim().to_owned()));
    }
    rows
}

#[test]
fn the_not_supported_list_is_true() {
    let rows = unsupported_rows();
    let row_names: Vec<&str> = rows.iter().map(|(what, _)| what.as_str()).collect();
    let case_names: Vec<&str> = UNSUPPORTED.iter().map(|c| c.what).collect();
    assert_eq!(row_names, case_names, "the document's rows and this test's cases, in order");
    let limits = pipewright::limits::DeviceLimits::webgpu_default();
    for (case, (_, message)) in UNSUPPORTED.iter().zip(&rows) {
        assert!(BASE_PIPELINE.contains(case.from), "{}: the edit applies", case.what);
        let project = support::Project::new(&[("fill.wgsl", case.shader)]);
        project.write("pipeline.ron", &BASE_PIPELINE.replacen(case.from, case.to, 1));
        let error = match pipewright::check::check_file(&project.path(), (64, 64), &limits) {
            Ok(_) => panic!("{}: `check` accepts it now; move it out of \"Not supported (yet)\"", case.what),
            Err(error) => error.to_string(),
        };
        assert!(error.contains(message.as_str()), "{}: the document says `{message}`, check says:\n{error}", case.what);
    }
}
