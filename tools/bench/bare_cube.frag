#version 460
// The frame floor's main pass for a point light's cube: a Lambert term toward the light times
// the mean of `taps` comparison lookups around the pixel's position in the face its direction
// from the light falls in (the major axis; faces +x, -x, +y, -y, +z, -z as layers), projected
// per pixel with that face's matrix. Nothing else.
layout(set = 0, binding = 0) uniform sampler2DArrayShadow map;
layout(set = 0, binding = 1) uniform U {
    mat4 clipFromWorld;
    mat4 lightClipFromWorld[6];
    vec4 light;
    vec4 params;
    vec4 splits;
    vec4 depthRow;
} u;
layout(location = 0) in vec3 worldNormal;
layout(location = 1) in vec3 worldPosition;
layout(location = 0) out vec4 color;
void main() {
    vec3 d = worldPosition - u.light.xyz;
    float lambert = max(dot(normalize(worldNormal), normalize(-d)), 0.0);
    vec3 a = abs(d);
    int face = a.x >= a.y && a.x >= a.z ? (d.x >= 0.0 ? 0 : 1) : a.y >= a.z ? (d.y >= 0.0 ? 2 : 3) : (d.z >= 0.0 ? 4 : 5);
    vec4 clip = u.lightClipFromWorld[face] * vec4(worldPosition, 1.0);
    vec3 ndc = clip.xyz / clip.w;
    vec2 uv = ndc.xy * 0.5 + 0.5;
    int taps = int(u.params.x);
    int side = int(sqrt(float(taps)));
    float sum = 0.0;
    for (int i = 0; i < taps; ++i) {
        vec2 o = vec2(float(i % side) - float(side / 2), float(i / side) - float(side / 2)) * u.params.y;
        sum += texture(map, vec4(uv + o, float(face), ndc.z));
    }
    color = vec4(vec3(lambert * sum / float(taps)), 1.0);
}
