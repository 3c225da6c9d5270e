//! Mip levels (issue 13, item 2): a pass that runs once per level (`mip: Down`, `mip: Up`), a pass that writes one
//! level (`mip: At(n)`), the `level` and per-level `resolution` built-ins, reading back any level
//! (`--texture NAME#LEVEL`), plan memory over every level, image textures with their levels, and every refusal as a
//! rendered, located diagnostic. Each render is checked against a CPU reference computed here from the pattern the
//! first pass writes, not from the renderer's own output.

mod support;

use pipewright::graph::{CompileOptions, Plan, level_size};
use pipewright::texture_data::{TextureData, footprint};
use pipewright::{Renderer, load};

/// A scratch project: a pipeline file and its shaders in a temporary directory.
struct Fixture(support::Project);

impl std::ops::Deref for Fixture {
    type Target = support::Project;

    fn deref(&self) -> &support::Project {
        &self.0
    }
}

impl Fixture {
    fn new(pipeline: &str) -> Self {
        let fixture = Self(support::Project::new(&[]));
        for (name, text) in [
            ("pattern.wgsl", PATTERN),
            ("box_down.wgsl", BOX_DOWN),
            ("box_down_compute.wgsl", BOX_DOWN_COMPUTE),
            ("nearest_up.wgsl", NEAREST_UP),
            ("copy_level.wgsl", COPY_LEVEL),
        ] {
            fixture.write(name, text);
        }
        fixture.write("pipeline.ron", pipeline);
        fixture
    }

    /// Renders one frame at `size` and reads every level of `texture` back.
    fn levels(&self, size: (u32, u32), texture: &str) -> (Plan, Vec<TextureData>) {
        let gpu = support::gpu();
        let pipeline = load(&self.path()).expect("load");
        let options = CompileOptions::new(size.0, size.1).retaining([texture]);
        let compiled = pipeline.compile(&options).unwrap_or_else(|e| panic!("compile: {e}"));
        let plan = compiled.plan.clone();
        let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).expect("renderer");
        renderer.render(gpu, 1, false).expect("render");
        let id = plan.texture_by_name(texture).expect("texture");
        let levels = (0..plan.textures[id.0].mip_levels)
            .map(|level| renderer.executor.read_level(gpu, id, level).expect("read level"))
            .collect();
        (plan, levels)
    }
}

/// Level 0 of the pattern: red `x + 16 y` (exact in f32 and f16), green 1, blue 0, alpha 0.
const PATTERN: &str = "@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let xy = floor(p.xy);
    return vec4<f32>(xy.x + 16.0 * xy.y, 1.0, 0.0, 0.0);
}
";

/// One level down: the mean of the texels of the larger level this texel covers (the same footprint as
/// `texture_data::footprint`), with the level written in alpha. The destination size is the `resolution` built-in,
/// which differs per iteration.
const BOX_DOWN: &str = "struct Params { resolution: vec2<f32>, level: u32 }
@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var m: texture_2d<f32>;

fn span(x: u32, big: u32, small: u32) -> vec2<u32> {
    let start = x * big / small;
    let end = max(min(((x + 1u) * big + small - 1u) / small, big), start + 1u);
    return vec2<u32>(start, end);
}

@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let big = textureDimensions(m);
    let small = vec2<u32>(u.resolution);
    let xy = vec2<u32>(p.xy);
    let cols = span(xy.x, big.x, small.x);
    let rows = span(xy.y, big.y, small.y);
    var sum = vec3<f32>(0.0);
    var count = 0.0;
    for (var y = rows.x; y < rows.y; y++) {
        for (var x = cols.x; x < cols.y; x++) {
            sum += textureLoad(m, vec2<u32>(x, y), 0).rgb;
            count += 1.0;
        }
    }
    return vec4<f32>(sum / count, f32(u.level));
}
";

