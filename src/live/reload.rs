//! One reload, as a value that can run on any thread: load the files, lay the panel's edits over them, compile,
//! build the executor. The frame thread hands a [`ReloadJob`] to a worker and keeps rendering the last good
//! pipeline; the worker hands back a [`ReloadDone`], which [`super::LiveSession::finish_reload`] swaps in.
//!
//! A file caught half-written (empty, missing, or still changing while it was read) makes the load fail for the
//! wrong reason: the job then reads again, a few times within [`RETRY_WINDOW`], before reporting the error.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use super::overlay::Overlay;
use crate::diag::Sources;
use crate::gpu::{Executor, Gpu, MeshBuffers};
use crate::graph::{Attribute, CompileOptions, ShaderCache};
use crate::scene::Scene;
use crate::spec::{CameraSpec, LoadedPipeline, MeshSpec, PipelineSpec, SceneSpec};
use crate::{Error, Pipeline};

/// How long after the first attempt a failing load is retried while a changed file looks half-written.
pub const RETRY_WINDOW: Duration = Duration::from_millis(150);
/// The pause between two attempts.
pub const RETRY_PAUSE: Duration = Duration::from_millis(15);

/// The scene of the running pipeline, reused by a reload that does not change it (meshes are not read again).
#[derive(Clone)]
pub struct SceneReuse {
    /// The scene as the files described it.
    pub spec: SceneSpec,
    /// The loaded scene.
    pub scene: Scene,
    /// The attributes it was loaded with.
    pub attributes: Vec<Attribute>,
    /// Its meshes on the device, drawn from by the new executor too (a shader edit uploads nothing).
    pub meshes: Option<MeshBuffers>,
}

/// Everything a reload needs, owned, so it can run on a worker thread.
pub struct ReloadJob {
    /// The pipeline file.
    pub path: PathBuf,
    /// Output size to plan for.
    pub output_size: (u32, u32),
    /// The texture the viewer shows, retained by the plan (see [`build`]).
    pub shown: Option<String>,
    /// The shader cache (moved in and handed back).
    pub cache: ShaderCache,
    /// The panel's edits when the job started.
    pub overlay: Overlay,
    /// The pipeline file as the running pipeline read it (edits not applied).
    pub old_file: PipelineSpec,
    /// The running scene, reusable unless its files changed.
    pub scene: Option<SceneReuse>,
    /// Files that changed since the last good reload.
    pub changed: Vec<PathBuf>,
    /// When the watcher noticed the change.
    pub noticed: Instant,
    /// How long a failing load is retried while a changed file looks half-written ([`RETRY_WINDOW`]).
    pub retry_window: Duration,
    /// The files as the last good reload read them: a burst whose files are all still so (the late events of a
    /// save the last reload already read, e.g. the second half of an empty-then-full save) reloads nothing.
    pub running_read: Vec<(PathBuf, FileState)>,
}

/// A new pipeline, built and ready to swap in.
pub struct Built {
    /// The pipeline file as read (edits not applied).
    pub file: PipelineSpec,
    /// The pipeline with the edits laid over it.
    pub pipeline: Pipeline,
    /// Its executor.
    pub executor: Executor,
    /// Its scene.
    pub scene: Option<Scene>,
    /// The edits, minus those of things the file changed.
    pub overlay: Overlay,
    /// Uniforms whose panel values gave way to a changed file value.
    pub dropped_uniforms: Vec<String>,
}

/// What a finished job hands back.
pub struct ReloadDone {
    /// The shader cache, with what this job parsed.
    pub cache: ShaderCache,
    /// The files that triggered it.
    pub changed: Vec<PathBuf>,
    /// When the watcher noticed the change.
    pub noticed: Instant,
    /// The changed files as they were when the last attempt began reading them.
    pub read: Vec<(PathBuf, FileState)>,
    /// Time spent loading, compiling and building (all attempts).
    pub rebuild: Duration,
    /// Attempts made (more than one when a file was caught half-written).
    pub attempts: u32,
    /// Every file the last attempt read or tried to read.
    pub files: BTreeSet<PathBuf>,
    /// The new pipeline, or why there is none.
    pub result: Result<Built, Error>,
    /// Nothing was read: every changed file is as the running pipeline read it (see [`ReloadJob::running_read`]).
    pub skipped: bool,
}

/// Plans and builds `pipeline`, reusing `reuse`'s loaded scene when the plan reads the same attributes. The texture
/// the viewer shows (`shown`) is retained, so its memory is never shared with a later texture and what the window
/// shows is that texture's content; a name the file no longer declares is ignored (the viewer falls back to the
/// output).
pub fn build(
    gpu: &Gpu,
    pipeline: &Pipeline,
    output_size: (u32, u32),
    shown: Option<&str>,
    cache: &mut ShaderCache,
    reuse: Option<&SceneReuse>,
) -> Result<(Executor, Option<Scene>), Error> {
    let declared = shown.filter(|name| pipeline.loaded.doc.value.textures.contains_key(*name));
    let options = CompileOptions::new(output_size.0, output_size.1).retaining(declared);
    let plan = pipeline.compile_with_cache(&options, cache)?.plan;
    let (scene, meshes) = match reuse {
        Some(reuse) if plan.attributes == reuse.attributes => (Some(reuse.scene.clone()), reuse.meshes.clone()),
        _ => (pipeline.load_scene(&plan)?, None),
    };
    let executor = Executor::with_meshes(gpu, plan, scene.clone(), meshes)?;
    Ok((executor, scene))
}

