//! The runner allocates, uploads and runs only what the output depends on, and the steady state creates nothing:
//! checked against wgpu-hal's own object and memory counters (wgpu's `counters` feature), not only our records.

mod support;

use std::path::{Path, PathBuf};

use pipewright::bench::profile::{ProfileOptions, frame_dependent_blocks, profile};
use pipewright::gpu::{DeviceCounters, Gpu};
use pipewright::graph::CompileOptions;
use pipewright::spec::UniformSpec;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

use support::exclusive;

fn settled(gpu: &Gpu) -> DeviceCounters {
    // wgpu frees dropped resources at the next submission it sees complete: submit nothing, then wait.
    gpu.settle();
    gpu.counters()
}

fn objects(c: &DeviceCounters) -> [isize; 6] {
    [c.textures, c.buffers, c.bind_groups, c.render_pipelines, c.compute_pipelines, c.shader_modules]
}

/// Every pipeline file: after a warm-up frame, five more frames create and destroy no texture, buffer, bind group,
/// render or compute pipeline or shader module, allocate no device memory, and write no uniform buffer whose bytes did not change. A
/// changed uniform is written once, on the next frame only.
#[test]
fn the_steady_state_creates_nothing_and_rewrites_only_changed_uniforms() {
    let _serial = exclusive();
    let gpu = support::gpu();
    let mut unchecked = Vec::new();
    for path in support::pipeline_files() {
        let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let plan = pipeline.compile(&CompileOptions::new(96, 54)).unwrap_or_else(|e| panic!("{e}")).plan;
        let per_frame = frame_dependent_blocks(&plan);
        let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
        renderer.render(gpu, 1, true).unwrap_or_else(|e| panic!("{e}"));
        let (before, stats_before) = (settled(gpu), renderer.executor.stats());
        renderer.render(gpu, 5, true).unwrap_or_else(|e| panic!("{e}"));
        let (after, stats_after) = (settled(gpu), renderer.executor.stats());
        let name = path.display();
        assert_eq!(objects(&before), objects(&after), "{name}: GPU objects changed in the steady state");
        assert_eq!(before.texture_memory, after.texture_memory, "{name}: texture memory changed");
        assert_eq!(before.buffer_memory, after.buffer_memory, "{name}: buffer memory changed");
        assert_eq!(stats_after.frames - stats_before.frames, 5);
        assert_eq!(
            stats_after.uniform_writes - stats_before.uniform_writes,
            5 * per_frame,
            "{name}: uniform writes in 5 static frames ({per_frame} block(s) read the `frame` built-in)"
        );

        // One changed value: one write on the next frame, none after. The first used f32 or u32 uniform is nudged;
        // a file without one cannot be checked here, is listed, and fails the test below.
        let nudge = |spec: &UniformSpec| match *spec {
            UniformSpec::F32 { value, min, max, step } => {
                let nudged = if max.is_some_and(|m| value + 1e-3 > m) { value - 1e-3 } else { value + 1e-3 };
                Some(UniformSpec::F32 { value: nudged, min, max, step })
            }
            UniformSpec::U32 { value, min, max } => {
                let nudged = if max.is_some_and(|m| value >= m) { value - 1 } else { value + 1 };
                Some(UniformSpec::U32 { value: nudged, min, max })
            }
            _ => None,
        };
        let plan = renderer.executor.plan();
        let found = plan.uniforms.iter().filter(|u| u.used).find_map(|u| Some((u.clone(), nudge(&u.spec)?)));
        let Some((uniform, changed)) = found else {
            unchecked.push(name.to_string());
            continue;
        };
        assert!(renderer.executor.set_uniform(&uniform.name, changed));
        let before = renderer.executor.stats();
        renderer.render(gpu, 3, false).unwrap_or_else(|e| panic!("{e}"));
        let written = renderer.executor.stats().uniform_writes - before.uniform_writes;
        let readers = renderer
            .executor
            .plan()
            .passes
            .iter()
            .flat_map(|p| &p.uniforms)
            .filter(|b| {
                b.fields.iter().any(|f| {
                    matches!(f.source, pipewright::graph::FieldSource::Uniform(id)
                        if renderer.executor.plan().uniforms[id.0].name == uniform.name)
                })
            })
            .count() as u64;
        assert!(readers >= 1, "{name}: `{}` is used but no block reads it", uniform.name);
        assert_eq!(written, readers + 3 * per_frame, "{name}: writes after changing `{}`", uniform.name);
    }
    assert!(unchecked.is_empty(), "no used f32/u32 uniform to change, the changed-value check skipped: {unchecked:?}");
}

