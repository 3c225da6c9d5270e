//! Stage 3, culling: backwards from the output, keep each pass that writes something a kept pass (or the output)
//! needs (a texture with mips stays needed above a pass that writes it: each pass writes one level; so does a layered
//! texture above a pass that writes some of its layers; a storage buffer
//! stays needed above every pass that writes it, which writes some of its elements). Persistent textures read before they are written carry a need into the end of the previous frame, so the
//! walk repeats until that set stops growing.

use std::collections::BTreeSet;

use super::check::Checked;
use super::plan::{BufferId, TextureId};
use super::resolve::Resolved;

/// For each pass of the file, whether it survives culling: the stage's value.
pub(super) struct Kept(pub(super) Vec<bool>);

/// For each pass of the file, whether it survives culling (passes after `stop_index` and unchecked ones never do).
pub(super) fn needed(checked: &[Option<Checked>], resolved: &Resolved) -> Kept {
    let textures = &resolved.tables.textures;
    let mut keep = vec![false; checked.len()];
    let mut carried: BTreeSet<TextureId> = BTreeSet::new();
    let mut carried_buffers: BTreeSet<BufferId> = BTreeSet::new();
    loop {
        let mut needed: BTreeSet<TextureId> = carried.clone();
        let mut needed_buffers: BTreeSet<BufferId> = carried_buffers.clone();
        needed.insert(resolved.output);
        for index in (0..=resolved.stop_index.min(checked.len().saturating_sub(1))).rev() {
            let Some(Some(pass)) = checked.get(index) else { continue };
            if pass.written().any(|t| needed.contains(&t))
                || pass.buffers_written().any(|b| needed_buffers.contains(&b))
            {
                keep[index] = true;
            }
            if keep[index] {
                // A pass writes one level of a texture with mips, or some layers of a layered one: the other levels
                // and layers are still needed.
                let whole = |t: &TextureId| {
                    textures[t.0].mip_levels == 1
                        && pass.layers.len() as u32 == super::dimension::layers(textures[t.0].dimension)
                };
                for written in pass.written().filter(whole) {
                    needed.remove(&written);
                }
                needed.extend(pass.read());
                // A buffer is never wholly overwritten (a pass writes some elements): its writers stay needed.
                needed_buffers.extend(pass.buffers_read());
            }
        }
        let next: BTreeSet<TextureId> = needed.into_iter().filter(|t| textures[t.0].persistent).collect();
        let grown: BTreeSet<TextureId> = carried.union(&next).copied().collect();
        let buffers = &resolved.tables.buffers;
        let next_buffers: BTreeSet<BufferId> =
            needed_buffers.into_iter().filter(|b| buffers[b.0].spec.persistent).collect();
        let grown_buffers: BTreeSet<BufferId> = carried_buffers.union(&next_buffers).copied().collect();
        if grown == carried && grown_buffers == carried_buffers {
            return Kept(keep);
        }
        carried = grown;
        carried_buffers = grown_buffers;
    }
}