/// The same reduction as a compute pass writing a storage view of one level.
const BOX_DOWN_COMPUTE: &str = "struct Params { level: u32 }
@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var src: texture_storage_2d<rgba32float, read>;
@group(0) @binding(2) var m: texture_storage_2d<rgba32float, write>;

fn span(x: u32, big: u32, small: u32) -> vec2<u32> {
    let start = x * big / small;
    let end = max(min(((x + 1u) * big + small - 1u) / small, big), start + 1u);
    return vec2<u32>(start, end);
}

@compute @workgroup_size(4, 4, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let big = textureDimensions(src);
    let small = textureDimensions(m);
    if (id.x >= small.x || id.y >= small.y) {
        return;
    }
    let cols = span(id.x, big.x, small.x);
    let rows = span(id.y, big.y, small.y);
    var sum = vec3<f32>(0.0);
    var count = 0.0;
    for (var y = rows.x; y < rows.y; y++) {
        for (var x = cols.x; x < cols.y; x++) {
            sum += textureLoad(src, vec2<u32>(x, y)).rgb;
            count += 1.0;
        }
    }
    textureStore(m, id.xy, vec4<f32>(sum / count, f32(u.level)));
}
";

/// One level up, added onto what the level holds (`blend: Additive`, `load: Load`): the texel of the smaller level
/// at `floor(x · from / to)` (nearest; `to` is the per-level `resolution`), red only.
const NEAREST_UP: &str = "struct Params { resolution: vec2<f32> }
@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var m: texture_2d<f32>;

@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let big = textureDimensions(m);
    let small = vec2<u32>(u.resolution);
    let at = min(vec2<u32>(p.xy) * big / small, big - vec2<u32>(1u));
    return vec4<f32>(textureLoad(m, at, 0).r, 0.0, 0.0, 0.0);
}
";

/// Level `show` of `m`, read with `textureLoad` at that level through the view of every level.
const COPY_LEVEL: &str = "struct Params { show: u32 }
@group(0) @binding(0) var<uniform> u: Params;
@group(0) @binding(1) var m: texture_2d<f32>;

@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let size = max(textureDimensions(m) >> vec2<u32>(u.show), vec2<u32>(1u));
    let at = min(vec2<u32>(p.xy), size - vec2<u32>(1u));
    return textureLoad(m, at, u.show);
}
";

fn pipeline(format: &str, mips: &str, passes: &str, output: &str) -> String {
    format!(
        r#"(
    textures: {{
        "m": (format: {format}, mips: {mips}),
        "shown": (format: Rgba32Float, size: Absolute(4, 4)),
    }},
    uniforms: {{ "show": U32(value: 1, min: 0, max: 8) }},
    passes: [
        Fullscreen(name: "pattern", shader: "pattern.wgsl", writes: ["m"]),
{passes}
    ],
    output: "{output}",
)
"#
    )
}

const DOWN: &str =
    r#"        Fullscreen(name: "down", shader: "box_down.wgsl", reads: ["m"], writes: ["m"], mip: Down),"#;

/// Level 0 as the pattern writes it (see [`PATTERN`]).
fn pattern(size: (u32, u32)) -> Vec<[f32; 4]> {
    let mut texels = Vec::new();
    for y in 0..size.1 {
        for x in 0..size.0 {
            texels.push([x as f32 + 16.0 * y as f32, 1.0, 0.0, 0.0]);
        }
    }
    texels
}

/// The CPU box reduction of one level (every channel), with the level in alpha.
fn box_down(texels: &[[f32; 4]], from: (u32, u32), to: (u32, u32), level: u32) -> Vec<[f32; 4]> {
    let mut out = Vec::new();
    for y in 0..to.1 {
        for x in 0..to.0 {
            let mut sum = [0.0f64; 3];
            let mut count = 0.0;
            for row in footprint(y, from.1, to.1) {
                for column in footprint(x, from.0, to.0) {
                    let t = texels[(row * from.0 + column) as usize];
                    (0..3).for_each(|c| sum[c] += f64::from(t[c]));
                    count += 1.0;
                }
            }
            out.push([(sum[0] / count) as f32, (sum[1] / count) as f32, (sum[2] / count) as f32, level as f32]);
        }
    }
    out
}