/// What the driver allocated for textures covers the plan's bytes with little padding: the plan's memory figure is
/// what the device really holds (on lavapipe; a discrete GPU pads more).
#[test]
fn the_plan_memory_is_what_the_driver_allocates() {
    let _serial = exclusive();
    let gpu = support::gpu();
    let options = ProfileOptions { size: (320, 180), frames: 1, rounds: 1, long_frames: 0 };
    let rows = profile(gpu, &[root().join("pipelines/ssao_toon.ron")], &options).unwrap_or_else(|e| panic!("{e}"));
    let row = &rows[0];
    let planned = row.bytes_planned as i64;
    assert!(row.device_texture_bytes >= planned, "driver {} < plan {planned}", row.device_texture_bytes);
    // Measured on lavapipe: 1.0× plus row alignment; 10% leaves room for another driver version's alignment.
    assert!(
        row.device_texture_bytes <= planned + planned / 10,
        "driver {} vs plan {planned}",
        row.device_texture_bytes
    );
    assert_eq!(row.resources.texture_bytes, row.bytes_planned);
    assert_eq!(row.steady_object_change, 0);
}

/// The paper's `repeat: 10` blur: two GPU textures for the AO however large the repeat, and the per-version
/// baseline (what no reuse would cost) grows with the repeat while the plan does not.
#[test]
fn a_repeated_pass_costs_two_textures_however_large_the_repeat() {
    let _serial = exclusive();
    let dir = tempfile::tempdir().expect("temp dir");
    let mut bytes = Vec::new();
    for repeat in [2u32, 10, 100] {
        let mut pipeline = pipewright::load(&root().join("pipelines/ssao_toon.ron")).unwrap_or_else(|e| panic!("{e}"));
        let spec = &mut pipeline.loaded.doc.value;
        spec.passes.iter_mut().filter(|p| p.common.name == "blur").for_each(|p| p.common.repeat = repeat);
        let plan = pipeline.compile(&CompileOptions::new(64, 36)).unwrap_or_else(|e| panic!("{e}")).plan;
        let ao = plan.texture_by_name("ao").expect("ao");
        assert_eq!(plan.textures[ao.0].physical.len(), 2, "repeat {repeat}");
        bytes.push((plan.total_bytes(), plan.per_version_bytes()));
    }
    assert!(bytes.windows(2).all(|w| w[0].0 == w[1].0), "plan bytes depend on the repeat: {bytes:?}");
    assert!(bytes.windows(2).all(|w| w[0].1 < w[1].1), "the no-reuse baseline must grow: {bytes:?}");
    drop(dir);
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

/// Vertex data: a scene shader that reads only positions causes position buffers only (no normals, no UVs are
/// computed or uploaded), and three objects sharing one primitive upload it once.
#[test]
fn only_the_attributes_the_scene_shader_reads_are_uploaded_once_per_mesh() {
    let _serial = exclusive();
    let gpu = support::gpu();
    let dir = tempfile::tempdir().expect("temp dir");
    write(
        dir.path(),
        "scene.ron",
        r#"(
    camera: (eye: (0.0, 2.0, 6.0), target: (0.0, 0.0, 0.0)),
    objects: [
        (mesh: Sphere(radius: 0.5), transform: (translation: (-1.5, 0.0, 0.0))),
        (mesh: Sphere(radius: 0.5)),
        (mesh: Sphere(radius: 0.5), transform: (translation: (1.5, 0.0, 0.0))),
    ],
)"#,
    );
    let positions_only = "struct Camera { view_proj: mat4x4<f32>, model: mat4x4<f32> }
@group(0) @binding(0) var<uniform> camera: Camera;
@vertex fn vs(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return camera.view_proj * camera.model * vec4<f32>(position, 1.0);
}
@fragment fn fs() -> @location(0) vec4<f32> { return vec4<f32>(1.0); }
";
    // The same, reading normals too (it shades with them).
    let with_normals = "struct Camera { view_proj: mat4x4<f32>, model: mat4x4<f32> }
@group(0) @binding(0) var<uniform> camera: Camera;
struct Out { @builtin(position) position: vec4<f32>, @location(0) normal: vec3<f32> }
@vertex fn vs(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> Out {
    return Out(camera.view_proj * camera.model * vec4<f32>(position, 1.0), normal);
}
@fragment fn fs(in: Out) -> @location(0) vec4<f32> { return vec4<f32>(abs(in.normal), 1.0); }
";
    // (buffers the driver layer gained, our records, vertices) for one shader.
    let build = |name: &str, shader: &str| {
        write(dir.path(), &format!("{name}.wgsl"), shader);
        let pipeline_path = write(
            dir.path(),
            &format!("{name}.ron"),
            &format!(
                r#"(
    scene: File("scene.ron"),
    textures: {{ "color": (format: Rgba8Unorm), "depth": (format: Depth32Float) }},
    passes: [ Scene(name: "draw", shader: "{name}.wgsl", writes: ["color"], depth: "depth") ],
    output: "color",
)"#
            ),
        );
        let pipeline = pipewright::load(&pipeline_path).unwrap_or_else(|e| panic!("{e}"));
        let plan = pipeline.compile(&CompileOptions::new(64, 36)).unwrap_or_else(|e| panic!("{e}")).plan;
        let scene = pipeline.load_scene(&plan).unwrap_or_else(|e| panic!("{e}")).expect("a scene");
        assert_eq!(scene.meshes.len(), 1, "three objects, one primitive: one mesh");
        assert!(scene.meshes[0].uvs.is_none(), "UVs were loaded though no shader reads them");
        let before = settled(gpu);
        let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
        // One frame retires wgpu's staging buffers for the initial uploads, so only what the executor keeps counts.
        renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
        let gained = settled(gpu).buffers - before.buffers;
        let vertices = renderer.executor.scene().expect("scene").meshes[0].positions.len() as u64;
        (gained, renderer.executor.resources(), vertices, scene.meshes[0].normals.is_empty())
    };
    let (flat_buffers, flat, vertices, flat_has_no_normals) = build("flat", positions_only);
    assert!(flat_has_no_normals, "normals were computed though no shader reads them");
    assert_eq!((flat.vertex_buffers, flat.index_buffers), (1, 1), "{flat:?}");
    assert_eq!(flat.vertex_bytes, vertices * 12, "positions only");
    let (shaded_buffers, shaded, _, shaded_has_no_normals) = build("shaded", with_normals);
    assert!(!shaded_has_no_normals);
    assert_eq!((shaded.vertex_buffers, shaded.vertex_bytes), (2, vertices * 24), "{shaded:?}");
    // The driver layer agrees: vertex + index + uniform + the timing ring's two buffers per slot, and reading normals
    // costs exactly one more.
    let timestamp_buffers = 2 * pipewright::gpu::RING_SLOTS as isize * isize::from(gpu.timestamps);
    assert_eq!(flat_buffers, 3 + timestamp_buffers, "driver buffers for the flat shader");
    assert_eq!(shaded_buffers - flat_buffers, 1, "driver buffers: flat {flat_buffers}, shaded {shaded_buffers}");
}

