//! The reload transaction: a new pipeline is loaded, checked, planned and built off to the side and swapped in only
//! when every step succeeded; otherwise the last good one keeps rendering and the error is kept for the panel.
//! Panel edits (pass order, enabled, repeat, uniform values) are an [`Overlay`] over the file: they go through the
//! same path, so a reorder that cannot work is refused with the compiler's reason, and they survive reloads.
//! No window here: this is what the reload tests drive.
//!
//! The watch set is every file the running pipeline read plus every file the last attempted load read or tried to
//! read, recomputed after every reload, good or failed: a broken new shader, a missing include or a scene that does
//! not parse stays watched, so fixing it is noticed.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::overlay::Overlay;
use super::reload::{self, Built, ReloadDone, ReloadJob, SceneReuse};
use crate::diag::Sources;
use crate::gpu::{Executor, FrameTimings, Gpu, GpuError, TimingMode};
use crate::graph::{Builtin, FieldSource, Plan, ShaderCache};
use crate::scene::Scene;
use crate::spec::{CameraSpec, PipelineSpec, SpecPath, UniformSpec};
use crate::{Error, Pipeline};

/// An edit the panel makes to the pass chain.
#[derive(Clone, Debug, PartialEq)]
pub enum PassEdit {
    /// Move pass `from` (index in the panel's list) to position `to`.
    Move {
        /// Current index.
        from: usize,
        /// New index.
        to: usize,
    },
    /// Enable or disable pass `index`.
    SetEnabled {
        /// Pass index.
        index: usize,
        /// New state.
        enabled: bool,
    },
    /// Set pass `index`'s repeat count.
    SetRepeat {
        /// Pass index.
        index: usize,
        /// New count (1..=1024).
        repeat: u32,
    },
}

/// How the last reload attempt went.
#[derive(Clone, Debug)]
pub struct ReloadOutcome {
    /// Whether the new pipeline was swapped in.
    pub ok: bool,
    /// From the change being noticed to the new executor being ready (the first frame follows).
    pub latency: Duration,
    /// Loading, compiling and building, all attempts (part of `latency`).
    pub rebuild: Duration,
    /// Attempts (more than one when a file was caught half-written).
    pub attempts: u32,
    /// The files that triggered it.
    pub changed: Vec<PathBuf>,
}

/// The running pipeline and everything needed to rebuild it.
pub struct LiveSession {
    path: PathBuf,
    output_size: (u32, u32),
    /// The texture the viewer shows (`None`: the output), retained by every plan (see [`reload::build`]).
    shown: Option<String>,
    /// The working cache; lent to a reload job while one runs.
    cache: ShaderCache,
    /// The shaders of the running pipeline, for re-planning it without reading files (edits, resizes).
    good: ShaderCache,
    /// The pipeline file as the running pipeline read it (no edits).
    file: PipelineSpec,
    /// The running pipeline (edits laid over the file).
    pipeline: Pipeline,
    executor: Executor,
    scene: Option<Scene>,
    /// The camera the scene file gives: the live camera is kept across reloads until this changes.
    scene_camera: Option<CameraSpec>,
    overlay: Overlay,
    current_files: BTreeSet<PathBuf>,
    attempt_files: BTreeSet<PathBuf>,
    /// Changes not yet in a good reload (a failed reload's changes count again at the next one).
    dirty: BTreeSet<PathBuf>,
    /// The current error (each distinct diagnostic once, rendered with file:line:column), until a good reload.
    pub error: Option<String>,
    /// How many distinct error diagnostics `error` holds.
    pub error_count: usize,
    /// The last reload attempt.
    pub last_reload: Option<ReloadOutcome>,
    /// Reload attempts finished so far (good or bad).
    pub reloads: u64,
    /// Counts executors swapped in (reloads, edits, resizes): tells a frame of the running one from an older one.
    generation: u64,
    /// The changed files as the last good reload read them (see [`ReloadJob::running_read`]).
    running_read: Vec<(PathBuf, reload::FileState)>,
    /// Pipeline executions so far, all executors together ([`LiveSession::run_frame`]): a redraw that changes no
    /// input of the pipeline runs none.
    pub runs: u64,
}

