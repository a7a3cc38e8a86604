#version 460
// Depth-only light pass: positions in (binding 0 only), no fragment shader.
#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

layout(location = PENUMBRA_LOCATION_POSITION) in vec3 osPosition;

layout(push_constant) uniform Draw {
    mat4 lightClipFromObject;
    vec4 material;  // unused here (depth_masked reads it)
} draw;

void main() {
    gl_Position = draw.lightClipFromObject * vec4(osPosition, 1.0);
}
