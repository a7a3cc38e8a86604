#version 460
// The light pass's vertex shader for a run of copies: one instanced draw (depth.vert.glsl).
#define PENUMBRA_INSTANCED 1
#extension GL_GOOGLE_include_directive : require
#include "depth.vert.glsl"
