//! The pipeline contract of the suite (`assets/hard-cases.ron`): which textures of a pipeline the checks read
//! (AO, the shaded image, view depth) and which uniforms are lengths. Data, like the pipelines: nothing in the code
//! names a pipeline's texture or uniform.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::HardCaseError;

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
}

impl Contract {
    /// Reads `root`'s [`CONTRACT_FILE`].
    pub fn load(root: &Path) -> Result<Self, HardCaseError> {
        let path: PathBuf = root.join(CONTRACT_FILE);
        let failed = |reason: String| HardCaseError::Contract { path: path.clone(), reason };
        let text = crate::fsio::read_text(&path, crate::fsio::FileKind::Scene).map_err(|e| failed(e.to_string()))?;
        Self::parse(&text).map_err(failed)
    }

    /// Parses the contract's RON text; the error names line and column.
    pub fn parse(text: &str) -> Result<Self, String> {
        ron::from_str(text).map_err(|e| format!("{}:{}: {}", e.span.start.line, e.span.start.col, e.code))
    }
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
    }

    #[test]
    fn an_unknown_role_is_an_error_with_its_place() {
        let error = Contract::parse(
            "(ao: \"ao\", ao_range: [], shaded: \"lit\", view_depth: \"d\", \
                                     length_uniforms: [], albedo: \"x\")",
        )
        .expect_err("unknown field");
        assert!(error.starts_with("1:") && error.contains("albedo"), "{error}");
    }
}