impl LiveSession {
    /// Loads, plans and builds `path` at `output_size`. Fails only when there is no good pipeline at all yet.
    pub fn open(gpu: &Gpu, path: &Path, output_size: (u32, u32)) -> Result<Self, Error> {
        let mut cache = ShaderCache::default();
        let sources = Sources::new();
        let pipeline = Pipeline { loaded: crate::spec::load_pipeline_into(&sources, path)? };
        let (executor, scene) = reload::build(gpu, &pipeline, output_size, None, &mut cache, None)?;
        let files = reload::files_read(path, &sources, Some(&pipeline.loaded), scene.as_ref());
        Ok(Self {
            path: path.to_path_buf(),
            output_size,
            shown: None,
            good: cache.frozen(),
            cache,
            file: pipeline.loaded.doc.value.clone(),
            scene_camera: reload::scene_camera(&pipeline),
            pipeline,
            executor,
            scene,
            overlay: Overlay::default(),
            current_files: files.clone(),
            attempt_files: files,
            dirty: BTreeSet::new(),
            error: None,
            error_count: 0,
            last_reload: None,
            reloads: 0,
            generation: 0,
            runs: 0,
            running_read: Vec::new(),
        })
    }

    /// Runs the pipeline once (counted in [`LiveSession::runs`]).
    pub fn run_frame(&mut self, gpu: &Gpu, mode: TimingMode) -> Result<Option<FrameTimings>, GpuError> {
        self.runs += 1;
        self.executor.render_frame(gpu, mode)
    }

    /// Puts the camera back where the scene file has it (no scene: the executor's default).
    pub fn reset_camera(&mut self) {
        if let Some(scene) = &self.scene {
            self.executor.set_camera(scene.camera);
        }
    }

    /// The pipeline file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The executor of the last good pipeline.
    pub fn executor(&self) -> &Executor {
        &self.executor
    }

    /// Mutable access to the executor (camera, uniforms, frames).
    pub fn executor_mut(&mut self) -> &mut Executor {
        &mut self.executor
    }

    /// The running pipeline (its spec includes the panel's edits).
    pub fn pipeline(&self) -> &Pipeline {
        &self.pipeline
    }

    /// The pipeline file as read, without the panel's edits.
    pub fn file(&self) -> &PipelineSpec {
        &self.file
    }

    /// The panel's edits.
    pub fn overlay(&self) -> &Overlay {
        &self.overlay
    }

    /// Which executor runs: changes whenever a reload, an edit or a resize swaps one in.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The plan running now.
    pub fn plan(&self) -> &Plan {
        self.executor.plan()
    }

    /// Whether frames differ without any change: a shader reads `time` or `frame`, or a texture persists across
    /// frames. Otherwise the window redraws only on a change.
    pub fn animated(&self) -> bool {
        let plan = self.plan();
        let reads_clock =
            plan.passes.iter().flat_map(|p| &p.uniforms).flat_map(|u| &u.fields).any(|f| {
                matches!(f.source, FieldSource::Builtin(Builtin::Time) | FieldSource::Builtin(Builtin::Frame))
            });
        reads_clock || !plan.frame_end_copies.is_empty() || plan.textures.iter().any(|t| t.persistent)
    }

    /// Every file whose change should trigger a reload: what the running pipeline read (pipeline, scene, shaders,
    /// includes, meshes) and what the last attempted load read or tried to read.
    pub fn watched_files(&self) -> Vec<PathBuf> {
        self.current_files.union(&self.attempt_files).cloned().collect()
    }

    /// Sets a uniform from the panel; remembered across reloads unless the file's value changes. A value equal to
    /// the file's at the precision the file writes it is no edit.
    pub fn set_uniform(&mut self, name: &str, value: UniformSpec) {
        if !self.executor.set_uniform(name, value.clone()) {
            return;
        }
        let loaded = &self.pipeline.loaded;
        let text = loaded.sources.text(loaded.doc.file);
        let at = loaded.doc.tree.locate(&SpecPath::root().field("uniforms").key(name).field("value"));
        let written = text.get(at).unwrap_or("");
        match self.file.uniforms.get(name) {
            Some(file) if crate::spec::edit::same_at_precision(written, file, &value) => {
                self.overlay.uniforms.remove(name);
            }
            _ => {
                self.overlay.uniforms.insert(name.to_owned(), value.clone());
            }
        }
        if let Some(spec) = self.pipeline.loaded.doc.value.uniforms.get_mut(name) {
            *spec = value;
        }
    }

    /// Forgets the panel's value of `name` and goes back to the file's.
    pub fn reset_uniform(&mut self, name: &str) {
        self.overlay.uniforms.remove(name);
        if let Some(spec) = self.file.uniforms.get(name).cloned() {
            self.executor.set_uniform(name, spec.clone());
            self.pipeline.loaded.doc.value.uniforms.insert(name.to_owned(), spec);
        }
    }

    /// Re-reads the files after `changed` changed on disk and swaps the result in if it is good (on this thread:
    /// [`LiveSession::begin_reload`], [`ReloadJob::run`] and [`LiveSession::finish_reload`] in a row).
    pub fn reload(&mut self, gpu: &Gpu, changed: &[PathBuf], noticed: Instant) -> &ReloadOutcome {
        let job = self.begin_reload(changed, noticed);
        let done = job.run(gpu);
        self.finish_reload(done)
    }

