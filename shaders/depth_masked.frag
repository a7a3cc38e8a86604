#version 460
// Alpha test of masked casters in the light pass: the same cutoff the main pass applies.
#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

layout(push_constant) uniform Draw {
    mat4 lightClipFromObject;
    vec4 material;
} draw;

layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_BASE_COLOR) uniform sampler2D baseColorMap;
layout(location = 0) in vec2 texCoord;

void main() {
    float alpha = draw.material.y;
    alpha *= texture(baseColorMap, texCoord).a;
    if (alpha < draw.material.x) discard;
}
