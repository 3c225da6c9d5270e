//! Scene set files (`--scenes SET`): the scene files a configuration may be fitted on (`train`) and the ones it is
//! judged on (`validation`), kept apart so a figure from the validation split is one the settings were not chosen on.
//!
//! ```ron
//! // comment
//! (
//!     train: ["../default.ron", "../bench/bunny.ron"],
//!     validation: ["../ao/beetle.ron"],
//! )
//! ```
//!
//! Paths are relative to the set file. Every scene named is read and parsed when the set loads, so a missing or
//! broken scene is reported at the entry that names it; a scene listed twice (in one split or in both) is an error
//! at its second entry, and the train split must name at least one scene. `validation` may be empty (`[]`).

use std::path::{Path, PathBuf};

use codespan_reporting::diagnostic::Diagnostic;
use serde::Deserialize;

use crate::diag::{self, Report, Sources};
use crate::fsio::FileKind;
use crate::spec::{Document, SpecPath, load_scene_file, parse_document, read_source_as, resolve};

/// The file as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneSetSpec {
    /// Scene files to fit on, relative to the set file.
    pub train: Vec<String>,
    /// Scene files to judge on, relative to the set file; may be empty.
    pub validation: Vec<String>,
}

/// Which split a scene belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Split {
    /// Fitted on (tuning chooses settings by this split's error); also every scene of a bench without a split.
    Train,
    /// Judged on only: the headline figures.
    Validation,
}

impl Split {
    /// `train` or `validation`.
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Validation => "validation",
        }
    }
}

/// A loaded set: the scene files of each split, resolved against the set file's folder.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSet {
    /// The set file.
    pub path: PathBuf,
    /// The train split, in the file's order.
    pub train: Vec<PathBuf>,
    /// The validation split, in the file's order.
    pub validation: Vec<PathBuf>,
}

/// Reads the set file at `path` and every scene file it names (see the module for what is refused).
pub fn load_scene_set(path: &Path) -> Result<SceneSet, Report> {
    let sources = Sources::new();
    let (file, text) = read_source_as(&sources, path, None, FileKind::SceneSet).map_err(|e| e.into_report(&sources))?;
    let doc: Document<SceneSetSpec> = parse_document(file, path, &text).map_err(|e| e.into_report(&sources))?;
    let mut diagnostics = Vec::new();
    let mut seen: Vec<(PathBuf, Split)> = Vec::new();
    let mut splits = (Vec::new(), Vec::new());
    for (split, entries) in [(Split::Train, &doc.value.train), (Split::Validation, &doc.value.validation)] {
        for (index, entry) in entries.iter().enumerate() {
            let at = doc.span(&SpecPath::root().field(split.name()).index(index));
            let scene = resolve(doc.dir(), entry);
            let identity = std::fs::canonicalize(&scene).unwrap_or_else(|_| scene.clone());
            if let Some((_, first)) = seen.iter().find(|(p, _)| *p == identity) {
                let why = if *first == split {
                    format!("listed twice in `{}`", split.name())
                } else {
                    "in both `train` and `validation`: a scene judged on must not be one the settings are fitted on"
                        .to_owned()
                };
                diagnostics.push(
                    Diagnostic::error()
                        .with_message(format!("scene set: {} is {why}", scene.display()))
                        .with_labels(vec![diag::primary(&at, "listed again here")]),
                );
                continue;
            }
            seen.push((identity, split));
            match load_scene_file(&sources, &scene, Some(at)) {
                Ok(_) => match split {
                    Split::Train => splits.0.push(scene),
                    Split::Validation => splits.1.push(scene),
                },
                Err(report) => diagnostics.extend(report.diagnostics),
            }
        }
    }
    if doc.value.train.is_empty() {
        let at = doc.span(&SpecPath::root().field("train"));
        diagnostics.push(
            Diagnostic::error()
                .with_message("scene set: the train split names no scene")
                .with_labels(vec![diag::primary(&at, "at least one scene file")]),
        );
    }
    if !diagnostics.is_empty() {
        return Err(Report { diagnostics, sources });
    }
    Ok(SceneSet { path: path.to_path_buf(), train: splits.0, validation: splits.1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = "(camera: (eye: (0.0, 1.0, 3.0), target: (0.0, 0.0, 0.0), fov_y_degrees: 50.0), objects: [(mesh: Sphere(radius: 1.0))])";

    fn project() -> tempfile::TempDir {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::create_dir_all(dir.path().join("scenes/sets")).expect("dirs");
        for name in ["a", "b", "c"] {
            std::fs::write(dir.path().join(format!("scenes/{name}.ron")), SCENE).expect("scene");
        }
        dir
    }

    fn load(dir: &Path, text: &str) -> Result<SceneSet, String> {
        let path = dir.join("scenes/sets/s.ron");
        std::fs::write(&path, text).expect("write set");
        load_scene_set(&path).map_err(|report| report.render())
    }

    #[test]
    fn a_set_resolves_its_splits_against_its_folder() {
        let dir = project();
        let set = load(dir.path(), "// two and one\n(train: [\"../a.ron\", \"../b.ron\"], validation: [\"../c.ron\"])")
            .expect("loads");
        let scenes = dir.path().join("scenes");
        assert_eq!(set.train, [scenes.join("a.ron"), scenes.join("b.ron")]);
        assert_eq!(set.validation, [scenes.join("c.ron")]);
        let empty = load(dir.path(), "(train: [\"../a.ron\"], validation: [])").expect("loads");
        assert!(empty.validation.is_empty());
    }

    #[test]
    fn bad_sets_are_located_errors() {
        let dir = project();
        let cases = [
            // A missing scene: its entry, line 2 column 23.
            ("(train: [\"../a.ron\"],\n validation: [\"../a.ron\", \"../nope.ron\"])", "s.ron:2:"),
            ("(train: [\"../a.ron\", \"../a.ron\"], validation: [])", "listed twice in `train`"),
            ("(train: [\"../a.ron\"], validation: [\"../b.ron\", \"../a.ron\"])", "in both `train` and `validation`"),
            ("(train: [], validation: [\"../a.ron\"])", "the train split names no scene"),
            ("(train: [\"../a.ron\"], validaton: [])", "validaton"),
            ("(train: [\"../a.ron\"])", "validation"),
        ];
        for (text, expected) in cases {
            let error = load(dir.path(), text).expect_err(text);
            assert!(error.contains(expected), "{text}: {error}");
            assert!(error.contains("s.ron:"), "{text}: located in the set file: {error}");
        }
        let missing = load(dir.path(), cases[0].0).expect_err("missing");
        assert!(missing.contains("s.ron:2:27") && missing.contains("nope.ron"), "{missing}");
        // A scene that does not parse is reported in the scene file itself.
        std::fs::write(dir.path().join("scenes/b.ron"), "(objects: [(mesh: Sphere(radius: 1.0)), oops])")
            .expect("scene");
        let error = load(dir.path(), "(train: [\"../b.ron\"], validation: [])").expect_err("bad scene");
        assert!(error.contains("b.ron:1:"), "{error}");
    }
}