    /// A reload job for a worker thread. The session keeps rendering; call [`LiveSession::finish_reload`] with the
    /// job's result (one job at a time: the shader cache travels with it).
    pub fn begin_reload(&mut self, changed: &[PathBuf], noticed: Instant) -> ReloadJob {
        self.dirty.extend(changed.iter().cloned());
        let scene = self.scene_reuse();
        ReloadJob {
            path: self.path.clone(),
            output_size: self.output_size,
            shown: self.shown.clone(),
            cache: std::mem::take(&mut self.cache),
            overlay: self.overlay.clone(),
            old_file: self.file.clone(),
            scene,
            changed: self.dirty.iter().cloned().collect(),
            noticed,
            retry_window: reload::RETRY_WINDOW,
            running_read: self.running_read.clone(),
        }
    }

    /// Takes back a job that did not run (its shader cache).
    pub fn cancel_reload(&mut self, job: ReloadJob) {
        self.cache = job.cache;
    }

    /// Takes a finished job's result: swaps the new pipeline in when it is good (keeping the camera unless the
    /// scene's camera changed, the clock, and the uniform edits made meanwhile), else keeps the error.
    pub fn finish_reload(&mut self, done: ReloadDone) -> &ReloadOutcome {
        self.cache = done.cache;
        if done.skipped {
            // Those changes are what runs: nothing to count, swap or report.
            for changed in &done.changed {
                self.dirty.remove(changed);
            }
            let outcome = ReloadOutcome {
                ok: true,
                latency: Duration::ZERO,
                rebuild: done.rebuild,
                attempts: 0,
                changed: done.changed,
            };
            return self.last_reload.get_or_insert(outcome);
        }
        self.reloads += 1;
        // A failed reload's changes count again at the next one (its mesh may still be the old one).
        self.dirty.extend(done.changed.iter().cloned());
        self.attempt_files = done.files;
        let ok = done.result.is_ok();
        self.running_read = if ok { done.read.clone() } else { Vec::new() };
        match done.result {
            Ok(built) => self.swap_in(built),
            Err(error) => {
                let (text, count) = render_error(&error);
                eprintln!("reload failed; still rendering the last good pipeline:\n{text}");
                self.error = Some(text);
                self.error_count = count;
            }
        }
        let outcome = ReloadOutcome {
            ok,
            latency: done.noticed.elapsed(),
            rebuild: done.rebuild,
            attempts: done.attempts,
            changed: done.changed,
        };
        self.last_reload.insert(outcome)
    }

    fn swap_in(&mut self, built: Built) {
        let Built { file, mut pipeline, mut executor, scene, overlay, dropped_uniforms: _ } = built;
        let camera_kept = reload::scene_camera(&pipeline) == self.scene_camera;
        if camera_kept {
            executor.set_camera(self.executor.camera());
        }
        executor.time = self.executor.time;
        // Uniform edits made while the job ran; the job's own were already in its spec.
        self.overlay.order = overlay.order;
        self.overlay.enabled = overlay.enabled;
        self.overlay.repeat = overlay.repeat;
        // Reconciled here, against the file this session ran: values set after the job was made count too.
        let mut uniforms = Overlay { uniforms: std::mem::take(&mut self.overlay.uniforms), ..Overlay::default() };
        uniforms.reconcile(&self.file, &file);
        self.overlay.uniforms = uniforms.uniforms;
        for (name, value) in &self.overlay.uniforms {
            if executor.set_uniform(name, value.clone())
                && let Some(spec) = pipeline.loaded.doc.value.uniforms.get_mut(name)
            {
                *spec = value.clone();
            }
        }
        self.scene_camera = reload::scene_camera(&pipeline);
        self.executor = executor;
        self.generation += 1;
        self.pipeline = pipeline;
        self.file = file;
        self.scene = scene;
        self.good = self.cache.frozen();
        self.current_files = self.attempt_files.clone();
        self.dirty.clear();
        self.error = None;
        self.error_count = 0;
    }

    /// Applies a panel edit to the pass chain; refused (with the reason) when the new chain does not plan.
    pub fn edit(&mut self, gpu: &Gpu, edit: &PassEdit) -> Result<(), String> {
        let mut passes = self.pipeline.loaded.doc.value.passes.clone();
        apply_edit(&mut passes, edit)?;
        let mut overlay = self.overlay.clone();
        overlay.record_passes(&self.file, &passes);
        let mut pipeline = self.pipeline.clone();
        pipeline.loaded.doc.value = overlay.apply(&self.file);
        match self.rebuild(gpu, pipeline, self.output_size) {
            Ok(()) => {
                self.overlay = overlay;
                Ok(())
            }
            Err(error) => Err(match &error {
                Error::File(report) => {
                    let notes: Vec<String> = report.diagnostics.first().map(|d| d.notes.clone()).unwrap_or_default();
                    format!("{}{}", report.headline(), notes.iter().map(|n| format!("; {n}")).collect::<String>())
                }
                other => other.to_string(),
            }),
        }
    }

