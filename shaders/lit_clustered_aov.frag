#version 460
#define PENUMBRA_AOV 1
#extension GL_GOOGLE_include_directive : require
#include "lit_clustered.frag.glsl"
