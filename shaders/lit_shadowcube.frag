#version 460
#define PENUMBRA_SHADOW_CUBE 1
#extension GL_GOOGLE_include_directive : require
#include "lit.frag.glsl"
