#version 460
#define PENUMBRA_SHADOW_2D 1
#extension GL_GOOGLE_include_directive : require
#include "lit.vert.glsl"
