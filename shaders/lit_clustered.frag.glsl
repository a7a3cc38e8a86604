// The light list pass: one draw per object adds every listed light (the frame's added spot and
// point lights) over the first light's pass, blended with ONE, ONE on the same depth. Each screen
// tile holds a bit per listed light whose range may reach it (built on the CPU, forward_lights.cpp);
// a subgroup takes the union of its pixels' bits, so every light's data is read once per subgroup
// with a uniform index (a per-pixel index makes software rasterisers gather each load lane by
// lane, docs/shadow-maps.md "Many lights"), and per light: KHR_lights_punctual attenuation, N.L
// and the light's shadow from its atlas tiles.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "penumbra_common.glsl"

layout(push_constant) uniform Draw {
    vec4 baseColor;
    vec4 material;  // x: alpha cutoff, z: the base colour texture's set, w: this draw's index (its lights' words)
} draw;

layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_BASE_COLOR) uniform sampler2D baseColorMap;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_ATLAS) uniform sampler2DArrayShadow shadowAtlas;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_ATLAS_TILES, std430) readonly buffer AtlasTiles {
    PenumbraAtlasTile tile[];
} atlasTiles;
#define PENUMBRA_ATLAS_TILES atlasTiles.tile
#include "penumbra_atlas.glsl"

// One listed light (forward.cpp, ListedLight).
struct ListedLight {
    vec4 positionType;    // xyz camera-relative position, w PENUMBRA_LIGHT_*
    vec4 directionRange;  // xyz unit direction light travels, w range (0: infinite)
    vec4 colorCosOuter;   // rgb colour x intensity x exposure, w cos(outer cone)
    vec4 shadow;          // x cos(inner cone), y strength (0: no shadow), z normal offset (world at 1 m), w tile side
    vec4 shadowColor;     // rgb the shadow's colour, w first tile (-1: none)
    vec4 cube;            // points: x near, y far of the cube faces
};
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_LIGHT_LIST, std430) readonly buffer LightList {
    ListedLight light[];
} lightList;
// The lights come in four classes, each its own loop with only its own code (software
// rasterisers run every branch's code, taken or not): shadowed spots, unshadowed spots, shadowed
// points, unshadowed points. grid: x tiles across, y tile size in pixels, z 32-bit words a class
// takes per tile; first: each class's first light in `light`. Then per tile (row-major) the four
// classes' words, bit i of word w set when light first[c] + 32 w + i may reach the tile; then
// from draws.x, per draw (Draw.material.w) the same words for the lights that reach its bounds;
// draws.y is the AOV light's index in `light` plus one (0: the AOV light is not listed).
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_LIGHT_TILES, std430) readonly buffer LightTiles {
    uvec4 grid;
    uvec4 first;
    uvec4 draws;
    uint data[];
} lightTiles;

layout(location = 0) in vec3 wsPosition;
layout(location = 1) in vec3 wsNormal;
layout(location = 2) in vec2 texCoord;
layout(location = 3) in vec2 lightMapCoord;
layout(location = 0) out vec4 outColor;
#ifdef PENUMBRA_AOV
layout(location = 1) out vec4 outPosition;  // masked off: the AOVs are the first light's
layout(location = 2) out vec4 outNormalV;   // alpha only, added (ForwardFrame::listAovLight: the listed AOV light's V)
#endif
#ifndef PENUMBRA_AOV_EDGE_ON
#define PENUMBRA_AOV_EDGE_ON 0.002  // as lit.frag.glsl: V = 0 where N.L is at most this
#endif

layout(constant_id = PENUMBRA_SPEC_ID_FEATURES) const int litFeatures = 0;
const bool litTextured = (litFeatures & PENUMBRA_FEATURE_TEXTURED) != 0;
const int litAlphaMode = (litFeatures >> PENUMBRA_FEATURE_ALPHA_SHIFT) & 3;

