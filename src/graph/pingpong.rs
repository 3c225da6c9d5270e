//! Ping-pong: which GPU texture holds each version of a logical texture. A pass that reads and writes one texture
//! gets a second GPU texture and flips between the two every iteration; the plan records the reads and writes of at
//! most two iteration sets, however large `repeat` is.

use std::collections::{BTreeSet, HashMap};

use super::check::Checked;
use super::plan::{IterationTargets, LogicalTexture, PhysicalId, PhysicalTexture, TextureId, level_size};

/// The GPU textures allocated so far and which one holds each logical texture's current version.
#[derive(Default)]
pub(super) struct PingPong {
    /// GPU textures, in allocation order ([`PhysicalId`] indexes it).
    pub(super) physical: Vec<PhysicalTexture>,
    /// For each logical texture, its GPU textures (none, one, or two when it ping-pongs).
    pub(super) of: Vec<Vec<PhysicalId>>,
    /// For each logical texture that has flipped, which of its GPU textures holds the current version.
    current: HashMap<TextureId, usize>,
}

impl PingPong {
    /// Room for `count` logical textures.
    pub(super) fn new(count: usize) -> Self {
        Self { of: vec![Vec::new(); count], ..Self::default() }
    }

    /// Which of `t`'s GPU textures holds its current version (0 or 1).
    pub(super) fn now(&self, t: TextureId) -> usize {
        *self.current.get(&t).unwrap_or(&0)
    }

    /// The GPU texture holding `t`'s current version, if it has one.
    pub(super) fn current(&self, t: TextureId) -> Option<PhysicalId> {
        self.of[t.0].get(self.now(t)).copied()
    }

    /// Gives `t` at least `n` GPU textures (the first carries its initial content; the second is labelled `#1`).
    pub(super) fn ensure(&mut self, textures: &[LogicalTexture], t: TextureId, n: usize) {
        while self.of[t.0].len() < n {
            let copy = self.of[t.0].len();
            let logical = &textures[t.0];
            let label = if copy == 0 { logical.name.clone() } else { format!("{}#{copy}", logical.name) };
            self.physical.push(PhysicalTexture {
                label,
                logical: t,
                format: logical.format,
                size: logical.size,
                mip_levels: logical.mip_levels,
                dimension: logical.dimension,
                render_target: false,
                sampled: false,
                storage: false,
                init: if copy == 0 { logical.init.clone() } else { None },
                image: if copy == 0 { logical.image.clone() } else { None },
            });
            self.of[t.0].push(PhysicalId(self.physical.len() - 1));
        }
    }

    /// Allocates what `pass` touches and returns the GPU textures of its iteration sets (one per level for a pass
    /// that runs once per mip level) and its depth attachment; afterwards each texture it reads and writes stands
    /// where `repeat` iterations left it. `target_size` is the level-0 size of its targets.
    pub(super) fn plan_pass(
        &mut self,
        textures: &[LogicalTexture],
        pass: &Checked,
        repeat: u32,
        target_size: (u32, u32),
    ) -> (Vec<IterationTargets>, Option<PhysicalId>) {
        let feedback: BTreeSet<TextureId> = pass.feedback().collect();
        let copies = |t: &TextureId| if feedback.contains(t) { 2 } else { 1 };
        for t in pass.read() {
            self.ensure(textures, t, copies(&t));
        }
        for t in pass.written() {
            self.ensure(textures, t, copies(&t));
        }
        let per_level = pass.mip.per_level();
        let sets = if per_level {
            pass.mip.levels.len()
        } else if pass.layers.len() > 1 {
            pass.layers.len()
        } else if feedback.is_empty() || repeat == 1 {
            1
        } else {
            2
        };
        let own: BTreeSet<TextureId> = pass.written().collect();
        let mut state = self.current.clone();
        let now = |state: &HashMap<TextureId, usize>, t: &TextureId| *state.get(t).unwrap_or(&0);
        let mut targets = Vec::new();
        for set in 0..sets {
            let level = pass.mip.levels[set % pass.mip.levels.len()];
            // The level a per-level pass reads of what it writes (the compiler checked it exists).
            let neighbour = level.saturating_add_signed(pass.mip.neighbour);
            let read = |t: &TextureId| self.of[t.0][now(&state, t)];
            let written = |t: &TextureId| {
                let slot = if feedback.contains(t) { 1 - now(&state, t) } else { now(&state, t) };
                self.of[t.0][slot]
            };
            let reads = pass.reads.iter().map(|(_, t)| read(t)).collect();
            let read_levels =
                pass.reads.iter().map(|(_, t)| (per_level && own.contains(t)).then_some(neighbour)).collect();
            let writes = pass.writes.iter().map(written).collect();
            let storage =
                pass.storage.iter().map(|(b, t)| if b.access.writes() { written(t) } else { read(t) }).collect();
            let storage_levels = pass
                .storage
                .iter()
                .map(|(b, t)| match (own.contains(t), b.access.writes()) {
                    (false, _) => 0,
                    (true, true) => level,
                    (true, false) => neighbour,
                })
                .collect();
            for t in &feedback {
                state.insert(*t, 1 - now(&state, t));
            }
            let size = level_size(target_size, level);
            let layer = pass.layers[set % pass.layers.len()];
            targets.push(IterationTargets { reads, read_levels, writes, storage, storage_levels, level, layer, size });
        }
        // After `repeat` iterations each feedback texture flipped `repeat` times.
        for t in &feedback {
            let now = self.now(*t);
            self.current.insert(*t, if repeat % 2 == 1 { 1 - now } else { now });
        }
        for target in &targets {
            for p in &target.reads {
                self.physical[p.0].sampled = true;
            }
            if pass.dispatch.is_none() {
                for p in &target.writes {
                    self.physical[p.0].render_target = true;
                }
            }
            for p in &target.storage {
                self.physical[p.0].storage = true;
            }
        }
        let depth = pass.depth.map(|t| {
            let p = self.of[t.0][self.now(t)];
            self.physical[p.0].render_target = true;
            p
        });
        (targets, depth)
    }
}
