#version 460
// The instancing floor: object-space positions times a per-instance clip-from-object matrix read
// from an instance-rate vertex buffer, one instanced draw for every copy. Nothing else.
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 clipFromObject0;
layout(location = 2) in vec4 clipFromObject1;
layout(location = 3) in vec4 clipFromObject2;
layout(location = 4) in vec4 clipFromObject3;
void main() {
    gl_Position = mat4(clipFromObject0, clipFromObject1, clipFromObject2, clipFromObject3) * vec4(position, 1.0);
}
