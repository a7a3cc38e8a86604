#version 460
// The benchmark's floor: world-space positions times one matrix. Nothing else.
layout(location = 0) in vec3 position;
layout(push_constant) uniform P { mat4 clipFromWorld; } p;
void main() { gl_Position = p.clipFromWorld * vec4(position, 1.0); }