/// The CPU chain of levels `Down` makes from the pattern at `size`.
fn down_chain(size: (u32, u32), levels: u32) -> Vec<Vec<[f32; 4]>> {
    let mut chain = vec![pattern(size)];
    for level in 1..levels {
        let from = level_size(size, level - 1);
        let reduced = box_down(&chain[level as usize - 1], from, level_size(size, level), level);
        chain.push(reduced);
    }
    chain
}

/// Largest relative difference of any channel, over every texel (sizes must match).
fn worst(actual: &TextureData, expected: &[[f32; 4]]) -> f32 {
    assert_eq!(actual.texels.len(), expected.len(), "texel count of a {}×{} level", actual.width, actual.height);
    let mut worst = 0.0f32;
    for (a, e) in actual.texels.iter().zip(expected) {
        for c in 0..4 {
            let difference = (a[c] - e[c]).abs() / e[c].abs().max(1.0);
            assert!(difference.is_finite(), "NaN or Inf in a level: {a:?} vs {e:?}");
            worst = worst.max(difference);
        }
    }
    worst
}

#[test]
fn a_down_chain_matches_the_cpu_box_reduction_at_every_level() {
    // 13×7: odd sides, so the footprints of three texels are exercised; `Full` is 4 levels (13×7, 6×3, 3×1, 1×1).
    let fixture = Fixture::new(&pipeline("Rgba32Float", "Full", DOWN, "m"));
    let (plan, levels) = fixture.levels((13, 7), "m");
    assert_eq!(levels.len(), 4, "a full chain of 13×7");
    let sizes: Vec<(u32, u32)> = levels.iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(sizes, [(13, 7), (6, 3), (3, 1), (1, 1)]);
    let down = plan.passes.iter().find(|p| p.name == "down").expect("down pass");
    assert_eq!(down.repeat, 3, "one iteration per level below the first");
    for (level, (actual, expected)) in levels.iter().zip(down_chain((13, 7), 4)).enumerate() {
        // f32 sums of at most nine exact integers against an f64 mean: a few ulps.
        let error = worst(actual, &expected);
        assert!(error < 1e-5, "level {level}: relative error {error}");
    }
}

#[test]
fn a_compute_down_chain_writes_each_level_through_a_storage_view() {
    let passes = r#"        Compute(name: "down", shader: "box_down_compute.wgsl", reads: ["m"], writes: ["m"], bind: {"src": "m"},
                mip: Down, dispatch: PerPixel("m")),"#;
    let fixture = Fixture::new(&pipeline("Rgba32Float", "Levels(3)", passes, "m"));
    let (plan, levels) = fixture.levels((21, 10), "m");
    let down = plan.passes.iter().find(|p| p.name == "down").expect("down pass");
    // Workgroups of 4×4 over each level written: 10×5 → 3×2, 5×2 → 2×1.
    match &down.kind {
        pipewright::graph::PlannedPassKind::Compute { groups, .. } => assert_eq!(groups, &[[3, 2, 1], [2, 1, 1]]),
        other => panic!("not a compute pass: {other:?}"),
    }
    for (level, (actual, expected)) in levels.iter().zip(down_chain((21, 10), 3)).enumerate() {
        let error = worst(actual, &expected);
        assert!(error < 1e-5, "level {level}: relative error {error}");
    }
}

