#version 460
// A host shader that moves every slot of the GLSL contract: compiled by glsl.contract.reflection
// with -DPENUMBRA_SPEC_ID_FILTER=7, its own block at set 2 binding 5 and its maps at 6 and 7.
#extension GL_GOOGLE_include_directive : require
#include "penumbra_shadow_types.glsl"

layout(set = 2, binding = 5, std140) uniform Lights {
    vec4 toLight;
    PenumbraShadow sun;
} lights;
#define PENUMBRA_SHADOW_DATA lights.sun
#include "penumbra_shadow.glsl"
#include "penumbra_lights.glsl"
layout(set = 2, binding = 6) uniform sampler2DArrayShadow sunMap;
layout(set = 2, binding = 7) uniform sampler2DArray sunDepth;

layout(location = 0) in vec3 wsPosition;
layout(location = 1) in vec3 wsNormal;
layout(location = 0) out vec4 color;

void main() {
    const vec3 n = normalize(wsNormal);
    const float att = penumbraLightAttenuation(PENUMBRA_LIGHT_DIRECTIONAL, -lights.toLight.xyz, vec3(0.0), 0.0, 0.0, 1.0,
                                               wsPosition);
    color = vec4(vec3(att * penumbraShadow2D(sunMap, sunDepth, wsPosition, n, gl_FragCoord.xy)), 1.0);
}
