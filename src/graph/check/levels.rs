//! Constant mip levels: `textureSampleLevel(t, s, uv, 3.0)` or `textureLoad(t, xy, 3)` with a constant level at or
//! past the level count of the texture `t` binds is an error naming the texture's `mips` in the file and the call in
//! the shader (the device would clamp or read level 0 without a word). A texture bound as one level (the level a
//! `mip: Down` / `Up` pass reads of what it writes) has one level.

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::error::GraphError;
use crate::graph::plan::TextureId;
use crate::graph::resolve::Tables;
use crate::shader::{Shader, TextureBinding};
use crate::spec::SpecPath;

impl Compiler<'_> {
    /// Every constant level the shader samples or loads a bound texture at, against its level count.
    pub(super) fn check_constant_levels(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        shader: &Shader,
        bound: &[(TextureBinding, TextureId)],
        one_level: &[TextureId],
    ) {
        for use_ in &shader.interface.constant_levels {
            let Some((_, t)) = bound.iter().find(|(b, _)| b.name == use_.texture) else { continue };
            let texture = &tables.textures[t.0];
            let (count, how) = if one_level.contains(t) {
                (1, "is bound as the one level this pass reads of what it writes".to_owned())
            } else {
                let count = texture.mip_levels;
                (count, format!("has {count} mip level{}", if count == 1 { "" } else { "s" }))
            };
            if use_.level < f64::from(count) {
                continue;
            }
            let path = SpecPath::root().field("textures").key(&texture.name);
            let spec = self.pipeline.doc.value.textures.get(&texture.name);
            let ron_path = if spec.is_some_and(|s| s.mips.is_some()) { path.field("mips") } else { path };
            self.errors.push(GraphError::Mismatch {
                message: format!(
                    "pass `{}` reads level {} of `{}`, which {how} (the last is level {})",
                    at.name(),
                    use_.level,
                    texture.name,
                    count.saturating_sub(1)
                ),
                ron: self.span(&ron_path),
                ron_label: format!("`{}` {how}", texture.name),
                wgsl: shader.span(use_.span.clone()),
                wgsl_label: format!("level {}", use_.level),
                help: Some(format!(
                    "give `{}` more levels (`mips: Full` or `Levels(n)`) or read a level below {count}",
                    texture.name
                )),
            });
        }
    }
}
