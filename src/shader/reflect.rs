//! What a validated naga module declares, in the terms the graph compiler binds by: textures, storage textures,
//! samplers and uniform members by name, compute workgroup sizes, vertex inputs and fragment outputs by name and
//! location, and the source span of each. naga's GLSL front end gives the same module shapes as its WGSL one (a
//! GLSL fragment output `out vec4 colour;` is a result-struct member named `colour`), so one reading serves both.

use std::ops::Range;

use naga::{AddressSpace, Binding, ImageClass, ScalarKind, ShaderStage, TypeInner, VectorSize};

use crate::spec::Format;

/// The type of a uniform-struct member or an inter-stage value, as far as binding by name cares.
#[allow(missing_docs)]
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ValueType {
    F32,
    I32,
    U32,
    Vec2F,
    Vec3F,
    Vec4F,
    Vec4U,
    Vec4I,
    Mat4F,
    /// Anything else, with its WGSL spelling for messages.
    Other(String),
}

impl ValueType {
    /// WGSL spelling.
    pub fn wgsl(&self) -> &str {
        match self {
            ValueType::F32 => "f32",
            ValueType::I32 => "i32",
            ValueType::U32 => "u32",
            ValueType::Vec2F => "vec2<f32>",
            ValueType::Vec3F => "vec3<f32>",
            ValueType::Vec4F => "vec4<f32>",
            ValueType::Vec4U => "vec4<u32>",
            ValueType::Vec4I => "vec4<i32>",
            ValueType::Mat4F => "mat4x4<f32>",
            ValueType::Other(name) => name,
        }
    }

    /// Size in bytes of the value as written into a uniform buffer.
    pub fn size(&self) -> usize {
        match self {
            ValueType::F32 | ValueType::I32 | ValueType::U32 => 4,
            ValueType::Vec2F => 8,
            ValueType::Vec3F => 12,
            ValueType::Vec4F | ValueType::Vec4U | ValueType::Vec4I => 16,
            ValueType::Mat4F => 64,
            ValueType::Other(_) => 0,
        }
    }
}

/// What a texture binding samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextureKind {
    /// `texture_2d<f32>`.
    Float,
    /// `texture_2d<u32>`.
    Uint,
    /// `texture_2d<i32>`.
    Sint,
    /// `texture_depth_2d`.
    Depth,
}

impl TextureKind {
    /// WGSL spelling.
    pub fn wgsl(self) -> &'static str {
        match self {
            TextureKind::Float => "texture_2d<f32>",
            TextureKind::Uint => "texture_2d<u32>",
            TextureKind::Sint => "texture_2d<i32>",
            TextureKind::Depth => "texture_depth_2d",
        }
    }
}

/// A `@group(g) @binding(b)` slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Slot {
    /// The group index.
    pub group: u32,
    /// The binding index.
    pub binding: u32,
}

/// A texture global.
#[derive(Clone, Debug)]
pub struct TextureBinding {
    /// The WGSL variable name.
    pub name: String,
    /// Where it binds.
    pub slot: Slot,
    /// Sample type.
    pub kind: TextureKind,
    /// View dimension (`texture_2d`, `texture_2d_array`, `texture_cube`, `texture_3d`).
    pub view: super::dimension::ViewDimension,
    /// Byte range in the expanded source.
    pub span: Range<usize>,
}

impl TextureBinding {
    /// The global's WGSL type (`texture_cube<f32>`, `texture_depth_2d_array`).
    pub fn wgsl(&self) -> String {
        let scalar = ["f32", "u32", "i32"];
        self.view.wgsl(match self.kind {
            TextureKind::Float => Some(scalar[0]),
            TextureKind::Uint => Some(scalar[1]),
            TextureKind::Sint => Some(scalar[2]),
            TextureKind::Depth => None,
        })
    }
}

/// What a shader does with a storage texture (`texture_storage_2d<FORMAT, ACCESS>`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StorageAccess {
    /// `read`: loads only.
    Read,
    /// `write`: stores only.
    Write,
    /// `read_write`: loads and stores the same texels in place.
    ReadWrite,
}

