//! The compiled plan: a pure value with typed handles, printable, no GPU needed.

use std::collections::BTreeSet;
use std::fmt;
use std::sync::Arc;

use crate::graph::builtins::{Attribute, Builtin};
use crate::shader::{Shader, Slot, StorageAccess, TextureKind};
use crate::spec::{Blend, Cull, Format, SamplerSpec, TextureInit, UniformSpec};

/// A logical texture of the pipeline file (what the RON names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TextureId(pub usize);

/// A GPU texture the executor allocates; a logical texture that ping-pongs has two.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PhysicalId(pub usize);

/// A uniform of the pipeline file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct UniformId(pub usize);

/// A storage buffer of the pipeline file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BufferId(pub usize);

/// A sampler (the default set first, then the file's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplerId(pub usize);

/// A logical texture.
#[derive(Clone, Debug)]
pub struct LogicalTexture {
    /// Its RON name.
    pub name: String,
    /// Format.
    pub format: Format,
    /// Size in pixels (width, height).
    pub size: (u32, u32),
    /// Initial content.
    pub init: Option<TextureInit>,
    /// The decoded image, for `init: Image(..)`.
    pub image: Option<std::sync::Arc<crate::spec::image::ImageTexels>>,
    /// Survives across frames.
    pub persistent: bool,
    /// Mip levels (at least 1).
    pub mip_levels: u32,
    /// 2D, 2D array, cube map or 3D (`graph::dimension`).
    pub dimension: crate::spec::Dimension,
    /// The GPU textures holding its versions (one, or two when it ping-pongs).
    pub physical: Vec<PhysicalId>,
    /// The GPU texture holding its content at the end of the frame (`None` when not allocated).
    pub last: Option<PhysicalId>,
}

/// A GPU texture.
#[derive(Clone, Debug)]
pub struct PhysicalTexture {
    /// Label for the GPU object (the RON name, `#1` for the ping-pong partner).
    pub label: String,
    /// The logical texture it holds.
    pub logical: TextureId,
    /// Format.
    pub format: Format,
    /// Size in pixels (level 0).
    pub size: (u32, u32),
    /// Mip levels (at least 1).
    pub mip_levels: u32,
    /// 2D, 2D array, cube map or 3D (`graph::dimension`).
    pub dimension: crate::spec::Dimension,
    /// Render target or depth attachment at some point.
    pub render_target: bool,
    /// Sampled by some pass.
    pub sampled: bool,
    /// Bound as a storage texture by some compute pass.
    pub storage: bool,
    /// Upload the initial content into it.
    pub init: Option<TextureInit>,
    /// The decoded image, for `init: Image(..)` (the content to upload).
    pub image: Option<std::sync::Arc<crate::spec::image::ImageTexels>>,
}

impl PhysicalTexture {
    /// Bytes of GPU memory over every mip level and layer (texels × bytes per texel; no driver padding counted).
    pub fn bytes(&self) -> u64 {
        let layers = u64::from(super::dimension::layers(self.dimension));
        (0..self.mip_levels).map(|level| level_bytes(self.size, self.format, level)).sum::<u64>() * layers
    }
}

/// Bytes of mip level `level` of a texture of `size` and `format` (no driver padding counted).
pub fn level_bytes(size: (u32, u32), format: Format, level: u32) -> u64 {
    let (w, h) = level_size(size, level);
    u64::from(w) * u64::from(h) * u64::from(format.bytes_per_texel())
}

/// The size of mip level `level` of a texture of `size`: each side halved per level, rounded down, at least 1.
pub fn level_size(size: (u32, u32), level: u32) -> (u32, u32) {
    let shift = |side: u32| side.checked_shr(level).unwrap_or(0).max(1);
    (shift(size.0), shift(size.1))
}

/// The number of levels of a full mip chain of `size`: `floor(log2(max side)) + 1`.
pub fn full_mip_levels(size: (u32, u32)) -> u32 {
    u32::BITS - size.0.max(size.1).max(1).leading_zeros()
}

/// A storage buffer.
#[derive(Clone, Debug)]
pub struct PlannedBuffer {
    /// Its RON name.
    pub name: String,
    /// Element type and length.
    pub spec: crate::spec::BufferSpec,
    /// Bound by some surviving pass (only those are allocated).
    pub used: bool,
}

