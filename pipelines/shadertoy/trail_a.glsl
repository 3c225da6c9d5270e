// Buffer A: its own last frame (iChannel0 = Buffer A) faded, with a dot on a Lissajous path over it.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec3 last = texelFetch(iChannel0, ivec2(fragCoord), 0).rgb;
    vec2 centre = 0.5 * iResolution.xy + 0.35 * iResolution.y * vec2(cos(2.0 * iTime), sin(3.0 * iTime));
    float dot_ = smoothstep(0.03 * iResolution.y, 0.015 * iResolution.y, length(fragCoord - centre));
    vec3 colour = 0.5 + 0.5 * cos(iTime + vec3(0.0, 2.0, 4.0));
    fragColor = vec4(max(last * 0.97, dot_ * colour), 1.0);
}
