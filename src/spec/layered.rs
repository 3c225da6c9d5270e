//! Image content of layered textures: a cube map from one image laid out as a horizontal cross, and a 3D texture
//! from a `.cube` colour lookup table (the Adobe / Resolve text format). Both give [`Layers`]: texels with the
//! layers one after the other (faces in WebGPU's order +X, −X, +Y, −Y, +Z, −Z; slices along blue).

use std::path::Path;

use codespan_reporting::diagnostic::Diagnostic;

use crate::diag::{self, FileId, Sources, Span};

/// Largest `LUT_3D_SIZE` a `.cube` file may declare (WebGPU's guaranteed 3D side is 2048; 256³ texels is 1 GiB of
/// f32, so this bounds memory well before it).
pub const MAX_LUT_SIZE: u32 = 256;

/// Square layers of texels, one after the other: `side × side × layers` RGBA texels, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct Layers {
    /// Width and height of each layer.
    pub side: u32,
    /// How many layers.
    pub layers: u32,
    /// The texels.
    pub texels: Vec<[f32; 4]>,
}

/// Where each face of a cube map lies in a horizontal cross (column, row in face sizes; 4 × 3 faces):
/// ```text
///       +Y
///   −X  +Z  +X  −Z
///       −Y
/// ```
/// seen from inside, each face upright as WebGPU samples it (so no face is flipped or turned).
pub const CROSS: [(u32, u32); 6] = [(2, 1), (0, 1), (1, 0), (1, 2), (1, 1), (3, 1)];

/// The six faces of a horizontal-cross image of `width × height` `texels` (4 × 3 square faces), or why it is not
/// one.
pub fn cube_from_cross(width: u32, height: u32, texels: &[[f32; 4]]) -> Result<Layers, String> {
    let side = width / 4;
    if side == 0 || width != 4 * side || height != 3 * side {
        return Err(format!(
            "a cube map's image is a horizontal cross of 4 × 3 square faces (width 4·s, height 3·s), not {width}×{height}"
        ));
    }
    let source = texels;
    let mut texels = Vec::with_capacity((side * side * 6) as usize);
    for (column, row) in CROSS {
        for y in 0..side {
            let start = ((row * side + y) * width + column * side) as usize;
            texels.extend_from_slice(&source[start..start + side as usize]);
        }
    }
    Ok(Layers { side, layers: 6, texels })
}