impl PlannedBuffer {
    /// Bytes of GPU memory.
    pub fn bytes(&self) -> u64 {
        u64::from(self.spec.length) * u64::from(self.spec.element.bytes())
    }
}

/// A storage-buffer binding of a pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BufferBindingPlan {
    /// Where it binds.
    pub slot: Slot,
    /// The buffer.
    pub buffer: BufferId,
    /// `read_write` in the shader (compute passes only).
    pub writable: bool,
}

/// A uniform with its current value.
#[derive(Clone, Debug)]
pub struct PlannedUniform {
    /// RON name.
    pub name: String,
    /// Type, value, range.
    pub spec: UniformSpec,
    /// Read by some surviving pass.
    pub used: bool,
}

/// Where a uniform-struct member's value comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FieldSource {
    /// A built-in the runner fills.
    Builtin(Builtin),
    /// A pipeline uniform.
    Uniform(UniformId),
    /// The pass's own value (`set`): an index into [`UniformBlockPlan::set`].
    Set(usize),
}

/// One member to write into a uniform buffer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformField {
    /// Byte offset (naga's layout).
    pub offset: u32,
    /// Value source.
    pub source: FieldSource,
}

/// A uniform buffer a pass binds.
#[derive(Clone, Debug)]
pub struct UniformBlockPlan {
    /// WGSL variable name (label).
    pub name: String,
    /// Where it binds.
    pub slot: Slot,
    /// Struct size in bytes.
    pub size: u32,
    /// What to write where.
    pub fields: Vec<UniformField>,
    /// Whether a member is per object (a scene pass then writes one copy per object).
    pub per_object: bool,
    /// The pass's own values of members (`set`), which [`FieldSource::Set`] indexes.
    pub set: Vec<UniformSpec>,
}

/// A texture binding of a pass.
#[derive(Clone, Debug)]
pub struct TextureBindingPlan {
    /// Where it binds.
    pub slot: Slot,
    /// The logical texture.
    pub texture: TextureId,
    /// The sample type the shader declares.
    pub kind: TextureKind,
    /// The view dimension the shader declares (the texture's).
    pub view: crate::shader::ViewDimension,
    /// Whether the layout may say filterable (format allows it).
    pub filterable: bool,
}

/// A sampler binding of a pass.
#[derive(Clone, Debug)]
pub struct SamplerBindingPlan {
    /// Where it binds.
    pub slot: Slot,
    /// Which sampler.
    pub sampler: SamplerId,
    /// Whether it filters (a non-filtering binding type otherwise).
    pub filtering: bool,
    /// A comparison sampler (`sampler_comparison`; the file gives its `compare`).
    pub comparison: bool,
}

/// Which GPU textures one iteration of a pass reads and writes, and at which mip levels.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IterationTargets {
    /// For each texture binding (same order as [`PlannedPass::textures`]), the GPU texture read.
    pub reads: Vec<PhysicalId>,
    /// For each texture binding, the one mip level bound, or `None` for every level.
    pub read_levels: Vec<Option<u32>>,
    /// For each colour target (a compute pass: each written texture), the GPU texture written.
    pub writes: Vec<PhysicalId>,
    /// For each storage binding (same order as the compute kind's `storage`), the GPU texture bound.
    pub storage: Vec<PhysicalId>,
    /// For each storage binding, the mip level bound (a storage view has one level).
    pub storage_levels: Vec<u32>,
    /// The mip level of the colour targets (and written storage textures) this iteration writes.
    pub level: u32,
    /// The layer (array layer, cube face, 3D slice) of the targets this iteration writes (0 for 2D targets).
    pub layer: u32,
    /// The size of the targets at that level: the `resolution` built-in.
    pub size: (u32, u32),
}

/// Kind-specific fields of a planned pass.
#[derive(Clone, Debug)]
pub enum PlannedPassKind {
    /// Draws the scene.
    Scene {
        /// Depth attachment.
        depth: Option<PhysicalId>,
        /// Colour clear value.
        clear: [f64; 4],
        /// Culling.
        cull: Cull,
        /// Vertex attributes by location.
        attributes: Vec<(u32, Attribute)>,
        /// Where the shader's per-object albedo texture (`builtins::ALBEDO_TEXTURE`) binds, if it declares one.
        albedo: Option<crate::shader::reflect::Slot>,
        /// The scene-file indices of the objects it draws (`objects`); `None`: every object.
        objects: Option<Vec<usize>>,
    },
    /// A full-screen triangle.
    Fullscreen,
    /// A compute dispatch per iteration.
    Compute {
        /// Workgroups on x, y and z: iteration `i` dispatches `groups[i % groups.len()]` (one entry, or one per mip
        /// level the pass writes in turn).
        groups: Vec<[u32; 3]>,
        /// Storage-texture bindings.
        storage: Vec<StorageBindingPlan>,
    },
}