#[test]
fn an_up_chain_adds_each_smaller_level_onto_the_next_larger() {
    let passes = format!(
        "{DOWN}\n{}",
        r#"        Fullscreen(name: "up", shader: "nearest_up.wgsl", reads: ["m"], writes: ["m"], mip: Up,
                   blend: Additive, load: Load),"#
    );
    let fixture = Fixture::new(&pipeline("Rgba16Float", "Full", &passes, "m"));
    let size = (16, 8);
    let (_, levels) = fixture.levels(size, "m");
    // CPU: the down chain, then from the second-smallest level up, red += red of the smaller level's texel at
    // floor(x / 2) (the smaller level is already updated).
    let mut chain = down_chain(size, 5);
    for level in (0..4).rev() {
        let (to, from) = (level_size(size, level), level_size(size, level + 1));
        for y in 0..to.1 {
            for x in 0..to.0 {
                let (sx, sy) = ((x * from.0 / to.0).min(from.0 - 1), (y * from.1 / to.1).min(from.1 - 1));
                let added = chain[level as usize + 1][(sy * from.0 + sx) as usize][0];
                chain[level as usize][(y * to.0 + x) as usize][0] += added;
            }
        }
    }
    for (level, (actual, expected)) in levels.iter().zip(&chain).enumerate() {
        // Rgba16Float: 11 significant bits, rounded at every level written: 2⁻¹⁰ relative, a few times over.
        let error = worst(actual, expected);
        assert!(error < 4e-3, "level {level}: relative error {error}");
    }
}

#[test]
fn one_level_is_written_with_at_and_any_level_is_read_later_and_read_back() {
    // `At(2)` writes the pattern into level 2 only (8×4 of a 32×16 texture); a later pass reads level `show` (2)
    // through the view of every level; `NAME#LEVEL` reads a level back.
    let passes = r#"        Fullscreen(name: "again", shader: "pattern.wgsl", writes: ["m"], mip: At(2)),
        Fullscreen(name: "copy", shader: "copy_level.wgsl", reads: ["m"], writes: ["shown"]),"#;
    let text = pipeline("Rgba32Float", "Full", passes, "shown").replace("value: 1,", "value: 2,");
    let fixture = Fixture::new(&text);
    let gpu = support::gpu();
    let level2 =
        support::render(gpu, &fixture.path(), (32, 16), &support::Job { texture: Some("m#2"), ..Default::default() })
            .expect("render m#2");
    assert_eq!((level2.width, level2.height), (8, 4), "level 2 of 32×16");
    assert_eq!(worst(&level2, &pattern((8, 4))), 0.0, "level 2 holds the pattern at its own size");
    let shown = support::render(gpu, &fixture.path(), (32, 16), &support::Job::default()).expect("render shown");
    assert_eq!(worst(&shown, &pattern((4, 4))[..16]), 0.0, "the copy reads level 2 of the full view");
    let level0 =
        support::render(gpu, &fixture.path(), (32, 16), &support::Job { texture: Some("m#0"), ..Default::default() })
            .expect("render m#0");
    assert_eq!(worst(&level0, &pattern((32, 16))), 0.0, "level 0 is untouched by `At(2)`");
}

#[test]
fn plan_memory_counts_every_level() {
    let fixture = Fixture::new(&pipeline("Rgba16Float", "Full", DOWN, "m"));
    let pipeline = load(&fixture.path()).expect("load");
    let plan = pipeline.compile(&CompileOptions::new(64, 64)).expect("compile").plan;
    let m = plan.texture_by_name("m").expect("m");
    assert_eq!(plan.textures[m.0].mip_levels, 7, "64×64 down to 1×1");
    // 8 bytes per texel over 64² + 32² + … + 1² = 5461 texels.
    let physical = plan.textures[m.0].physical[0];
    assert_eq!(plan.physical[physical.0].bytes(), 8 * 5461);
    assert!(plan.to_string().contains("7 mips"), "the printout says how many levels:\n{plan}");
}