/// Every file a load read or tried to read: the pipeline file, its scene, shaders and includes (from the load's
/// `sources`), the scene's mesh files, and the material libraries of the meshes `scene` loaded.
pub fn files_read(
    path: &Path,
    sources: &Sources,
    loaded: Option<&LoadedPipeline>,
    scene: Option<&Scene>,
) -> BTreeSet<PathBuf> {
    let mut files: BTreeSet<PathBuf> = sources.read_paths().into_iter().collect();
    files.insert(path.to_path_buf());
    files.extend(scene.iter().flat_map(|s| s.mesh_files.iter().cloned()));
    if let Some(scene) = loaded.and_then(|l| l.scene.as_ref()) {
        for object in &scene.spec.objects {
            if let MeshSpec::Obj { path, .. } = &object.mesh {
                files.insert(crate::spec::resolve(&scene.dir, path));
            }
        }
    }
    files
}

/// The camera a loaded pipeline's scene starts with.
pub fn scene_camera(pipeline: &Pipeline) -> Option<CameraSpec> {
    pipeline.loaded.scene.as_ref().map(|s| s.spec.camera)
}

/// A file's size and modification time (`None`: missing), to tell a file still being written.
pub type FileState = Option<(u64, Option<SystemTime>)>;

/// The state of `path` now.
pub fn file_state(path: &Path) -> FileState {
    std::fs::metadata(path).ok().map(|m| (m.len(), m.modified().ok()))
}

fn snapshot(files: &[PathBuf]) -> Vec<FileState> {
    files.iter().map(|f| file_state(f)).collect()
}

impl ReloadJob {
    /// Adds files that changed (a burst of the watcher's, first seen at `noticed`).
    pub fn add_changes(&mut self, files: &[PathBuf], noticed: Instant) {
        for file in files {
            if !self.changed.contains(file) {
                self.changed.push(file.clone());
            }
        }
        self.noticed = noticed;
    }

    /// Runs the reload (on any thread), retrying while a changed file looks half-written.
    pub fn run(mut self, gpu: &Gpu) -> ReloadDone {
        let started = Instant::now();
        if self.already_running() {
            let read = self.running_read.clone();
            let result = Err(Error::Usage("every changed file is as the running pipeline read it".into()));
            let (cache, changed, noticed) = (self.cache, self.changed, self.noticed);
            let (rebuild, files) = (started.elapsed(), BTreeSet::new());
            return ReloadDone { cache, changed, noticed, read, rebuild, attempts: 0, files, result, skipped: true };
        }
        let mut attempts = 0;
        let (files, result, read) = loop {
            attempts += 1;
            let before = snapshot(&self.changed);
            let read: Vec<(PathBuf, FileState)> = self.changed.iter().cloned().zip(before.iter().cloned()).collect();
            let (files, result) = self.attempt(gpu);
            let after = snapshot(&self.changed);
            let half_written = after.iter().any(|s| matches!(s, None | Some((0, _)))) || before != after;
            if result.is_ok() || !half_written || started.elapsed() + RETRY_PAUSE > self.retry_window {
                break (files, result, read);
            }
            std::thread::sleep(RETRY_PAUSE);
        };
        ReloadDone {
            cache: self.cache,
            changed: self.changed,
            noticed: self.noticed,
            read,
            rebuild: started.elapsed(),
            attempts,
            files,
            result,
            skipped: false,
        }
    }

    /// Whether every changed file is, size and modification time, as the running pipeline's reload read it.
    fn already_running(&self) -> bool {
        !self.changed.is_empty()
            && self.changed.iter().all(|changed| {
                let now = file_state(changed);
                now.is_some() && self.running_read.iter().any(|(path, read)| path == changed && *read == now)
            })
    }

    fn attempt(&mut self, gpu: &Gpu) -> (BTreeSet<PathBuf>, Result<Built, Error>) {
        let sources = Sources::new();
        let loaded = match crate::spec::load_pipeline_into(&sources, &self.path) {
            Ok(loaded) => loaded,
            Err(report) => return (files_read(&self.path, &sources, None, None), Err(report.into())),
        };
        let file = loaded.doc.value.clone();
        let mut overlay = self.overlay.clone();
        let dropped_uniforms = overlay.reconcile(&self.old_file, &file);
        let mut pipeline = Pipeline { loaded };
        pipeline.loaded.doc.value = overlay.apply(&file);
        let reuse = self.scene.as_ref().filter(|reuse| {
            let unchanged = pipeline.loaded.scene.as_ref().is_some_and(|s| s.spec == reuse.spec);
            let meshes_changed =
                reuse.scene.mesh_files.iter().any(|m| self.changed.iter().any(|c| super::watch::same_file(c, m)));
            unchanged && !meshes_changed
        });
        let result = build(gpu, &pipeline, self.output_size, self.shown.as_deref(), &mut self.cache, reuse);
        let scene = result.as_ref().ok().and_then(|(_, scene)| scene.as_ref());
        let files = files_read(&self.path, &sources, Some(&pipeline.loaded), scene);
        let result =
            result.map(|(executor, scene)| Built { file, pipeline, executor, scene, overlay, dropped_uniforms });
        (files, result)
    }
}
