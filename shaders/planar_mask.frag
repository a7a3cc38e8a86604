#version 460
// Planar shadow masks: 1 in this light's channel (the pipeline's colour write mask) wherever a
// flattened caster lands inside the receiver's outline. The value is a constant, so overlapping
// projected triangles leave the same mask: no stencil needed.
#extension GL_GOOGLE_include_directive : require
#include "penumbra_planar.glsl"

layout(location = 0) in vec4 hsShadow;
layout(location = 0) out vec4 outMask;

void main() {
    vec3 wsShadow = hsShadow.xyz / hsShadow.w;
    vec2 uv = vec2(dot(wsShadow, planar.axisU.xyz) - planar.axisU.w, dot(wsShadow, planar.axisV.xyz) - planar.axisV.w);
    for (int i = 0; i < int(planar.counts.x); ++i)
        if (dot(planar.edges[i].xy, uv) > planar.edges[i].z) discard;
    outMask = vec4(1.0);
}
