//! Storage buffers: one wgpu buffer per buffer of the file that a surviving pass binds (`None` for the others),
//! zeroed at the start of every frame unless persistent, bound read-only or read-write as the shader declares, and
//! read back as raw 32-bit words.

use std::num::NonZeroU64;

use super::super::context::{Gpu, GpuError};
use super::Executor;
use crate::graph::{BufferBindingPlan, BufferId, Plan};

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

impl Executor {
    /// Zeroes every non-persistent storage buffer, first thing in a frame.
    pub(super) fn clear_buffers(&self, encoder: &mut wgpu::CommandEncoder) {
        for (buffer, planned) in self.buffers.iter().zip(&self.plan.buffers) {
            if let Some(buffer) = buffer
                && !planned.spec.persistent
            {
                encoder.clear_buffer(buffer, 0, None);
            }
        }
    }

    /// Reads a storage buffer back as 32-bit little-endian words (`length × element bytes / 4` of them), as the last
    /// frame left it. Blocks until the GPU is done.
    pub fn read_buffer(&self, gpu: &Gpu, buffer: BufferId) -> Result<Vec<u32>, GpuError> {
        let planned = self.plan.buffers.get(buffer.0).ok_or_else(|| GpuError::Unsupported("no such buffer".into()))?;
        let Some(Some(source)) = self.buffers.get(buffer.0) else {
            return Err(GpuError::Unsupported(format!("buffer `{}` is bound by no surviving pass", planned.name)));
        };
        let bytes = super::super::readback::read_buffer(gpu, source, &planned.name)?;
        Ok(bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect())
    }

    /// [`Executor::read_buffer`] with the name and element type the file declares (what `output::save_buffer` takes).
    pub fn read_buffer_data(&self, gpu: &Gpu, buffer: BufferId) -> Result<crate::texture_data::BufferData, GpuError> {
        let words = self.read_buffer(gpu, buffer)?;
        let planned = &self.plan.buffers[buffer.0];
        Ok(crate::texture_data::BufferData { name: planned.name.clone(), element: planned.spec.element, words })
    }
}
