//! Why a bench, figure, tune or reference pool could not run ([`BenchError`]): what the bench itself refuses, as
//! opposed to the files it loads (those are [`crate::Error::File`]).

use std::path::PathBuf;

use super::metrics::MetricError;

/// What a bench refuses, with the words the user reads.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A texture named by `--ao` (or a tuned size) is not in the pipeline.
    #[error("no texture named `{name}`")]
    NoTexture {
        /// The name asked for.
        name: String,
    },
    /// The pipeline draws no scene, so there is no AO.
    #[error("{label}: the pipeline draws no scene, so there is no AO{}", if *to_judge { " to judge" } else { "" })]
    NoScene {
        /// The point or pipeline.
        label: String,
        /// Said as "no AO to judge" (the bench) rather than "no AO" (the figure).
        to_judge: bool,
    },
    /// The AO and its reference differ in size.
    #[error(transparent)]
    Metric(#[from] MetricError),
    /// Something of one point or pipeline failed.
    #[error("{label}: {source}")]
    At {
        /// The point or pipeline (and the texture).
        label: String,
        /// What failed.
        source: Box<BenchError>,
    },
    /// A texture the reference stands in for is not at the reference's size.
    #[error(
        "`{name}` is {}×{}, the reference {}×{}: the reference cannot stand in for it",
        texture[0], texture[1], reference[0], reference[1]
    )]
    StandInSize {
        /// The texture.
        name: String,
        /// Its size.
        texture: [u32; 2],
        /// The reference's size.
        reference: [u32; 2],
    },
    /// A sweep point names a pipeline file the bench did not load.
    #[error("sweep point {label} names a pipeline not loaded")]
    NotLoaded {
        /// The point.
        label: String,
    },
    /// A pooled reference was not kept.
    #[error("the reference {label} was not kept")]
    NotKept {
        /// The reference's key, in words.
        label: String,
    },
    /// A file a reference is keyed by could not be read.
    #[error("cannot read {} to key its reference: {reason}", file.display())]
    Key {
        /// The file.
        file: PathBuf,
        /// Why.
        reason: String,
    },
    /// `figure` was given no pipeline.
    #[error("the figure needs at least one pipeline")]
    NoPipeline,
    /// `tune` was given no train scene.
    #[error("tune needs at least one train scene")]
    NoTrainScene,
    /// The pipeline has nothing `tune` can vary.
    #[error(
        "nothing to tune in {}: its AO passes ({passes}) read no uniform with both `min` and `max`, none repeats \
         over its own output, and the AO texture has no `size: Relative(..)`",
        pipeline.display()
    )]
    NothingToTune {
        /// The pipeline file.
        pipeline: PathBuf,
        /// Its AO passes, comma-separated.
        passes: String,
    },
    /// A bench measured no point with AO.
    #[error("the bench measured no point")]
    NoPoint,
    /// The validation bench measured fewer than two points.
    #[error("the validation bench measured fewer than two points")]
    FewValidationPoints,
    /// The tuned values could not be written into the pipeline's text.
    #[error("cannot edit {}: {reason}", path.display())]
    Edit {
        /// The pipeline file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A tuned value is not a number.
    #[error("`{name}` value `{value}` is not a number")]
    NotANumber {
        /// The setting.
        name: String,
        /// Its value.
        value: String,
    },
}
