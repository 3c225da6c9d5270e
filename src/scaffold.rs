//! The default pipeline (`pipelines/ssao_toon.ron`), its shaders with their includes and its scene, embedded in the
//! binary, so `pipewright run` and `pipewright` with no arguments work from any directory and after
//! `cargo install`, and `pipewright new NAME` can scaffold a project to start from.
//!
//! Files are only ever written into a directory this module creates (or finds holding exactly these files): never
//! over a file someone else wrote.

use std::path::{Path, PathBuf};

use crate::Error;

/// The default pipeline's path inside a project.
pub const DEFAULT_PIPELINE: &str = "pipelines/ssao_toon.ron";

/// The embedded project: path inside the project → content. Same layout as the repository, so the pipeline's
/// relative paths (`../shaders/...`, `../assets/scenes/default.ron`) hold.
pub const FILES: &[(&str, &str)] = &[
    (DEFAULT_PIPELINE, include_str!("../pipelines/ssao_toon.ron")),
    ("assets/scenes/default.ron", include_str!("../assets/scenes/default.ron")),
    ("shaders/common.wgsl", include_str!("../shaders/common.wgsl")),
    ("shaders/gbuffer.wgsl", include_str!("../shaders/gbuffer.wgsl")),
    ("shaders/ssao_paper.wgsl", include_str!("../shaders/ssao_paper.wgsl")),
    ("shaders/blur_gauss3x3.wgsl", include_str!("../shaders/blur_gauss3x3.wgsl")),
    ("shaders/lighting.wgsl", include_str!("../shaders/lighting.wgsl")),
    ("shaders/toon_lighting.wgsl", include_str!("../shaders/toon_lighting.wgsl")),
    ("shaders/outline_paper.wgsl", include_str!("../shaders/outline_paper.wgsl")),
];

/// Why `pipewright new` (or the built-in pipeline's copy) found no directory to write into.
#[derive(Debug, thiserror::Error)]
pub enum ScaffoldError {
    /// The directory asked for exists.
    #[error("{} already exists; `new` writes only into a new directory", dir.display())]
    Exists {
        /// The directory.
        dir: PathBuf,
    },
    /// Every candidate directory under `root` is taken.
    #[error("no free directory for the built-in pipeline under {}", root.display())]
    NoFreeDirectory {
        /// Where the copy was to go.
        root: PathBuf,
    },
}

/// Writes the embedded project into `dir`, which must not exist yet (`pipewright new`). Returns the pipeline's
/// path in it.
pub fn new_project(dir: &Path) -> Result<PathBuf, Error> {
    if dir.exists() || dir.symlink_metadata().is_ok() {
        return Err(ScaffoldError::Exists { dir: dir.to_path_buf() }.into());
    }
    write_files(dir)?;
    Ok(dir.join(DEFAULT_PIPELINE))
}

fn write_files(dir: &Path) -> Result<(), Error> {
    let io = |path: &Path, source: std::io::Error| Error::Io { action: "write", path: path.to_path_buf(), source };
    for (relative, text) in FILES {
        let path = dir.join(relative);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
        }
        // `create_new`: never replaces a file, even one that appeared since the check.
        let mut file =
            std::fs::OpenOptions::new().write(true).create_new(true).open(&path).map_err(|e| io(&path, e))?;
        std::io::Write::write_all(&mut file, text.as_bytes()).map_err(|e| io(&path, e))?;
    }
    Ok(())
}

/// Whether `dir` holds every embedded file with exactly the embedded content.
fn holds_embedded(dir: &Path) -> bool {
    FILES.iter().all(|(relative, text)| std::fs::read(dir.join(relative)).is_ok_and(|bytes| bytes == text.as_bytes()))
}

/// Where the embedded copy goes: `$XDG_CACHE_HOME/pipewright`, else `~/.cache/pipewright`, else the temp dir.
pub fn cache_root() -> PathBuf {
    let from = |var: &str| std::env::var_os(var).filter(|v| !v.is_empty()).map(PathBuf::from);
    match (from("XDG_CACHE_HOME"), from("HOME")) {
        (Some(cache), _) => cache.join("pipewright"),
        (None, Some(home)) => home.join(".cache").join("pipewright"),
        (None, None) => std::env::temp_dir().join("pipewright"),
    }
}

/// A directory under `root` holding the embedded project: the first `default-VERSION[-N]` that already holds
/// exactly the embedded files, or else the first that does not exist, created and filled. A directory whose
/// files differ (someone edited them) is left alone.
pub fn embedded_project(root: &Path) -> Result<PathBuf, Error> {
    let base = format!("default-{}", env!("CARGO_PKG_VERSION"));
    for n in 0..100 {
        let dir = root.join(if n == 0 { base.clone() } else { format!("{base}-{n}") });
        if dir.exists() {
            if holds_embedded(&dir) {
                return Ok(dir);
            }
            continue;
        }
        write_files(&dir)?;
        return Ok(dir);
    }
    Err(ScaffoldError::NoFreeDirectory { root: root.to_path_buf() }.into())
}

/// `path` when it exists; when it is the default pipeline's relative path and missing (run from another
/// directory, or installed), the embedded copy's pipeline, with a line saying where it is.
pub fn resolve_default(path: &Path) -> Result<PathBuf, Error> {
    if path.exists() || path != Path::new(DEFAULT_PIPELINE) {
        return Ok(path.to_path_buf());
    }
    let dir = embedded_project(&cache_root())?;
    let pipeline = dir.join(DEFAULT_PIPELINE);
    println!(
        "{DEFAULT_PIPELINE} is not in this directory: running the built-in copy in {} (edit it there, or start a \
         project of your own with `pipewright new NAME`)",
        dir.display()
    );
    Ok(pipeline)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_copy_never_goes_over_edited_files_and_is_reused_when_untouched() {
        let root = tempfile::tempdir().expect("temp dir");
        let first = embedded_project(root.path()).expect("written");
        assert!(holds_embedded(&first));
        assert_eq!(embedded_project(root.path()).expect("reused"), first, "an untouched copy is reused");

        // Someone edits the copy: it is theirs now; the next run writes a fresh one beside it.
        let shader = first.join("shaders/toon_lighting.wgsl");
        std::fs::write(&shader, "// mine\n").expect("write");
        let second = embedded_project(root.path()).expect("written");
        assert_ne!(second, first);
        assert_eq!(std::fs::read_to_string(&shader).expect("read"), "// mine\n", "the edit is kept");
        assert!(holds_embedded(&second));
    }

    #[test]
    fn new_refuses_an_existing_path() {
        let root = tempfile::tempdir().expect("temp dir");
        let error = new_project(root.path()).expect_err("exists");
        assert!(error.to_string().contains("already exists"), "{error}");
        let pipeline = new_project(&root.path().join("fresh")).expect("new");
        assert!(pipeline.ends_with(DEFAULT_PIPELINE) && pipeline.exists());
    }

    #[test]
    fn every_include_of_the_embedded_shaders_is_embedded() {
        for (relative, text) in FILES.iter().filter(|(p, _)| p.ends_with(".wgsl")) {
            for line in text.lines().filter(|l| l.trim_start().starts_with("#include")) {
                let name = line.split('"').nth(1).expect("quoted include");
                let included = format!("shaders/{name}");
                assert!(FILES.iter().any(|(p, _)| *p == included), "{relative} includes {name}, not embedded");
            }
        }
    }
}
