// Depth-only light pass (depth.vert, depth_instanced.vert): positions in (binding 0), no fragment
// shader. With PENUMBRA_INSTANCED a run of copies of one mesh is one instanced draw: each copy's
// transform relative to the run's first comes per instance (binding 2) and the push constant is
// the light's clip matrix times the first copy's transform. Without it (a caster drawn alone) the
// push constant is the light's clip matrix times the caster's transform, and nothing more is read.
#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

layout(location = PENUMBRA_LOCATION_POSITION) in vec3 osPosition;
#ifdef PENUMBRA_INSTANCED
layout(location = PENUMBRA_LOCATION_INSTANCE) in mat4 runFromObject;
#endif

layout(push_constant) uniform Draw {
    mat4 lightClipFromObject;  // instanced: from the run's first copy
    vec4 material;  // unused here (depth_masked reads it)
} draw;

void main() {
#ifdef PENUMBRA_INSTANCED
    gl_Position = draw.lightClipFromObject * (runFromObject * vec4(osPosition, 1.0));
#else
    gl_Position = draw.lightClipFromObject * vec4(osPosition, 1.0);
#endif
}
