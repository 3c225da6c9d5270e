//! Storage buffers: one wgpu buffer per buffer of the file that a surviving pass binds (`None` for the others),
//! zeroed at the start of every frame unless persistent, bound read-only or read-write as the shader declares, and
//! read back as raw 32-bit words.

use std::num::NonZeroU64;

use crate::gpu::context::{Gpu, GpuError};
use crate::graph::{BufferBindingPlan, Plan};

/// Makes the plan's used storage buffers (zeroed, as wgpu creates them).
pub(super) fn create_buffers(gpu: &Gpu, plan: &Plan) -> Result<Vec<Option<wgpu::Buffer>>, GpuError> {
    let mut buffers = Vec::with_capacity(plan.buffers.len());
    for buffer in &plan.buffers {
        if !buffer.used {
            buffers.push(None);
            continue;
        }
        let made = gpu.scoped(&format!("storage buffer `{}`", buffer.name), |d| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&buffer.name),
                size: buffer.bytes(),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        })?;
        buffers.push(Some(made));
    }
    Ok(buffers)
}

/// The layout entry of one storage-buffer binding.
pub(super) fn layout_entry(binding: &BufferBindingPlan, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: binding.slot.binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: !binding.writable },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The bind-group entry of one storage-buffer binding (the compiler made sure the buffer is used, so it exists).
pub(super) fn group_entry<'a>(
    binding: &BufferBindingPlan,
    buffers: &'a [Option<wgpu::Buffer>],
) -> Option<wgpu::BindGroupEntry<'a>> {
    let buffer = buffers.get(binding.buffer.0)?.as_ref()?;
    Some(wgpu::BindGroupEntry {
        binding: binding.slot.binding,
        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer,
            offset: 0,
            size: NonZeroU64::new(buffer.size()),
        }),
    })
}
