//! The pipeline file's schema: plain serde types, exactly what the RON says. Names are still strings here; the graph
//! compiler turns them into typed handles.

use std::collections::BTreeMap;

use serde::Deserialize;

pub use super::sampler::{AddressMode, Compare, Filter, SamplerSpec};
use super::scene::SceneSpec;
pub use super::shape::{Dimension, Layer};

/// A whole pipeline file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PipelineSpec {
    /// The scene that scene passes draw.
    #[serde(default)]
    pub scene: Option<SceneRef>,
    /// Every texture the passes use, by name.
    #[serde(default)]
    pub textures: BTreeMap<String, TextureSpec>,
    /// Named uniform values, bound to WGSL uniform-struct members of the same name.
    #[serde(default)]
    pub uniforms: BTreeMap<String, UniformSpec>,
    /// Named samplers, in addition to the default set.
    #[serde(default)]
    pub samplers: BTreeMap<String, SamplerSpec>,
    /// Storage buffers (arrays) passes read and write, by name (names shared with no texture).
    #[serde(default)]
    pub buffers: BTreeMap<String, BufferSpec>,
    /// The pass chain, executed in this order.
    pub passes: Vec<PassSpec>,
    /// The texture shown or saved.
    pub output: String,
}

/// Where the scene comes from.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub enum SceneRef {
    /// A scene RON file, relative to the pipeline file.
    File(String),
    /// A scene written in the pipeline file itself.
    Inline(SceneSpec),
}

/// A texture: format, size class, initial content, persistence.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TextureSpec {
    /// Texel format.
    pub format: Format,
    /// Size, relative to the output or absolute (the output's size when left out; an image texture takes its
    /// image's size and may not give one).
    #[serde(default)]
    pub size: Option<SizeSpec>,
    /// Content uploaded once at creation.
    #[serde(default)]
    pub init: Option<TextureInit>,
    /// Keep content across frames (history); may then be read before it is written in a frame.
    #[serde(default)]
    pub persistent: bool,
    /// Mip levels (one when left out).
    #[serde(default)]
    pub mips: Option<Mips>,
    /// One 2D image (the default), an array of them, a cube map or a 3D volume.
    #[serde(default)]
    pub dimension: Dimension,
}

/// How many mip levels a texture has. Level `l` is `max(1, size >> l)` on each side.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
pub enum Mips {
    /// Every level down to 1×1: `floor(log2(max(width, height))) + 1`.
    Full,
    /// This many levels (at least 1, at most what `Full` gives).
    Levels(u32),
}

/// Which mip level a pass writes, and how often it runs.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum Mip {
    /// Writes level 0; textures it reads are bound with every level.
    #[default]
    Base,
    /// Writes this level of every texture it writes.
    At(u32),
    /// Runs once per level `l = 1 .. N−1` of the textures it writes (N levels), writing level `l`; a texture it also
    /// reads is bound as level `l − 1` alone (a downsampling chain).
    Down,
    /// Runs once per level `l = N−2 .. 0`, writing level `l`; a texture it also reads is bound as level `l + 1`
    /// alone (an upsampling chain).
    Up,
}

/// A storage buffer: an array of `length` elements, bound to a WGSL `var<storage, ..>` array of its name.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct BufferSpec {
    /// The element type.
    pub element: Element,
    /// How many elements.
    pub length: u32,
    /// Keep the content across frames; otherwise every frame starts with the buffer zeroed.
    #[serde(default)]
    pub persistent: bool,
}

/// The element type of a storage buffer (WGSL: `u32` or `atomic<u32>`, `i32` or `atomic<i32>`, `f32`, `vec2<f32>`,
/// `vec4<f32>`).
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
pub enum Element {
    U32,
    I32,
    F32,
    Vec2,
    Vec4,
}

impl Element {
    /// Bytes per element (the WGSL array stride: each type's size is its alignment's multiple).
    pub fn bytes(self) -> u32 {
        match self {
            Element::U32 | Element::I32 | Element::F32 => 4,
            Element::Vec2 => 8,
            Element::Vec4 => 16,
        }
    }
}

/// Size class of a texture.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
pub enum SizeSpec {
    /// The output size times this factor, rounded to the nearest pixel and at least 1.
    Relative(f32),
    /// Width and height in pixels.
    Absolute(u32, u32),
}