impl StorageAccess {
    /// WGSL spelling.
    pub fn wgsl(self) -> &'static str {
        match self {
            StorageAccess::Read => "read",
            StorageAccess::Write => "write",
            StorageAccess::ReadWrite => "read_write",
        }
    }

    /// Whether the shader stores into it (the texture is then one the pass writes).
    pub fn writes(self) -> bool {
        self != StorageAccess::Read
    }
}

/// A `texture_storage_2d` global.
#[derive(Clone, Debug)]
pub struct StorageTextureBinding {
    /// The WGSL variable name.
    pub name: String,
    /// Where it binds.
    pub slot: Slot,
    /// The texel format, when it is one a pipeline file can declare.
    pub format: Option<Format>,
    /// The texel format as WGSL spells it (`rgba16float`).
    pub format_wgsl: String,
    /// Read, write or both.
    pub access: StorageAccess,
    /// Byte range in the expanded source.
    pub span: Range<usize>,
}

impl StorageTextureBinding {
    /// The declared type as WGSL spells it.
    pub fn wgsl(&self) -> String {
        format!("texture_storage_2d<{}, {}>", self.format_wgsl, self.access.wgsl())
    }
}

/// A storage-buffer global: `var<storage, read> NAME: array<T, N>` (or `array<T>`, or `read_write` with `atomic<T>`
/// elements).
#[derive(Clone, Debug)]
pub struct StorageBufferBinding {
    /// The WGSL variable name.
    pub name: String,
    /// Where it binds.
    pub slot: Slot,
    /// The element type (an `atomic<u32>` element is `U32`, marked by `atomic`).
    pub element: ValueType,
    /// Whether the elements are atomics.
    pub atomic: bool,
    /// The array length, `None` for a runtime-sized array.
    pub length: Option<u32>,
    /// Bytes from one element to the next.
    pub stride: u32,
    /// `read` or `read_write`.
    pub writable: bool,
    /// Byte range in the expanded source.
    pub span: Range<usize>,
}

impl StorageBufferBinding {
    /// The declared type as WGSL spells it.
    pub fn wgsl(&self) -> String {
        let element =
            if self.atomic { format!("atomic<{}>", self.element.wgsl()) } else { self.element.wgsl().to_owned() };
        let access = if self.writable { "read_write" } else { "read" };
        match self.length {
            Some(n) => format!("var<storage, {access}> array<{element}, {n}>"),
            None => format!("var<storage, {access}> array<{element}>"),
        }
    }
}

/// A sampler global.
#[derive(Clone, Debug)]
pub struct SamplerBinding {
    /// The WGSL variable name.
    pub name: String,
    /// Where it binds.
    pub slot: Slot,
    /// `sampler_comparison`.
    pub comparison: bool,
    /// Byte range in the expanded source.
    pub span: Range<usize>,
}

/// One member of a uniform struct.
#[derive(Clone, Debug)]
pub struct UniformMember {
    /// Member name (what it binds to).
    pub name: String,
    /// Byte offset in the struct, as naga's layouter computed it.
    pub offset: u32,
    /// Its type.
    pub ty: ValueType,
    /// Byte range of the member's name in the expanded source (falls back to the struct).
    pub span: Range<usize>,
}

/// A `var<uniform>` global of struct type.
#[derive(Clone, Debug)]
pub struct UniformBlock {
    /// The WGSL variable name.
    pub name: String,
    /// Where it binds.
    pub slot: Slot,
    /// Struct size in bytes.
    pub size: u32,
    /// The members.
    pub members: Vec<UniformMember>,
    /// Byte range in the expanded source.
    pub span: Range<usize>,
}

/// A `@location` input or output of an entry point.
#[derive(Clone, Debug)]
pub struct Interstage {
    /// Argument or struct-member name.
    pub name: String,
    /// The location.
    pub location: u32,
    /// Its type.
    pub ty: ValueType,
}

