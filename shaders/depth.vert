#version 460
// The light pass's vertex shader for a caster drawn alone (depth.vert.glsl).
#extension GL_GOOGLE_include_directive : require
#include "depth.vert.glsl"
