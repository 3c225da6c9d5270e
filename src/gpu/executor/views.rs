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
    /// Of a 2D array or cube map, a 2D view of level 0 per layer (what a `layer:` pass draws into); else empty.
    layers: Vec<Vec<wgpu::TextureView>>,
    /// Whether it is 3D: a `layer:` pass draws into a slice of its level view (`depth_slice`).
    sliced: Vec<bool>,
}

/// The views of one GPU texture ([`TextureViews::make`]).
#[derive(Clone)]
pub(super) struct Made {
    all: wgpu::TextureView,
    levels: Vec<wgpu::TextureView>,
    layers: Vec<wgpu::TextureView>,
    sliced: bool,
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
        Self {
            all: Vec::with_capacity(count),
            levels: Vec::with_capacity(count),
            layers: Vec::with_capacity(count),
            sliced: Vec::with_capacity(count),
        }
    }

    /// Makes the views of the next GPU texture (of `dimension`), labelled `label` (and `label#mipN`).
    pub(super) fn make(texture: &wgpu::Texture, label: &str, mip_levels: u32, dimension: Dimension) -> Made {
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
        let layers = match dimension {
            Dimension::D2Array(_) | Dimension::Cube => (0..dimension::layers(dimension))
                .map(|layer| {
                    texture.create_view(&wgpu::TextureViewDescriptor {
                        label: Some(&format!("{label}/{layer}")),
                        dimension: Some(wgpu::TextureViewDimension::D2),
                        mip_level_count: Some(1),
                        base_array_layer: layer,
                        array_layer_count: Some(1),
                        ..Default::default()
                    })
                })
                .collect(),
            _ => Vec::new(),
        };
        Made { all, levels, layers, sliced: matches!(dimension, Dimension::D3(_)) }
    }

    /// Adds the next GPU texture's views.
    pub(super) fn push(&mut self, made: Made) {
        self.all.push(made.all);
        self.levels.push(made.levels);
        self.layers.push(made.layers);
        self.sliced.push(made.sliced);
    }

    /// What an iteration writing `level` and `layer` of `physical` draws into: the view, and the 3D slice.
    pub(super) fn target(&self, physical: PhysicalId, level: u32, layer: u32) -> (&wgpu::TextureView, Option<u32>) {
        match self.layers[physical.0].get(layer as usize) {
            Some(view) => (view, None),
            None => (self.level(physical, level), self.sliced[physical.0].then_some(layer)),
        }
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
