//! The pipeline contract of the suite (`assets/hard-cases.ron`): which textures of a pipeline the checks read
//! (AO, the shaded image, view depth) and which uniforms are lengths. Data, like the pipelines: nothing in the code
//! names a pipeline's texture or uniform.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::checks::Check;
use super::error::HardCaseError;

/// The contract file, relative to the project root.
pub const CONTRACT_FILE: &str = "assets/hard-cases.ron";

/// What the suite reads from a pipeline, by name (see the comments in [`CONTRACT_FILE`]).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Contract {
    /// The AO texture the AO checks judge.
    pub ao: String,
    /// The AO textures whose texels must lie in [0, 1].
    pub ao_range: Vec<String>,
    /// The shaded image before any outline.
    pub shaded: String,
    /// Linear view-space depth.
    pub view_depth: String,
    /// Uniforms that are lengths in view units (scaled with the scene).
    pub length_uniforms: Vec<String>,
    /// The documented properties of the paper's method that the table shows as failures (the first match is the
    /// one a failure is attributed to).
    pub known_properties: Vec<KnownProperty>,
}

/// A failure that is a property of the paper's method (or of a variant that keeps that part of it), not a bug: the
/// suite reports it as [`super::Status::Known`] for every pipeline whose plan runs `shader`; a pipeline running
/// `fixed_by` instead passes the same check on the same scenes.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KnownProperty {
    /// The shader (file name under `shaders/`) that has the property.
    pub shader: String,
    /// Scenes where it shows.
    pub scenes: Vec<String>,
    /// The checks it fails.
    pub checks: Vec<Check>,
    /// Why, in a sentence.
    pub why: String,
    /// The shader (file name) that fixes it.
    pub fixed_by: String,
}

impl KnownProperty {
    fn covers(&self, shaders: &[String], scene: &str, check: Check) -> bool {
        shaders.contains(&self.shader) && self.scenes.iter().any(|s| s == scene) && self.checks.contains(&check)
    }

    /// Whether a pipeline whose plan runs `shaders` is one of this property's fixes (runs `fixed_by`, not `shader`).
    pub fn fixed_in(&self, shaders: &[String]) -> bool {
        shaders.contains(&self.fixed_by) && !shaders.contains(&self.shader)
    }
}

impl Contract {
    /// Reads `root`'s [`CONTRACT_FILE`].
    pub fn load(root: &Path) -> Result<Self, HardCaseError> {
        let path: PathBuf = root.join(CONTRACT_FILE);
        let failed = |reason: String| HardCaseError::Contract { path: path.clone(), reason };
        let text = crate::fsio::read_text(&path, crate::fsio::FileKind::Scene).map_err(|e| failed(e.to_string()))?;
        Self::parse(&text).map_err(|e| failed(e.to_string()))
    }

    /// The known property covering a failure of `check` on `scene` by a pipeline whose plan runs `shaders`, if any.
    pub fn known_property(&self, shaders: &[String], scene: &str, check: Check) -> Option<&KnownProperty> {
        self.known_properties.iter().find(|k| k.covers(shaders, scene, check))
    }

    /// Parses the contract's RON text; the error names line and column.
    pub fn parse(text: &str) -> Result<Self, ContractSyntax> {
        ron::from_str(text).map_err(|e| ContractSyntax {
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
    }
}

/// Where and why the contract's RON does not parse.
#[derive(Debug, thiserror::Error)]
#[error("{line}:{column}: {message}")]
pub struct ContractSyntax {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// RON's message.
    pub message: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_contract_parses_and_names_every_role() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let contract = Contract::load(root).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(contract.ao, "ao");
        assert!(contract.ao_range.contains(&contract.ao), "the judged AO is range-checked too");
        assert!(!contract.length_uniforms.is_empty());
        let toon = contract.known_property(&["toon_lighting.wgsl".into()], "toon_band_edge", Check::BandEdge);
        assert_eq!(toon.map(|k| k.fixed_by.as_str()), Some("toon_lighting_stable.wgsl"));
        assert!(
            contract.known_property(&["toon_lighting_stable.wgsl".into()], "toon_band_edge", Check::BandEdge).is_none()
        );
    }

    #[test]
    fn an_unknown_role_is_an_error_with_its_place() {
        let error = Contract::parse(
            "(ao: \"ao\", ao_range: [], shaded: \"lit\", view_depth: \"d\", length_uniforms: [], \
             known_properties: [], albedo: \"x\")",
        )
        .expect_err("unknown field")
        .to_string();
        assert!(error.starts_with("1:") && error.contains("albedo"), "{error}");
    }
}
