#version 460
// The alpha-masked light pass's vertex shader for a caster drawn alone (depth_masked.vert.glsl).
#extension GL_GOOGLE_include_directive : require
#include "depth_masked.vert.glsl"