// One listed light's direct term at this pixel, KHR_lights_punctual, with its shadow when
// `shadowed` (a constant at every call: each class compiles only its own code).
vec3 listedLight(uint li, bool point, bool shadowed, vec3 n, vec3 ng, vec3 nOffset, inout float aovV) {
    vec4 pt = lightList.light[li].positionType;
    vec4 dr = lightList.light[li].directionRange;
    vec4 cc = lightList.light[li].colorCosOuter;
    vec4 sh = lightList.light[li].shadow;
    vec3 d = pt.xyz - wsPosition;
    float dist2 = max(dot(d, d), 1e-8);
    float att = 1.0 / dist2;
    if (dr.w > 0.0) att *= clamp(1.0 - dist2 * dist2 / (dr.w * dr.w * dr.w * dr.w), 0.0, 1.0);
    vec3 l = d * inversesqrt(dist2);
    if (!point) {
        float t = clamp((dot(dr.xyz, -l) - cc.w) / max(sh.x - cc.w, 1e-4), 0.0, 1.0);
        att *= t * t;
    }
    float ndotl = max(dot(n, l), 0.0);
    vec3 shade = vec3(1.0);
    if (shadowed) {
        vec4 sc = lightList.light[li].shadowColor;
        float visibility;
        if (point) {
            // The six faces' rectangles read with the light's (uniform) index, then the one this
            // pixel's direction selects: no per-pixel index into the table.
            vec3 v = -d;
            float m = max(abs(v.x), max(abs(v.y), abs(v.z)));
            v += nOffset * (sh.z * m);
            int f = penumbraCubeFace(v), t0 = int(sc.w);
            vec4 rect = f == 0 ? PENUMBRA_ATLAS_TILES[t0].rect : f == 1 ? PENUMBRA_ATLAS_TILES[t0 + 1].rect
                      : f == 2 ? PENUMBRA_ATLAS_TILES[t0 + 2].rect : f == 3 ? PENUMBRA_ATLAS_TILES[t0 + 3].rect
                      : f == 4 ? PENUMBRA_ATLAS_TILES[t0 + 4].rect : PENUMBRA_ATLAS_TILES[t0 + 5].rect;
            vec4 cube = lightList.light[li].cube;
            visibility = penumbraAtlasCube(shadowAtlas, rect, v, cube.x, cube.y, sh.w);
        } else {
            visibility = penumbraAtlasSpot(shadowAtlas, int(sc.w), wsPosition, nOffset * (sh.z * sqrt(dist2)));
        }
        shade = mix(vec3(1.0), mix(sc.rgb, vec3(1.0), visibility), sh.y);
#ifdef PENUMBRA_AOV
        if (li + 1u == lightTiles.draws.y) aovV = dot(ng, l) > PENUMBRA_AOV_EDGE_ON ? visibility : 0.0;
#endif
    }
#ifdef PENUMBRA_AOV
    if (!shadowed && li + 1u == lightTiles.draws.y) aovV = dot(ng, l) > PENUMBRA_AOV_EDGE_ON ? 1.0 : 0.0;
#endif
    return cc.rgb * (att * ndotl) * shade;
}

// Every light of class `c` whose bit some pixel of this subgroup's tiles has and that reaches
// this draw's bounds: the union is uniform across the subgroup, so each light's data is read with
// a uniform index.
vec3 listedClass(uint c, bool point, bool shadowed, uint base, vec3 n, vec3 ng, vec3 nOffset, inout float aovV) {
    vec3 sum = vec3(0.0);
    uint words = lightTiles.grid.z;
    uint drawBase = lightTiles.draws.x + uint(draw.material.w) * 4u * words;
    for (uint w = 0u; w < words; ++w) {
        // The subgroup's tiles' lights that also reach this draw (both uniform).
        uint bits = subgroupOr(lightTiles.data[base + c * words + w]) & lightTiles.data[drawBase + c * words + w];
        while (bits != 0u) {
            uint li = lightTiles.first[c] + w * 32u + uint(findLSB(bits));
            bits &= bits - 1u;
            sum += listedLight(li, point, shadowed, n, ng, nOffset, aovV);
        }
    }
    return sum;
}

void main() {
    vec4 albedo = draw.baseColor;
    if (litTextured) albedo *= texture(baseColorMap, draw.material.z > 0.5 ? lightMapCoord : texCoord);
    if (litAlphaMode == PENUMBRA_ALPHA_MASK && albedo.a < draw.material.x) discard;
    if (litAlphaMode != PENUMBRA_ALPHA_BLEND) albedo.a = 1.0;
    vec3 n = normalize(wsNormal);
    if (!gl_FrontFacing) n = -n;
    vec3 ng = normalize(cross(dFdx(wsPosition), dFdy(wsPosition)));
    if (dot(ng, -wsPosition) < 0.0) ng = -ng;
    vec3 nOffset = dot(n, ng) > 0.0 ? n : ng;  // the normal offset on the side the face shows

    uvec2 t = uvec2(gl_FragCoord.xy) / lightTiles.grid.y;
    uint base = (t.y * lightTiles.grid.x + t.x) * 4u * lightTiles.grid.z;
    float aovV = 0.0;
    vec3 direct = listedClass(0u, false, true, base, n, ng, nOffset, aovV) + listedClass(1u, false, false, base, n, ng, nOffset, aovV) +
                  listedClass(2u, true, true, base, n, ng, nOffset, aovV) + listedClass(3u, true, false, base, n, ng, nOffset, aovV);
    outColor = vec4(albedo.rgb * direct, albedo.a);
#ifdef PENUMBRA_AOV
    outPosition = vec4(0.0);
    outNormalV = vec4(0.0, 0.0, 0.0, aovV);
#endif
}
