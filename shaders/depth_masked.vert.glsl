// Light pass for alpha-masked casters (depth_masked.vert, depth_masked_instanced.vert): positions
// and the texture coordinate the mask samples (binding 1, any stride); PENUMBRA_INSTANCED as in
// depth.vert.glsl.
#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

layout(location = PENUMBRA_LOCATION_POSITION) in vec3 osPosition;
layout(location = PENUMBRA_LOCATION_UV0) in vec2 uv;
#ifdef PENUMBRA_INSTANCED
layout(location = PENUMBRA_LOCATION_INSTANCE) in mat4 runFromObject;
#endif

layout(push_constant) uniform Draw {
    mat4 lightClipFromObject;  // instanced: from the run's first copy
    vec4 material;  // x: alpha cutoff, y: alpha factor, z: 1 textured
} draw;

layout(location = 0) out vec2 texCoord;

void main() {
    texCoord = uv;
#ifdef PENUMBRA_INSTANCED
    gl_Position = draw.lightClipFromObject * (runFromObject * vec4(osPosition, 1.0));
#else
    gl_Position = draw.lightClipFromObject * vec4(osPosition, 1.0);
#endif
}
