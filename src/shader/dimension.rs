//! What view dimension a sampled texture global declares (`texture_2d`, `texture_2d_array`, `texture_cube`,
//! `texture_3d`, and their depth forms), read off naga's image type.

/// The view dimension of a texture global.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewDimension {
    /// `texture_2d`, `texture_depth_2d`.
    D2,
    /// `texture_2d_array`, `texture_depth_2d_array`.
    D2Array,
    /// `texture_cube`, `texture_depth_cube`.
    Cube,
    /// `texture_3d`.
    D3,
}

impl ViewDimension {
    /// From naga's image dimension and `arrayed` flag; `None` for what the runner does not bind (1D, cube arrays).
    pub fn from_naga(dim: naga::ImageDimension, arrayed: bool) -> Option<Self> {
        match (dim, arrayed) {
            (naga::ImageDimension::D2, false) => Some(Self::D2),
            (naga::ImageDimension::D2, true) => Some(Self::D2Array),
            (naga::ImageDimension::Cube, false) => Some(Self::Cube),
            (naga::ImageDimension::D3, false) => Some(Self::D3),
            _ => None,
        }
    }

    /// The WGSL type's spelling for a sample type `scalar` (`f32`, `u32`, `i32`) or a depth texture (`None`).
    pub fn wgsl(self, scalar: Option<&str>) -> String {
        let shape = match self {
            Self::D2 => "2d",
            Self::D2Array => "2d_array",
            Self::Cube => "cube",
            Self::D3 => "3d",
        };
        match scalar {
            Some(scalar) => format!("texture_{shape}<{scalar}>"),
            None => format!("texture_depth_{shape}"),
        }
    }
}
