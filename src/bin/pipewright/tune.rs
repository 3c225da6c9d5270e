//! `pipewright tune`: a coordinate search over a file's declared ranges under a time budget.

use std::path::PathBuf;

use pipewright::Error;
use pipewright::gpu::Gpu;

use crate::common::{DEFAULT_REFERENCE_CACHE, DEFAULT_SCENE_SET, ReferenceArgs, parse_budget, parse_size};

/// `pipewright tune`.
#[derive(clap::Args)]
pub struct TuneArgs {
    /// The pipeline file.
    pipeline: PathBuf,
    /// The scene set file: the search fits on its `train` split; the chosen point is judged on `validation`.
    #[arg(long, value_name = "SET.ron", default_value = DEFAULT_SCENE_SET)]
    scenes: PathBuf,
    /// Output size, WIDTHxHEIGHT.
    #[arg(long, default_value = "320x180", value_parser = parse_size)]
    size: (u32, u32),
    /// The most the AO passes may take, milliseconds (median over the timing rounds); default: no bound.
    #[arg(long, value_parser = parse_budget)]
    budget_ms: Option<f64>,
    /// The most points evaluated, the file as written included.
    #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u32).range(1..=10000))]
    evaluations: u32,
    /// Timed frames per round and evaluation, after one warm-up frame.
    #[arg(long, default_value_t = 3)]
    frames: u32,
    /// Timing rounds per evaluation (the AO passes' time is the median over them).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    rounds: u32,
    /// The AO texture judged (its final version), or NAME@PASS.
    #[arg(long, default_value = "ao")]
    ao: String,
    #[command(flatten)]
    reference: ReferenceArgs,
    /// Where traced references are kept across runs (keyed by scene content, size, spp, radius and seed).
    #[arg(long, default_value = DEFAULT_REFERENCE_CACHE)]
    reference_cache: PathBuf,
}

/// What `tune` prints while it searches: the dimensions, then each evaluation above a progress bar (on stderr).
struct TuneProgress {
    bar: Option<indicatif::ProgressBar>,
}

impl pipewright::bench::tune::Observer for TuneProgress {
    fn searching(&mut self, dims: &[pipewright::bench::tune::space::Dim], evaluations: usize) {
        outln!("searching {} dimension{} for at most {evaluations} evaluations:", dims.len(), plural(dims.len()));
        for dim in dims {
            outln!("  {}", dim.describe());
        }
        let bar = indicatif::ProgressBar::new(evaluations as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("tune {bar:40} {pos}/{len} evaluations, eta {eta}") {
            bar.set_style(style);
        }
        self.bar = Some(bar);
    }

    fn evaluated(&mut self, evaluation: &pipewright::bench::tune::Evaluation) {
        match &self.bar {
            Some(bar) => {
                bar.suspend(|| outln!("{}", evaluation.line()));
                bar.inc(1);
            }
            None => outln!("{}", evaluation.line()),
        }
    }

    fn judging(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        eprintln!("judging the file and the chosen point on the validation split");
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

impl TuneArgs {
    /// Searches, prints the path and the judgement, writes the tuned file.
    pub fn run(self) -> Result<(), Error> {
        tune(&self)
    }
}

fn tune(args: &TuneArgs) -> Result<(), Error> {
    let set = pipewright::spec::scene_set::load_scene_set(&args.scenes)?;
    let options = pipewright::bench::tune::TuneOptions {
        pipeline: args.pipeline.clone(),
        train: set.train,
        validation: set.validation,
        size: args.size,
        budget_ms: args.budget_ms,
        evaluations: args.evaluations as usize,
        frames: args.frames,
        rounds: args.rounds,
        ao: args.ao.clone(),
        spp: args.reference.spp,
        radius: args.reference.radius,
        seed: args.reference.seed,
        reference_cache: Some(args.reference_cache.clone()),
        progress: true,
    };
    let gpu = Gpu::new()?;
    eprintln!("adapter: {}", gpu.describe());
    let mut progress = TuneProgress { bar: None };
    let tuned = pipewright::bench::tune::tune(&gpu, &options, &mut progress)?;
    if let Some(bar) = progress.bar.take() {
        bar.finish_and_clear();
    }
    for note in &tuned.notes {
        outln!("note: {note}");
    }
    for line in tuned.summary() {
        outln!("{line}");
    }
    Ok(())
}
