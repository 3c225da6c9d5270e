//! Mip levels of a pass (`mip`): which level of its targets each iteration writes, and which level of a texture it
//! both reads and writes is bound for reading. `At(n)` needs `n` below every target's level count; `Down` and `Up`
//! need targets with at least two levels, one level count among them, no `repeat` and no depth target; a pass that
//! reads a texture it writes must be `Down` or `Up` (another mode would bind the level it writes). A scene pass draws
//! into level 0 only.

use super::pass::PassAt;
use crate::graph::compiler::Compiler;
use crate::graph::plan::TextureId;
use crate::graph::resolve::Tables;
use crate::spec::Mip;

/// What a pass's `mip` resolves to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(in crate::graph) struct PassMip {
    /// The level written by each iteration, in order (one entry unless the pass runs per level).
    pub(in crate::graph) levels: Vec<u32>,
    /// For a texture the pass reads and writes, the level read relative to the one written (−1 for `Down`, +1 for
    /// `Up`); 0 otherwise.
    pub(in crate::graph) neighbour: i32,
}

impl PassMip {
    /// Level 0, once.
    pub(in crate::graph) fn base() -> Self {
        Self { levels: vec![0], neighbour: 0 }
    }

    /// Whether the pass runs once per level.
    pub(in crate::graph) fn per_level(&self) -> bool {
        self.neighbour != 0
    }
}

impl Compiler<'_> {
    /// Resolves the pass's `mip` against its targets `writes` (colour or storage) and the textures it lists in
    /// `reads`; `None` (with an error) when the combination cannot run.
    pub(super) fn check_mip(
        &mut self,
        at: &PassAt,
        tables: &Tables,
        writes: &[TextureId],
        listed: &[TextureId],
    ) -> Option<PassMip> {
        let mip = at.spec.common.mip;
        let span = self.span(&at.base.field("mip"));
        let self_read = listed.iter().find(|t| writes.contains(t)).map(|t| tables.textures[t.0].name.clone());
        if mip == Mip::Base {
            return Some(PassMip::base());
        }
        if at.is_scene() {
            self.invalid(span, "a Scene pass draws into level 0 of its targets", "here", None);
            return None;
        }
        let counts: Vec<u32> = writes.iter().map(|t| tables.textures[t.0].mip_levels).collect();
        let Some(&levels) = counts.iter().min() else { return Some(PassMip::base()) };
        match mip {
            Mip::Base => Some(PassMip::base()),
            Mip::At(level) => {
                if level >= levels {
                    self.invalid(
                        span,
                        format!("pass `{}` writes level {level}, but its targets have {levels} level(s)", at.name()),
                        "this level",
                        Some("give the targets `mips: Full` or more `Levels(n)`".into()),
                    );
                    return None;
                }
                if let Some(name) = self_read {
                    self.invalid(
                        span,
                        format!("pass `{}` writes level {level} of `{name}` and also reads `{name}`", at.name()),
                        "this level",
                        Some("`mip: Down` or `mip: Up` read the neighbouring level of what they write".into()),
                    );
                    return None;
                }
                Some(PassMip { levels: vec![level], neighbour: 0 })
            }
            Mip::Down | Mip::Up => self.check_chain(at, mip, &counts, levels),
        }
    }

    /// `Down` or `Up` over targets with `counts` levels (their minimum is `levels`).
    fn check_chain(&mut self, at: &PassAt, mip: Mip, counts: &[u32], levels: u32) -> Option<PassMip> {
        let span = self.span(&at.base.field("mip"));
        if counts.iter().any(|c| *c != levels) {
            self.invalid(
                span,
                format!("the targets of pass `{}` have different level counts: {counts:?}", at.name()),
                "runs once per level",
                Some("give every target of a per-level pass the same `mips`".into()),
            );
            return None;
        }
        if levels < 2 {
            self.invalid(
                span,
                format!("pass `{}` runs once per level, but its targets have one level", at.name()),
                "here",
                Some("give the targets `mips: Full` or `mips: Levels(n)` with n ≥ 2".into()),
            );
            return None;
        }
        if at.spec.common.repeat != 1 {
            self.invalid(
                self.span(&at.base.field("repeat")),
                format!("pass `{}` runs once per level; it cannot also `repeat`", at.name()),
                "here",
                None,
            );
            return None;
        }
        Some(match mip {
            Mip::Down => PassMip { levels: (1..levels).collect(), neighbour: -1 },
            _ => PassMip { levels: (0..levels - 1).rev().collect(), neighbour: 1 },
        })
    }
}