    /// Re-plans at a new output size (window resize).
    pub fn resize(&mut self, gpu: &Gpu, output_size: (u32, u32)) -> Result<(), Error> {
        self.rebuild(gpu, self.pipeline.clone(), output_size)?;
        self.output_size = output_size;
        Ok(())
    }

    /// Shows `texture` in the viewer (`None`: the output): re-plans with it retained unless the running plan already
    /// keeps its content intact to the end of the frame.
    pub fn show(&mut self, gpu: &Gpu, texture: Option<String>) -> Result<(), Error> {
        let before = std::mem::replace(&mut self.shown, texture);
        if self.shown_intact() {
            return Ok(());
        }
        let rebuilt = self.rebuild(gpu, self.pipeline.clone(), self.output_size);
        if rebuilt.is_err() {
            self.shown = before;
        }
        rebuilt
    }

    /// The texture the viewer shows (`None`: the output).
    pub fn shown(&self) -> Option<&str> {
        self.shown.as_deref()
    }

    /// Whether the running plan keeps the shown texture's content to the end of the frame: false only when a later
    /// texture reuses its memory (true for the output, and for a name the plan has no GPU texture for: the viewer
    /// shows the output then).
    pub fn shown_intact(&self) -> bool {
        let plan = self.plan();
        let id = self.shown.as_deref().and_then(|name| plan.texture_by_name(name));
        id.is_none_or(|id| !matches!(plan.readable(id), Err(crate::graph::ReadError::Overwritten { .. })))
    }

    /// The running scene, its meshes on the device included, for a build that may keep it.
    fn scene_reuse(&self) -> Option<SceneReuse> {
        let (scene, source) = (self.scene.as_ref()?, self.pipeline.loaded.scene.as_ref()?);
        Some(SceneReuse {
            spec: source.spec.clone(),
            scene: scene.clone(),
            attributes: self.plan().attributes.clone(),
            meshes: self.executor.mesh_buffers(),
        })
    }

    /// Re-plans the running pipeline's files (edited or resized) from the shaders it already runs.
    fn rebuild(&mut self, gpu: &Gpu, pipeline: Pipeline, output_size: (u32, u32)) -> Result<(), Error> {
        let reuse = self.scene_reuse();
        let mut cache = self.good.clone();
        let shown = self.shown.as_deref();
        let (mut executor, scene) = reload::build(gpu, &pipeline, output_size, shown, &mut cache, reuse.as_ref())?;
        executor.set_camera(self.executor.camera());
        executor.time = self.executor.time;
        self.executor = executor;
        self.generation += 1;
        self.pipeline = pipeline;
        self.scene = scene;
        Ok(())
    }
}

/// An error as the panel shows it: each distinct error diagnostic once (an error in an include is reported by
/// every shader that includes it), warnings left out. Returns the text and the number of distinct errors.
pub fn render_error(error: &Error) -> (String, usize) {
    match error {
        Error::File(report) => {
            let mut seen: Vec<String> = Vec::new();
            for diagnostic in &report.diagnostics {
                if diagnostic.severity < codespan_reporting::diagnostic::Severity::Error {
                    continue;
                }
                let text = report.sources.render(std::slice::from_ref(diagnostic));
                if !seen.contains(&text) {
                    seen.push(text);
                }
            }
            if seen.is_empty() {
                return (report.render(), 1);
            }
            let count = seen.len();
            (seen.concat(), count)
        }
        other => (other.to_string(), 1),
    }
}

/// Applies `edit` to a pass list.
pub fn apply_edit(passes: &mut Vec<crate::spec::PassSpec>, edit: &PassEdit) -> Result<(), String> {
    let count = passes.len();
    let check = |i: usize| if i < count { Ok(()) } else { Err(format!("there is no pass {i}")) };
    match *edit {
        PassEdit::Move { from, to } => {
            check(from)?;
            check(to)?;
            let pass = passes.remove(from);
            passes.insert(to, pass);
        }
        PassEdit::SetEnabled { index, enabled } => {
            check(index)?;
            passes[index].common.enabled = enabled;
        }
        PassEdit::SetRepeat { index, repeat } => {
            check(index)?;
            passes[index].common.repeat = repeat;
        }
    }
    Ok(())
}