impl Default for SizeSpec {
    fn default() -> Self {
        SizeSpec::Relative(1.0)
    }
}

/// Initial content of a texture.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum TextureInit {
    /// Unit vectors uniformly distributed on the sphere in rgb, a = 1; deterministic for the seed.
    RandomVectors {
        /// Seed of the generator.
        seed: u32,
    },
    /// Every texel set to this RGBA value.
    Constant([f32; 4]),
    /// An image file (PNG, JPEG or Radiance HDR, by its content), relative to the pipeline file; the texture takes
    /// the image's size. Texels are RGBA in [0, 1] (HDR: as stored); `srgb: true` decodes sRGB-encoded colour to
    /// linear first (alpha is never decoded). Read again, like a shader, when the file changes in live mode.
    Image {
        /// The file.
        path: String,
        /// Whether the file's colour channels are sRGB-encoded (photographs, painted albedo): decoded to linear.
        #[serde(default)]
        srgb: bool,
    },
}

/// Texel formats a pipeline may declare (a subset of WebGPU's, named as WebGPU names them).
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Hash)]
pub enum Format {
    R8Unorm,
    Rg8Unorm,
    Rgba8Unorm,
    Rgba8UnormSrgb,
    Bgra8Unorm,
    R16Float,
    Rg16Float,
    Rgba16Float,
    R32Float,
    Rg32Float,
    Rgba32Float,
    R32Uint,
    Rgba32Uint,
    Rgb10a2Unorm,
    Rg11b10Ufloat,
    Rgb9e5Ufloat,
    Depth32Float,
    Depth24Plus,
    Depth16Unorm,
}

/// A typed uniform value with an optional range and step (the live panel's slider).
#[allow(missing_docs)]
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum UniformSpec {
    F32 {
        value: f32,
        #[serde(default)]
        min: Option<f32>,
        #[serde(default)]
        max: Option<f32>,
        #[serde(default)]
        step: Option<f32>,
    },
    I32 {
        value: i32,
        #[serde(default)]
        min: Option<i32>,
        #[serde(default)]
        max: Option<i32>,
    },
    U32 {
        value: u32,
        #[serde(default)]
        min: Option<u32>,
        #[serde(default)]
        max: Option<u32>,
    },
    Vec2 {
        value: [f32; 2],
    },
    Vec3 {
        value: [f32; 3],
    },
    Vec4 {
        value: [f32; 4],
    },
    /// Linear RGBA; a `vec4<f32>` in WGSL.
    Color {
        value: [f32; 4],
    },
    /// A `u32` 0 or 1 in WGSL.
    Bool {
        value: bool,
    },
}

/// Face culling of a scene pass.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum Cull {
    #[default]
    Back,
    Front,
    None,
}

/// One pass of the chain, as the rest of the crate sees it.
/// Deserialised through the RON shape of `spec::raw_pass` (one variant per kind, unknown fields refused).
#[derive(Clone, Debug, PartialEq)]
pub struct PassSpec {
    /// Fields every kind has.
    pub common: PassCommon,
    /// What kind of pass, with the kind's own fields.
    pub kind: PassKind,
}

/// The kind of a pass.
#[derive(Clone, Debug, PartialEq)]
pub enum PassKind {
    /// Draws every scene object into colour targets (plus an optional depth target).
    Scene {
        /// A depth-format texture; reversed-Z (cleared to 0, compare Greater).
        depth: Option<String>,
        /// The value every colour target is cleared to.
        clear: [f64; 4],
        /// Face culling.
        cull: Cull,
        /// Only the scene objects of these names (every object when `None`).
        objects: Option<Vec<String>>,
    },
    /// Runs a fragment shader over the written targets (the runner supplies the vertex stage).
    Fullscreen,
    /// Runs the shader's one `@compute` entry point; it writes its textures through `texture_storage_2d` globals.
    Compute {
        /// How many workgroups each iteration dispatches.
        dispatch: Dispatch,
    },
}

/// How what a pass writes combines with what its colour targets hold (every colour target of the pass).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum Blend {
    /// The written value replaces the target's.
    #[default]
    Replace,
    /// `src + dst` (colour and alpha).
    Additive,
    /// `src.rgb · src.a + dst.rgb · (1 − src.a)`; alpha `src.a + dst.a · (1 − src.a)`.
    Alpha,
    /// Premultiplied alpha: `src + dst · (1 − src.a)` (colour and alpha).
    Premultiplied,
}