/// A storage-texture binding of a compute pass.
#[derive(Clone, Debug)]
pub struct StorageBindingPlan {
    /// Where it binds.
    pub slot: Slot,
    /// The logical texture.
    pub texture: TextureId,
    /// Its format (the shader declares the same).
    pub format: Format,
    /// Read, write or both.
    pub access: StorageAccess,
}

/// A pass that survived culling.
#[derive(Clone, Debug)]
pub struct PlannedPass {
    /// RON name.
    pub name: String,
    /// Index in the file's `passes`.
    pub index: usize,
    /// Kind.
    pub kind: PlannedPassKind,
    /// The shader.
    pub shader: Arc<Shader>,
    /// Logical textures written (colour targets, location order).
    pub writes: Vec<TextureId>,
    /// Texture bindings.
    pub textures: Vec<TextureBindingPlan>,
    /// Sampler bindings.
    pub samplers: Vec<SamplerBindingPlan>,
    /// Uniform buffers.
    pub uniforms: Vec<UniformBlockPlan>,
    /// Storage-buffer bindings.
    pub buffers: Vec<BufferBindingPlan>,
    /// Iterations to run.
    pub repeat: u32,
    /// Targets per iteration: iteration `i` uses `targets[i % targets.len()]` (one entry, or two when ping-ponging).
    pub targets: Vec<IterationTargets>,
    /// Size of the colour targets in pixels (level 0; each iteration's level size is in its targets).
    pub target_size: (u32, u32),
    /// How the output combines with each colour target (in `writes` order).
    pub blends: Vec<Blend>,
    /// The value each colour target is cleared to first, or `None` where the pass loads what it holds.
    pub clears: Vec<Option<[f64; 4]>>,
    /// Its camera: an index into the scene's named cameras in name order (`Scene::cameras`); `None`: the scene's
    /// `camera` (the one live mode orbits).
    pub camera: Option<usize>,
}

impl PlannedPass {
    /// Targets of iteration `i` (0-based).
    pub fn iteration(&self, i: u32) -> &IterationTargets {
        &self.targets[i as usize % self.targets.len()]
    }
}

/// Why a pass is not in the plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CullReason {
    /// `enabled: false`.
    Disabled,
    /// Nothing that reaches the output reads what it writes.
    NotNeeded,
    /// The plan stops earlier (a texture was requested as of an earlier pass).
    AfterRequestedPoint,
}

impl fmt::Display for CullReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CullReason::Disabled => "disabled",
            CullReason::NotNeeded => "nothing that reaches the output reads what it writes",
            CullReason::AfterRequestedPoint => "after the requested pass",
        })
    }
}

/// A pass that was dropped, and why.
#[derive(Clone, Debug)]
pub struct CulledPass {
    /// RON name.
    pub name: String,
    /// Why.
    pub reason: CullReason,
}

/// A copy at the end of the frame, so a persistent texture's next frame starts from its first GPU texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameEndCopy {
    /// Source.
    pub from: PhysicalId,
    /// Destination.
    pub to: PhysicalId,
}

/// The compiled pipeline.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Output size in pixels.
    pub output_size: (u32, u32),
    /// Logical textures of the file, allocated or not (`physical` empty when unused).
    pub textures: Vec<LogicalTexture>,
    /// GPU textures to allocate.
    pub physical: Vec<PhysicalTexture>,
    /// Samplers (default set first).
    pub samplers: Vec<(String, SamplerSpec)>,
    /// Uniforms of the file.
    pub uniforms: Vec<PlannedUniform>,
    /// Storage buffers of the file ([`BufferId`] indexes it).
    pub buffers: Vec<PlannedBuffer>,
    /// Surviving passes, in execution order.
    pub passes: Vec<PlannedPass>,
    /// Dropped passes.
    pub culled: Vec<CulledPass>,
    /// The texture shown or saved, and the GPU texture holding its final version.
    pub output: (TextureId, PhysicalId),
    /// The mip level of the output that is read back and shown (0 unless asked).
    pub output_level: u32,
    /// Copies after the last pass (persistent ping-pong).
    pub frame_end_copies: Vec<FrameEndCopy>,
    /// Vertex attributes any scene pass reads (what the mesh loader must produce).
    pub attributes: Vec<Attribute>,
    /// Whether any pass draws the scene or takes one of its named cameras (the scene is then loaded).
    pub draws_scene: bool,
    /// Textures the caller reads back after the frame ([`crate::graph::CompileOptions::retained`]): never
    /// memory-shared.
    pub retained: BTreeSet<TextureId>,
    /// For each GPU texture, the allocation holding it: textures with disjoint lifetimes share one (see `alias`).
    pub allocation: Vec<usize>,
}

