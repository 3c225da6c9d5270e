//! The reload transaction: a new pipeline is loaded, checked, planned and built off to the side and swapped in only
//! when every step succeeded; otherwise the last good one keeps rendering and the error is kept for the panel.
//! Panel edits (pass order, enabled, repeat) go through the same path, so a reorder that cannot work is refused with
//! the compiler's reason. No window here: this is what the reload tests drive.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::gpu::{Executor, Gpu};
use crate::graph::{CompileOptions, Plan, ShaderCache};
use crate::scene::{Camera, Scene};
use crate::spec::UniformSpec;
use crate::{Error, Pipeline};

/// An edit the panel makes to the pass chain.
#[derive(Clone, Debug, PartialEq)]
pub enum PassEdit {
    /// Move pass `from` (index in the file's list) to position `to`.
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
    /// The files that triggered it.
    pub changed: Vec<PathBuf>,
}

/// The running pipeline and everything needed to rebuild it.
pub struct LiveSession {
    path: PathBuf,
    output_size: (u32, u32),
    cache: ShaderCache,
    pipeline: Pipeline,
    executor: Executor,
    scene: Option<Scene>,
    /// Uniform values edited in the panel: they survive reloads where the uniform still exists with the same type.
    uniform_edits: BTreeMap<String, UniformSpec>,
    /// The current error (rendered, with file:line), until the next good reload.
    pub error: Option<String>,
    /// The last reload attempt.
    pub last_reload: Option<ReloadOutcome>,
    /// Reload attempts so far (good or bad).
    pub reloads: u64,
}

impl LiveSession {
    /// Loads, plans and builds `path` at `output_size`. Fails only when there is no good pipeline at all yet.
    pub fn open(gpu: &Gpu, path: &Path, output_size: (u32, u32)) -> Result<Self, Error> {
        let mut cache = ShaderCache::default();
        let pipeline = crate::load(path)?;
        let plan = pipeline.compile_with_cache(&CompileOptions::new(output_size.0, output_size.1), &mut cache)?.plan;
        let scene = pipeline.load_scene(&plan)?;
        let executor = Executor::new(gpu, plan, scene.clone())?;
        Ok(Self {
            path: path.to_path_buf(),
            output_size,
            cache,
            pipeline,
            executor,
            scene,
            uniform_edits: BTreeMap::new(),
            error: None,
            last_reload: None,
            reloads: 0,
        })
    }

    /// The executor of the last good pipeline.
    pub fn executor(&self) -> &Executor {
        &self.executor
    }

    /// Mutable access to the executor (camera, uniforms, frames).
    pub fn executor_mut(&mut self) -> &mut Executor {
        &mut self.executor
    }

    /// The last good pipeline (its spec includes the panel's pass edits).
    pub fn pipeline(&self) -> &Pipeline {
        &self.pipeline
    }

    /// The plan running now.
    pub fn plan(&self) -> &Plan {
        self.executor.plan()
    }

    /// Every file whose change should trigger a reload: the pipeline, its scene, every shader and include, meshes.
    pub fn watched_files(&self) -> Vec<PathBuf> {
        let mut files = self.pipeline.loaded.sources.paths();
        if let Some(scene) = &self.scene {
            files.extend(scene.mesh_files.iter().cloned());
        }
        if !files.contains(&self.path) {
            files.push(self.path.clone());
        }
        files.sort();
        files.dedup();
        files
    }

    /// Sets a uniform from the panel; remembered across reloads.
    pub fn set_uniform(&mut self, name: &str, value: UniformSpec) {
        if self.executor.set_uniform(name, value.clone()) {
            self.uniform_edits.insert(name.to_owned(), value);
        }
    }

    /// Forgets the panel's value of `name` and goes back to the file's.
    pub fn reset_uniform(&mut self, name: &str) {
        self.uniform_edits.remove(name);
        if let Some(spec) = self.pipeline.loaded.doc.value.uniforms.get(name).cloned() {
            self.executor.set_uniform(name, spec);
        }
    }

    /// Re-reads the files after `changed` changed on disk and swaps the result in if it is good.
    pub fn reload(&mut self, gpu: &Gpu, changed: &[PathBuf], noticed: Instant) -> &ReloadOutcome {
        self.cache.invalidate(changed);
        let result = crate::load(&self.path).and_then(|pipeline| {
            let scene_changed = self.scene_files().iter().any(|f| changed.iter().any(|c| same_file(c, f)));
            self.build(gpu, pipeline, !scene_changed)
        });
        self.finish(result, changed.to_vec(), noticed)
    }

    /// Applies a panel edit to the pass chain; refused (with the reason) when the new chain does not plan.
    pub fn edit(&mut self, gpu: &Gpu, edit: &PassEdit) -> Result<(), String> {
        let mut pipeline = self.pipeline.clone();
        apply_edit(&mut pipeline.loaded.doc.value.passes, edit)?;
        match self.build(gpu, pipeline, true) {
            Ok(()) => Ok(()),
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
        let old = self.output_size;
        self.output_size = output_size;
        let result = self.build(gpu, self.pipeline.clone(), true);
        if result.is_err() {
            self.output_size = old;
        }
        result
    }

    fn scene_files(&self) -> Vec<PathBuf> {
        let mut files = Vec::new();
        if let Some(scene) = &self.pipeline.loaded.scene {
            files.push(self.pipeline.loaded.sources.path(scene.file));
        }
        if let Some(scene) = &self.scene {
            files.extend(scene.mesh_files.iter().cloned());
        }
        files
    }

    /// Plans and builds `pipeline`; swaps it in on success. `reuse_scene`: the scene files did not change, so the
    /// loaded meshes are kept (a shader edit does not reload meshes).
    fn build(&mut self, gpu: &Gpu, mut pipeline: Pipeline, reuse_scene: bool) -> Result<(), Error> {
        for (name, value) in &self.uniform_edits {
            if let Some(spec) = pipeline.loaded.doc.value.uniforms.get_mut(name)
                && std::mem::discriminant(spec) == std::mem::discriminant(value)
            {
                *spec = value.clone();
            }
        }
        let options = CompileOptions::new(self.output_size.0, self.output_size.1);
        let plan = pipeline.compile_with_cache(&options, &mut self.cache)?.plan;
        let scene = match (&self.scene, reuse_scene) {
            (Some(scene), true) if plan.attributes == self.executor.plan().attributes => Some(scene.clone()),
            _ => pipeline.load_scene(&plan)?,
        };
        let camera: Camera = self.executor.camera();
        let time = self.executor.time;
        let mut executor = Executor::new(gpu, plan, scene.clone())?;
        // The camera survives a reload unless the scene file itself changed.
        if reuse_scene {
            executor.set_camera(camera);
        }
        executor.time = time;
        self.executor = executor;
        self.pipeline = pipeline;
        self.scene = scene;
        Ok(())
    }

    fn finish(&mut self, result: Result<(), Error>, changed: Vec<PathBuf>, noticed: Instant) -> &ReloadOutcome {
        self.reloads += 1;
        let ok = result.is_ok();
        match result {
            Ok(()) => self.error = None,
            Err(error) => {
                let text = error.to_string();
                eprintln!("reload failed; still rendering the last good pipeline:\n{text}");
                self.error = Some(text);
            }
        }
        self.last_reload.insert(ReloadOutcome { ok, latency: noticed.elapsed(), changed })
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

fn same_file(a: &Path, b: &Path) -> bool {
    let canon = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    a == b || canon(a) == canon(b)
}
