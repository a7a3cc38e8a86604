#version 460
// A host shader that moves every slot of the GLSL contract: compiled by glsl.contract.reflection
// with -DPENUMBRA_SPEC_ID_FILTER=7, its own block at set 2 binding 5 and its maps at 6 and 7.
#extension GL_GOOGLE_include_directive : require
#include "penumbra_shadow_types.glsl"

layout(set = 2, binding = 5, std140) uniform Lights {
    vec4 toLight;
    PenumbraShadow sun;
} lights;
#define PENUMBRA_SHADOW_DATA lights.sun
#include "penumbra_shadow.glsl"
#include "penumbra_lights.glsl"
layout(set = 2, binding = 6) uniform sampler2DArrayShadow sunMap;
layout(set = 2, binding = 7) uniform sampler2DArray sunDepth;
// The shadow atlas with the host's own tile table (penumbra_atlas.glsl).
layout(set = 2, binding = 8, std430) readonly buffer Tiles {
    PenumbraAtlasTile tile[];
} tiles;
#define PENUMBRA_ATLAS_TILES tiles.tile
#include "penumbra_atlas.glsl"
layout(set = 2, binding = 9) uniform sampler2DArrayShadow atlas;

layout(location = 0) in vec3 wsPosition;
layout(location = 1) in vec3 wsNormal;
layout(location = 0) out vec4 color;

void main() {
    const vec3 n = normalize(wsNormal);
    const float att = penumbraLightAttenuation(PENUMBRA_LIGHT_DIRECTIONAL, -lights.toLight.xyz, vec3(0.0), 0.0, 0.0, 1.0,
                                               wsPosition);
    const vec3 v = wsPosition - lights.toLight.xyz;
    const float lamps = penumbraAtlasSpot(atlas, 0, wsPosition, n * 0.01) *
                        penumbraAtlasCube(atlas, tiles.tile[1 + penumbraCubeFace(v)].rect, v, 0.05, 10.0, 512.0) *
                        penumbraAtlasPoint(atlas, 7, wsPosition, lights.toLight.xyz, n * 0.01, 512.0);
    color = vec4(vec3(att * penumbraShadow2D(sunMap, sunDepth, wsPosition, n, gl_FragCoord.xy) * lamps), 1.0);
}