#[test]
fn an_image_with_mips_uploads_its_box_filtered_levels() {
    // A 4×2 greyscale PNG: 0, 40, 80, 120 / 160, 200, 240, 255. Level 1 (2×1) is the mean of each 2×2 block.
    let fixture = Fixture::new(
        r#"(
    textures: {
        "photo": (format: Rgba32Float, init: Image(path: "photo.png"), mips: Full),
        "out": (format: Rgba32Float, size: Absolute(2, 1)),
    },
    uniforms: { "show": U32(value: 1, min: 0, max: 8) },
    passes: [ Fullscreen(name: "copy", shader: "copy_level.wgsl", reads: ["photo"], writes: ["out"], bind: {"m": "photo"}) ],
    output: "out",
)
"#,
    );
    let values = [0u8, 40, 80, 120, 160, 200, 240, 255];
    let image = image::GrayImage::from_raw(4, 2, values.to_vec()).expect("image");
    image.save(fixture.dir().join("photo.png")).expect("save png");
    let out = support::render(support::gpu(), &fixture.path(), (2, 1), &support::Job::default()).expect("render");
    let mean = |a: u8, b: u8, c: u8, d: u8| (f32::from(a) + f32::from(b) + f32::from(c) + f32::from(d)) / 4.0 / 255.0;
    let expected = [mean(0, 40, 160, 200), mean(80, 120, 240, 255)];
    for (texel, want) in out.texels.iter().zip(expected) {
        assert!((texel[0] - want).abs() < 1e-6, "level 1 red {} vs {want}", texel[0]);
    }
}

#[test]
fn the_shipped_depth_pyramid_holds_the_min_and_max_of_each_footprint() {
    // pipelines/hiz.ron at 75×41 (odd sides at most levels): level 0 is the view depth with the sky at `far`;
    // level l is the min of the mins and the max of the maxes of its footprint in level l − 1 (exact: no
    // arithmetic, so every texel must match bit for bit).
    let gpu = support::gpu();
    let path = support::pipelines_dir().join("hiz.ron");
    let pipeline = load(&path).expect("load hiz.ron");
    let options = CompileOptions::new(75, 41).retaining(["hiz", "view_depth"]);
    let compiled = pipeline.compile(&options).unwrap_or_else(|e| panic!("compile: {e}"));
    let plan = compiled.plan.clone();
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan).expect("renderer");
    renderer.render(gpu, 1, false).expect("render");
    let hiz = plan.texture_by_name("hiz").expect("hiz");
    let depth = renderer.executor.read(gpu, plan.texture_by_name("view_depth").expect("view_depth")).expect("depth");
    let far = renderer.executor.scene().expect("scene").camera.far;
    let levels: Vec<TextureData> = (0..plan.textures[hiz.0].mip_levels)
        .map(|level| renderer.executor.read_level(gpu, hiz, level).expect("level"))
        .collect();
    assert_eq!(levels.len(), 7, "75×41 down to 1×1");
    let sky = depth.texels.iter().filter(|t| t[0] <= 0.0).count();
    assert!(sky > 0 && sky < depth.texels.len(), "the default view shows both sky and geometry ({sky} sky px)");
    for (texel, d) in levels[0].texels.iter().zip(&depth.texels) {
        let z = if d[0] <= 0.0 { far } else { d[0] };
        assert_eq!((texel[0], texel[1]), (z, z), "level 0 is the view depth, sky at far");
    }
    for level in 1..levels.len() {
        let (big, small) = (&levels[level - 1], &levels[level]);
        for y in 0..small.height {
            for x in 0..small.width {
                let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
                for row in footprint(y, big.height, small.height) {
                    for column in footprint(x, big.width, small.width) {
                        let t = big.at(column, row);
                        (lo, hi) = (lo.min(t[0]), hi.max(t[1]));
                    }
                }
                let t = small.at(x, y);
                assert_eq!((t[0], t[1]), (lo, hi), "level {level} texel ({x}, {y})");
            }
        }
    }
    let top = levels[levels.len() - 1].at(0, 0);
    let finite: Vec<f32> = depth.texels.iter().map(|t| t[0]).filter(|d| *d > 0.0).collect();
    let nearest = finite.iter().copied().fold(f32::INFINITY, f32::min);
    assert_eq!((top[0], top[1]), (nearest, far), "the 1×1 level bounds the whole view: nearest surface, sky");
}

