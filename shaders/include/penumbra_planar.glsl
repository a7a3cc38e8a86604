// The planar mask pass's uniforms (C++ mirror: PlanarUniforms in engine/src/forward_planar.cpp).
#ifndef PENUMBRA_PLANAR_GLSL
#define PENUMBRA_PLANAR_GLSL
#extension GL_GOOGLE_include_directive : require
#include "penumbra_common.glsl"

layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_PLANAR_UBO, std140) uniform PlanarUniforms {
    mat4 shadowFromWorld;  // the flattening matrix, camera-relative
    vec4 clipBeyondLight;  // >= 0 keeps (nothing at or beyond the light)
    vec4 clipLightSide;    // >= 0 keeps (the light's side of the receiver)
    vec4 plane;            // xyz: unit normal toward the lit side, w: d (camera-relative)
    vec4 axisU;            // xyz: in-plane axis; w: origin offset along it
    vec4 axisV;
    vec4 edges[8];         // the receiver's convex outline: inside when dot(xy, uv) <= z for all
    vec4 counts;           // x: edges, y: the lift's factor on clip-space z (1: none)
} planar;

#endif
