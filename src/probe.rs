//! Pixel history: for one pixel of the output, the value of every texture after every pass that wrote it, read
//! from one frame (`render --probe X,Y`, and the live panel's pixel inspector). Each texture a pass writes — colour
//! targets, written storage textures, its depth attachment — is copied out as the pass leaves it (the capture
//! support of [`crate::gpu::Executor::add_capture`], every texture retained so no later one shares its memory), and
//! the texel under the pixel is read: output pixel `(x, y)` is texel `(x·w/W, y·h/H)` of a `w×h` texture (level 0)
//! when the output is `W×H`. Values are printed in their format's own precision; depth also as view distance.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use crate::gpu::{Executor, Gpu};
use crate::graph::{CompileOptions, PlannedPassKind, TextureId};
use crate::shader::StorageAccess;
use crate::spec::Format;
use crate::{Error, Pipeline, Renderer};

/// One texture as one pass left it, at the probed pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeRow {
    /// The pass that wrote it.
    pub pass: String,
    /// The texture.
    pub texture: String,
    /// Its format.
    pub format: Format,
    /// The texel read (level 0).
    pub texel: (u32, u32),
    /// RGBA as decoded from the stored bytes (missing channels 0, alpha 1; depth: its value in `r`).
    pub value: [f32; 4],
    /// For depth: the distance along the view axis the value stands for (the camera's reversed-Z projection).
    pub view_distance: Option<f32>,
}

/// The pixel history of one pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelHistory {
    /// The output pixel.
    pub at: (u32, u32),
    /// The output size.
    pub output_size: (u32, u32),
    /// In pass order, each texture each pass wrote.
    pub rows: Vec<ProbeRow>,
}