/// An entry point.
#[derive(Clone, Debug)]
pub struct EntryPoint {
    /// Function name.
    pub name: String,
    /// Stage.
    pub stage: ShaderStage,
    /// `@location` inputs (vertex attributes for a vertex stage).
    pub inputs: Vec<Interstage>,
    /// `@location` outputs (colour targets for a fragment stage).
    pub outputs: Vec<Interstage>,
    /// `@workgroup_size(x, y, z)` of a compute stage (`[0; 3]` for other stages).
    pub workgroup_size: [u32; 3],
    /// Byte range of `fn NAME` (GLSL: `void main`) in the expanded source (empty at 0 when not found).
    pub span: Range<usize>,
    /// Byte range of a compute stage's `@workgroup_size(...)` (GLSL: `layout(local_size_x = ...`), or [`Self::span`]
    /// when there is none.
    pub workgroup_span: Range<usize>,
}

/// Everything the graph compiler binds against.
#[derive(Clone, Debug, Default)]
pub struct Interface {
    /// Entry points, in declaration order.
    pub entry_points: Vec<EntryPoint>,
    /// Texture globals.
    pub textures: Vec<TextureBinding>,
    /// Storage texture globals.
    pub storage_textures: Vec<StorageTextureBinding>,
    /// Sampler globals.
    pub samplers: Vec<SamplerBinding>,
    /// Uniform struct globals.
    pub uniforms: Vec<UniformBlock>,
    /// Storage-buffer globals (arrays).
    pub storage_buffers: Vec<StorageBufferBinding>,
    /// (texture global, sampler global) pairs some entry point samples together (`textureSample(t, s, ...)`), from
    /// naga's analysis: what decides whether a filtering sampler meets a non-filterable texture.
    pub sampled_with: Vec<(String, String)>,
    /// Globals the runner cannot bind (arrayed, 3D or multisampled textures, storage structs...), with a reason.
    pub unsupported: Vec<(String, String, Range<usize>)>,
    /// Samples and loads at a constant mip level (`super::usage`), checked against the texture's level count.
    pub constant_levels: Vec<super::usage::ConstantLevel>,
    /// Where a vertex stage takes `@builtin(instance_index)`, if one does (`super::usage`).
    pub instance_index: Option<Range<usize>>,
}

impl Interface {
    /// The one entry point of `stage`, if there is exactly one.
    pub fn entry(&self, stage: ShaderStage) -> Vec<&EntryPoint> {
        self.entry_points.iter().filter(|e| e.stage == stage).collect()
    }
}

