//! Device limits as plain data, checked before the GPU sees a plan ([`crate::graph::limits`]) or a mesh
//! ([`crate::scene::limits`]). Without an adapter (`check` on a machine with no GPU) the WebGPU default limits apply;
//! with one, its device's limits. Every message says which.

/// Where a set of limits came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LimitsSource {
    /// The WebGPU specification's default limits (what every conforming device offers).
    WebGpuDefault,
    /// The device opened on this adapter (its name).
    Adapter(String),
}

/// The limits a plan and its scene are checked against (the subset that user files can exceed).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DeviceLimits {
    /// Largest width or height of a 2D texture, in pixels.
    pub max_texture_side: u32,
    /// Most layers of a 2D-array texture (`maxTextureArrayLayers`).
    pub max_texture_layers: u32,
    /// Largest side (width, height or depth) of a 3D texture (`maxTextureDimension3D`).
    pub max_texture_3d_side: u32,
    /// Largest buffer, in bytes (vertex and index buffers of meshes).
    pub max_buffer_bytes: u64,
    /// Most colour targets a pass may write.
    pub max_color_attachments: u32,
    /// Most textures one shader stage may sample.
    pub max_sampled_textures: u32,
    /// Most storage textures one shader stage may bind (what a compute pass writes).
    pub max_storage_textures: u32,
    /// Most samplers one shader stage may bind.
    pub max_samplers: u32,
    /// Most uniform blocks one pipeline layout may bind (each is a dynamic-offset uniform buffer).
    pub max_uniform_blocks: u32,
    /// Most bind groups (`@group(0)` .. `@group(N − 1)`).
    pub max_bind_groups: u32,
    /// Most storage buffers one shader stage may bind.
    pub max_storage_buffers: u32,
    /// Largest storage-buffer binding, in bytes.
    pub max_storage_buffer_binding_size: u64,
    /// Largest `@workgroup_size` on x, y and z.
    pub max_workgroup_size: [u32; 3],
    /// Most invocations in one workgroup (x · y · z).
    pub max_workgroup_invocations: u32,
    /// Most workgroups one dispatch may have on each axis.
    pub max_workgroups_per_dimension: u32,
    /// Largest `@binding(n)` + 1 in one bind group (`maxBindingsPerBindGroup`).
    pub max_bindings_per_bind_group: u32,
    /// Most vertex attributes, and the largest vertex-input `@location` + 1 (`maxVertexAttributes`).
    pub max_vertex_attributes: u32,
    /// The largest inter-stage `@location` + 1: vertex outputs, fragment inputs (`maxInterStageShaderVariables`).
    pub max_inter_stage_variables: u32,
    /// Most bytes one sample of a pass's colour targets may take together (`maxColorAttachmentBytesPerSample`,
    /// counted as [`crate::spec::Format::target_byte_cost`] says).
    pub max_color_attachment_bytes_per_sample: u32,
    /// Where these limits came from.
    pub source: LimitsSource,
}

impl Default for DeviceLimits {
    fn default() -> Self {
        Self::webgpu_default()
    }
}

impl DeviceLimits {
    /// The WebGPU default limits (`maxTextureDimension2D` 8192, 256 array layers, 3D sides of 2048, `maxBufferSize` 256 MiB, 8 colour attachments,
    /// 16 sampled and 4 storage textures, 16 samplers and 8 storage buffers (of at most 128 MiB) per stage, 8 dynamic
    /// uniform buffers per layout, 4 bind groups, workgroups of at most 256×256×64 and 256 invocations, 65535
    /// workgroups per dispatch axis, bindings 0..1000 per group, 16 vertex attributes and 16 inter-stage locations).
    pub fn webgpu_default() -> Self {
        Self {
            max_texture_side: 8192,
            max_texture_layers: 256,
            max_texture_3d_side: 2048,
            max_buffer_bytes: 256 << 20,
            max_color_attachments: 8,
            max_sampled_textures: 16,
            max_storage_textures: 4,
            max_samplers: 16,
            max_uniform_blocks: 8,
            max_bind_groups: 4,
            max_storage_buffers: 8,
            max_storage_buffer_binding_size: 128 << 20,
            max_workgroup_size: [256, 256, 64],
            max_workgroup_invocations: 256,
            max_workgroups_per_dimension: 65535,
            max_bindings_per_bind_group: 1000,
            max_vertex_attributes: 16,
            max_inter_stage_variables: 16,
            max_color_attachment_bytes_per_sample: 32,
            source: LimitsSource::WebGpuDefault,
        }
    }

    /// Where the limits came from, for messages: "the WebGPU default limits (no adapter)" or "the limits of
    /// llvmpipe's device".
    pub fn describe(&self) -> String {
        match &self.source {
            LimitsSource::WebGpuDefault => "the WebGPU default limits (no adapter was used)".to_owned(),
            LimitsSource::Adapter(name) => format!("the limits of the device on {name}"),
        }
    }
}
