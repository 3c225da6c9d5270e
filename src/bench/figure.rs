//! The AO figure (`pipewright ao-figure`): each pipeline's AO texture side by side with the ray-traced reference of
//! the same pixels, and under each its error map `|ao − reference|` on a fixed scale, with the unfitted error of each.
//!
//! Top row: the AO of each pipeline (the final version of the texture named `ao`, as lighting reads it, shown as grey
//! clamped to [0, 1]), then the reference. Bottom row: the error map of each pipeline (0 black … [`ERROR_SCALE`] and
//! above white; sky pixels black, as the metrics leave them out), then the reference's own standard error on the same
//! scale (its noise floor).

use std::path::PathBuf;

use super::BenchError;
use super::metrics::{AoError, ao_error};
use crate::gpu::{Gpu, TextureData};
use crate::graph::CompileOptions;
use crate::output::Mapping;
use crate::output::montage::{Layout, Montage};
use crate::reference::{AoParams, ReferenceImage, reference_camera, reference_scene, trace_ao};
use crate::spec::{Cull, Format};
use crate::{Error, Renderer};

/// The absolute AO error shown as white in an error map (0 is black, linear between, clamped above).
pub const ERROR_SCALE: f32 = 0.5;

/// What to draw.
#[derive(Clone, Debug)]
pub struct FigureOptions {
    /// Pipeline files, one column each, in order.
    pub pipelines: Vec<PathBuf>,
    /// The scene every pipeline draws (in place of its own) and the reference traces.
    pub scene: PathBuf,
    /// Panel size, pixels.
    pub size: (u32, u32),
    /// The AO texture read from each pipeline (its final version).
    pub ao: String,
    /// Frames rendered before the AO is read (at least 1): a pipeline that accumulates over frames (a persistent
    /// history) shows its AO after this many; the others are the same on every frame.
    pub frames: u32,
    /// How the reference is traced.
    pub params: AoParams,
    /// Show a progress bar while tracing.
    pub progress: bool,
}

/// One pipeline's column.
pub struct FigureColumn {
    /// The pipeline file's stem.
    pub label: String,
    /// Its AO, one value a pixel, row-major.
    pub ao: Vec<f32>,
    /// Its unfitted error against the reference.
    pub error: AoError,
}

/// A finished figure: the columns and the reference they were judged against.
pub struct AoFigure {
    /// One per pipeline, in order.
    pub columns: Vec<FigureColumn>,
    /// The ray-traced reference of the same pixels.
    pub reference: ReferenceImage,
}

/// `|ao − reference| / ERROR_SCALE`, clamped to [0, 1], per pixel: the error map's grey level. 0 on sky pixels (the
/// reference's coverage) and NaN where the AO is not finite (drawn magenta).
pub fn error_map(ao: &[f32], reference: &ReferenceImage) -> Vec<f32> {
    ao.iter()
        .zip(&reference.ao)
        .zip(&reference.coverage)
        .map(|((&value, &truth), &covered)| match covered {
            false => 0.0,
            true if !value.is_finite() => f32::NAN,
            true => ((value - truth).abs() / ERROR_SCALE).min(1.0),
        })
        .collect()
}