/// Why a pixel could not be probed.
#[derive(Debug, thiserror::Error)]
pub enum ProbeError {
    /// The pixel is outside the output.
    #[error("pixel {x},{y} is outside the {width}×{height} output")]
    Outside {
        /// Asked for.
        x: u32,
        /// Asked for.
        y: u32,
        /// Output width.
        width: u32,
        /// Output height.
        height: u32,
    },
    /// A texture cannot be copied out after a pass.
    #[error(transparent)]
    Capture(#[from] crate::graph::CaptureError),
    /// The device failed.
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    /// Loading, compiling or building failed.
    #[error(transparent)]
    Render(#[from] Box<Error>),
}

impl From<Error> for ProbeError {
    fn from(error: Error) -> Self {
        ProbeError::Render(Box::new(error))
    }
}

/// The logical textures pass `position` writes: colour targets, written storage textures, its depth.
fn written_by(plan: &crate::graph::Plan, position: usize) -> Vec<TextureId> {
    let pass = &plan.passes[position];
    let mut written: BTreeSet<usize> = BTreeSet::new();
    for i in 0..pass.repeat.max(1) {
        written.extend(pass.iteration(i).writes.iter().map(|p| plan.physical[p.0].logical.0));
    }
    match &pass.kind {
        PlannedPassKind::Scene { depth: Some(depth), .. } => {
            written.insert(plan.physical[depth.0].logical.0);
        }
        PlannedPassKind::Compute { storage, .. } => {
            written.extend(storage.iter().filter(|s| s.access != StorageAccess::Read).map(|s| s.texture.0));
        }
        _ => {}
    }
    written.into_iter().map(TextureId).collect()
}

/// Renders one frame of `pipeline` at `size` with every texture retained and copied out after each pass that
/// writes it, and returns the history of output pixel `at`. `setup` prepares the executor before the frame (the
/// live window hands over its camera, clock and pointer; headless leaves it as built).
pub fn pixel_history(
    gpu: &Gpu,
    pipeline: &Pipeline,
    size: (u32, u32),
    at: (u32, u32),
    setup: impl FnOnce(&mut Executor),
) -> Result<PixelHistory, ProbeError> {
    if at.0 >= size.0 || at.1 >= size.1 {
        let (x, y, width, height) = (at.0, at.1, size.0, size.1);
        return Err(ProbeError::Outside { x, y, width, height });
    }
    let names: Vec<String> = pipeline.loaded.doc.value.textures.keys().cloned().collect();
    let mut options = CompileOptions::new(size.0, size.1).retaining(names);
    options.limits = crate::device_limits(gpu);
    let plan = pipeline.compile(&options)?.plan;
    let mut points = Vec::new();
    for position in 0..plan.passes.len() {
        for texture in written_by(&plan, position) {
            let point = plan.capture_point(texture, &plan.passes[position].name, 0)?;
            points.push((position, texture, point));
        }
    }
    let mut renderer = Renderer::new(gpu, pipeline, plan)?;
    setup(&mut renderer.executor);
    let mut captures = Vec::new();
    for (position, texture, point) in points {
        captures.push((position, texture, renderer.executor.add_capture(gpu, point)?));
    }
    renderer.executor.render(gpu, false)?;
    let camera = renderer.executor.camera();
    let plan = renderer.executor.plan();
    let mut rows = Vec::new();
    for (position, texture, capture) in captures {
        let bytes = renderer.executor.read_capture(gpu, capture)?;
        let data = bytes.decode();
        let texel = (at.0 * data.width / size.0, at.1 * data.height / size.1);
        let value = data.texels[(texel.1 * data.width + texel.0) as usize];
        let format = plan.textures[texture.0].format;
        let view_distance = format.is_depth().then(|| view_distance(value[0], camera.near, camera.far));
        let (pass, texture) = (plan.passes[position].name.clone(), plan.textures[texture.0].name.clone());
        rows.push(ProbeRow { pass, texture, format, texel, value, view_distance });
    }
    Ok(PixelHistory { at, output_size: size, rows })
}

/// The view distance a reversed-Z depth value stands for (1 at `near`, 0 at `far`).
pub fn view_distance(depth: f32, near: f32, far: f32) -> f32 {
    near * far / (depth * (far - near) + near)
}

/// One channel in its format's precision: f32 as the shortest text that reads back to the same f32, f16 likewise
/// for f16, unorm as the value to 4 decimals with the stored integer, integers as integers.
pub fn channel_text(format: Format, value: f32) -> String {
    use Format::*;
    match format {
        R16Float | Rg16Float | Rgba16Float => format!("{}", half::f16::from_f32(value)),
        R8Unorm | Rg8Unorm | Rgba8Unorm | Rgba8UnormSrgb | Bgra8Unorm => {
            format!("{value:.4} ({})", (value * 255.0).round() as u32)
        }
        Depth16Unorm => format!("{value:.6} ({})", (value * 65535.0).round() as u32),
        R32Uint | Rgba32Uint => format!("{}", value as u64),
        _ => format!("{value}"),
    }
}

impl PixelHistory {
    /// The table `render --probe` prints and the panel shows: one line per pass and texture, the channels the
    /// format has.
    pub fn table(&self) -> String {
        let (w, h) = self.output_size;
        let mut out = format!(
            "pixel {},{} of the {w}×{h} output, after each pass that writes a texture:\n",
            self.at.0, self.at.1
        );
        for row in &self.rows {
            let channels = row.format.channels().max(1) as usize;
            let values: Vec<String> = row.value[..channels].iter().map(|v| channel_text(row.format, *v)).collect();
            let (pass, texture, format) = (&row.pass, &row.texture, format!("{:?}", row.format));
            let (x, y) = row.texel;
            let _ = write!(out, "{pass:<14} {texture:<14} {format:<14} {x:>4},{y:<4} {}", values.join("  "));
            if let Some(distance) = row.view_distance {
                let _ = write!(out, "  (view distance {distance})");
            }
            out.push('\n');
        }
        out
    }
}

impl From<ProbeError> for Error {
    fn from(error: ProbeError) -> Self {
        match error {
            ProbeError::Render(error) => *error,
            ProbeError::Gpu(error) => Error::Gpu(error),
            other => Error::Usage(other.to_string()),
        }
    }
}

/// Parses `X,Y` (a pixel of the output).
pub fn parse_pixel(text: &str) -> Result<(u32, u32), String> {
    let (x, y) = text.split_once(',').ok_or_else(|| format!("expected X,Y (a pixel), got `{text}`"))?;
    let parse = |v: &str| v.trim().parse::<u32>().map_err(|_| format!("bad pixel coordinate in `{text}`"));
    Ok((parse(x)?, parse(y)?))
}
