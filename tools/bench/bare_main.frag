#version 460
// The frame floor's main pass: a Lambert term toward a point light times the mean of `taps`
// comparison lookups around the pixel's light-space position. Nothing else.
layout(set = 0, binding = 0) uniform sampler2DShadow map;
layout(set = 0, binding = 1) uniform U {
    mat4 clipFromWorld;
    mat4 lightClipFromWorld;
    vec4 lightPosition;
    vec4 params;  // x taps, y texel
} u;
layout(location = 0) in vec4 lightClip;
layout(location = 1) in vec3 worldNormal;
layout(location = 2) in vec3 worldPosition;
layout(location = 0) out vec4 color;
void main() {
    float lambert = max(dot(normalize(worldNormal), normalize(u.lightPosition.xyz - worldPosition)), 0.0);
    vec3 ndc = lightClip.xyz / lightClip.w;
    vec2 uv = ndc.xy * 0.5 + 0.5;
    int taps = int(u.params.x);
    int side = int(sqrt(float(taps)));
    float sum = 0.0;
    for (int i = 0; i < taps; ++i) {
        vec2 o = vec2(float(i % side) - float(side / 2), float(i / side) - float(side / 2)) * u.params.y;
        sum += texture(map, vec3(uv + o, ndc.z));
    }
    color = vec4(vec3(lambert * sum / float(taps)), 1.0);
}
