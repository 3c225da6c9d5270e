//! Montages: rendered panels side by side on one canvas, in rows of `columns`, with a white gutter between them
//! (`pipewright montage`).

use super::OutputError;
use crate::texture_data::TextureData;

/// Why a montage cannot be laid out, drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum MontageError {
    /// More panels than a canvas can index.
    #[error("too many panels")]
    TooManyPanels {
        /// How many were asked for.
        panels: usize,
    },
    /// A side of the canvas would not fit in 32 bits.
    #[error("montage of {panels} panels of {}×{} is too large", panel.0, panel.1)]
    TooLarge {
        /// How many panels.
        panels: u32,
        /// One panel's size.
        panel: (u32, u32),
    },
    /// The canvas would hold more than [`MAX_MONTAGE_BYTES`].
    #[error(
        "montage would be {width}×{height} pixels, more than the {MAX_MONTAGE_BYTES} bytes allowed; pass a smaller \
         --size"
    )]
    OverBudget {
        /// Canvas width, pixels.
        width: u32,
        /// Canvas height, pixels.
        height: u32,
    },
    /// A panel's texels do not fill its stated size.
    #[error("panel {} is {width}×{height} but holds a different number of texels", index + 1)]
    PanelSize {
        /// The panel, 0-based.
        index: usize,
        /// Its stated width.
        width: u32,
        /// Its stated height.
        height: u32,
    },
    /// The PNG could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Pixels of white between panels.
pub const GUTTER: u32 = 2;

/// Most bytes of a montage canvas (RGBA8) held in memory.
pub const MAX_MONTAGE_BYTES: u64 = 1 << 30;

/// A montage laid out: canvas size and the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Canvas width, pixels.
    pub width: u32,
    /// Canvas height, pixels.
    pub height: u32,
    /// Panels per row.
    pub columns: u32,
    /// One panel's size.
    pub panel: (u32, u32),
}

impl Layout {
    /// The canvas for `panels` panels of `panel` size in `columns` columns (at least one, at most `panels`), or a
    /// [`MontageError`] when it would not fit in memory ([`MAX_MONTAGE_BYTES`]).
    pub fn new(panels: usize, panel: (u32, u32), columns: u32) -> Result<Self, MontageError> {
        let panels = u32::try_from(panels).map_err(|_| MontageError::TooManyPanels { panels })?;
        let columns = columns.clamp(1, panels.max(1));
        let rows = panels.div_ceil(columns);
        let side = |count: u32, size: u32| {
            count.checked_mul(size).and_then(|n| n.checked_add(count.saturating_sub(1).checked_mul(GUTTER)?))
        };
        let too_big = || MontageError::TooLarge { panels, panel };
        let (width, height) = (side(columns, panel.0).ok_or_else(too_big)?, side(rows, panel.1).ok_or_else(too_big)?);
        if u64::from(width) * u64::from(height) * 4 > MAX_MONTAGE_BYTES {
            return Err(MontageError::OverBudget { width, height });
        }
        Ok(Self { width, height, columns, panel })
    }

    /// Row and column (0-based) of panel `index`.
    pub fn cell(&self, index: usize) -> (u32, u32) {
        let index = index as u32;
        (index / self.columns, index % self.columns)
    }
}

/// A canvas being filled panel by panel.
pub struct Montage {
    layout: Layout,
    canvas: image::RgbaImage,
}

impl Montage {
    /// A white canvas for `layout`.
    pub fn new(layout: Layout) -> Self {
        Self { layout, canvas: image::RgbaImage::from_pixel(layout.width, layout.height, image::Rgba([255; 4])) }
    }

    /// Draws `data` (mapped to display colours as `render` does, [`super::auto_mapping`]) as panel `index`.
    pub fn place(&mut self, index: usize, data: &TextureData) -> Result<(), MontageError> {
        self.place_mapped(index, data, super::auto_mapping(data))
    }

    /// Draws `data` under a stated `mapping` as panel `index`.
    pub fn place_mapped(
        &mut self,
        index: usize,
        data: &TextureData,
        mapping: super::Mapping,
    ) -> Result<(), MontageError> {
        let pixels = super::to_rgba8(data, mapping);
        let panel = image::RgbaImage::from_raw(data.width, data.height, pixels).ok_or(MontageError::PanelSize {
            index,
            width: data.width,
            height: data.height,
        })?;
        let (row, column) = self.layout.cell(index);
        let (x, y) = (column * (self.layout.panel.0 + GUTTER), row * (self.layout.panel.1 + GUTTER));
        image::imageops::overlay(&mut self.canvas, &panel, i64::from(x), i64::from(y));
        Ok(())
    }

    /// The canvas's RGBA8 pixel at `(x, y)`, or `None` outside it.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        (x < self.layout.width && y < self.layout.height).then(|| self.canvas.get_pixel(x, y).0)
    }

    /// The layout the canvas was made with.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Writes the canvas as a PNG, atomically.
    pub fn save(&self, path: &std::path::Path) -> Result<(), MontageError> {
        Ok(super::write_png(path, self.canvas.as_raw(), self.layout.width, self.layout.height)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panels_lay_out_in_rows_with_gutters() {
        let layout = Layout::new(5, (10, 4), 2).expect("fits");
        assert_eq!((layout.width, layout.height), (2 * 10 + GUTTER, 3 * 4 + 2 * GUTTER));
        assert_eq!((layout.cell(1), layout.cell(4)), ((0, 1), (2, 0)), "row-major: (row, column)");
        assert_eq!(Layout::new(3, (10, 4), 9).expect("fits").columns, 3, "at most one column per panel");
    }

    #[test]
    fn a_canvas_too_large_is_an_error() {
        let error = Layout::new(4, (60000, 60000), 2).expect_err("too large").to_string();
        assert!(error.contains("more than the") || error.contains("too large"), "{error}");
    }
}
