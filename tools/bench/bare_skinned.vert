#version 460
// The GPU skinning floor: each vertex blended from four joint influences (linear blend skinning,
// glTF's sum of w_i * jointMatrix_i), the two joints' clip-from-bind matrices pushed. Nothing else.
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 weights;
layout(location = 2) in uvec4 joints;
layout(push_constant) uniform P { mat4 clipFromBind[2]; } p;
void main() {
    mat4 m = weights.x * p.clipFromBind[joints.x] + weights.y * p.clipFromBind[joints.y] +
             weights.z * p.clipFromBind[joints.z] + weights.w * p.clipFromBind[joints.w];
    gl_Position = m * vec4(position, 1.0);
}
