// The main pass's vertex shader (lit.vert; lit_shadow2d.vert with PENUMBRA_SHADOW_2D also gives
// the fragment shader each layer's light clip coordinates, docs/shadow-maps.md).
#extension GL_GOOGLE_include_directive : require
#include "penumbra_common.glsl"

layout(location = PENUMBRA_LOCATION_POSITION) in vec3 osPosition;
layout(location = PENUMBRA_LOCATION_NORMAL) in vec3 osNormal;
layout(location = PENUMBRA_LOCATION_UV0) in vec2 uv0;
layout(location = PENUMBRA_LOCATION_UV1) in vec2 uv1;

// Camera-relative, per instance (an instanced draw of copies of one mesh and material); the
// draw's material is the fragment shader's push constant block.
layout(location = PENUMBRA_LOCATION_INSTANCE) in mat4 worldFromObject;

// The same depth in every light's pass: added lights are drawn with an equal-depth test. The
// position math is `precise` (no fused or reordered operations, SPIR-V NoContraction), so every
// pipeline built from this shader computes the same bits. Not `invariant gl_Position`: glslang
// puts Invariant on a gl_PerVertex member, which Mesa reports as an invalid decoration.

layout(location = 0) out vec3 wsPosition;
layout(location = 1) out vec3 wsNormal;
layout(location = 2) out vec2 texCoord;       // uv0
layout(location = 3) out vec2 lightMapCoord;
#ifdef PENUMBRA_SHADOW_2D
// Per layer of the 2D map (a spot's one, a sun's cascades: at most 4, ShadowSettings::cascades):
// its light clip coordinates and those of the normal offset along the vertex normal. Both are
// affine in the position, so interpolating them is exact where a per-pixel matrix product was
// the cost (penumbraLightClip); only the offset's length, which grows with the distance to a spot
// light, and the normal are interpolated rather than recomputed per pixel. The fragment shader
// picks the cascade (docs/shadow-maps.md, "Where the main pass's time goes"). Layers the map
// lacks are 0 and never read.
layout(location = 4) out vec4 lsClip[4];
layout(location = 8) out vec4 lsClipOffset[4];
#endif

void main() {
    precise vec4 ws = worldFromObject * vec4(osPosition, 1.0);
    wsPosition = ws.xyz;
    // Normals go through the inverse transpose, so non-uniform and negative scales stay right.
    wsNormal = transpose(inverse(mat3(worldFromObject))) * osNormal;
    texCoord = uv0;  // the fragment shader picks each texture's set (uv1: lightMapCoord)
    lightMapCoord = uv1;
    precise vec4 csPosition = frame.clipFromWorld * ws;
    gl_Position = csPosition;
#ifdef PENUMBRA_SHADOW_2D
    vec3 n = normalize(wsNormal);
    int layers = int(frame.shadow.layout_.x);
    for (int layer = 0; layer < 4; ++layer) {
        lsClip[layer] = layer < layers ? penumbraLightClip(layer, ws.xyz, vec3(0.0)) : vec4(0.0);
        lsClipOffset[layer] = layer < layers ? penumbraLightClipOffset(layer, ws.xyz, n) : vec4(0.0);
    }
#endif
}
