//! Properties of texel formats the compiler checks against (no GPU needed).

use crate::shader::TextureKind;
use crate::spec::Format;

/// How a format's texels read back to the CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TexelKind {
    /// Normalised unsigned 8/10-bit channels.
    Unorm,
    /// Half floats.
    F16,
    /// 32-bit floats.
    F32,
    /// 32-bit unsigned integers.
    U32,
    /// Packed float formats (11/11/10, 9/9/9/5).
    PackedFloat,
    /// Depth.
    Depth,
}

impl Format {
    /// Bytes per texel.
    pub fn bytes_per_texel(self) -> u32 {
        use Format::*;
        match self {
            R8Unorm => 1,
            Rg8Unorm | R16Float | Depth16Unorm => 2,
            Rgba8Unorm | Rgba8UnormSrgb | Bgra8Unorm | Rg16Float | R32Float | R32Uint | Rgb10a2Unorm
            | Rg11b10Ufloat | Rgb9e5Ufloat | Depth32Float | Depth24Plus => 4,
            Rgba16Float | Rg32Float => 8,
            Rgba32Float | Rgba32Uint => 16,
        }
    }

    /// Number of channels.
    pub fn channels(self) -> u32 {
        use Format::*;
        match self {
            R8Unorm | R16Float | R32Float | R32Uint | Depth32Float | Depth24Plus | Depth16Unorm => 1,
            Rg8Unorm | Rg16Float | Rg32Float => 2,
            Rg11b10Ufloat | Rgb9e5Ufloat => 3,
            Rgba8Unorm | Rgba8UnormSrgb | Bgra8Unorm | Rgba16Float | Rgba32Float | Rgba32Uint | Rgb10a2Unorm => 4,
        }
    }

    /// A depth format (a depth attachment, read as `texture_depth_2d`).
    pub fn is_depth(self) -> bool {
        matches!(self, Format::Depth32Float | Format::Depth24Plus | Format::Depth16Unorm)
    }

    /// Can take `init` content (uploaded by a copy): every colour format; a depth texture's content comes only from
    /// the depth tests of a `Scene` pass (WebGPU copies into no depth format but `Depth16Unorm`, the runner into none).
    pub fn takes_init(self) -> bool {
        !self.is_depth()
    }

    /// What one sample of this format costs among a pass's colour targets and how that cost is aligned (WebGPU's
    /// render-target pixel byte cost and component alignment, checked against `maxColorAttachmentBytesPerSample`);
    /// `None` for a format that is no colour target.
    pub fn target_byte_cost(self) -> Option<(u32, u32)> {
        use Format::*;
        match self {
            R8Unorm => Some((1, 1)),
            Rg8Unorm => Some((2, 1)),
            // 4 bytes a texel, 8 in WebGPU's table.
            Rgba8Unorm | Rgba8UnormSrgb | Bgra8Unorm => Some((8, 1)),
            R16Float => Some((2, 2)),
            Rg16Float => Some((4, 2)),
            Rgba16Float => Some((8, 2)),
            R32Float | R32Uint => Some((4, 4)),
            Rg32Float | Rgb10a2Unorm => Some((8, 4)),
            Rgba32Float | Rgba32Uint => Some((16, 4)),
            Rg11b10Ufloat | Rgb9e5Ufloat | Depth32Float | Depth24Plus | Depth16Unorm => None,
        }
    }

    /// Can be a colour render target.
    pub fn is_color_renderable(self) -> bool {
        // Rg11b10Ufloat renders only with the optional device feature RG11B10UFLOAT_RENDERABLE, which the runner
        // does not ask for: readable (sampled, `init`) but not a target.
        !self.is_depth() && !matches!(self, Format::Rgb9e5Ufloat | Format::Rg11b10Ufloat)
    }

    /// Can be sampled with a filtering sampler without optional device features.
    pub fn is_filterable(self) -> bool {
        !matches!(
            self,
            Format::R32Float
                | Format::Rg32Float
                | Format::Rgba32Float
                | Format::R32Uint
                | Format::Rgba32Uint
                | Format::Depth32Float
                | Format::Depth24Plus
                | Format::Depth16Unorm
        )
    }

    /// Whether a shader binding of `kind` may read this format.
    pub fn readable_as(self, kind: TextureKind) -> bool {
        match kind {
            TextureKind::Depth => self.is_depth(),
            TextureKind::Float => !matches!(self, Format::R32Uint | Format::Rgba32Uint | Format::Depth24Plus),
            TextureKind::Uint => matches!(self, Format::R32Uint | Format::Rgba32Uint),
            TextureKind::Sint => false,
        }
    }

    /// The sampled type a shader should declare to read this format.
    pub fn natural_kind(self) -> TextureKind {
        if self.is_depth() {
            TextureKind::Depth
        } else if matches!(self, Format::R32Uint | Format::Rgba32Uint) {
            TextureKind::Uint
        } else {
            TextureKind::Float
        }
    }

    /// Readback texel layout.
    pub fn texel_kind(self) -> TexelKind {
        use Format::*;
        match self {
            R8Unorm | Rg8Unorm | Rgba8Unorm | Rgba8UnormSrgb | Bgra8Unorm | Rgb10a2Unorm => TexelKind::Unorm,
            R16Float | Rg16Float | Rgba16Float => TexelKind::F16,
            R32Float | Rg32Float | Rgba32Float => TexelKind::F32,
            R32Uint | Rgba32Uint => TexelKind::U32,
            Rg11b10Ufloat | Rgb9e5Ufloat => TexelKind::PackedFloat,
            Depth32Float | Depth24Plus | Depth16Unorm => TexelKind::Depth,
        }
    }

    /// Whether a colour target of this format can blend without optional device features (renderable and
    /// filterable: not the 32-bit float or integer formats).
    pub fn is_blendable(self) -> bool {
        self.is_color_renderable() && self.is_filterable()
    }

    /// Whether a compute shader may bind it as a storage texture on any WebGPU device (no optional features):
    /// `rgba8unorm`, `rgba16float`, `r32float`, `rg32float`, `rgba32float`, `r32uint`, `rgba32uint` of the formats a
    /// pipeline declares. `rgba8unorm-srgb`, `bgra8unorm`, the 8- and 16-bit single/dual-channel and packed formats
    /// need adapter-specific features.
    pub fn is_storage(self) -> bool {
        use Format::*;
        matches!(self, Rgba8Unorm | Rgba16Float | R32Float | Rg32Float | Rgba32Float | R32Uint | Rgba32Uint)
    }

    /// Whether WebGPU allows `read_write` storage access to it without optional features (the single-channel
    /// 32-bit formats only).
    pub fn is_storage_read_write(self) -> bool {
        matches!(self, Format::R32Float | Format::R32Uint)
    }

    /// The formats [`Format::is_storage`] accepts, in WGSL's spelling, for messages.
    pub fn storage_formats_wgsl() -> &'static str {
        "rgba8unorm, rgba16float, r32float, rg32float, rgba32float, r32uint, rgba32uint"
    }

    /// The format as a WGSL storage texel format is spelled (`Rgba16Float` → `rgba16float`).
    pub fn wgsl(self) -> String {
        format!("{self:?}").to_lowercase()
    }

    /// Whether the fragment output for this target is an unsigned integer vector rather than a float one.
    pub fn is_uint(self) -> bool {
        matches!(self, Format::R32Uint | Format::Rgba32Uint)
    }
}