/// Renders every pipeline of `options` on its scene, reads its AO, traces the reference once (with the first
/// pipeline's culling) and judges each AO against it.
pub fn ao_figure(gpu: &Gpu, options: &FigureOptions) -> Result<AoFigure, Error> {
    let (width, height) = options.size;
    let mut columns = Vec::new();
    let mut reference: Option<ReferenceImage> = None;
    for path in &options.pipelines {
        let mut pipeline = crate::load(path)?;
        pipeline.replace_scene(&options.scene)?;
        let plan = pipeline.compile(&CompileOptions::new(width, height).retaining([options.ao.clone()]))?.plan;
        let cull = plan.scene_cull().unwrap_or(Cull::Back);
        let mut renderer = Renderer::new(gpu, &pipeline, plan)?;
        renderer.render(gpu, options.frames.max(1), false)?;
        let label = path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned());
        let id = renderer.executor.plan().texture_by_name(&options.ao).ok_or_else(|| BenchError::At {
            label: label.clone(),
            source: Box::new(BenchError::NoTexture { name: options.ao.clone() }),
        })?;
        // An AO of another size (one that lighting upsamples itself) is shown and judged as lighting reads it.
        let data = renderer.executor.read(gpu, id)?.read_as_lighting(options.size);
        let reference = match &mut reference {
            Some(traced) => &*traced,
            None => {
                let scene = renderer
                    .executor
                    .scene()
                    .ok_or_else(|| BenchError::NoScene { label: label.clone(), to_judge: false })?;
                let camera = reference_camera(&scene.camera, options.size, cull);
                &*reference.insert(trace_ao(&reference_scene(scene)?, &camera, &options.params, options.progress))
            }
        };
        let ao: Vec<f32> = data.texels.iter().map(|t| t[0]).collect();
        let error = ao_error(&ao, reference)
            .map_err(|e| BenchError::At { label: label.clone(), source: Box::new(e.into()) })?;
        columns.push(FigureColumn { label, ao, error });
    }
    let reference = reference.ok_or(BenchError::NoPipeline)?;
    Ok(AoFigure { columns, reference })
}

impl AoFigure {
    /// The montage: AO panels then the reference on the top row, error maps then the reference's standard error
    /// on the bottom row.
    pub fn montage(&self) -> Result<Montage, Error> {
        let (width, height) = (self.reference.width, self.reference.height);
        let panel = |values: Vec<f32>| TextureData {
            width,
            height,
            format: Format::R32Float,
            texels: values.into_iter().map(|v| [v, v, v, 1.0]).collect(),
        };
        let count = self.columns.len() + 1;
        let mut montage = Montage::new(Layout::new(2 * count, (width, height), count as u32)?);
        for (i, column) in self.columns.iter().enumerate() {
            montage.place_mapped(i, &panel(column.ao.clone()), Mapping::Unit)?;
            montage.place_mapped(count + i, &panel(error_map(&column.ao, &self.reference)), Mapping::Unit)?;
        }
        montage.place_mapped(count - 1, &panel(self.reference.ao.clone()), Mapping::Unit)?;
        let noise: Vec<f32> = self.reference.std_error.iter().map(|e| (e / ERROR_SCALE).min(1.0)).collect();
        montage.place_mapped(2 * count - 1, &panel(noise), Mapping::Unit)?;
        Ok(montage)
    }

    /// Writes each column's error map, unscaled, as `dir/LABEL-error.exr` ([`super::error_map`]); returns the paths.
    pub fn save_error_maps(&self, dir: &std::path::Path) -> Result<Vec<PathBuf>, Error> {
        let mut paths = Vec::with_capacity(self.columns.len());
        for column in &self.columns {
            paths.push(super::error_map::save_error_map(dir, &column.label, &column.ao, &self.reference)?);
        }
        Ok(paths)
    }

    /// One line per column: label, unfitted RMSE, occluded RMSE, bias and skill; then the reference's mean standard
    /// error.
    pub fn summary(&self) -> Vec<String> {
        let mut lines: Vec<String> = self
            .columns
            .iter()
            .map(|c| {
                format!(
                    "{}: unfitted RMSE {:.4}, occluded RMSE {:.4}, bias {:+.4}, skill {:.3}",
                    c.label, c.error.rmse, c.error.rmse_occluded, c.error.bias, c.error.skill
                )
            })
            .collect();
        let covered: Vec<f64> = self
            .reference
            .std_error
            .iter()
            .zip(&self.reference.coverage)
            .filter(|(_, c)| **c)
            .map(|(e, _)| f64::from(*e))
            .collect();
        let mean = covered.iter().sum::<f64>() / covered.len().max(1) as f64;
        lines.push(format!("reference: mean standard error {mean:.4} over {} geometry pixels", covered.len()));
        lines
    }
}
