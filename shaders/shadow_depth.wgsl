// shadow_depth.wgsl: a depth-only scene pass that renders the shadow map from the scene's directional light:
// every object drawn with the built-in `light_view_proj` (an orthographic camera along -towards_light fitted to the
// scene's bounds, reversed-Z like the camera: nearest the light is depth 1) instead of the camera's matrices.
// Writes no colour target: the pass's `depth` texture is the shadow map (`writes: []`). No tunable constants: the
// bias is applied where the map is read (shadow.wgsl).
// Inputs: vertex `position`; built-ins `light_view_proj` (frame), `model` (object).

struct Frame {
    light_view_proj: mat4x4<f32>,
}

struct Object {
    model: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> obj: Object;

@vertex
fn vs_main(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return frame.light_view_proj * (obj.model * vec4<f32>(position, 1.0));
}

@fragment
fn fs_main() {}
