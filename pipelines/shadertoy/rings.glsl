// A Shadertoy image shader as one pastes it: `mainImage`, no `#version`, no `main`.
// `pipewright run pipelines/shadertoy/rings.glsl` opens it live; `pipewright render ... -o rings.png` renders it.
// (Shadertoy shaders have no named uniforms: their numbers stay in the code, as on shadertoy.com.)

vec3 palette(float t) {
    return 0.5 + 0.5 * cos(6.28318 * (t + vec3(0.0, 0.33, 0.67)));
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 p = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    float r = length(p);
    float rings = 0.5 + 0.5 * sin(24.0 * r - 3.0 * iTime);
    vec3 colour = palette(0.25 * r + 0.1 * iTime) * rings;
    colour *= smoothstep(1.4, 0.2, r);
    fragColor = vec4(colour, 0.0); // alpha is shown as 1, as on Shadertoy
}
