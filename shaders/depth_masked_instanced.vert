#version 460
// The alpha-masked light pass's vertex shader for a run of copies (depth_masked.vert.glsl).
#define PENUMBRA_INSTANCED 1
#extension GL_GOOGLE_include_directive : require
#include "depth_masked.vert.glsl"
