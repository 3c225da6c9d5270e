//! Texture dimensions (`dimension: D2 | D2Array(n) | Cube | D3(n)`): every rule about them is here, as plain
//! functions the stages turn into located errors. A texture's layer count and view dimension, what its size and the
//! device allow, which shader globals may read it, and what passes may not yet do with a texture that is not 2D.

use crate::limits::DeviceLimits;
use crate::shader::{TextureBinding, ViewDimension};
use crate::spec::{Dimension, Layer, Mip, TextureInit, TextureSpec};

/// Layers (array layers, cube faces, or 3D slices) of a texture of `dimension`.
pub fn layers(dimension: Dimension) -> u32 {
    match dimension {
        Dimension::D2 => 1,
        Dimension::D2Array(n) | Dimension::D3(n) => n,
        Dimension::Cube => 6,
    }
}

/// The view dimension a shader global must declare to sample a texture of `dimension`.
pub fn view_of(dimension: Dimension) -> ViewDimension {
    match dimension {
        Dimension::D2 => ViewDimension::D2,
        Dimension::D2Array(_) => ViewDimension::D2Array,
        Dimension::Cube => ViewDimension::Cube,
        Dimension::D3(_) => ViewDimension::D3,
    }
}

/// How the file writes a dimension (`D2Array(4)`), for messages.
pub fn written(dimension: Dimension) -> String {
    match dimension {
        Dimension::D2 => "D2".into(),
        Dimension::D2Array(n) => format!("D2Array({n})"),
        Dimension::Cube => "Cube".into(),
        Dimension::D3(n) => format!("D3({n})"),
    }
}

/// What is wrong with a texture's dimension given its `size`, content, mips and the device (`None`: nothing); the
/// error belongs at its `dimension` field. (An image's own shape, a cross or a LUT, is checked where it is read:
/// `spec::layered`.)
pub fn texture_problem(texture: &TextureSpec, (w, h): (u32, u32), limits: &DeviceLimits) -> Option<String> {
    let problem = match texture.dimension {
        Dimension::D2 => return None,
        Dimension::D2Array(n) if n == 0 || n > limits.max_texture_layers => {
            format!("{n} layers; 1..={} are allowed ({})", limits.max_texture_layers, limits.describe())
        }
        Dimension::Cube if w != h => format!("a cube map's faces are square, but its size is {w}×{h}"),
        Dimension::D3(n) if n == 0 || w.max(h).max(n) > limits.max_texture_3d_side => format!(
            "{w}×{h}×{n}; a 3D texture's sides are within 1..={} ({})",
            limits.max_texture_3d_side,
            limits.describe()
        ),
        Dimension::D3(_) if texture.mips.is_some() => "a 3D texture has one mip level (no `mips`)".into(),
        Dimension::D2Array(_) if matches!(texture.init, Some(TextureInit::Image { .. })) => {
            "`init: Image` fills a 2D texture, a cube map (a horizontal cross) or a 3D texture (a `.cube` LUT)".into()
        }
        _ => return None,
    };
    Some(format!("({}): {problem}", written(texture.dimension)))
}

/// Why a texture of `dimension` cannot be the output (shown and saved as one 2D image; an array or a cube map
/// shows its layer 0), with a help line.
pub fn output_problem(name: &str, dimension: Dimension) -> Option<(String, String)> {
    match dimension {
        Dimension::D3(_) => Some((
            format!("the output `{name}` is a 3D texture, which cannot be shown as one image"),
            format!("save one slice with `render --texture {name}/SLICE`"),
        )),
        _ => None,
    }
}

/// What a pass writes, for [`pass_layers`].
pub struct Writer<'a> {
    /// The pass's name.
    pub pass: &'a str,
    /// Its `layer` field.
    pub layer: Option<Layer>,
    /// Every texture it writes (colour targets, depth or storage), by name, with its dimension.
    pub written: Vec<(&'a str, Dimension)>,
    /// Whether it also samples one of them.
    pub reads_written: bool,
    /// Whether it is a raster (`Scene`, `Fullscreen`) pass.
    pub raster: bool,
    /// Its `repeat` and `mip`.
    pub repeat: u32,
    /// Its `mip`.
    pub mip: Mip,
}

/// Why a pass cannot write as its `layer` says: the message and, when the fault is a texture's (a layered texture
/// written without `layer`), that texture's name.
pub struct LayerProblem {
    /// What is wrong.
    pub message: String,
    /// The texture to point at instead of the pass's `layer`.
    pub texture: Option<String>,
}

/// The layer each iteration of a pass writes, in order (one entry unless `layer: Each`), or why it cannot run.
/// Without `layer` a pass writes 2D textures; with it, layered ones only (any of 2D array, cube, 3D): `At(n)` below
/// every target's layer count, `Each` over one count, with no `repeat`, at level 0, not sampling what it writes.
pub fn pass_layers(w: &Writer) -> Result<Vec<u32>, LayerProblem> {
    let problem = |message: String| Err(LayerProblem { message, texture: None });
    let Some(layer) = w.layer else {
        return match w.written.iter().find(|(_, d)| *d != Dimension::D2) {
            Some((name, d)) => Err(LayerProblem {
                message: format!("pass `{}` writes `{name}`, a {} texture, but has no `layer`", w.pass, written(*d)),
                texture: Some((*name).to_owned()),
            }),
            None => Ok(vec![0]),
        };
    };
    if !w.raster {
        return problem(format!("pass `{}`: a compute pass stores into 2D textures only (no `layer`)", w.pass));
    }
    if let Some((name, _)) = w.written.iter().find(|(_, d)| *d == Dimension::D2) {
        return problem(format!("pass `{}` writes one layer, but `{name}` is a 2D texture", w.pass));
    }
    if w.reads_written || w.mip != Mip::Base {
        return problem(format!(
            "pass `{}` writes a layer: it cannot also read its targets or write a mip level",
            w.pass
        ));
    }
    let counts: Vec<u32> = w.written.iter().map(|(_, d)| layers(*d)).collect();
    let fewest = counts.iter().copied().min().unwrap_or(1);
    match layer {
        Layer::At(n) if n >= fewest => {
            problem(format!("pass `{}` writes layer {n}, but its targets have {fewest} layer(s)", w.pass))
        }
        Layer::At(n) => Ok(vec![n]),
        Layer::Each if counts.iter().any(|c| *c != fewest) => {
            problem(format!("the targets of pass `{}` have different layer counts: {counts:?}", w.pass))
        }
        Layer::Each if w.repeat != 1 => {
            problem(format!("pass `{}` runs once per layer; it cannot also `repeat`", w.pass))
        }
        Layer::Each => Ok((0..fewest).collect()),
    }
}

/// Why `binding` cannot sample texture `name` of `dimension` (its view dimension differs), with the declaration
/// that would.
pub fn binding_problem(name: &str, dimension: Dimension, binding: &TextureBinding) -> Option<(String, String)> {
    let want = view_of(dimension);
    if binding.view == want {
        return None;
    }
    let should = TextureBinding { view: want, ..binding.clone() }.wgsl();
    Some((
        format!("texture `{name}` is {}, which a `{}` cannot read", written(dimension), binding.wgsl()),
        format!("declare it as `{should}`"),
    ))
}

/// Why a storage global (always `texture_storage_2d`) cannot bind a texture of `dimension`.
pub fn storage_problem(name: &str, dimension: Dimension) -> Option<String> {
    (dimension != Dimension::D2)
        .then(|| format!("texture `{name}` is {}; storage textures are 2D only", written(dimension)))
}