#[test]
fn a_gpu_error_during_a_frame_names_the_pass_and_its_shader() {
    // The compiler never binds the level a pass writes for reading; a plan edited by hand to do so makes wgpu reject
    // the frame (a texture level used as attachment and sampled at once), and the error must say which pass did it.
    let fixture = Fixture::new(&pipeline("Rgba16Float", "Full", DOWN, "m"));
    let gpu = support::gpu();
    let pipeline = load(&fixture.path()).expect("load");
    let mut plan = pipeline.compile(&CompileOptions::new(16, 8)).expect("compile").plan;
    let down = plan.passes.iter_mut().find(|p| p.name == "down").expect("down pass");
    down.targets[0].read_levels[0] = Some(down.targets[0].level);
    let mut renderer = Renderer::new(gpu, &pipeline, plan).expect("renderer");
    let error = renderer.render(gpu, 1, false).expect_err("a level both sampled and drawn into").to_string();
    assert!(error.contains("in pass `down` (shader "), "the pass is not named: {error}");
    assert!(error.contains("box_down.wgsl"), "the shader file is not named: {error}");
}

// ---------------------------------------------------------------------------------------------------------------
// Refusals, as rendered diagnostics

fn refusal(text: &str) -> String {
    let fixture = Fixture::new(text);
    support::compile_error(&fixture.path(), (32, 16))
}

fn assert_located(error: &str, message: &str, snippet: &str) {
    assert!(error.contains(message), "message `{message}` missing from:\n{error}");
    assert!(error.contains("pipeline.ron:"), "no file:line:column in:\n{error}");
    assert!(error.contains(snippet), "snippet `{snippet}` missing from:\n{error}");
}

#[test]
fn too_many_levels_are_refused_at_the_texture() {
    let error = refusal(&pipeline("Rgba16Float", "Levels(7)", DOWN, "m"));
    assert_located(&error, "texture `m`: 7 mip levels, but a 32×16 texture has 1..=6", "mips: Levels(7)");
}

#[test]
fn a_per_level_pass_over_one_level_is_refused() {
    let text = pipeline("Rgba16Float", "Levels(1)", DOWN, "m");
    let error = refusal(&text);
    assert_located(&error, "pass `down` runs once per level, but its targets have one level", "mip: Down");
}

#[test]
fn writing_a_level_past_the_last_is_refused() {
    let passes = r#"        Fullscreen(name: "again", shader: "pattern.wgsl", writes: ["m"], mip: At(6)),"#;
    let error = refusal(&pipeline("Rgba16Float", "Full", passes, "m"));
    assert_located(&error, "pass `again` writes level 6, but its targets have 6 level(s)", "mip: At(6)");
}

#[test]
fn reading_what_a_single_level_pass_writes_is_refused() {
    let passes =
        r#"        Fullscreen(name: "down", shader: "box_down.wgsl", reads: ["m"], writes: ["m"], mip: At(1)),"#;
    let error = refusal(&pipeline("Rgba16Float", "Full", passes, "m"));
    assert_located(&error, "pass `down` writes level 1 of `m` and also reads `m`", "mip: At(1)");
}

#[test]
fn a_per_level_pass_cannot_repeat() {
    let passes = DOWN.replace("mip: Down", "mip: Down, repeat: 2");
    let error = refusal(&pipeline("Rgba16Float", "Full", &passes, "m"));
    assert_located(&error, "pass `down` runs once per level; it cannot also `repeat`", "repeat: 2");
}

#[test]
fn reading_back_a_level_that_does_not_exist_is_refused() {
    let fixture = Fixture::new(&pipeline("Rgba16Float", "Levels(2)", DOWN, "m"));
    let pipeline = load(&fixture.path()).expect("load");
    let error = pipeline.compile(&CompileOptions::new(32, 16).showing("m#2")).expect_err("level 2 of 2").to_string();
    assert_located(&error, "`m` has 2 mip level(s); level 2 was asked for", "\"m\"");
}

