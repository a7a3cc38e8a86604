#version 460
// The frame floor's main pass for a sun's cascades: a Lambert term toward the sun times the mean
// of `taps` comparison lookups around the pixel's position in the cascade its view depth falls
// in (the first whose far end is beyond it), from the per-vertex coordinates. Nothing else.
layout(set = 0, binding = 0) uniform sampler2DArrayShadow map;
layout(set = 0, binding = 1) uniform U {
    mat4 clipFromWorld;
    mat4 lightClipFromWorld[6];
    vec4 light;
    vec4 params;
    vec4 splits;
    vec4 depthRow;
} u;
layout(location = 0) in vec4 lightClip[4];
layout(location = 4) in vec3 worldNormal;
layout(location = 5) in vec3 worldPosition;
layout(location = 0) out vec4 color;
void main() {
    float lambert = max(dot(normalize(worldNormal), u.light.xyz), 0.0);
    float depth = dot(u.depthRow.xyz, worldPosition) + u.depthRow.w;
    int layers = int(u.params.z);
    int c = 0;
    while (c < layers - 1 && depth > u.splits[c]) ++c;
    vec4 clip = lightClip[c];
    vec3 ndc = clip.xyz / clip.w;
    vec2 uv = ndc.xy * 0.5 + 0.5;
    int taps = int(u.params.x);
    int side = int(sqrt(float(taps)));
    float sum = 0.0;
    for (int i = 0; i < taps; ++i) {
        vec2 o = vec2(float(i % side) - float(side / 2), float(i / side) - float(side / 2)) * u.params.y;
        sum += texture(map, vec4(uv + o, float(c), ndc.z));
    }
    color = vec4(vec3(lambert * sum / float(taps)), 1.0);
}