/// Reads the interface off a validated module (`info` is its validation result). `text` is the expanded source the
/// spans refer to, written in `language`. A GLSL block without an instance name (`uniform Params { .. };`) is named
/// by its block name.
pub fn reflect(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    text: &str,
    language: super::Language,
) -> Interface {
    let glsl = language != super::Language::Wgsl;
    let mut interface = Interface::default();
    let global_name =
        |h: naga::Handle<naga::GlobalVariable>| module.global_variables[h].name.clone().unwrap_or_default();
    for index in 0..module.entry_points.len() {
        for key in &info.get_entry_point(index).sampling_set {
            let pair = (global_name(key.image), global_name(key.sampler));
            if !interface.sampled_with.contains(&pair) {
                interface.sampled_with.push(pair);
            }
        }
    }
    interface.sampled_with.sort();
    interface.constant_levels = super::usage::constant_levels(module);
    interface.instance_index = super::usage::instance_index_input(module, text);
    for (handle, global) in module.global_variables.iter() {
        // A GLSL block without an instance name (`uniform Params { .. };`) is a nameless global: named by its block.
        let name = global.name.clone().or_else(|| module.types[global.ty].name.clone()).unwrap_or_default();
        let span = module.global_variables.get_span(handle).to_range().unwrap_or(0..0);
        let Some(binding) = &global.binding else { continue };
        let slot = Slot { group: binding.group, binding: binding.binding };
        let inner = &module.types[global.ty].inner;
        match (global.space, inner) {
            (
                AddressSpace::Handle,
                TypeInner::Image {
                    dim: naga::ImageDimension::D2,
                    arrayed: false,
                    class: ImageClass::Storage { format, access },
                },
            ) => {
                interface.storage_textures.push(StorageTextureBinding {
                    name,
                    slot,
                    format: spec_format(*format),
                    format_wgsl: format!("{format:?}").to_lowercase(),
                    access: storage_access(*access),
                    span,
                });
            }
            (AddressSpace::Handle, TypeInner::Image { dim, arrayed, class }) => {
                let kind = match class {
                    ImageClass::Sampled { kind: ScalarKind::Float, multi: false } => Some(TextureKind::Float),
                    ImageClass::Sampled { kind: ScalarKind::Uint, multi: false } => Some(TextureKind::Uint),
                    ImageClass::Sampled { kind: ScalarKind::Sint, multi: false } => Some(TextureKind::Sint),
                    ImageClass::Depth { multi: false } => Some(TextureKind::Depth),
                    _ => None,
                };
                let view = super::dimension::ViewDimension::from_naga(*dim, *arrayed);
                match (kind, view) {
                    (Some(kind), Some(view))
                        if view != super::dimension::ViewDimension::D3 || kind != TextureKind::Depth =>
                    {
                        interface.textures.push(TextureBinding { name, slot, kind, view, span });
                    }
                    _ => interface.unsupported.push((
                        name,
                        "only single-sampled 2D, 2D-array, cube or 3D sampled and depth textures and 2D storage \
                         textures are bound"
                            .into(),
                        span,
                    )),
                }
            }
            (AddressSpace::Handle, TypeInner::Sampler { comparison }) => {
                interface.samplers.push(SamplerBinding { name, slot, comparison: *comparison, span });
            }
            (AddressSpace::Uniform, TypeInner::Struct { members, span: size }) => {
                let struct_span = module.types.get_span(global.ty).to_range().unwrap_or(span.clone());
                let find_member = |member_name: &str| match glsl {
                    true => super::glsl::member_span(text, span.start, member_name),
                    false => member_span(text, &struct_span, member_name),
                };
                let members = members
                    .iter()
                    .map(|member| {
                        let member_name = member.name.clone().unwrap_or_default();
                        UniformMember {
                            span: find_member(&member_name).unwrap_or(struct_span.clone()),
                            name: member_name,
                            offset: member.offset,
                            ty: value_type(module, member.ty),
                        }
                    })
                    .collect();
                interface.uniforms.push(UniformBlock { name, slot, size: *size, members, span });
            }
            (AddressSpace::Uniform, _) if glsl => interface.unsupported.push((
                name,
                "a GLSL uniform must be a member of a block (`uniform Block { float NAME; };`), which binds it by name"
                    .into(),
                span,
            )),
            (AddressSpace::Uniform, _) => interface.unsupported.push((
                name,
                "a var<uniform> must be a struct whose members bind uniforms by name".into(),
                span,
            )),
            (AddressSpace::Storage { access }, _) => {
                match storage_buffer(module, global.ty, name.clone(), slot, span.clone()) {
                    Some(mut buffer) => {
                        buffer.writable = access.contains(naga::StorageAccess::STORE);
                        interface.storage_buffers.push(buffer);
                    }
                    None => interface.unsupported.push((
                        name,
                        "a storage buffer must be an array of u32, i32, f32, vec2<f32> or vec4<f32> (or atomic<u32>, \
                     atomic<i32>)"
                            .into(),
                        span,
                    )),
                }
            }
            _ => interface.unsupported.push((name, "this address space cannot be bound".into(), span)),
        }
    }
    for entry in &module.entry_points {
        let mut inputs = Vec::new();
        for argument in &entry.function.arguments {
            collect_locations(module, argument.name.as_deref(), argument.ty, argument.binding.as_ref(), &mut inputs);
        }
        let mut outputs = Vec::new();
        if let Some(result) = &entry.function.result {
            collect_locations(module, None, result.ty, result.binding.as_ref(), &mut outputs);
        }
        inputs.sort_by_key(|i| i.location);
        outputs.sort_by_key(|o| o.location);
        let workgroup_size = if entry.stage == ShaderStage::Compute { entry.workgroup_size } else { [0; 3] };
        let span = if glsl { super::glsl::entry_span(text) } else { fn_span(text, &entry.name) };
        let workgroup_span = match (entry.stage, glsl) {
            (ShaderStage::Compute, true) => super::glsl::workgroup_span(text),
            (ShaderStage::Compute, false) => wgsl_workgroup_span(text, &span),
            _ => None,
        };
        interface.entry_points.push(EntryPoint {
            name: entry.name.clone(),
            stage: entry.stage,
            inputs,
            outputs,
            workgroup_size,
            workgroup_span: workgroup_span.unwrap_or(span.clone()),
            span,
        });
    }
    interface
}

