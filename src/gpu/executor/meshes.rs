//! The scene's meshes on the device: one vertex buffer per attribute the scene shaders read, one index buffer.

use std::collections::HashMap;

use super::super::context::{Gpu, GpuError};
use crate::graph::Attribute;
use crate::scene::Scene;

/// One mesh's buffers.
#[derive(Clone)]
pub(super) struct GpuMesh {
    pub vertex_buffers: HashMap<Attribute, wgpu::Buffer>,
    pub index_buffer: wgpu::Buffer,
    pub index_count: u32,
}

/// The bytes of `attribute` for `mesh`; zeros for an attribute the mesh lacks (the loader was asked for it, so this
/// only happens for UVs of a mesh that has none, or normals of a mesh whose normals were not computed).
fn attribute_bytes(mesh: &crate::mesh::MeshData, attribute: Attribute) -> Vec<u8> {
    match attribute {
        Attribute::Position => bytemuck::cast_slice(&mesh.positions).to_vec(),
        Attribute::Normal if mesh.normals.len() == mesh.positions.len() => bytemuck::cast_slice(&mesh.normals).to_vec(),
        Attribute::Normal => vec![0u8; mesh.positions.len() * 12],
        Attribute::Uv => match &mesh.uvs {
            Some(uvs) if uvs.len() == mesh.positions.len() => bytemuck::cast_slice(uvs).to_vec(),
            _ => vec![0u8; mesh.positions.len() * 8],
        },
        // Per copy of an object, not per vertex: `upload_instances`.
        Attribute::Instance => Vec::new(),
    }
}

/// Uploads every mesh of `scene` with the attributes in `attributes`.
pub(super) fn upload_meshes(gpu: &Gpu, scene: &Scene, attributes: &[Attribute]) -> Result<Vec<GpuMesh>, GpuError> {
    use wgpu::util::DeviceExt;
    let mut meshes = Vec::with_capacity(scene.meshes.len());
    for mesh in &scene.meshes {
        let mut vertex_buffers = HashMap::new();
        for attribute in attributes.iter().filter(|a| a.per_vertex()) {
            let bytes = attribute_bytes(mesh, *attribute);
            let label = format!("{} {}", mesh.name, attribute.name());
            let buffer = gpu.scoped(&format!("vertex buffer `{label}`"), |d| {
                d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(&label),
                    contents: &bytes,
                    usage: wgpu::BufferUsages::VERTEX,
                })
            })?;
            vertex_buffers.insert(*attribute, buffer);
        }
        let label = format!("{} indices", mesh.name);
        let index_buffer = gpu.scoped(&format!("index buffer `{label}`"), |d| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(&label),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            })
        })?;
        meshes.push(GpuMesh { vertex_buffers, index_buffer, index_count: mesh.indices.len() as u32 });
    }
    Ok(meshes)
}

/// One buffer per object of `scene` holding its copies' `instance` values (`(0, 0, 0, 1)` for an object drawn once),
/// when the plan's scene shaders read `instance`; none otherwise.
pub(super) fn upload_instances(
    gpu: &Gpu,
    scene: &Scene,
    attributes: &[Attribute],
) -> Result<Vec<wgpu::Buffer>, GpuError> {
    use wgpu::util::DeviceExt;
    if !attributes.contains(&Attribute::Instance) {
        return Ok(Vec::new());
    }
    let once = [[0.0f32, 0.0, 0.0, 1.0]];
    let mut buffers = Vec::with_capacity(scene.objects.len());
    for object in &scene.objects {
        let copies: &[[f32; 4]] = if object.instances.is_empty() { &once } else { &object.instances };
        let label = format!("{} instances", object.name);
        buffers.push(gpu.scoped(&format!("instance buffer `{label}`"), |d| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(&label),
                contents: bytemuck::cast_slice(copies),
                usage: wgpu::BufferUsages::VERTEX,
            })
        })?);
    }
    Ok(buffers)
}

/// The meshes of a scene as uploaded, to hand to the next executor of the same scene (a reload that changed no scene
/// file): GPU buffers are immutable once uploaded, so two executors can draw from the same ones, and a shader edit
/// uploads nothing. Valid only for the scene and attributes it was made with, which [`MeshBuffers::fits`] checks.
#[derive(Clone)]
pub struct MeshBuffers {
    pub(super) attributes: Vec<Attribute>,
    /// Vertex and index count of each mesh, in order (what the buffers were made from).
    pub(super) shapes: Vec<(usize, usize)>,
    pub(super) meshes: Vec<GpuMesh>,
}

impl MeshBuffers {
    pub(super) fn new(scene: &Scene, attributes: &[Attribute], meshes: Vec<GpuMesh>) -> Self {
        Self { attributes: attributes.to_vec(), shapes: shapes(scene), meshes }
    }

    /// Whether these buffers were made from `scene`'s meshes with exactly `attributes`.
    pub(super) fn fits(&self, scene: &Scene, attributes: &[Attribute]) -> bool {
        self.attributes == attributes && self.shapes == shapes(scene)
    }
}

fn shapes(scene: &Scene) -> Vec<(usize, usize)> {
    scene.meshes.iter().map(|m| (m.positions.len(), m.indices.len())).collect()
}
