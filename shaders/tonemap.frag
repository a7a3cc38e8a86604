#version 460
// The tone mapper: the main pass's linear HDR colour (exposure already applied to the lights)
// through Khronos PBR Neutral (the Khronos 3D Commerce Working Group's neutral tone mapper,
// 2024): linear up to a start of compression at 0.76, then highlights compressed toward 1 with a
// slight desaturation, so base colours keep their hue and stay below 1 (no hard clip). The output
// stays linear; the target's sRGB encoding (or the tools' PNG writer) encodes it.
layout(set = 0, binding = 0) uniform sampler2D hdr;
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 outColor;

vec3 pbrNeutral(vec3 c) {
    const float startCompression = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(c.r, min(c.g, c.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;  // a toe that lifts near-black smoothly
    c -= offset;
    float peak = max(c.r, max(c.g, c.b));
    if (peak < startCompression) return c;
    float d = 1.0 - startCompression;
    float newPeak = 1.0 - d * d / (peak + d - startCompression);
    c *= newPeak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - newPeak) + 1.0);
    return mix(c, vec3(newPeak), g);
}

void main() {
    vec4 c = texelFetch(hdr, ivec2(gl_FragCoord.xy), 0);
    outColor = vec4(pbrNeutral(max(c.rgb, vec3(0.0))), c.a);
}
