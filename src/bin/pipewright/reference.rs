//! `pipewright reference`: ground-truth AO of a scene traced on the CPU.

use std::path::{Path, PathBuf};
use std::time::Instant;

use pipewright::Error;

use crate::common::{ReferenceArgs, check_output, parse_cull, parse_size, print_mesh_warnings, save_reference};

/// `pipewright reference`.
#[derive(clap::Args)]
pub struct ReferenceCommand {
    /// The scene file.
    pub scene: PathBuf,
    /// Where to write: `.bin` (the PWF32 float file), `.exr` (channels ao, coverage, depth, std_error) or `.npy`
    /// (H×W×4 float32 in the order ao, depth, coverage, std_error); the preview goes to the same path with `.png`.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "320x180", value_parser = parse_size)]
    pub size: (u32, u32),
    #[command(flatten)]
    pub ao: ReferenceArgs,
    /// Back-face culling of primary rays, as the scene pass does it: back or none.
    #[arg(long, default_value = "back", value_parser = parse_cull)]
    pub cull: pipewright::spec::Cull,
    /// Also print the tracing throughput: rays traced, the process CPU time and wall time the tracing took, and
    /// million rays per CPU-second (CPU time is what to compare on a shared machine).
    #[arg(long)]
    pub stats: bool,
}

impl ReferenceCommand {
    /// Traces and writes the reference and its preview.
    pub fn run(self) -> Result<(), Error> {
        let ReferenceCommand { scene, output, size, ao, cull, stats } = self;
        reference(&scene, &output, size, (ao.params(), stats), cull)
    }
}

fn reference(
    scene_path: &Path,
    out: &Path,
    size: (u32, u32),
    (params, stats): (pipewright::reference::AoParams, bool),
    cull: pipewright::spec::Cull,
) -> Result<(), Error> {
    let started = Instant::now();
    let max = pipewright::graph::compile::MAX_TEXTURE_SIDE;
    if size.0 > max || size.1 > max {
        return Err(Error::Usage(format!("--size {}x{}: each side must be at most {max}", size.0, size.1)));
    }
    let preview_path = out.with_extension("png");
    check_output(out, pipewright::fsio::write::REFERENCE_FILE, &[scene_path.to_path_buf()])?;
    check_output(&preview_path, pipewright::fsio::write::PNG, &[scene_path.to_path_buf()])?;
    let sources = pipewright::diag::Sources::new();
    let source = pipewright::spec::load_scene_file(&sources, scene_path, None)?;
    let needs = pipewright::mesh::AttributeNeeds { normals: false, uvs: false };
    let scene = pipewright::scene::build_scene(&source, needs, &sources)?;
    print_mesh_warnings(&scene.warnings);
    let mut inputs = sources.paths();
    inputs.extend(scene.mesh_files.iter().cloned());
    check_output(out, pipewright::fsio::write::REFERENCE_FILE, &inputs)?;
    check_output(&preview_path, pipewright::fsio::write::PNG, &inputs)?;
    let traced = pipewright::reference::reference_scene(&scene)?;
    let camera = pipewright::reference::reference_camera(&scene.camera, size, cull);
    eprintln!(
        "tracing {} triangles at {}×{}, {} spp, radius {}, seed {}",
        traced.triangle_count(),
        size.0,
        size.1,
        params.samples_per_pixel,
        params.radius,
        params.seed
    );
    let (cpu, wall) = (pipewright::process::process_cpu_time(), Instant::now());
    let image = pipewright::reference::trace_ao(&traced, &camera, &params, true);
    if stats {
        print_trace_stats(&image, &params, cpu, wall);
    }
    let preview = save_reference(&image, out)?;
    let covered = image.coverage.iter().filter(|c| **c).count().max(1);
    let mean_error: f64 = image.std_error.iter().map(|e| f64::from(*e)).sum::<f64>() / covered as f64;
    outln!(
        "wrote {} and {} in {:.1} s ({covered} geometry pixels, mean standard error {mean_error:.4})",
        out.display(),
        preview.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `reference --stats`: rays, CPU and wall time of the tracing alone (not the scene or BVH build), Mrays per
/// CPU-second.
fn print_trace_stats(
    image: &pipewright::reference::ReferenceImage,
    params: &pipewright::reference::AoParams,
    cpu_start: Option<std::time::Duration>,
    wall_start: Instant,
) {
    let wall = wall_start.elapsed().as_secs_f64();
    let rays = image.rays_traced(params);
    let cpu = cpu_start.zip(pipewright::process::process_cpu_time()).map(|(a, b)| (b - a).as_secs_f64());
    let rate = cpu.filter(|c| *c > 0.0).map_or("n/a".to_string(), |c| format!("{:.2}", rays as f64 / c / 1e6));
    let cpu = cpu.map_or("n/a".to_string(), |c| format!("{c:.3}"));
    outln!(
        "stats: {rays} rays, {cpu} CPU-s, {wall:.3} s wall, {} threads: {rate} Mrays per CPU-second",
        rayon::current_num_threads()
    );
}
