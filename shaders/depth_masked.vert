#version 460
// Light pass for alpha-masked casters: positions and the texture coordinate the mask samples
// (binding 1, any stride).
#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

layout(location = PENUMBRA_LOCATION_POSITION) in vec3 osPosition;
layout(location = PENUMBRA_LOCATION_UV0) in vec2 uv;
layout(location = PENUMBRA_LOCATION_INSTANCE) in mat4 runFromObject;  // as depth.vert (binding 2)

layout(push_constant) uniform Draw {
    mat4 lightClipFromRun;
    vec4 material;  // x: alpha cutoff, y: alpha factor, z: 1 textured
} draw;

layout(location = 0) out vec2 texCoord;

void main() {
    texCoord = uv;
    gl_Position = draw.lightClipFromRun * (runFromObject * vec4(osPosition, 1.0));
}
