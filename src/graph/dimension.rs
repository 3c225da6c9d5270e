//! Texture dimensions (`dimension: D2 | D2Array(n) | Cube | D3(n)`): every rule about them is here, as plain
//! functions the stages turn into located errors. A texture's layer count and view dimension, what its size and the
//! device allow, which shader globals may read it, and what passes may not yet do with a texture that is not 2D.

use crate::limits::DeviceLimits;
use crate::shader::{TextureBinding, ViewDimension};
use crate::spec::{Dimension, TextureInit, TextureSpec};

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

/// Why a pass cannot draw or store into a texture of `dimension` (passes write 2D textures only).
pub fn write_problem(pass: &str, name: &str, dimension: Dimension) -> Option<String> {
    (dimension != Dimension::D2).then(|| {
        format!("pass `{pass}` writes `{name}`, a {} texture; passes write 2D textures only", written(dimension))
    })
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
