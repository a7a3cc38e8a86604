#version 460
// Light pass for alpha-masked casters: positions and the texture coordinate the mask samples.
#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

layout(location = PENUMBRA_LOCATION_POSITION) in vec3 osPosition;
layout(location = PENUMBRA_LOCATION_UV0) in vec2 uv0;
layout(location = PENUMBRA_LOCATION_UV1) in vec2 uv1;

layout(push_constant) uniform Draw {
    mat4 lightClipFromObject;
    vec4 material;  // x: alpha cutoff, y: base colour alpha, z: texture set (-1: none)
} draw;

layout(location = 0) out vec2 texCoord;

void main() {
    texCoord = draw.material.z > 0.5 ? uv1 : uv0;
    gl_Position = draw.lightClipFromObject * vec4(osPosition, 1.0);
}
