//! Transient aliasing: GPU textures whose lifetimes within a frame do not overlap, and whose format and size match,
//! share one allocation. Persistent textures, textures with initial content, the output and the textures the caller
//! retains for reading back are never shared: their content must outlive the frame (or be there before its first
//! pass). [`Plan::readable`] refuses a read of any other texture that a later one overwrote.

use super::error::ReadError;
use super::plan::{PhysicalId, Plan, PlannedPassKind, TextureId};

/// First and last pass (positions in `Plan::passes`) that touch a GPU texture; `None` when no pass does.
pub fn lifetimes(plan: &Plan) -> Vec<Option<(usize, usize)>> {
    let mut spans: Vec<Option<(usize, usize)>> = vec![None; plan.physical.len()];
    let mut touch = |p: PhysicalId, at: usize| {
        let span = &mut spans[p.0];
        *span = Some(span.map_or((at, at), |(first, last)| (first.min(at), last.max(at))));
    };
    for (at, pass) in plan.passes.iter().enumerate() {
        for targets in &pass.targets {
            targets.reads.iter().chain(&targets.writes).chain(&targets.storage).for_each(|p| touch(*p, at));
        }
        if let PlannedPassKind::Scene { depth: Some(d), .. } = &pass.kind {
            touch(*d, at);
        }
    }
    spans
}

/// Assigns every GPU texture an allocation (greedy by first use). Without `reuse`, each gets its own.
pub fn assign(plan: &Plan, reuse: bool) -> Vec<usize> {
    let spans = lifetimes(plan);
    let pinned = |p: usize| {
        let physical = &plan.physical[p];
        let logical = &plan.textures[physical.logical.0];
        !reuse
            || logical.persistent
            || physical.init.is_some()
            || PhysicalId(p) == plan.output.1
            || plan.retained.contains(&physical.logical)
            || spans[p].is_none()
    };
    let mut order: Vec<usize> = (0..plan.physical.len()).collect();
    order.sort_by_key(|p| spans[*p].map_or(usize::MAX, |(first, _)| first));
    let mut allocation = vec![usize::MAX; plan.physical.len()];
    // (representative physical, last use) per shareable allocation.
    let mut open: Vec<(usize, usize, usize)> = Vec::new(); // (allocation, representative, last use)
    let mut next = 0;
    for p in order {
        if !pinned(p)
            && let Some((first, last)) = spans[p]
        {
            let fits = open.iter_mut().find(|(_, rep, free_after)| {
                let r = &plan.physical[*rep];
                let me = &plan.physical[p];
                *free_after < first && r.format == me.format && r.size == me.size && r.mip_levels == me.mip_levels
            });
            if let Some((slot, _, free_after)) = fits {
                allocation[p] = *slot;
                *free_after = last;
                continue;
            }
            open.push((next, p, last));
        }
        allocation[p] = next;
        next += 1;
    }
    allocation
}

/// The GPU texture that shares `physical`'s allocation and is first used after `physical`'s last use (it overwrites
/// what `physical` held at the end of the frame); `None` when nothing does.
pub fn overwritten_by(plan: &Plan, physical: PhysicalId) -> Option<PhysicalId> {
    let spans = lifetimes(plan);
    let last_use = spans.get(physical.0).copied().flatten()?.1;
    let allocation = plan.allocation.get(physical.0)?;
    (0..plan.physical.len())
        .filter(|q| *q != physical.0 && plan.allocation.get(*q) == Some(allocation))
        .find(|q| spans[*q].is_some_and(|(first, _)| first > last_use))
        .map(PhysicalId)
}

impl Plan {
    /// The GPU texture holding `texture`'s final content after a frame, for reading it back. An error when the plan
    /// does not allocate it, or when its memory was shared with a texture that a later pass wrote (its content is
    /// gone): retain it ([`crate::graph::CompileOptions::retained`]) to read it.
    pub fn readable(&self, texture: TextureId) -> Result<PhysicalId, ReadError> {
        let Some(logical) = self.textures.get(texture.0) else {
            return Err(ReadError::NotAllocated { texture: format!("#{}", texture.0) });
        };
        let Some(last) = logical.last else {
            return Err(ReadError::NotAllocated { texture: logical.name.clone() });
        };
        match overwritten_by(self, last) {
            Some(by) => Err(ReadError::Overwritten {
                texture: logical.name.clone(),
                by: self.textures[self.physical[by.0].logical.0].name.clone(),
            }),
            None => Ok(last),
        }
    }
}