/// A disabled pass costs nothing: no pipeline, no bind group, no texture of its own.
#[test]
fn a_disabled_pass_builds_nothing() {
    let _serial = exclusive();
    let gpu = support::gpu();
    let path = root().join("pipelines/ssao_toon.ron");
    let build = |disable: bool| {
        let mut pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
        if disable {
            let spec = &mut pipeline.loaded.doc.value;
            spec.passes.iter_mut().filter(|p| p.common.name == "blur").for_each(|p| p.common.enabled = false);
        }
        let plan = pipeline.compile(&CompileOptions::new(64, 36)).unwrap_or_else(|e| panic!("{e}")).plan;
        let renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
        renderer.executor.resources()
    };
    let (all, without_blur) = (build(false), build(true));
    assert_eq!(without_blur.pipelines, all.pipelines - 1);
    assert_eq!(without_blur.bind_groups, all.bind_groups - 2, "the blur's two ping-pong bind groups are gone");
    assert!(without_blur.texture_bytes < all.texture_bytes, "the AO's ping-pong partner is gone");
}

/// Executor builds share compiled pipelines (`gpu::pipeline_cache`): a second build of an unchanged plan compiles no
/// render pipeline, and one after an edit of one shader compiles exactly that pass's. Counted by wgpu-hal while both
/// executors are alive (a shared pipeline counts once), and the cached build's output is bit-identical to a build
/// from a cold cache.
#[test]
fn a_rebuild_compiles_only_the_pipelines_whose_description_changed() {
    let _serial = exclusive();
    let gpu = support::gpu();
    let dir = tempfile::tempdir().expect("temp dir");
    let project = dir.path();
    for sub in ["pipelines", "shaders", "assets"] {
        copy_dir(&root().join(sub), &project.join(sub));
    }
    let path = project.join("pipelines/ssao_toon.ron");
    let build = || {
        let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let plan = pipeline.compile(&CompileOptions::new(64, 36)).unwrap_or_else(|e| panic!("{e}")).plan;
        let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
        renderer.render(gpu, 1, false).unwrap_or_else(|e| panic!("{e}"));
        renderer
    };
    let pipelines = || settled(gpu).render_pipelines;
    gpu.clear_pipeline_cache();
    let cold = build();
    let cold_image = cold.read_output(gpu).expect("read").texels;
    let after_cold = pipelines();
    let warm = build();
    assert_eq!(pipelines(), after_cold, "an unchanged plan compiled pipelines again");
    assert_eq!(warm.read_output(gpu).expect("read").texels, cold_image, "the cached build renders differently");

    let lighting = project.join("shaders/toon_lighting.wgsl");
    let text = std::fs::read_to_string(&lighting).expect("read");
    let edited =
        text.replace("return vec4<f32>(s.albedo * i * u.light_color, 1.0);", "return vec4<f32>(i, i, i, 1.0);");
    assert_ne!(edited, text, "the edit applies");
    std::fs::write(&lighting, edited).expect("write");
    let after_edit = build();
    assert_eq!(pipelines(), after_cold + 1, "an edit of one shader compiles that pass's pipeline only");
    let edited_image = after_edit.read_output(gpu).expect("read").texels;
    assert_ne!(edited_image, cold_image, "the edit shows");
    drop((warm, after_edit));
    gpu.clear_pipeline_cache();
    let cold_edited = build();
    assert_eq!(cold_edited.read_output(gpu).expect("read").texels, edited_image, "cached and cold builds differ");
    drop(cold);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for entry in std::fs::read_dir(from).expect("read dir") {
        let entry = entry.expect("entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("type").is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).expect("copy");
        }
    }
}

