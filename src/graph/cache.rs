//! The shader cache: naga's parse, validation and reflection reused across compiles (several passes of one
//! pipeline, and live reloads where a shader did not change).
//!
//! `#include` expansion always runs — it is cheap, and it is what registers the shader and every include in the
//! *new* compile's [`Sources`] — so spans, file ids and the registry of files read are always the new load's. Only
//! the expensive part is cached, keyed by the shader's path and its expanded text: a shader (or any of its
//! includes) that changed on disk expands to a different text and is parsed again; nothing has to be invalidated.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::diag::{Sources, Span};
use crate::shader::{self, PassStages, Shader, ShaderError};

/// Parsed shaders by path, reused while their expanded text stays the same.
#[derive(Default, Debug, Clone)]
pub struct ShaderCache {
    entries: HashMap<PathBuf, Entry>,
    /// Incremented by every compile: passes of one compile share one [`Shader`] (and so one GPU module).
    generation: u64,
    /// Serve every cached shader as it is, without reading its files again (see [`ShaderCache::frozen`]).
    frozen: bool,
    /// naga parses done (cache misses) since the cache was made; for tests and the live panel.
    pub parses: u64,
}

#[derive(Debug, Clone)]
struct Entry {
    shader: Arc<Shader>,
    generation: u64,
}

impl ShaderCache {
    /// Starts a compile: shaders loaded from now on are re-expanded once (against the new compile's sources).
    pub fn begin_compile(&mut self) {
        self.generation += 1;
    }

    /// The shader at `path`: expanded against `sources` (registering every file it reads there), then parsed,
    /// validated and reflected unless the same path expanded to the same text, read in the same language, before.
    /// `named_at` is where the pipeline names it; `stages` what the pass runs (a `.glsl` file's stage).
    pub fn load(
        &mut self,
        sources: &Sources,
        path: &Path,
        named_at: Option<Span>,
        stages: PassStages,
    ) -> Result<Arc<Shader>, ShaderError> {
        // The language decides whether a cached entry serves; a refused one (GLSL in a Scene pass) never does, and is
        // reported below, located, once the shader's file is registered.
        let language = shader::language::language(path, stages, named_at.as_ref(), &Span::new(0, 0..0));
        if let Some(entry) = self.entries.get(path)
            && (entry.generation == self.generation || self.frozen)
            && language.as_ref().is_ok_and(|l| *l == entry.shader.language)
        {
            return Ok(entry.shader.clone());
        }
        let source = shader::expand(sources, path, named_at.clone())?;
        let language = shader::language::language(path, stages, named_at.as_ref(), &Span::new(source.root, 0..0))?;
        let source = shader::wrap_shadertoy(sources, path, source, language);
        let shader = match self.entries.get(path) {
            Some(entry) if entry.shader.source.text == source.text && entry.shader.language == language => {
                let old = &entry.shader;
                Shader {
                    path: path.to_path_buf(),
                    language,
                    source,
                    module: old.module.clone(),
                    interface: old.interface.clone(),
                }
            }
            _ => {
                self.parses += 1;
                shader::from_expanded(path, source, language)?
            }
        };
        let shader = Arc::new(shader);
        self.entries.insert(path.to_path_buf(), Entry { shader: shader.clone(), generation: self.generation });
        Ok(shader)
    }

    /// A copy that serves the shaders cached now as they are, without reading their files again: for re-planning
    /// what already runs (a panel edit, a window resize) while the files on disk may be mid-edit. Shaders it has
    /// not seen are loaded as usual.
    pub fn frozen(&self) -> Self {
        Self { frozen: true, ..self.clone() }
    }

    /// How many shaders are cached.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing is cached.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHADER: &str =
        "#include \"inc.wgsl\"\n@fragment fn fs_main() -> @location(0) vec4<f32> { return vec4<f32>(K); }\n";

    #[test]
    fn a_hit_registers_every_file_in_the_new_sources_and_a_changed_include_parses_again() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("s.wgsl");
        std::fs::write(&path, SHADER).expect("write");
        std::fs::write(dir.path().join("inc.wgsl"), "const K: f32 = 1.0;\n").expect("write");
        let mut cache = ShaderCache::default();

        cache.begin_compile();
        let first = Sources::new();
        cache.load(&first, &path, None, PassStages::Fragment).expect("loads");
        assert_eq!(cache.parses, 1);

        // A second compile against new sources: served from the cache, but both files are in the new registry,
        // and the shader's spans point into it.
        cache.begin_compile();
        let second = Sources::new();
        let shader = cache.load(&second, &path, None, PassStages::Fragment).expect("loads");
        assert_eq!(cache.parses, 1, "unchanged text is not parsed again");
        let names: Vec<String> =
            second.paths().iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
        assert_eq!(names, ["s.wgsl", "inc.wgsl"]);
        assert_eq!(second.path(shader.source.root), path);
        assert_eq!(second.path(shader.span(0..1).file), dir.path().join("inc.wgsl"), "the include comes first");
        // Twice in one compile: one shared shader, no second expansion.
        let again = cache.load(&second, &path, None, PassStages::Fragment).expect("loads");
        assert!(Arc::ptr_eq(&shader, &again));
        assert_eq!(second.paths().len(), 2);

        // The include changes: the text differs, so it is parsed again.
        std::fs::write(dir.path().join("inc.wgsl"), "const K: f32 = 0.5;\n").expect("write");
        cache.begin_compile();
        cache.load(&Sources::new(), &path, None, PassStages::Fragment).expect("loads");
        assert_eq!(cache.parses, 2);
    }

    /// A `.glsl` file's stage is its pass's: the same file loaded for a Compute pass after a Fullscreen one (in one
    /// compile, or the next) is parsed again as a compute shader, not served as the fragment shader.
    #[test]
    fn a_glsl_file_is_cached_per_stage() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("s.glsl");
        std::fs::write(&path, "#version 450\nvoid main() {}\n").expect("write");
        let mut cache = ShaderCache::default();
        cache.begin_compile();
        let sources = Sources::new();
        let stage = |shader: &Shader| shader.interface.entry_points.iter().map(|e| e.stage).collect::<Vec<_>>();
        let fragment = cache.load(&sources, &path, None, PassStages::Fragment).expect("loads");
        assert_eq!(stage(&fragment), [naga::ShaderStage::Fragment]);
        let compute = cache.load(&sources, &path, None, PassStages::Compute).expect("loads");
        assert_eq!(stage(&compute), [naga::ShaderStage::Compute]);
        assert_eq!(cache.parses, 2);
        cache.begin_compile();
        let compute = cache.load(&Sources::new(), &path, None, PassStages::Compute).expect("loads");
        assert_eq!(stage(&compute), [naga::ShaderStage::Compute]);
        assert_eq!(cache.parses, 2, "the same text in the same stage is not parsed again");
    }
}
