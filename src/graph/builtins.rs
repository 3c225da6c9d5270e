//! Uniform names the runner fills itself (documented in docs/pipeline-format.md, "Built-in uniform names").

use crate::shader::ValueType;

/// The texture global a scene pass's shader reads each object's albedo texture through (the scene object's
/// `albedo`, or a 1×1 white texture): bound per object by the runner, never a pipeline texture, so it is not listed
/// in `reads`. Declared `var albedo_map: texture_2d<f32>`.
pub const ALBEDO_TEXTURE: &str = "albedo_map";

/// A value the runner computes: per frame and pass, or per object in scene passes.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Builtin {
    Resolution,
    InvResolution,
    OutputResolution,
    Time,
    TimeDelta,
    Frame,
    Mouse,
    Date,
    Iteration,
    Level,
    Layer,
    View,
    Proj,
    ViewProj,
    InvView,
    InvProj,
    InvViewProj,
    Near,
    Far,
    FovY,
    CameraPosition,
    LightDirection,
    LightDirectionView,
    LightColor,
    LightView,
    LightViewProj,
    // Per object (scene passes only):
    Model,
    NormalMatrix,
    ModelView,
    NormalView,
    BaseColor,
    ObjectIndex,
}

impl Builtin {
    /// Every built-in, in documentation order.
    pub const ALL: [Builtin; 32] = [
        Builtin::Resolution,
        Builtin::InvResolution,
        Builtin::OutputResolution,
        Builtin::Time,
        Builtin::TimeDelta,
        Builtin::Frame,
        Builtin::Mouse,
        Builtin::Date,
        Builtin::Iteration,
        Builtin::Level,
        Builtin::Layer,
        Builtin::View,
        Builtin::Proj,
        Builtin::ViewProj,
        Builtin::InvView,
        Builtin::InvProj,
        Builtin::InvViewProj,
        Builtin::Near,
        Builtin::Far,
        Builtin::FovY,
        Builtin::CameraPosition,
        Builtin::LightDirection,
        Builtin::LightDirectionView,
        Builtin::LightColor,
        Builtin::LightView,
        Builtin::LightViewProj,
        Builtin::Model,
        Builtin::NormalMatrix,
        Builtin::ModelView,
        Builtin::NormalView,
        Builtin::BaseColor,
        Builtin::ObjectIndex,
    ];

    /// The WGSL member name.
    pub fn name(self) -> &'static str {
        match self {
            Builtin::Resolution => "resolution",
            Builtin::InvResolution => "inv_resolution",
            Builtin::OutputResolution => "output_resolution",
            Builtin::Time => "time",
            Builtin::TimeDelta => "time_delta",
            Builtin::Date => "date",
            Builtin::Frame => "frame",
            Builtin::Mouse => "mouse",
            Builtin::Iteration => "iteration",
            Builtin::Level => "level",
            Builtin::Layer => "layer",
            Builtin::View => "view",
            Builtin::Proj => "proj",
            Builtin::ViewProj => "view_proj",
            Builtin::InvView => "inv_view",
            Builtin::InvProj => "inv_proj",
            Builtin::InvViewProj => "inv_view_proj",
            Builtin::Near => "near",
            Builtin::Far => "far",
            Builtin::FovY => "fov_y",
            Builtin::CameraPosition => "camera_position",
            Builtin::LightDirection => "light_direction",
            Builtin::LightDirectionView => "light_direction_view",
            Builtin::LightColor => "light_color",
            Builtin::LightView => "light_view",
            Builtin::LightViewProj => "light_view_proj",
            Builtin::Model => "model",
            Builtin::NormalMatrix => "normal_matrix",
            Builtin::ModelView => "model_view",
            Builtin::NormalView => "normal_view",
            Builtin::BaseColor => "base_color",
            Builtin::ObjectIndex => "object_index",
        }
    }

    /// The WGSL type the member must have.
    pub fn ty(self) -> ValueType {
        match self {
            Builtin::Resolution | Builtin::InvResolution | Builtin::OutputResolution => ValueType::Vec2F,
            Builtin::Time | Builtin::TimeDelta | Builtin::Near | Builtin::Far | Builtin::FovY => ValueType::F32,
            Builtin::Frame | Builtin::Iteration | Builtin::Level | Builtin::Layer | Builtin::ObjectIndex => {
                ValueType::U32
            }
            Builtin::CameraPosition | Builtin::LightDirection | Builtin::LightDirectionView | Builtin::LightColor => {
                ValueType::Vec3F
            }
            Builtin::BaseColor | Builtin::Mouse | Builtin::Date => ValueType::Vec4F,
            Builtin::View
            | Builtin::Proj
            | Builtin::ViewProj
            | Builtin::InvView
            | Builtin::InvProj
            | Builtin::InvViewProj
            | Builtin::LightView
            | Builtin::LightViewProj
            | Builtin::Model
            | Builtin::NormalMatrix
            | Builtin::ModelView
            | Builtin::NormalView => ValueType::Mat4F,
        }
    }

    /// Whether the value differs per object (only scene passes have these).
    pub fn per_object(self) -> bool {
        matches!(
            self,
            Builtin::Model
                | Builtin::NormalMatrix
                | Builtin::ModelView
                | Builtin::NormalView
                | Builtin::BaseColor
                | Builtin::ObjectIndex
        )
    }

    /// The built-in of this name.
    pub fn from_name(name: &str) -> Option<Builtin> {
        Builtin::ALL.into_iter().find(|b| b.name() == name)
    }
}

/// Vertex attributes a scene shader may declare, by input name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Attribute {
    /// `position: vec3<f32>`, object space.
    Position,
    /// `normal: vec3<f32>`, object space, unit length.
    Normal,
    /// `uv: vec2<f32>`.
    Uv,
    /// `instance: vec4<f32>`, per copy of an instanced object: its world offset in `xyz` and scale in `w` (world
    /// position `w · (model · position) + xyz`); `(0, 0, 0, 1)` for an object drawn once.
    Instance,
}

impl Attribute {
    /// Every attribute.
    pub const ALL: [Attribute; 4] = [Attribute::Position, Attribute::Normal, Attribute::Uv, Attribute::Instance];

    /// The WGSL input name.
    pub fn name(self) -> &'static str {
        match self {
            Attribute::Position => "position",
            Attribute::Normal => "normal",
            Attribute::Uv => "uv",
            Attribute::Instance => "instance",
        }
    }

    /// The WGSL type.
    pub fn ty(self) -> ValueType {
        match self {
            Attribute::Position | Attribute::Normal => ValueType::Vec3F,
            Attribute::Uv => ValueType::Vec2F,
            Attribute::Instance => ValueType::Vec4F,
        }
    }

    /// Whether it comes from the mesh (one value per vertex) rather than from the object's copies (per instance).
    pub fn per_vertex(self) -> bool {
        self != Attribute::Instance
    }

    /// The attribute of this name.
    pub fn from_name(name: &str) -> Option<Attribute> {
        Attribute::ALL.into_iter().find(|a| a.name() == name)
    }
}
