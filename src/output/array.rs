//! Read-back data as a typed array (shape, channel names, samples in the type the format stores): what the NPY and
//! EXR writers take, so both see the same values and neither converts what it does not have to.

use half::f16;

use crate::spec::{Element, Format};
use crate::texture_data::{BufferData, TexelBytes};

/// Why data cannot go into the file asked for: what is wrong, and what to do instead.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what}; {hint}")]
pub struct Unsavable {
    /// What cannot be saved, and why.
    pub what: String,
    /// What to do instead.
    pub hint: String,
}

/// Samples in the type they are stored as, row-major with the channels innermost.
#[derive(Clone, Debug, PartialEq)]
pub enum Samples {
    /// 8-bit unorm channels as stored (0–255).
    U8(Vec<u8>),
    /// Half floats, bit for bit.
    F16(Vec<f16>),
    /// 32-bit floats, bit for bit (also the decoded value of formats with no exact integer type of their own).
    F32(Vec<f32>),
    /// 32-bit unsigned integers.
    U32(Vec<u32>),
    /// 32-bit signed integers.
    I32(Vec<i32>),
}

impl Samples {
    /// How many samples there are.
    pub fn len(&self) -> usize {
        match self {
            Samples::U8(v) => v.len(),
            Samples::F16(v) => v.len(),
            Samples::F32(v) => v.len(),
            Samples::U32(v) => v.len(),
            Samples::I32(v) => v.len(),
        }
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// NumPy's name of the type (`float16`, `float32`, `uint8`, `uint32`, `int32`).
    pub fn numpy_name(&self) -> &'static str {
        match self {
            Samples::U8(_) => "uint8",
            Samples::F16(_) => "float16",
            Samples::F32(_) => "float32",
            Samples::U32(_) => "uint32",
            Samples::I32(_) => "int32",
        }
    }
}

/// A typed array: `shape` (H × W × C for a texture; N, or N × C for a buffer of vectors), the names of the last
/// axis's channels, and the samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    /// The axes' lengths, outermost first.
    pub shape: Vec<usize>,
    /// Names of the channels (`R`, `G`, `B`, `A`; `Z` for depth; `x`.. for buffer vectors).
    pub channels: Vec<&'static str>,
    /// The values.
    pub samples: Samples,
    /// What the samples are, for messages: `Rg16Float`, `buffer of U32`.
    pub source: String,
}

const RGBA: [&str; 4] = ["R", "G", "B", "A"];

impl Array {
    /// A texture level as an array of shape H × W × C with the format's own channel count. Unorm 8-bit formats
    /// keep their bytes (`uint8`, BGRA reordered to RGBA), the float formats their bits (`float16`, `float32`),
    /// the integer formats their words (`uint32`); Rgb10a2, the packed floats and Depth16 are decoded exactly to
    /// `float32` (the value [`TexelBytes::decode`] gives). Depth is one channel named `Z`.
    pub fn from_texels(texels: &TexelBytes) -> Result<Self, Unsavable> {
        use Format::*;
        let format = texels.format;
        let channels = format.channels() as usize;
        let count = texels.texel_count();
        let names = if format.is_depth() { vec!["Z"] } else { RGBA[..channels].to_vec() };
        let words = || texels.bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]));
        let samples = match format {
            R8Unorm | Rg8Unorm | Rgba8Unorm | Rgba8UnormSrgb => Samples::U8(texels.bytes.clone()),
            Bgra8Unorm => Samples::U8(texels.bytes.chunks_exact(4).flat_map(|p| [p[2], p[1], p[0], p[3]]).collect()),
            R16Float | Rg16Float | Rgba16Float => {
                Samples::F16(texels.bytes.chunks_exact(2).map(|h| f16::from_le_bytes([h[0], h[1]])).collect())
            }
            R32Float | Rg32Float | Rgba32Float | Depth32Float => Samples::F32(words().map(f32::from_bits).collect()),
            R32Uint | Rgba32Uint => Samples::U32(words().collect()),
            Depth24Plus => {
                return Err(Unsavable {
                    what: "Depth24Plus has no defined bytes to save".into(),
                    hint: "declare the texture Depth32Float to read it back".into(),
                });
            }
            Rgb10a2Unorm | Rg11b10Ufloat | Rgb9e5Ufloat | Depth16Unorm => {
                let decoded = texels.decode();
                Samples::F32(decoded.texels.iter().flat_map(|t| t[..channels].to_vec()).collect())
            }
        };
        Ok(Self {
            shape: vec![texels.height as usize, texels.width as usize, channels],
            channels: names,
            samples,
            source: format!("{format:?}"),
        })
        .and_then(|array: Self| array.checked(count * channels))
    }

    /// A storage buffer as an array: shape N for scalar elements (`uint32`, `int32`, `float32`), N × 2 or N × 4
    /// (channels `x y` / `x y z w`) for vector elements; every word kept bit for bit.
    pub fn from_buffer(buffer: &BufferData) -> Result<Self, Unsavable> {
        let components = buffer.components();
        let samples = match buffer.element {
            Element::U32 => Samples::U32(buffer.words.clone()),
            Element::I32 => Samples::I32(buffer.words.iter().map(|w| *w as i32).collect()),
            Element::F32 | Element::Vec2 | Element::Vec4 => {
                Samples::F32(buffer.words.iter().map(|w| f32::from_bits(*w)).collect())
            }
        };
        let (shape, channels) = match components {
            1 => (vec![buffer.len()], Vec::new()),
            n => (vec![buffer.len(), n], ["x", "y", "z", "w"][..n].to_vec()),
        };
        let array =
            Self { shape, channels, samples, source: format!("buffer `{}` of {:?}", buffer.name, buffer.element) };
        array.checked(buffer.len() * components)
    }

    /// `self`, when it holds `expected` samples and its shape says as much.
    fn checked(self, expected: usize) -> Result<Self, Unsavable> {
        let product: usize = self.shape.iter().product();
        if self.samples.len() != expected || product != expected {
            return Err(Unsavable {
                what: format!(
                    "{} holds {} samples, its shape {:?} says {product}",
                    self.source,
                    self.samples.len(),
                    self.shape
                ),
                hint: "the read-back was cut short".into(),
            });
        }
        Ok(self)
    }
}
