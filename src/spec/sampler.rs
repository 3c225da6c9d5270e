//! Samplers as the pipeline file declares them: filter, address mode and, for a comparison sampler, its compare
//! function.

use serde::Deserialize;

/// A sampler.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct SamplerSpec {
    /// Minification and magnification filter.
    #[serde(default)]
    pub filter: Filter,
    /// Address mode on both axes.
    #[serde(default)]
    pub address: AddressMode,
    /// A comparison sampler (WGSL `sampler_comparison`, `textureSampleCompare`): the function a sample compares the
    /// reference value against each texel with (`reference OP texel`), 1.0 where it holds, filtered like any sample.
    #[serde(default)]
    pub compare: Option<Compare>,
}

/// Texture filter.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum Filter {
    #[default]
    Linear,
    Nearest,
}

/// Texture address mode.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum AddressMode {
    #[default]
    ClampToEdge,
    Repeat,
    MirrorRepeat,
}

/// The compare function of a comparison sampler: a sample is 1.0 where `reference OP texel` holds, else 0.0.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
pub enum Compare {
    Never,
    Less,
    LessEqual,
    Equal,
    GreaterEqual,
    Greater,
    NotEqual,
    Always,
}