#[test]
fn a_shader_over_the_binding_limits_is_refused_at_the_declaration() {
    // Nine uniform blocks (8 dynamic uniform buffers per layout by default) and a fifth bind group.
    let mut blocks = String::new();
    for i in 0..9 {
        blocks.push_str(&format!("struct B{i} {{ v: f32 }}\n@group(0) @binding({i}) var<uniform> b{i}: B{i};\n"));
    }
    let sum: Vec<String> = (0..9).map(|i| format!("b{i}.v")).collect();
    let shader = format!(
        "{blocks}@fragment\nfn main() -> @location(0) vec4<f32> {{ return vec4<f32>({}); }}\n",
        sum.join(" + ")
    );
    let text = pipeline("Rgba16Float", "Levels(1)", "", "m")
        .replace("\"pattern.wgsl\"", "\"blocks.wgsl\"")
        .replace("uniforms: { \"show\": U32(value: 1, min: 0, max: 8) },", "uniforms: { \"v\": F32(value: 1.0) },");
    let fixture = Fixture::new(&text);
    fixture.write("blocks.wgsl", &shader);
    let error = support::compile_error(&fixture.path(), (8, 8));
    assert!(error.contains("the shader of pass `pattern` binds 9 uniform blocks; at most 8 are allowed"), "{error}");
    assert!(error.contains("var<uniform> b8"), "not located at the ninth block:\n{error}");
    let grouped = "@group(4) @binding(0) var t: texture_2d<f32>;\n@fragment\nfn main() -> @location(0) vec4<f32> { return textureLoad(t, vec2<u32>(0u), 0); }\n";
    fixture.write("blocks.wgsl", grouped);
    let error = support::compile_error(&fixture.path(), (8, 8));
    assert!(error.contains("uses @group(4); groups 0..4 exist"), "{error}");
}

#[test]
fn a_persistent_texture_keeps_every_level_across_frames() {
    // `acc` reads level 1 of last frame's `h` (through the view of every level) and writes level 0 = that + 1; `down`
    // then copies level 0 into level 1. `acc` reads and writes `h`, so `h` ping-pongs and is copied back at the end of
    // each frame: only if level 1 is copied too does frame n read n − 1, so after three frames both levels hold 3.
    let acc = "@group(0) @binding(0) var h: texture_2d<f32>;
@fragment
fn main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(textureLoad(h, vec2<u32>(0u), 1).r + 1.0, 0.0, 0.0, 1.0);
}
";
    let text = r#"(
    textures: { "h": (format: Rgba32Float, size: Absolute(4, 4), persistent: true, mips: Levels(2)) },
    passes: [
        Fullscreen(name: "acc", shader: "acc.wgsl", reads: ["h"], writes: ["h"]),
        Fullscreen(name: "down", shader: "box_down.wgsl", reads: ["h"], writes: ["h"], bind: {"m": "h"}, mip: Down),
    ],
    output: "h",
)
"#;
    let fixture = Fixture::new(text);
    fixture.write("acc.wgsl", acc);
    let gpu = support::gpu();
    let pipeline = load(&fixture.path()).expect("load");
    let compiled = pipeline.compile(&CompileOptions::new(4, 4)).unwrap_or_else(|e| panic!("compile: {e}"));
    assert!(!compiled.plan.frame_end_copies.is_empty(), "h ends the frame in its second GPU texture");
    let mut renderer = Renderer::new(gpu, &pipeline, compiled.plan.clone()).expect("renderer");
    renderer.render(gpu, 3, false).expect("render");
    let h = compiled.plan.texture_by_name("h").expect("h");
    for level in 0..2 {
        let data = renderer.executor.read_level(gpu, h, level).expect("read");
        assert!(data.texels.iter().all(|t| t[0] == 3.0), "level {level} after 3 frames: {:?}", data.texels[0]);
    }
}
