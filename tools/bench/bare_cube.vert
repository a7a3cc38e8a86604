#version 460
// The frame floor's main pass for a point light's cube: world-space positions and normals and the
// camera's clip position (the face is chosen per pixel). Nothing else.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(set = 0, binding = 1) uniform U {
    mat4 clipFromWorld;
    mat4 lightClipFromWorld[6];
    vec4 light;     // xyz the direction toward a sun, or a point light's position
    vec4 params;    // x taps, y texel, z layers
    vec4 splits;    // cascades: view depth at the far end of each
    vec4 depthRow;  // view depth = dot(depthRow.xyz, p) + depthRow.w
} u;
layout(location = 0) out vec3 worldNormal;
layout(location = 1) out vec3 worldPosition;
void main() {
    gl_Position = u.clipFromWorld * vec4(position, 1.0);
    worldNormal = normal;
    worldPosition = position;
}
