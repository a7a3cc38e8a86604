#version 460
#extension GL_GOOGLE_include_directive : require
#include "penumbra_shadow_types.glsl"

layout(set = 0, binding = 0, std140) uniform Host {
    mat4 clipFromWorld;
    vec4 cameraPosition;
    vec4 toLight;
    PenumbraShadow shadow;
} host;
#define PENUMBRA_SHADOW_DATA host.shadow
#include "penumbra_shadow.glsl"
// The map Penumbra's light pass rendered, bound twice: compare and plain nearest.
layout(set = 0, binding = 1) uniform sampler2DArrayShadow shadowMap;
layout(set = 0, binding = 2) uniform sampler2DArray shadowDepth;

layout(push_constant) uniform Draw { mat4 worldFromObject; vec4 color; } draw;

layout(location = 0) in vec3 wsPosition;
layout(location = 1) in vec3 wsNormal;
layout(location = 0) out vec4 outColor;

void main() {
    vec3 n = normalize(wsNormal);
    float ndotl = max(dot(n, host.toLight.xyz), 0.0);
    float v = ndotl > 0.0 ? penumbraShadow2D(shadowMap, shadowDepth, wsPosition, n, gl_FragCoord.xy) : 0.0;
    outColor = vec4(draw.color.rgb * (0.15 + 0.85 * ndotl * v), 1.0);
}
