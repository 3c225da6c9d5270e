//! The scene objects' albedo textures on the device (the `albedo_map` global of scene shaders): one texture per
//! image the scene names and a 1×1 white one for objects that name none, each made once at build time.
//!
//! Texels are stored as `Rgba8UnormSrgb` from the file's own 8-bit values, so the GPU decodes sRGB before filtering
//! (exact for 8-bit files; 16-bit and HDR files are rounded to 8 bits and clamped to [0, 1]).

use std::collections::HashMap;

use wgpu::util::DeviceExt;

use crate::gpu::context::{Gpu, GpuError};
use crate::scene::Scene;

/// One view per object of `scene`, in object order: its albedo texture, or the shared white one (one white view
/// for a scene without objects).
pub(super) fn object_albedo_views(gpu: &Gpu, scene: &Scene) -> Result<Vec<wgpu::TextureView>, GpuError> {
    let white = upload(gpu, "albedo white", 1, 1, &[255; 4])?;
    let mut made: HashMap<usize, wgpu::TextureView> = HashMap::new();
    let mut views = Vec::with_capacity(scene.objects.len());
    for object in &scene.objects {
        let Some(index) = object.albedo else {
            views.push(white.clone());
            continue;
        };
        if let Some(view) = made.get(&index) {
            views.push(view.clone());
            continue;
        }
        let image = &scene.albedo_images[index];
        let bytes = srgb_bytes(&image.texels);
        let label = format!("albedo {}", image.path.display());
        let view = upload(gpu, &label, image.width, image.height, &bytes)?;
        made.insert(index, view.clone());
        views.push(view);
    }
    if views.is_empty() {
        views.push(white); // a pass's shared bind group still needs a view (nothing is drawn)
    }
    Ok(views)
}

/// The file's stored (sRGB-encoded) values as 8-bit codes.
fn srgb_bytes(texels: &[[f32; 4]]) -> Vec<u8> {
    let code = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    texels.iter().flat_map(|t| t.map(code)).collect()
}

fn upload(gpu: &Gpu, label: &str, width: u32, height: u32, bytes: &[u8]) -> Result<wgpu::TextureView, GpuError> {
    let texture = gpu.scoped(&format!("texture `{label}`"), |d| {
        d.create_texture_with_data(
            &gpu.queue,
            &wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8UnormSrgb,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytes,
        )
    })?;
    Ok(texture.create_view(&wgpu::TextureViewDescriptor { label: Some(label), ..Default::default() }))
}