/// Parses a `.cube` 3D LUT (`LUT_3D_SIZE N`, optional `TITLE`, `DOMAIN_MIN`/`DOMAIN_MAX` of 0 0 0 and 1 1 1, `#`
/// comments, then N³ lines `r g b` with red changing fastest, then green, then blue) into an N×N×N texture:
/// texel (x, y, z) is the entry for red index x, green y, blue z; alpha 1. `file` is the text's id in `sources`;
/// an error points at its line.
pub fn parse_cube_lut(path: &Path, text: &str, file: FileId) -> Result<Layers, Diagnostic<FileId>> {
    let error = |range: std::ops::Range<usize>, message: String, label: &str| {
        Diagnostic::error().with_message(message).with_labels(vec![diag::primary(&Span::new(file, range), label)])
    };
    let mut size = None;
    let mut texels: Vec<[f32; 4]> = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let content = line.split('#').next().unwrap_or("").trim();
        let range = start..start + line.trim_end().len();
        let mut words = content.split_whitespace();
        let Some(first) = words.next() else { continue };
        match first {
            "TITLE" => continue,
            "LUT_3D_SIZE" => {
                let n = words.next().and_then(|w| w.parse::<u32>().ok()).filter(|n| (2..=MAX_LUT_SIZE).contains(n));
                let Some(n) = n else {
                    return Err(error(range, format!("LUT_3D_SIZE must be 2..={MAX_LUT_SIZE}"), "here"));
                };
                size = Some(n);
                texels.reserve((n * n * n) as usize);
            }
            "DOMAIN_MIN" | "DOMAIN_MAX" => {
                let want = if first == "DOMAIN_MIN" { 0.0 } else { 1.0 };
                let values: Vec<Option<f32>> = words.map(|w| w.parse().ok()).collect();
                if values != [Some(want); 3] {
                    return Err(error(range, format!("only {first} {want} {want} {want} is read"), "here"));
                }
            }
            "LUT_1D_SIZE" => return Err(error(range, "a 1D LUT is no 3D texture".into(), "here")),
            _ => {
                let values: Vec<Option<f32>> = content.split_whitespace().map(|w| w.parse().ok()).collect();
                let Some(n) = size else {
                    return Err(error(range, "a table entry before LUT_3D_SIZE".into(), "here"));
                };
                match values[..] {
                    [Some(r), Some(g), Some(b)] if [r, g, b].iter().all(|c| c.is_finite()) => {
                        if texels.len() == (n * n * n) as usize {
                            return Err(error(range, format!("more than {n}³ entries"), "this one is extra"));
                        }
                        texels.push([r, g, b, 1.0]);
                    }
                    _ => return Err(error(range, "expected three finite numbers `r g b`".into(), "here")),
                }
            }
        }
    }
    let Some(n) = size else {
        return Err(error(0..0, format!("{} has no LUT_3D_SIZE line", path.display()), "in this file"));
    };
    if texels.len() != (n * n * n) as usize {
        let message = format!("LUT_3D_SIZE {n} needs {} entries; the file has {}", n * n * n, texels.len());
        return Err(error(text.len()..text.len(), message, "the file ends here"));
    }
    Ok(Layers { side: n, layers: n, texels })
}

/// Reads a `.cube` file through the bounded reader, registers it in `sources` (its errors point at its lines) and
/// parses it; a read error is a message for the texture's `init`.
pub fn load_cube_lut(path: &Path, sources: &Sources) -> Result<Layers, LutFailure> {
    let text =
        crate::fsio::read_text(path, crate::fsio::FileKind::Image).map_err(|e| LutFailure::Read(e.to_string()))?;
    let file = sources.add(path, text.as_str());
    parse_cube_lut(path, &text, file).map_err(LutFailure::Parse)
}

/// Why a `.cube` file gave no texture.
pub enum LutFailure {
    /// It could not be read (the message).
    Read(String),
    /// It was read and is wrong at a line of its own.
    Parse(Diagnostic<FileId>),
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Layers, String> {
        let sources = Sources::new();
        let file = sources.add(Path::new("t.cube"), text);
        parse_cube_lut(Path::new("t.cube"), text, file).map_err(|d| d.message)
    }

    #[test]
    fn a_lut_is_read_red_fastest_and_bad_lines_are_refused() {
        let mut text = String::from("TITLE \"t\"\n# comment\nLUT_3D_SIZE 2\nDOMAIN_MIN 0 0 0\n");
        for i in 0..8 {
            text.push_str(&format!("{} {} {}\n", i & 1, (i >> 1) & 1, i as f32 / 10.0));
        }
        let lut = parse(&text).expect("parses");
        assert_eq!((lut.side, lut.layers), (2, 2));
        // Texel (x=1, y=0, z=1) is entry 1 + 0·2 + 1·4 = 5.
        assert_eq!(lut.texels[5], [1.0, 0.0, 0.5, 1.0]);
        assert!(parse("LUT_3D_SIZE 2\n0 0 0\n").unwrap_err().contains("needs 8 entries; the file has 1"));
        assert!(parse("LUT_3D_SIZE 1\n").unwrap_err().contains("LUT_3D_SIZE must be"));
        assert!(parse("0 0 0\n").unwrap_err().contains("before LUT_3D_SIZE"));
        assert!(parse("LUT_3D_SIZE 2\n0 x 0\n").unwrap_err().contains("three finite numbers"));
        assert!(parse("DOMAIN_MAX 2 2 2\n").unwrap_err().contains("only DOMAIN_MAX 1 1 1"));
    }
}
