//! Where a texture's version right after a pass lives in a plan: the pass's place in the frame and the GPU texture
//! holding that version, so a caller can copy it out mid-frame (`render --texture NAME@PASS --out-dir`) and read
//! several intermediates from one frame.

use super::plan::{PhysicalId, Plan, PlannedPassKind, TextureId};

/// A texture's version right after a pass: copy `level` of `physical` once pass `after` (a position in
/// [`Plan::passes`]) has run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CapturePoint {
    /// Position in [`Plan::passes`] after which to copy.
    pub after: usize,
    /// The GPU texture holding the version then.
    pub physical: PhysicalId,
    /// The mip level to copy.
    pub level: u32,
}

/// Why a texture cannot be taken right after a pass of this plan.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CaptureError {
    /// The file has no pass of that name.
    #[error("the pipeline has no pass `{pass}`")]
    NoPass {
        /// The name asked for.
        pass: String,
    },
    /// The pass is in the file but does not run in this plan.
    #[error("pass `{pass}` does not run in this frame ({reason})")]
    Culled {
        /// Its name.
        pass: String,
        /// Why ([`super::CullReason`]).
        reason: String,
    },
    /// No pass that runs uses the texture, so it has no GPU texture.
    #[error("texture `{texture}` is not allocated in this frame: nothing that runs uses it")]
    NotAllocated {
        /// Its name.
        texture: String,
    },
    /// The level does not exist.
    #[error("texture `{texture}` has {levels} mip level(s); level {level} does not exist")]
    NoLevel {
        /// Its name.
        texture: String,
        /// Its levels.
        levels: u32,
        /// The level asked for.
        level: u32,
    },
}

impl Plan {
    /// Where `texture`'s version right after pass `pass` (its name) is: the GPU texture that pass or the last one
    /// before it wrote the texture into, or, when none did, the texture's own (what it started the frame with). The
    /// caller must retain the texture ([`crate::graph::CompileOptions::retained`]) so no later texture shares its
    /// memory before the copy.
    pub fn capture_point(&self, texture: TextureId, pass: &str, level: u32) -> Result<CapturePoint, CaptureError> {
        let logical = &self.textures[texture.0];
        let Some(after) = self.passes.iter().position(|p| p.name == pass) else {
            return Err(match self.culled.iter().find(|c| c.name == pass) {
                Some(culled) => CaptureError::Culled { pass: pass.to_owned(), reason: culled.reason.to_string() },
                None => CaptureError::NoPass { pass: pass.to_owned() },
            });
        };
        if level >= logical.mip_levels.max(1) {
            return Err(CaptureError::NoLevel { texture: logical.name.clone(), levels: logical.mip_levels, level });
        }
        let Some(&first) = logical.physical.first() else {
            return Err(CaptureError::NotAllocated { texture: logical.name.clone() });
        };
        let mut physical = first;
        for planned in &self.passes[..=after] {
            let depth = match &planned.kind {
                PlannedPassKind::Scene { depth: Some(d), .. } => Some(*d),
                _ => None,
            };
            for iteration in 0..planned.repeat {
                let mut written = planned.iteration(iteration).writes.iter().copied().chain(depth);
                if let Some(last) = written.rfind(|p| self.physical[p.0].logical == texture) {
                    physical = last;
                }
            }
        }
        Ok(CapturePoint { after, physical, level })
    }
}
