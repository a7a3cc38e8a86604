#version 460
#extension GL_GOOGLE_include_directive : require
#include "penumbra_common.glsl"

layout(location = PENUMBRA_LOCATION_POSITION) in vec3 osPosition;
layout(location = PENUMBRA_LOCATION_NORMAL) in vec3 osNormal;

layout(push_constant) uniform Draw {
    mat4 worldFromObject;
    vec4 baseColor;
} draw;

layout(location = 0) out vec3 wsPosition;
layout(location = 1) out vec3 wsNormal;

void main() {
    vec4 ws = draw.worldFromObject * vec4(osPosition, 1.0);
    wsPosition = ws.xyz;
    // Normals go through the inverse transpose, so non-uniform and negative scales stay right.
    wsNormal = transpose(inverse(mat3(draw.worldFromObject))) * osNormal;
    gl_Position = frame.clipFromWorld * ws;
}
