//! Albedo textures of scene objects (`albedo`, decoded once per file) and the rule for meshes without texture
//! coordinates in a plan whose scene shader reads `uv`: an error when the object has a texture to map, a warning
//! naming the fallback (`uv` reads (0, 0)) when it has none.

use std::sync::Arc;

use codespan_reporting::diagnostic::Diagnostic;

use super::mesh_path;
use crate::diag::{self, Report, Sources};
use crate::mesh::MeshWarning;
use crate::spec::image::ImageTexels;
use crate::spec::{MeshSpec, ObjectSpec, SceneSource, SpecPath};

/// The index in `images` of `object`'s albedo texture, decoded (as stored: sRGB-encoded) the first time a file is
/// named and added to `files` (what live mode watches); `None` when it names none. A file that is missing or not an
/// image is an error at the object's `albedo`.
pub(super) fn load(
    source: &SceneSource,
    sources: &Sources,
    at: &SpecPath,
    object: &ObjectSpec,
    images: &mut Vec<Arc<ImageTexels>>,
    files: &mut Vec<std::path::PathBuf>,
) -> Result<Option<usize>, Report> {
    let Some(path) = &object.albedo else { return Ok(None) };
    let full = crate::spec::resolve(&source.dir, path);
    if let Some(index) = images.iter().position(|i| i.path == full) {
        return Ok(Some(index));
    }
    let image = crate::spec::image::decode_image(&full, false).map_err(|message| {
        let span = source.span(&at.field("albedo"));
        Report::single(
            sources,
            Diagnostic::error()
                .with_message(message.to_string())
                .with_labels(vec![diag::primary(&span, "this albedo texture")]),
        )
    })?;
    files.push(full);
    images.push(Arc::new(image));
    Ok(Some(images.len() - 1))
}

/// For a mesh `name` of `object` that has no UVs in a plan reading `uv`: the error when the object has an albedo
/// texture, else one warning per mesh (`warned` says whether it was given).
#[allow(clippy::too_many_arguments)] // one call site; the scene builder's state, passed through
pub(super) fn check_uvs(
    source: &SceneSource,
    sources: &Sources,
    at: &SpecPath,
    object: &ObjectSpec,
    name: &str,
    has_albedo: bool,
    warned: &mut bool,
    warnings: &mut Vec<MeshWarning>,
) -> Result<(), Report> {
    if has_albedo {
        let mesh = source.span(&at.field("mesh"));
        let albedo = source.span(&at.field("albedo"));
        let diagnostic = Diagnostic::error()
            .with_message(format!(
                "mesh `{name}` has no texture coordinates, but a scene shader of this pipeline reads the vertex input \
                 `uv` to map this object's albedo texture"
            ))
            .with_labels(vec![
                diag::primary(&mesh, "this mesh has no UVs"),
                diag::secondary(&albedo, "the texture it cannot map"),
            ])
            .with_notes(vec![
                "help: give every face of the OBJ `vt` coordinates (`f v/vt` or `f v/vt/vn`), use a procedural mesh \
                 (all have UVs), or drop `uv` from the shader's vertex inputs"
                    .into(),
            ]);
        return Err(Report::single(sources, diagnostic));
    }
    if !*warned {
        *warned = true;
        warnings.push(MeshWarning {
            path: match &object.mesh {
                MeshSpec::Obj { path, .. } => mesh_path(&source.dir, path).unwrap_or(path.into()),
                MeshSpec::Procedural(_) => source.dir.clone(), // never: every primitive has UVs
            },
            line: 0,
            message: format!(
                "mesh `{name}` has no texture coordinates: the scene shader's vertex input `uv` reads (0, 0) on it \
                 (the object names no `albedo`, so only a shader that uses `uv` otherwise is affected)"
            ),
        });
    }
    Ok(())
}
