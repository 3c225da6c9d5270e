// backface_depth.wgsl: scene pass drawing back faces only (`cull: Front`) into one R32Float target: the positive
// linear view depth of the nearest back face under each pixel, 0 where there is none (clear value). For a closed
// mesh that is where the camera ray leaves the first object it enters, so the AO pass (vbao.wgsl) knows how thick
// the solid behind each visible sample is; an open surface (a floor plane, a single-sided wall) has no back face
// behind it and reads 0. Inputs: vertex `position`; built-ins `proj`, `model_view`. No tunable constants.

struct Frame {
    proj: mat4x4<f32>,
}

struct Object {
    model_view: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> obj: Object;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_z: f32,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>) -> VsOut {
    let p = obj.model_view * vec4<f32>(position, 1.0);
    var out: VsOut;
    out.clip = frame.proj * p;
    out.view_z = p.z;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return vec4<f32>(-in.view_z, 0.0, 0.0, 1.0);
}