/// A storage global of type `ty`, when it is an array the runner binds (see [`StorageBufferBinding`]).
fn storage_buffer(
    module: &naga::Module,
    ty: naga::Handle<naga::Type>,
    name: String,
    slot: Slot,
    span: Range<usize>,
) -> Option<StorageBufferBinding> {
    let TypeInner::Array { base, size, stride } = &module.types[ty].inner else { return None };
    let length = match size {
        naga::ArraySize::Constant(n) => Some(n.get()),
        naga::ArraySize::Dynamic => None,
        naga::ArraySize::Pending(_) => return None,
    };
    let (element, atomic) = match &module.types[*base].inner {
        TypeInner::Atomic(scalar) => (scalar_type(*scalar)?, true),
        _ => (value_type(module, *base), false),
    };
    let known =
        matches!(element, ValueType::U32 | ValueType::I32 | ValueType::F32 | ValueType::Vec2F | ValueType::Vec4F);
    if !known || (atomic && element == ValueType::F32) {
        return None;
    }
    Some(StorageBufferBinding { name, slot, element, atomic, length, stride: *stride, writable: false, span })
}

fn scalar_type(scalar: naga::Scalar) -> Option<ValueType> {
    match (scalar.kind, scalar.width) {
        (ScalarKind::Uint, 4) => Some(ValueType::U32),
        (ScalarKind::Sint, 4) => Some(ValueType::I32),
        (ScalarKind::Float, 4) => Some(ValueType::F32),
        _ => None,
    }
}

/// The pipeline format of a WGSL storage format, when a pipeline file can declare it.
fn spec_format(format: naga::StorageFormat) -> Option<Format> {
    use naga::StorageFormat as S;
    Some(match format {
        S::R8Unorm => Format::R8Unorm,
        S::Rg8Unorm => Format::Rg8Unorm,
        S::Rgba8Unorm => Format::Rgba8Unorm,
        S::Bgra8Unorm => Format::Bgra8Unorm,
        S::R16Float => Format::R16Float,
        S::Rg16Float => Format::Rg16Float,
        S::Rgba16Float => Format::Rgba16Float,
        S::R32Float => Format::R32Float,
        S::Rg32Float => Format::Rg32Float,
        S::Rgba32Float => Format::Rgba32Float,
        S::R32Uint => Format::R32Uint,
        S::Rgba32Uint => Format::Rgba32Uint,
        S::Rgb10a2Unorm => Format::Rgb10a2Unorm,
        S::Rg11b10Ufloat => Format::Rg11b10Ufloat,
        _ => return None,
    })
}

/// naga's access flags as the three WGSL access modes.
fn storage_access(access: naga::StorageAccess) -> StorageAccess {
    let load = access.contains(naga::StorageAccess::LOAD);
    let store = access.contains(naga::StorageAccess::STORE);
    match (load, store) {
        (true, true) => StorageAccess::ReadWrite,
        (true, false) => StorageAccess::Read,
        _ => StorageAccess::Write,
    }
}

fn collect_locations(
    module: &naga::Module,
    name: Option<&str>,
    ty: naga::Handle<naga::Type>,
    binding: Option<&Binding>,
    out: &mut Vec<Interstage>,
) {
    match binding {
        Some(Binding::Location { location, .. }) => out.push(Interstage {
            name: name.unwrap_or("").to_owned(),
            location: *location,
            ty: value_type(module, ty),
        }),
        Some(Binding::BuiltIn(_)) => {}
        None => {
            if let TypeInner::Struct { members, .. } = &module.types[ty].inner {
                for member in members {
                    collect_locations(module, member.name.as_deref(), member.ty, member.binding.as_ref(), out);
                }
            }
        }
    }
}

