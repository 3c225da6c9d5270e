//! What `render` saves and where: the output, textures (`NAME[#LEVEL][@PASS]`) and storage buffers, to one file
//! (`-o`) or several (`--out-dir`), all from one run. Checked in the order a user's mistake is cheapest to report:
//! the file types, the names (against the pipeline file, errors on the command line), the plan (levels, passes that
//! run, formats a file type cannot hold), and only then rendered once; `NAME@PASS` is copied out as its pass leaves
//! it ([`crate::gpu::Executor::add_capture`]) when several things are saved.
//!
//! May use: everything below the front ends (`graph`, `gpu`, `output`, `request`).

use std::path::PathBuf;

use crate::gpu::{CaptureId, Gpu};
use crate::graph::{CompileOptions, Plan};
use crate::output::TextureFile;
use crate::request::{CommandLine, TextureRequest};
use crate::{Error, Pipeline, Renderer};

/// Where `render` writes.
#[derive(Clone, Debug)]
pub enum Target {
    /// One file; its extension says the type (`.png`, `.exr`, `.npy`; a buffer: `.npy`, `.json`, `.csv`).
    File(PathBuf),
    /// A directory, one file per texture (named from the texture, level and pass) in `format`; buffers as `.npy`.
    Dir {
        /// The directory (created if missing).
        dir: PathBuf,
        /// The texture file type.
        format: TextureFile,
    },
}

/// What the command line asked for.
#[derive(Clone, Debug)]
pub struct Job {
    /// `--texture` values.
    pub textures: Vec<String>,
    /// `--buffer` values.
    pub buffers: Vec<String>,
    /// `-o` or `--out-dir`.
    pub target: Target,
    /// `--png16`: `.png` files are 16-bit.
    pub png16: bool,
}

/// One thing to save.
#[derive(Clone, Debug)]
enum Item {
    /// The file's output, or the one texture shown instead (`-o` with one `--texture`).
    Shown { file: TextureFile },
    /// A texture at the end of the frame or after a pass (`--out-dir`).
    Texture { request: TextureRequest, file: TextureFile },
    /// A storage buffer.
    Buffer { name: String },
}

/// The outputs of one render, checked; [`Outputs::options`] compiles for them, [`Outputs::save`] writes them.
#[derive(Clone, Debug)]
pub struct Outputs {
    items: Vec<(Item, PathBuf)>,
    /// `-o` with one texture: shown as the output (`CompileOptions::showing`).
    shown: Option<String>,
}

/// Checks the target's file type before anything is loaded (the cheapest mistake first).
pub fn check_target(job: &Job) -> Result<(), Error> {
    match &job.target {
        Target::File(path) if !job.buffers.is_empty() && job.textures.is_empty() => {
            crate::output::buffer_file(path, &[])?;
        }
        Target::File(path) => {
            crate::output::texture_file(path, job.png16, &[])?;
        }
        Target::Dir { dir, .. } => {
            if dir.exists() && !dir.is_dir() {
                return Err(Error::Usage(format!("--out-dir {}: it exists and is not a directory", dir.display())));
            }
        }
    }
    Ok(())
}

impl Outputs {
    /// The outputs `job` asks of `pipeline`: names checked against its file (errors at the word on `line`), one file
    /// per thing, none of them an input.
    pub fn plan(pipeline: &Pipeline, job: &Job, line: &CommandLine) -> Result<Self, Error> {
        let spec = &pipeline.loaded.doc.value;
        let requests = crate::request::textures(spec, &job.textures, line)?;
        let buffers = crate::request::buffers(spec, &job.buffers, line)?;
        let inputs = pipeline.loaded.sources.paths();
        let mut items = Vec::new();
        let mut shown = None;
        match &job.target {
            Target::File(path) => {
                if requests.len() + buffers.len() > 1 {
                    return Err(Error::Usage(format!(
                        "-o {} names one file, and {} textures and buffers were asked for; write them with \
                         --out-dir DIR (one file each)",
                        path.display(),
                        requests.len() + buffers.len()
                    )));
                }
                if let Some(name) = buffers.first() {
                    crate::output::buffer_file(path, &inputs)?;
                    items.push((Item::Buffer { name: name.clone() }, path.clone()));
                } else {
                    shown = requests.first().map(|r| r.text.clone());
                    items.push((
                        Item::Shown { file: crate::output::texture_file(path, job.png16, &inputs)? },
                        path.clone(),
                    ));
                }
            }
            Target::Dir { dir, format } => {
                let format = if *format == TextureFile::Png && job.png16 { TextureFile::Png16 } else { *format };
                let mut requests = requests;
                if requests.is_empty() && buffers.is_empty() {
                    requests.push(TextureRequest::parse(&spec.output));
                }
                for request in requests {
                    let path = dir.join(request.file_name(format.extension()));
                    crate::output::texture_file(&path, format == TextureFile::Png16, &inputs)?;
                    items.push((Item::Texture { request, file: format }, path));
                }
                for name in buffers {
                    let path = dir.join(format!("{name}.npy"));
                    crate::output::buffer_file(&path, &inputs)?;
                    items.push((Item::Buffer { name }, path));
                }
            }
        }
        Ok(Self { items, shown })
    }

    /// What to compile for: the shown texture, or every named texture retained (so no later texture shares its
    /// memory before it is read or copied).
    pub fn options(&self, mut options: CompileOptions) -> CompileOptions {
        if let Some(shown) = &self.shown {
            return options.showing(shown);
        }
        let names = self.items.iter().filter_map(|(item, _)| match item {
            Item::Texture { request, .. } => Some(request.name.clone()),
            _ => None,
        });
        options.retained.extend(names);
        options
    }

