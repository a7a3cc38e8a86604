#version 460
// Depth-only light pass: positions in (binding 0) and a transform per instance (binding 2), no
// fragment shader.
#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

layout(location = PENUMBRA_LOCATION_POSITION) in vec3 osPosition;
// Per instance (binding 2): the copy's transform relative to its run's first copy, so a run of
// copies of one mesh is one instanced draw (identity for a caster drawn alone).
layout(location = PENUMBRA_LOCATION_INSTANCE) in mat4 runFromObject;

layout(push_constant) uniform Draw {
    mat4 lightClipFromRun;  // the light's clip matrix times the run's first copy's transform
    vec4 material;  // unused here (depth_masked reads it)
} draw;

void main() {
    gl_Position = draw.lightClipFromRun * (runFromObject * vec4(osPosition, 1.0));
}
