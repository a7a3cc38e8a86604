#version 460
// The floor of a filter: `taps` comparison lookups per pixel around the pixel's uv, averaged.
layout(set = 0, binding = 0) uniform sampler2DShadow map;
layout(push_constant) uniform P { int taps; float texel; } p;
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
void main() {
    float sum = 0.0;
    for (int i = 0; i < p.taps; ++i) {
        vec2 o = vec2(float(i % 8) - 3.5, float(i / 8) - 3.5) * p.texel;
        sum += texture(map, vec3(uv + o, 0.5));
    }
    color = vec4(sum / float(max(p.taps, 1)));
}