impl Plan {
    /// Whether a scene pass's shader reads the per-object albedo texture (`builtins::ALBEDO_TEXTURE`).
    pub fn reads_albedo(&self) -> bool {
        self.passes.iter().any(|p| matches!(p.kind, PlannedPassKind::Scene { albedo: Some(_), .. }))
    }

    /// The face culling of the first scene pass (the primary visibility a ray-traced reference of the same pixels
    /// must match); `None` without a scene pass.
    pub fn scene_cull(&self) -> Option<Cull> {
        self.passes.iter().find_map(|p| match p.kind {
            PlannedPassKind::Scene { cull, .. } => Some(cull),
            PlannedPassKind::Fullscreen | PlannedPassKind::Compute { .. } => None,
        })
    }

    /// The logical texture of this name.
    pub fn texture_by_name(&self, name: &str) -> Option<TextureId> {
        self.textures.iter().position(|t| t.name == name).map(TextureId)
    }

    /// GPU memory of the allocations, in bytes (after transient aliasing).
    pub fn total_bytes(&self) -> u64 {
        let mut seen = std::collections::BTreeSet::new();
        self.physical.iter().zip(&self.allocation).filter(|(_, a)| seen.insert(**a)).map(|(p, _)| p.bytes()).sum()
    }

    /// GPU memory if every GPU texture had its own allocation, in bytes.
    pub fn unaliased_bytes(&self) -> u64 {
        self.physical.iter().map(PhysicalTexture::bytes).sum()
    }

    /// GPU memory a runner without any reuse would allocate, in bytes: one GPU texture per version, i.e. per
    /// texture written by each iteration of each pass (so `repeat: 10` counts ten; of a texture with mips, the level
    /// the iteration writes), per depth attachment of each scene-pass iteration, plus the textures with initial
    /// content and the history of persistent textures. This is the baseline that ping-pong and transient aliasing
    /// are measured against.
    pub fn per_version_bytes(&self) -> u64 {
        let of_level = |id: TextureId, level: u32| {
            let texture = &self.textures[id.0];
            level_bytes(texture.size, texture.format, level) * u64::from(super::dimension::layers(texture.dimension))
        };
        let texture_bytes = |id: TextureId| (0..self.textures[id.0].mip_levels).map(|l| of_level(id, l)).sum::<u64>();
        let mut bytes = 0;
        for pass in &self.passes {
            let depth = match &pass.kind {
                PlannedPassKind::Scene { depth: Some(d), .. } => self.physical[d.0].bytes(),
                _ => 0,
            };
            for iteration in 0..pass.repeat {
                // A pass writes one level of a texture with mips: that level is the version it makes.
                let level = pass.iteration(iteration).level;
                let written: u64 = pass
                    .writes
                    .iter()
                    .map(|t| if self.textures[t.0].mip_levels > 1 { of_level(*t, level) } else { texture_bytes(*t) })
                    .sum();
                bytes += written + depth;
            }
        }
        for (index, texture) in self.textures.iter().enumerate() {
            if !texture.physical.is_empty() && (texture.init.is_some() || texture.persistent) {
                bytes += texture_bytes(TextureId(index));
            }
        }
        bytes
    }

    /// The uniform of this name.
    pub fn uniform_by_name(&self, name: &str) -> Option<UniformId> {
        self.uniforms.iter().position(|u| u.name == name).map(UniformId)
    }
}

/// Bytes as KiB/MiB for humans.
pub fn human_bytes(bytes: u64) -> String {
    if bytes >= 1 << 20 {
        format!("{:.2} MiB", bytes as f64 / f64::from(1u32 << 20))
    } else {
        format!("{:.1} KiB", bytes as f64 / 1024.0)
    }
}
