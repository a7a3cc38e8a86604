#version 460
#define PENUMBRA_SHADOW_VIRTUAL 1
#extension GL_GOOGLE_include_directive : require
#include "lit.frag.glsl"