/// A reload that keeps the scene draws from the running executor's mesh buffers (`Executor::with_meshes`): the
/// second executor allocates every buffer the first did except the meshes' vertex and index buffers (counted by
/// wgpu-hal while both are alive), and renders the same image.
#[test]
fn an_executor_of_the_same_scene_shares_the_mesh_buffers() {
    let _serial = exclusive();
    let gpu = support::gpu();
    let path = root().join("pipelines/ssao_toon.ron");
    let pipeline = pipewright::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let plan = || pipeline.compile(&CompileOptions::new(64, 36)).unwrap_or_else(|e| panic!("{e}")).plan;
    let first_plan = plan();
    let scene = pipeline.load_scene(&first_plan).unwrap_or_else(|e| panic!("{e}")).expect("a scene");
    let mesh_buffers = scene.meshes.len() * (first_plan.attributes.len() + 1);
    assert!(mesh_buffers > 0, "the scene has meshes");
    let buffers = || settled(gpu).buffers;
    let before = buffers();
    let mut first = pipewright::gpu::Executor::new(gpu, first_plan, Some(scene.clone())).expect("build");
    let after_first = buffers();
    let shared = first.mesh_buffers();
    assert!(shared.is_some(), "a scene plan hands its meshes on");
    let mut second = pipewright::gpu::Executor::with_meshes(gpu, plan(), Some(scene), shared).expect("build");
    let after_second = buffers();
    assert_eq!(
        (after_first - before) - (after_second - after_first),
        mesh_buffers as isize,
        "the second executor made its own mesh buffers"
    );
    let image = |e: &mut pipewright::gpu::Executor| {
        e.render_frame(gpu, pipewright::gpu::TimingMode::Off).expect("frame");
        e.read_output(gpu).expect("read").texels
    };
    assert_eq!(image(&mut first), image(&mut second), "shared meshes render differently");
}

/// A compute pass is built once, into one compute pipeline (wgpu-hal's counter, not the executor's records), and
/// its frames create nothing: the steady-state test above then covers it through `pipelines/compute_blur.ron`.
#[test]
fn a_compute_pass_is_one_compute_pipeline_built_once() {
    let _serial = exclusive();
    let gpu = support::gpu();
    let pipeline = pipewright::load(&root().join("pipelines/compute_blur.ron")).unwrap_or_else(|e| panic!("{e}"));
    let plan = pipeline.compile(&CompileOptions::new(96, 54)).unwrap_or_else(|e| panic!("{e}")).plan;
    let compute_passes =
        plan.passes.iter().filter(|p| matches!(p.kind, pipewright::graph::PlannedPassKind::Compute { .. })).count();
    assert_eq!(compute_passes, 1, "compute_blur.ron has one compute pass");
    // From a cold pipeline cache: another test may have built this pipeline already.
    gpu.clear_pipeline_cache();
    let before = settled(gpu);
    let mut renderer = pipewright::Renderer::new(gpu, &pipeline, plan).unwrap_or_else(|e| panic!("{e}"));
    renderer.render(gpu, 1, true).unwrap_or_else(|e| panic!("{e}"));
    let built = settled(gpu);
    assert_eq!(built.compute_pipelines - before.compute_pipelines, 1, "one compute pipeline for the compute pass");
    renderer.render(gpu, 5, true).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(objects(&settled(gpu)), objects(&built), "frames of a compute pass create no GPU object");
}