/// One colour target's own blend and load (`targets: {"accum": (blend: Additive, load: Load)}`); what it leaves out
/// is the pass's.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TargetState {
    /// How what the pass writes combines with what this target holds.
    #[serde(default)]
    pub blend: Option<Blend>,
    /// What this target holds when the pass starts.
    #[serde(default)]
    pub load: Option<Load>,
}

/// What a pass's colour targets hold when it starts.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
pub enum Load {
    /// Cleared to this RGBA value.
    Clear([f64; 4]),
    /// What the target holds (what the last pass that wrote it left): the pass reads it.
    Load,
}

/// The workgroup count of a compute pass.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
pub enum Dispatch {
    /// One invocation per texel of this texture: `ceil(size / @workgroup_size)` groups on x and y, one on z.
    PerPixel(String),
    /// This many workgroups on x, y and z.
    Groups(u32, u32, u32),
}

/// Fields every pass kind has.
#[derive(Clone, Debug, PartialEq)]
pub struct PassCommon {
    /// Unique name, used for labels, timings and messages.
    pub name: String,
    /// WGSL file, relative to the pipeline file.
    pub shader: String,
    /// Textures this pass samples.
    pub reads: Vec<String>,
    /// Colour targets, in `@location` order (compute passes: the textures its storage globals write).
    pub writes: Vec<String>,
    /// WGSL global name → texture name, for shaders reused on differently named textures.
    pub bind: BTreeMap<String, String>,
    /// How many times the pass runs in a row (ping-ponging what it reads and writes).
    pub repeat: u32,
    /// A disabled pass is skipped as if absent.
    pub enabled: bool,
    /// Values for members of the shader's uniform structs in this pass only (over the file's uniform of the name).
    pub set: BTreeMap<String, PassValue>,
    /// How the pass's output combines with its colour targets (raster passes).
    pub blend: Blend,
    /// What the colour targets hold when the pass starts (`None`: cleared; raster passes).
    pub load: Option<Load>,
    /// Blend and load of single colour targets, by texture name, over the pass's `blend` and `load` (raster passes).
    pub targets: BTreeMap<String, TargetState>,
    /// Which mip level it writes, and whether it runs once per level.
    pub mip: Mip,
    /// A named camera of the scene (`cameras`) whose matrices the built-ins hold in this pass (`None`: the scene's
    /// `camera`).
    pub camera: Option<String>,
    /// Which layer of its layered targets it writes, and whether it runs once per layer (raster passes; `None`:
    /// it writes 2D textures).
    pub layer: Option<Layer>,
}

/// A value a pass gives one uniform member (`set: {"direction": Vec2((1.0, 0.0))}`); typed like [`UniformSpec`].
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
pub enum PassValue {
    F32(f32),
    I32(i32),
    U32(u32),
    Vec2([f32; 2]),
    Vec3([f32; 3]),
    Vec4([f32; 4]),
    /// Linear RGBA; a `vec4<f32>` in WGSL.
    Color([f32; 4]),
    /// A `u32` 0 or 1 in WGSL.
    Bool(bool),
}

impl PassValue {
    /// The same value as a uniform (no range).
    pub fn to_uniform(self) -> UniformSpec {
        match self {
            PassValue::F32(value) => UniformSpec::F32 { value, min: None, max: None, step: None },
            PassValue::I32(value) => UniformSpec::I32 { value, min: None, max: None },
            PassValue::U32(value) => UniformSpec::U32 { value, min: None, max: None },
            PassValue::Vec2(value) => UniformSpec::Vec2 { value },
            PassValue::Vec3(value) => UniformSpec::Vec3 { value },
            PassValue::Vec4(value) => UniformSpec::Vec4 { value },
            PassValue::Color(value) => UniformSpec::Color { value },
            PassValue::Bool(value) => UniformSpec::Bool { value },
        }
    }
}

impl PassSpec {
    /// The pass kind as written in RON.
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            PassKind::Scene { .. } => "Scene",
            PassKind::Fullscreen => "Fullscreen",
            PassKind::Compute { .. } => "Compute",
        }
    }
}