    /// Checks the compiled plan against what is to be saved (levels, passes that run, buffers bound, formats each
    /// file type holds), before anything renders.
    pub fn check(&self, plan: &Plan, line: &CommandLine) -> Result<(), Error> {
        for (item, path) in &self.items {
            let unsupported = |reason| crate::output::OutputError::Unsupported { path: path.clone(), reason };
            match item {
                Item::Shown { file } => {
                    let format = plan.textures[plan.output.0.0].format;
                    crate::output::check_texture(format, *file).map_err(unsupported)?;
                }
                Item::Texture { request, file } => {
                    let id = texture_id(plan, &request.name)?;
                    let texture = &plan.textures[id.0];
                    let at = ("--texture", request.text.as_str());
                    if request.level >= texture.mip_levels.max(1) {
                        let message = format!(
                            "`{}` has {} mip level(s); level {} was asked for",
                            texture.name, texture.mip_levels, request.level
                        );
                        let help = format!("levels are 0..={}", texture.mip_levels.max(1) - 1);
                        return Err(line.error(at, message, "no such level", Some(help)).into());
                    }
                    let layers = crate::graph::dimension::layers(texture.dimension);
                    if request.layer >= layers || (request.layer_given && request.pass.is_some()) {
                        let message = match request.pass {
                            Some(_) => format!("`{}`: a layer is saved at the end of the frame only", request.text),
                            None => format!(
                                "`{}` has {layers} layer(s); layer {} was asked for",
                                texture.name, request.layer
                            ),
                        };
                        let help = format!("layers are 0..={} (`NAME/LAYER`, no `@PASS`)", layers - 1);
                        return Err(line.error(at, message, "no such layer", Some(help)).into());
                    }
                    let problem = match &request.pass {
                        Some(pass) => plan.capture_point(id, pass, request.level).err().map(|e| e.to_string()),
                        None => plan.readable(id).err().map(|e| e.to_string()),
                    };
                    if let Some(problem) = problem {
                        let help = match request.pass {
                            Some(_) => {
                                "save it in a run of its own: `--texture NAME@PASS -o FILE` plans the frame up to that pass"
                            }
                            None => "only a texture some pass that runs writes or reads has GPU memory to read",
                        };
                        return Err(line
                            .error(at, problem, "cannot be taken from this frame", Some(help.into()))
                            .into());
                    }
                    crate::output::check_texture(texture.format, *file).map_err(unsupported)?;
                }
                Item::Buffer { name, .. } => {
                    let buffer = plan.buffers.iter().find(|b| &b.name == name).filter(|b| b.used);
                    if buffer.is_none() {
                        let message =
                            format!("buffer `{name}` is bound by no pass that runs, so it is never allocated");
                        let help = "a pass culled because the output does not depend on it does not run".to_owned();
                        return Err(line.error(("--buffer", name), message, "not in this frame", Some(help)).into());
                    }
                }
            }
        }
        Ok(())
    }

    /// Adds the mid-frame copies the `NAME@PASS` textures need (render after this).
    pub fn add_captures(&self, gpu: &Gpu, renderer: &mut Renderer) -> Result<Vec<Option<CaptureId>>, Error> {
        let mut captures = Vec::with_capacity(self.items.len());
        for (item, _) in &self.items {
            let capture = match item {
                Item::Texture { request: TextureRequest { name, level, pass: Some(pass), .. }, .. } => {
                    let plan = renderer.executor.plan();
                    let point = plan
                        .capture_point(texture_id(plan, name)?, pass, *level)
                        .map_err(|e| Error::Usage(e.to_string()))?;
                    Some(renderer.executor.add_capture(gpu, point)?)
                }
                _ => None,
            };
            captures.push(capture);
        }
        Ok(captures)
    }

    /// Reads each thing back (after the frames) and writes its file; returns a line per file for the user.
    pub fn save(&self, gpu: &Gpu, renderer: &Renderer, captures: &[Option<CaptureId>]) -> Result<Vec<String>, Error> {
        let executor = &renderer.executor;
        let plan = executor.plan();
        let mut lines = Vec::with_capacity(self.items.len());
        for (index, (item, path)) in self.items.iter().enumerate() {
            let (what, texels) = match item {
                Item::Shown { .. } => (plan.textures[plan.output.0.0].name.clone(), executor.read_output_bytes(gpu)?),
                Item::Texture { request, .. } => {
                    let texels = match captures.get(index).copied().flatten() {
                        Some(capture) => executor.read_capture(gpu, capture)?,
                        None => {
                            let id = texture_id(plan, &request.name)?;
                            executor.read_layer_bytes(gpu, id, request.level, request.layer)?
                        }
                    };
                    (request.text.clone(), texels)
                }
                Item::Buffer { name, .. } => {
                    let id = plan.buffers.iter().position(|b| &b.name == name).map(crate::graph::BufferId);
                    let id = id.ok_or_else(|| Error::Usage(format!("no buffer `{name}`")))?;
                    let buffer = executor.read_buffer_data(gpu, id)?;
                    let note = crate::output::save_buffer(&buffer, path)?;
                    lines.push(format!("wrote {} (buffer {name}, {note})", path.display()));
                    continue;
                }
            };
            let png16 = matches!(
                item,
                Item::Shown { file: TextureFile::Png16 } | Item::Texture { file: TextureFile::Png16, .. }
            );
            let note = crate::output::save_texture(&texels, path, png16)?;
            let (format, w, h) = (texels.format, texels.width, texels.height);
            lines.push(format!("wrote {} ({what}, {format:?} {w}×{h}, {note})", path.display()));
        }
        Ok(lines)
    }
}

fn texture_id(plan: &Plan, name: &str) -> Result<crate::graph::TextureId, Error> {
    plan.texture_by_name(name).ok_or_else(|| Error::Usage(format!("no texture `{name}` in the plan")))
}
