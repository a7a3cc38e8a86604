#version 460
// A host's own fragment shader using Penumbra's shadow lookup from the installed GLSL, with its
// own uniform block layout (docs/embedding.md).
#extension GL_GOOGLE_include_directive : require
#include "penumbra_shadow_types.glsl"

layout(set = 0, binding = 0, std140) uniform Host {
    vec4 toLight;
    PenumbraShadow shadow;
} host;
#define PENUMBRA_SHADOW_DATA host.shadow
#include "penumbra_shadow.glsl"
layout(set = 0, binding = 1) uniform sampler2DArrayShadow shadowMap;
layout(set = 0, binding = 2) uniform sampler2DArray shadowDepth;

layout(location = 0) in vec3 wsPosition;
layout(location = 1) in vec3 wsNormal;
layout(location = 0) out vec4 color;

void main() {
    const vec3 n = normalize(wsNormal);
    const float v = penumbraShadow2D(shadowMap, shadowDepth, wsPosition, n, gl_FragCoord.xy);
    color = vec4(vec3(max(dot(n, host.toLight.xyz), 0.0) * v), 1.0);
}
