//! How an OBJ file is loaded.

use super::super::AttributeNeeds;

/// How a file is loaded.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObjOptions {
    /// Which attributes to read or compute; the rest are neither parsed nor kept.
    pub needs: AttributeNeeds,
    /// When normals are computed (the file has none, or `needs.normals` and some faces lack them), faces meeting
    /// at more than this angle in degrees (0..=180) keep a hard edge; `None` smooths everything. Normals read
    /// from the file are used as they are.
    pub crease_degrees: Option<f32>,
}
