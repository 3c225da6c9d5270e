//! Copying a GPU texture back to the CPU as f32 RGBA, whatever its format.

use half::f16;

use super::context::{Gpu, GpuError};
use crate::graph::format::TexelKind;
use crate::spec::Format;
pub use crate::texture_data::TextureData;

/// Reads mip level `level` (of `size`) of `texture` (of `format`) back. Blocks until the GPU is done.
pub fn read_texture(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    format: Format,
    (level, size): (u32, (u32, u32)),
    label: &str,
) -> Result<TextureData, GpuError> {
    if format == Format::Depth24Plus {
        return Err(GpuError::Readback {
            texture: label.into(),
            reason: "Depth24Plus cannot be copied to the CPU; use Depth32Float".into(),
        });
    }
    let bytes_per_texel = format.bytes_per_texel();
    let unpadded = size.0 * bytes_per_texel;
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
    let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    let aspect = if format.is_depth() { wgpu::TextureAspect::DepthOnly } else { wgpu::TextureAspect::All };
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo { texture, mip_level: level, origin: wgpu::Origin3d::ZERO, aspect },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(size.1),
            },
        },
        wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
    );
    gpu.queue.submit([encoder.finish()]);
    map_for_reading(gpu, &buffer, label)?;
    let mapped = buffer
        .slice(..)
        .get_mapped_range()
        .map_err(|e| GpuError::Readback { texture: label.into(), reason: e.to_string() })?;
    let mut texels = Vec::with_capacity(size.0 as usize * size.1 as usize);
    for row in 0..size.1 {
        let start = (row * padded) as usize;
        let line = &mapped[start..start + unpadded as usize];
        for texel in line.chunks_exact(bytes_per_texel as usize) {
            texels.push(decode(format, texel));
        }
    }
    drop(mapped);
    buffer.unmap();
    Ok(TextureData { width: size.0, height: size.1, format, texels })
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
    gpu.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| error(e.to_string()))?;
    match receiver.recv() {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(error(e.to_string())),
        Err(_) => Err(error("map callback dropped".into())),
    }
}

fn decode(format: Format, bytes: &[u8]) -> [f32; 4] {
    let channels = format.channels() as usize;
    let mut out = [0.0, 0.0, 0.0, 1.0];
    match format.texel_kind() {
        TexelKind::Unorm if format == Format::Rgb10a2Unorm => {
            let v = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
            out = [
                (v & 0x3ff) as f32 / 1023.0,
                ((v >> 10) & 0x3ff) as f32 / 1023.0,
                ((v >> 20) & 0x3ff) as f32 / 1023.0,
                (v >> 30) as f32 / 3.0,
            ];
        }
        TexelKind::Unorm => {
            for c in 0..channels {
                out[c] = f32::from(bytes[c]) / 255.0;
            }
            if format == Format::Bgra8Unorm {
                out.swap(0, 2);
            }
        }
        TexelKind::F16 => {
            for c in 0..channels {
                out[c] = f16::from_le_bytes([bytes[2 * c], bytes[2 * c + 1]]).to_f32();
            }
        }
        TexelKind::F32 => {
            for c in 0..channels {
                let b = &bytes[4 * c..4 * c + 4];
                out[c] = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            }
        }
        TexelKind::U32 => {
            for c in 0..channels {
                let b = &bytes[4 * c..4 * c + 4];
                out[c] = u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32;
            }
        }
        TexelKind::Depth => {
            out[0] = if format == Format::Depth16Unorm {
                f32::from(u16::from_le_bytes([bytes[0], bytes[1]])) / 65535.0
            } else {
                f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]])
            };
        }
        TexelKind::PackedFloat => {
            let v = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
            if format == Format::Rgb9e5Ufloat {
                let exponent = (v >> 27) as i32 - 15 - 9;
                let scale = 2f32.powi(exponent);
                out = [
                    (v & 0x1ff) as f32 * scale,
                    ((v >> 9) & 0x1ff) as f32 * scale,
                    ((v >> 18) & 0x1ff) as f32 * scale,
                    1.0,
                ];
            } else {
                out = [small_float(v & 0x7ff, 6), small_float((v >> 11) & 0x7ff, 6), small_float(v >> 22, 5), 1.0];
            }
        }
    }
    out
}

/// An unsigned float with 5 exponent bits and `mantissa_bits` mantissa bits (the 11/10-bit floats of Rg11b10Ufloat).
fn small_float(bits: u32, mantissa_bits: u32) -> f32 {
    let mantissa = bits & ((1 << mantissa_bits) - 1);
    let exponent = bits >> mantissa_bits;
    let m = mantissa as f32 / (1u32 << mantissa_bits) as f32;
    match exponent {
        0 => m * 2f32.powi(-14),
        31 => {
            if mantissa == 0 {
                f32::INFINITY
            } else {
                f32::NAN
            }
        }
        e => (1.0 + m) * 2f32.powi(e as i32 - 15),
    }
}
