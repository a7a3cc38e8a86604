#version 460
// The frame floor's main pass: world-space positions and normals, the camera's clip position and
// the light's clip coordinates per vertex. Nothing else.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(set = 0, binding = 1) uniform U {
    mat4 clipFromWorld;
    mat4 lightClipFromWorld;
    vec4 lightPosition;
    vec4 params;  // x taps, y texel
} u;
layout(location = 0) out vec4 lightClip;
layout(location = 1) out vec3 worldNormal;
layout(location = 2) out vec3 worldPosition;
void main() {
    gl_Position = u.clipFromWorld * vec4(position, 1.0);
    lightClip = u.lightClipFromWorld * vec4(position, 1.0);
    worldNormal = normal;
    worldPosition = position;
}
