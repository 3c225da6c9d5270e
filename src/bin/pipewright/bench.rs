//! `pipewright bench`: speed against error over sweeps, with the report, CSV and plot.

use std::path::{Path, PathBuf};

use pipewright::Error;
use pipewright::gpu::Gpu;

use crate::common::{DEFAULT_REFERENCE_CACHE, ReferenceArgs, parse_size, save_reference, write_file};

/// `pipewright bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Pipeline files (variants as whole files). The first is the baseline (marked as the paper's) unless
    /// --baseline says otherwise.
    #[arg(required = true)]
    pub pipelines: Vec<PathBuf>,
    /// NAME=a,b,c: a uniform, PASS.repeat (0 disables the pass), `scale` (resolution) or `frames` (rendered before the AO is judged,
    /// for temporal pipelines); repeatable, crossed. STEM:NAME=a,b,c applies to the pipeline file with that stem
    /// only.
    #[arg(long = "sweep", value_name = "NAME=a,b,c")]
    pub sweeps: Vec<String>,
    /// Like --sweep, but not crossed: each value is tried alone on the file as written.
    #[arg(long = "vary", value_name = "NAME=a,b,c")]
    pub varies: Vec<String>,
    /// Output size at scale 1, WIDTHxHEIGHT.
    #[arg(long, default_value = "320x180", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Timed frames per point and round (median), after one warm-up frame.
    #[arg(long, default_value_t = 5)]
    pub frames: u32,
    /// Interleaved timing rounds (A B C ... A B C ...): each point reports the median and the spread of its round
    /// medians, and "N× cheaper" is claimed only where the spreads separate.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub rounds: u32,
    /// Judge every point on this scene file instead of the pipeline's own (repeat for a scene set, e.g.
    /// assets/scenes/default.ron assets/scenes/bench/*.ron); errors are pooled over the set and listed per
    /// scene; times are taken on the first.
    #[arg(long = "scene", value_name = "SCENE.ron")]
    pub scenes: Vec<PathBuf>,
    /// A scene set file (`train` and `validation` lists of scene files): every point is judged on both splits,
    /// apart, and the headline figures (summary, Pareto front, AO RMSE column) are the validation split's; the
    /// train split's stands beside them. Not with --scene.
    #[arg(long = "scenes", value_name = "SET.ron", conflicts_with = "scenes")]
    pub scene_set: Option<PathBuf>,
    /// Where traced references are kept across runs (keyed by scene content, size, spp, radius and seed).
    #[arg(long, default_value = DEFAULT_REFERENCE_CACHE)]
    pub reference_cache: PathBuf,
    /// The AO texture judged (its final version), or NAME@PASS.
    #[arg(long, default_value = "ao")]
    pub ao: String,
    /// Also judge this AO texture, e.g. the raw AO before the blur: `ao@ssao`.
    #[arg(long)]
    pub raw_ao: Option<String>,
    /// The configuration marked as the paper's (this file as written); default: the first pipeline.
    #[arg(long)]
    pub baseline: Option<PathBuf>,
    #[command(flatten)]
    pub reference: ReferenceArgs,
    /// Directory for the report, CSV, plot and reference images.
    #[arg(long, default_value = "target/bench")]
    pub out: PathBuf,
    /// Also write each point's error map per scene, unscaled, as OUT/error-maps/LABEL-SCENE-error.exr (channels
    /// ao, reference, error = ao − reference, std_error).
    #[arg(long)]
    pub error_maps: bool,
}

impl BenchArgs {
    /// Measures every point and writes the report.
    pub fn run(self) -> Result<(), Error> {
        let BenchArgs {
            pipelines,
            sweeps,
            varies,
            size,
            frames,
            rounds,
            scenes,
            scene_set,
            reference_cache,
            ao,
            raw_ao,
            baseline,
            reference,
            out,
            error_maps,
        } = self;
        let uncrossed = |text: &String| {
            pipewright::bench::sweep::parse_sweep(text)
                .map(|sweep| pipewright::bench::sweep::Sweep { crossed: false, ..sweep })
        };
        let parsed: Result<Vec<_>, _> = sweeps
            .iter()
            .map(|s| pipewright::bench::sweep::parse_sweep(s))
            .chain(varies.iter().map(uncrossed))
            .collect();
        let set = scene_set.map(|path| pipewright::spec::scene_set::load_scene_set(&path)).transpose();
        match (parsed, set) {
            (Err(e), _) => Err(Error::Sweep(e)),
            (_, Err(report)) => Err(Error::File(report)),
            (Ok(parsed), Ok(set)) => {
                let baseline = baseline.unwrap_or_else(|| pipelines[0].clone());
                let (scenes, validation) = match set {
                    Some(set) => (set.train, set.validation),
                    None => (scenes, Vec::new()),
                };
                let options = pipewright::bench::run::BenchOptions {
                    pipelines,
                    sweeps: parsed,
                    size,
                    frames,
                    rounds,
                    scenes,
                    validation,
                    ao,
                    raw_ao,
                    baseline,
                    spp: reference.spp,
                    radius: reference.radius,
                    seed: reference.seed,
                    progress: true,
                    reference_cache: Some(reference_cache),
                    error_maps,
                };
                bench(&options, &out)
            }
        }
    }
}

fn bench(options: &pipewright::bench::run::BenchOptions, out: &Path) -> Result<(), Error> {
    use pipewright::bench::report;
    let gpu = Gpu::new()?;
    let adapter = gpu.describe();
    eprintln!("adapter: {adapter}");
    let result = pipewright::bench::run::run(&gpu, options)?;
    for (name, image) in &result.references {
        save_reference(image, &out.join(format!("reference-{name}.bin")))?;
    }
    for judged in &result.error_maps {
        if let Some((_, reference)) = result.references.iter().find(|(name, _)| *name == judged.reference) {
            let label = format!("{}-{}", judged.label, judged.reference);
            pipewright::bench::error_map::save_error_map(&out.join("error-maps"), &label, &judged.ao, reference)?;
        }
    }
    if !result.error_maps.is_empty() {
        outln!("wrote {} error maps into {}", result.error_maps.len(), out.join("error-maps").display());
    }
    let csv = out.join("bench.csv");
    let plot = out.join("bench.svg");
    report::write_csv(&result.points, &csv)?;
    report::plot_svg(&result.points, &plot, "AO error against GPU time")?;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let text = report::bench_markdown(&result, options, &adapter, &args.join(" "));
    let table = out.join("bench.md");
    write_file(&table, text.as_bytes())?;
    outln!("{text}");
    outln!("wrote {}, {} and {}", table.display(), csv.display(), plot.display());
    Ok(())
}
