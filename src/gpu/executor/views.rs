//! The views of every GPU texture: one over all its mip levels and layers (what a pass samples, in the texture's
//! view dimension) and one per level (what a render pass draws into, a storage binding binds, a per-level pass
//! samples alone, and the viewer shows: of an array or a cube map, a 2D view of layer 0; of a 3D texture, the
//! level's 3D view). A 2D texture with one level has one view serving both. Textures that alias share their
//! allocation's views.

use crate::graph::{PhysicalId, dimension};
use crate::shader::ViewDimension;
use crate::spec::Dimension;

/// Views per GPU texture of the plan.
pub(super) struct TextureViews {
    /// Every level, per GPU texture.
    all: Vec<wgpu::TextureView>,
    /// One view per level, per GPU texture (for one level: the same view as `all`).
    levels: Vec<Vec<wgpu::TextureView>>,
}

/// wgpu's name for a view dimension.
pub(in crate::gpu) fn wgpu_view_dimension(view: ViewDimension) -> wgpu::TextureViewDimension {
    match view {
        ViewDimension::D2 => wgpu::TextureViewDimension::D2,
        ViewDimension::D2Array => wgpu::TextureViewDimension::D2Array,
        ViewDimension::Cube => wgpu::TextureViewDimension::Cube,
        ViewDimension::D3 => wgpu::TextureViewDimension::D3,
    }
}

impl TextureViews {
    /// No views yet.
    pub(super) fn with_capacity(count: usize) -> Self {
        Self { all: Vec::with_capacity(count), levels: Vec::with_capacity(count) }
    }

    /// Makes the views of the next GPU texture (of `dimension`), labelled `label` (and `label#mipN`).
    pub(super) fn make(
        texture: &wgpu::Texture,
        label: &str,
        mip_levels: u32,
        dimension: Dimension,
    ) -> (wgpu::TextureView, Vec<wgpu::TextureView>) {
        let all = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some(label),
            dimension: Some(wgpu_view_dimension(dimension::view_of(dimension))),
            ..Default::default()
        });
        let levels = if mip_levels <= 1 && dimension == Dimension::D2 {
            vec![all.clone()]
        } else {
            let (view, layers) = match dimension {
                Dimension::D3(_) => (wgpu::TextureViewDimension::D3, None),
                _ => (wgpu::TextureViewDimension::D2, Some(1)),
            };
            (0..mip_levels.max(1))
                .map(|level| {
                    texture.create_view(&wgpu::TextureViewDescriptor {
                        label: Some(&format!("{label}#mip{level}")),
                        dimension: Some(view),
                        base_mip_level: level,
                        mip_level_count: Some(1),
                        array_layer_count: layers,
                        ..Default::default()
                    })
                })
                .collect()
        };
        (all, levels)
    }

    /// Adds the next GPU texture's views.
    pub(super) fn push(&mut self, all: wgpu::TextureView, levels: Vec<wgpu::TextureView>) {
        self.all.push(all);
        self.levels.push(levels);
    }

    /// The view over every level of `physical`.
    pub(super) fn all(&self, physical: PhysicalId) -> &wgpu::TextureView {
        &self.all[physical.0]
    }

    /// The view of one level of `physical` (the compiler checked the level exists; past the last it is the last).
    pub(super) fn level(&self, physical: PhysicalId, level: u32) -> &wgpu::TextureView {
        let levels = &self.levels[physical.0];
        &levels[(level as usize).min(levels.len() - 1)]
    }

    /// The view a binding reads: one level, or every level.
    pub(super) fn read(&self, physical: PhysicalId, level: Option<u32>) -> &wgpu::TextureView {
        match level {
            Some(level) => self.level(physical, level),
            None => self.all(physical),
        }
    }
}
