// penumbra_atlas.glsl: shadow lookups into the shadow atlas (ShadowPass with
// ShadowLightRequest::atlas), for Penumbra's light list pass and for a host's. Installed with the
// headers (include/penumbra/glsl/). Positions are camera-relative world space.
//
// Use: declare the tile table as a std430 buffer of PenumbraAtlasTile (penumbra_shadow_types.glsl) (filled from
// ShadowPass::atlasTileUniforms(), six entries a light: its layers, or cube faces +X -X +Y -Y +Z
// -Z), #define PENUMBRA_ATLAS_TILES to that array (e.g. `atlasTiles.tile`), include this file,
// bind the atlas's view with a comparison sampler (linear: 2x2 PCF; nearest: hard), and call
// penumbraAtlasSpot() or penumbraAtlasPoint() with the light's first tile. Both return
// visibility 0..1 toward the light. Each lookup stays inside its tile: the 2x2 footprint is
// clamped half a texel in from the tile's edges, so neighbouring tiles never bleed in.
#ifndef PENUMBRA_ATLAS_GLSL
#define PENUMBRA_ATLAS_GLSL

#include "penumbra_shadow_types.glsl"  // PenumbraAtlasTile

#ifndef PENUMBRA_ATLAS_TILES
#error "define PENUMBRA_ATLAS_TILES to the PenumbraAtlasTile array before including penumbra_atlas.glsl"
#endif

// The compare of depth `z` at `uv` (0..1 across the tile) in the tile at `rect`: the 2x2
// footprint clamped half a texel inside the tile.
float penumbraAtlasCompare(sampler2DArrayShadow atlas, vec4 rect, vec2 uv, float z) {
    vec2 texel = 1.0 / vec2(textureSize(atlas, 0).xy);
    vec2 a = clamp(rect.xy + uv * rect.zw, rect.xy + 0.5 * texel, rect.xy + rect.zw - 0.5 * texel);
    return texture(atlas, vec4(a, 0.0, max(z, 0.0)));
}

// Light clip coordinates `cs` as a tile's uv (0..1 across it) and depth: false outside the
// tile's frustum (behind the light, beside the tile or beyond its far plane).
bool penumbraClipToTile(vec4 cs, out vec2 uv, out float z) {
    vec3 ndc = cs.xyz / cs.w;
    uv = ndc.xy * 0.5 + 0.5;
    z = ndc.z;
    return cs.w > 0.0 && all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0))) && z <= 1.0;
}

// The light clip coordinates `cs` looked up in tile `tile`: 1 outside the tile's frustum.
float penumbraAtlasLookup(sampler2DArrayShadow atlas, int tile, vec4 cs) {
    vec4 rect = PENUMBRA_ATLAS_TILES[tile].rect;
    vec2 uv;
    float z;
    if (rect.z <= 0.0 || !penumbraClipToTile(cs, uv, z)) return 1.0;
    return penumbraAtlasCompare(atlas, rect, uv, z);
}

// A spot light's shadow at wsPos. `offset`: the receiver's normal offset, a world vector (the
// unit normal x ShadowSettings::normalOffsetTexels x the texel's world size there,
// ShadowUniforms::texelWorld[0] x the distance to the light).
float penumbraAtlasSpot(sampler2DArrayShadow atlas, int firstTile, vec3 wsPos, vec3 offset) {
    return penumbraAtlasLookup(atlas, firstTile, PENUMBRA_ATLAS_TILES[firstTile].clipFromWorld * vec4(wsPos + offset, 1.0));
}

// The cube face (Vulkan order +X -X +Y -Y +Z -Z) a light-to-point vector falls in.
int penumbraCubeFace(vec3 v) {
    vec3 a = abs(v);
    if (a.x >= a.y && a.x >= a.z) return v.x >= 0.0 ? 0 : 1;
    if (a.y >= a.z) return v.y >= 0.0 ? 2 : 3;
    return v.z >= 0.0 ? 4 : 5;
}

// A light-to-point vector `v`'s coordinates in the cube face it selects, with no matrix:
// Vulkan's cube-face selection (sc, tc, ma) gives the face's uv, as a cube sampler would read the
// face ShadowPass drew, and `z` is the depth the face projection stores at m = |ma| moved half a
// texel nearer (penumbraCubeCompareDepth), f (m - n) / ((f - n) m), from the light's near and
// far planes. `resolution`: the face tile's side.
void penumbraCubeFaceCoordinates(vec3 v, float nearPlane, float farPlane, float resolution, out vec2 uv, out float z) {
    vec3 a = abs(v);
    float sc, tc, ma;
    if (a.x >= a.y && a.x >= a.z) {
        ma = a.x;
        sc = v.x >= 0.0 ? -v.z : v.z;
        tc = -v.y;
    } else if (a.y >= a.z) {
        ma = a.y;
        sc = v.x;
        tc = v.y >= 0.0 ? v.z : -v.z;
    } else {
        ma = a.z;
        sc = v.z >= 0.0 ? v.x : -v.x;
        tc = -v.y;
    }
    uv = 0.5 * vec2(sc, tc) / ma + 0.5;
    float m = ma * (1.0 - 1.0 / resolution);
    z = farPlane * (m - nearPlane) / ((farPlane - nearPlane) * m);
}

// The atlas lookup of a light-to-point vector `v` in the cube face it selects, from that face's
// tile rectangle `rect` (PenumbraAtlasTile.rect of tile first + penumbraCubeFace(v)) and the
// light's near and far planes (penumbraCubeFaceCoordinates). `resolution`: the tile's side.
float penumbraAtlasCube(sampler2DArrayShadow atlas, vec4 rect, vec3 v, float nearPlane, float farPlane, float resolution) {
    if (rect.z <= 0.0) return 1.0;
    vec2 uv;
    float z;
    penumbraCubeFaceCoordinates(v, nearPlane, farPlane, resolution, uv, z);
    if (z > 1.0) return 1.0;
    return penumbraAtlasCompare(atlas, rect, uv, z);
}

// A point light's shadow at wsPos, from the tile of the face its direction selects. `offset` as
// for a spot (a face texel is 2 m / resolution at m along the face axis); `resolution`: the
// tiles' side in texels. The compare depth is moved half a texel nearer along the light ray,
// as penumbraCubeCompareDepth does for a cube map (penumbra_shadow.glsl says why).
float penumbraAtlasPoint(sampler2DArrayShadow atlas, int firstTile, vec3 wsPos, vec3 lightPos, vec3 offset, float resolution) {
    vec3 v = wsPos + offset - lightPos;
    int tile = firstTile + penumbraCubeFace(v);
    vec3 p = lightPos + v * (1.0 - 1.0 / resolution);
    return penumbraAtlasLookup(atlas, tile, PENUMBRA_ATLAS_TILES[tile].clipFromWorld * vec4(p, 1.0));
}

#endif
