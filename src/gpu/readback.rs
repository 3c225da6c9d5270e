//! Copying a GPU texture back to the CPU: its bytes as stored ([`TexelBytes`]), or decoded to f32 RGBA whatever its
//! format ([`TexelBytes::decode`]).

use super::context::{Gpu, GpuError};
use crate::spec::Format;
pub use crate::texture_data::{TexelBytes, TextureData};

/// Reads mip level `level` (of `size`) of `texture` (of `format`) back as f32 RGBA. Blocks until the GPU is done.
pub fn read_texture(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    format: Format,
    level: (u32, (u32, u32)),
    label: &str,
) -> Result<TextureData, GpuError> {
    Ok(read_texture_bytes(gpu, texture, format, level, label)?.decode())
}

/// Reads mip level `level` (of `size`) of `texture` (of `format`) back as the bytes it stores, so nothing is lost
/// (u32 above 2^24, f16 bit patterns). Blocks until the GPU is done.
pub fn read_texture_bytes(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    format: Format,
    level: (u32, (u32, u32)),
    label: &str,
) -> Result<TexelBytes, GpuError> {
    read_layer_bytes(gpu, texture, format, level, 0, label)
}

/// [`read_texture_bytes`] of one layer (array layer, cube face or 3D slice) `layer`.
pub fn read_layer_bytes(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    format: Format,
    level: (u32, (u32, u32)),
    layer: u32,
    label: &str,
) -> Result<TexelBytes, GpuError> {
    let staging = Staging::new(gpu, format, level, label)?.at_layer(layer);
    let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    staging.record_copy(&mut encoder, texture);
    gpu.queue.submit([encoder.finish()]);
    staging.read(gpu, label)
}

/// A buffer one mip level of a texture is copied into (rows padded to wgpu's alignment), to be mapped later: the
/// readback above, and the mid-frame copies of `Executor::add_capture`.
pub(crate) struct Staging {
    buffer: wgpu::Buffer,
    format: Format,
    level: u32,
    layer: u32,
    size: (u32, u32),
    padded: u32,
}

impl Staging {
    /// A buffer for level `level` (of `size`) of a texture of `format`; Depth24Plus has no bytes to copy.
    pub(crate) fn new(
        gpu: &Gpu,
        format: Format,
        (level, size): (u32, (u32, u32)),
        label: &str,
    ) -> Result<Self, GpuError> {
        if format == Format::Depth24Plus {
            return Err(GpuError::Readback {
                texture: label.into(),
                reason: "Depth24Plus cannot be copied to the CPU; use Depth32Float".into(),
            });
        }
        let unpadded = size.0 * format.bytes_per_texel();
        let padded = unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer_label = format!("{label} readback");
        let buffer = gpu.scoped(&buffer_label, |d| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&buffer_label),
                size: u64::from(padded) * u64::from(size.1),
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            })
        })?;
        Ok(Self { buffer, format, level, layer: 0, size, padded })
    }

    /// The same, copying layer (array layer, cube face or 3D slice) `layer` instead of layer 0.
    pub(crate) fn at_layer(self, layer: u32) -> Self {
        Self { layer, ..self }
    }

    /// Records the copy of the level out of `texture` (of the format and size this was made for).
    pub(crate) fn record_copy(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) {
        let aspect = if self.format.is_depth() { wgpu::TextureAspect::DepthOnly } else { wgpu::TextureAspect::All };
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: self.level,
                origin: wgpu::Origin3d { x: 0, y: 0, z: self.layer },
                aspect,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded),
                    rows_per_image: Some(self.size.1),
                },
            },
            wgpu::Extent3d { width: self.size.0, height: self.size.1, depth_or_array_layers: 1 },
        );
    }

    /// Waits for the submitted copy and returns the texels, padding removed.
    pub(crate) fn read(&self, gpu: &Gpu, label: &str) -> Result<TexelBytes, GpuError> {
        map_for_reading(gpu, &self.buffer, label)?;
        let mapped = self
            .buffer
            .slice(..)
            .get_mapped_range()
            .map_err(|e| GpuError::Readback { texture: label.into(), reason: e.to_string() })?;
        let unpadded = (self.size.0 * self.format.bytes_per_texel()) as usize;
        let mut bytes = Vec::with_capacity(unpadded * self.size.1 as usize);
        for row in 0..self.size.1 as usize {
            let start = row * self.padded as usize;
            bytes.extend_from_slice(&mapped[start..start + unpadded]);
        }
        drop(mapped);
        self.buffer.unmap();
        Ok(TexelBytes { width: self.size.0, height: self.size.1, format: self.format, bytes })
    }
}

/// Copies `source` (a buffer with `COPY_SRC`) back to the CPU. Blocks until the GPU is done.
pub fn read_buffer(gpu: &Gpu, source: &wgpu::Buffer, label: &str) -> Result<Vec<u8>, GpuError> {
    let error = |reason: String| GpuError::Readback { texture: label.into(), reason };
    let staging_label = format!("{label} readback");
    let staging = gpu.scoped(&staging_label, |d| {
        d.create_buffer(&wgpu::BufferDescriptor {
            label: Some(&staging_label),
            size: source.size(),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        })
    })?;
    let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    encoder.copy_buffer_to_buffer(source, 0, &staging, 0, source.size());
    gpu.queue.submit([encoder.finish()]);
    map_for_reading(gpu, &staging, label)?;
    let bytes = staging.slice(..).get_mapped_range().map_err(|e| error(e.to_string()))?.to_vec();
    staging.unmap();
    Ok(bytes)
}

/// Maps `buffer` (with `MAP_READ`, its copy submitted) for reading and waits until it is mapped.
fn map_for_reading(gpu: &Gpu, buffer: &wgpu::Buffer, label: &str) -> Result<(), GpuError> {
    let error = |reason: String| GpuError::Readback { texture: label.into(), reason };
    let (sender, receiver) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |result| {
        let _ = sender.send(result);
    });
    let polled = gpu.device.poll(wgpu::PollType::wait_indefinitely());
    gpu.check_lost()?;
    polled.map_err(|e| error(e.to_string()))?;
    match receiver.recv() {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(gpu.check_lost().err().unwrap_or_else(|| error(e.to_string()))),
        Err(_) => Err(error("map callback dropped".into())),
    }
}