fn value_type(module: &naga::Module, ty: naga::Handle<naga::Type>) -> ValueType {
    use naga::Scalar;
    match &module.types[ty].inner {
        TypeInner::Scalar(Scalar::F32) => ValueType::F32,
        TypeInner::Scalar(Scalar::I32) => ValueType::I32,
        TypeInner::Scalar(Scalar::U32) => ValueType::U32,
        TypeInner::Vector { size: VectorSize::Bi, scalar: Scalar::F32 } => ValueType::Vec2F,
        TypeInner::Vector { size: VectorSize::Tri, scalar: Scalar::F32 } => ValueType::Vec3F,
        TypeInner::Vector { size: VectorSize::Quad, scalar: Scalar::F32 } => ValueType::Vec4F,
        TypeInner::Vector { size: VectorSize::Quad, scalar: Scalar::U32 } => ValueType::Vec4U,
        TypeInner::Vector { size: VectorSize::Quad, scalar: Scalar::I32 } => ValueType::Vec4I,
        TypeInner::Matrix { columns: VectorSize::Quad, rows: VectorSize::Quad, scalar: Scalar::F32 } => {
            ValueType::Mat4F
        }
        other => ValueType::Other(wgsl_name(module, other)),
    }
}

fn wgsl_name(module: &naga::Module, inner: &TypeInner) -> String {
    match inner {
        TypeInner::Scalar(s) => scalar_name(*s).to_owned(),
        TypeInner::Vector { size, scalar } => format!("vec{}<{}>", *size as u8, scalar_name(*scalar)),
        TypeInner::Matrix { columns, rows, scalar } => {
            format!("mat{}x{}<{}>", *columns as u8, *rows as u8, scalar_name(*scalar))
        }
        TypeInner::Array { base, .. } => format!("array<{}>", wgsl_name(module, &module.types[*base].inner)),
        TypeInner::Struct { .. } => "struct".to_owned(),
        _ => "a non-value type".to_owned(),
    }
}

fn scalar_name(scalar: naga::Scalar) -> &'static str {
    match (scalar.kind, scalar.width) {
        (ScalarKind::Float, 4) => "f32",
        (ScalarKind::Float, 2) => "f16",
        (ScalarKind::Float, 8) => "f64",
        (ScalarKind::Sint, 4) => "i32",
        (ScalarKind::Uint, 4) => "u32",
        (ScalarKind::Bool, _) => "bool",
        _ => "scalar",
    }
}

/// `fn NAME` in `text` (followed by its parameter list), or `0..0`.
fn fn_span(text: &str, name: &str) -> Range<usize> {
    let needle = format!("fn {name}");
    text.match_indices(&needle)
        .map(|(i, _)| i)
        .find(|&i| {
            let before_ok = i == 0 || !is_ident(text.as_bytes()[i - 1]);
            before_ok && text[i + needle.len()..].trim_start().starts_with('(')
        })
        .map_or(0..0, |i| i..i + needle.len())
}

/// The `@workgroup_size(...)` attribute before the entry point at `entry`, or `None`.
fn wgsl_workgroup_span(text: &str, entry: &Range<usize>) -> Option<Range<usize>> {
    let fn_at = entry.start;
    let start = text.get(..fn_at)?.rfind("@workgroup_size")?;
    let end = text[start..fn_at].find(')').map_or(fn_at, |close| start + close + 1);
    Some(start..end)
}

/// naga keeps one span per struct, not per member: find `name :` inside the struct's text.
fn member_span(text: &str, struct_span: &Range<usize>, name: &str) -> Option<Range<usize>> {
    let body = text.get(struct_span.clone())?;
    let mut search = 0;
    while let Some(found) = body[search..].find(name) {
        let start = search + found;
        let end = start + name.len();
        let before_ok = start == 0 || !is_ident(body.as_bytes()[start - 1]);
        let after = body[end..].trim_start();
        if before_ok && after.starts_with(':') && body.as_bytes().get(end).is_none_or(|c| !is_ident(*c)) {
            return Some(struct_span.start + start..struct_span.start + end);
        }
        search = end;
    }
    None
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}
