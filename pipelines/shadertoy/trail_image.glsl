// Image: Buffer A (iChannel0), gamma-encoded for the screen.
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec3 linear = texture(iChannel0, fragCoord / iResolution.xy).rgb;
    fragColor = vec4(pow(linear, vec3(1.0 / 2.2)), 1.0);
}
