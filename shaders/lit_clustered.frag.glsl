// The light list pass: one draw per object adds every listed light (the frame's added spot and
// point lights) over the first light's pass, blended with ONE, ONE on the same depth. Each screen
// tile holds a bit per listed light whose range may reach it (built on the CPU, forward_lights.cpp);
// a subgroup takes the union of its pixels' bits, keeps the lights that add light to one of its
// pixels at least, and shades those with a uniform index (docs/shadow-maps.md "Many lights"): per
// light KHR_lights_punctual attenuation, N.L and the light's shadow from its atlas tiles.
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
// grid: x tiles across, y tile size in pixels, z 32-bit words per tile, w lights; then per tile
// (row-major) its words, bit i of word w set when light 32 w + i may reach the tile; then from
// draws.x, per draw (Draw.material.w) the same words for the lights that reach its bounds;
// draws.y is the AOV light's index in `light` plus one (0: the AOV light is not listed).
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_LIGHT_TILES, std430) readonly buffer LightTiles {
    uvec4 grid;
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

// One listed light's direct term at this pixel, KHR_lights_punctual, with its shadow. Spots and
// points, shadowed or not, take the same code (software rasterisers run every branch's code,
// taken or not, and a loop's body at least once even when it has nothing to do, so one loop
// with one shadow lookup costs less than a loop per kind of light): a point light's cone is the
// whole sphere, and its shadow coordinates are selected over the spot's before the one lookup.
vec3 listedLight(uint li, vec3 n, vec3 ng, vec3 nOffset, inout float aovV) {
    vec4 pt = lightList.light[li].positionType;
    vec4 dr = lightList.light[li].directionRange;
    vec4 cc = lightList.light[li].colorCosOuter;
    vec4 sh = lightList.light[li].shadow;
    vec4 sc = lightList.light[li].shadowColor;
    vec4 cube = lightList.light[li].cube;
    bool point = pt.w == float(PENUMBRA_LIGHT_POINT);
    vec3 d = pt.xyz - wsPosition;
    float dist2 = max(dot(d, d), 1e-8);
    float att = 1.0 / dist2;
    if (dr.w > 0.0) att *= clamp(1.0 - dist2 * dist2 / (dr.w * dr.w * dr.w * dr.w), 0.0, 1.0);
    vec3 l = d * inversesqrt(dist2);
    float cone = clamp((dot(dr.xyz, -l) - cc.w) / max(sh.x - cc.w, 1e-4), 0.0, 1.0);
    att *= point ? 1.0 : cone * cone;
    float ndotl = max(dot(n, l), 0.0);

    // The shadow: a spot's tile through its clip matrix, a point light's through the face its
    // direction selects (penumbra_atlas.glsl; the six rectangles read with the light's uniform
    // index, clamped to the table for a spot, whose one tile may be the last).
    int t0 = max(int(sc.w), 0), last = atlasTiles.tile.length() - 1;
    vec4 spotClip = PENUMBRA_ATLAS_TILES[t0].clipFromWorld * vec4(wsPosition + nOffset * (sh.z * sqrt(dist2)), 1.0);
    vec3 v = -d;
    float m = max(abs(v.x), max(abs(v.y), abs(v.z)));
    v += nOffset * (sh.z * m);
    int f = penumbraCubeFace(v);
    vec4 spotRect = PENUMBRA_ATLAS_TILES[t0].rect;
    vec4 rect = f == 0 ? spotRect : f == 1 ? PENUMBRA_ATLAS_TILES[min(t0 + 1, last)].rect
              : f == 2 ? PENUMBRA_ATLAS_TILES[min(t0 + 2, last)].rect : f == 3 ? PENUMBRA_ATLAS_TILES[min(t0 + 3, last)].rect
              : f == 4 ? PENUMBRA_ATLAS_TILES[min(t0 + 4, last)].rect : PENUMBRA_ATLAS_TILES[min(t0 + 5, last)].rect;
    vec2 uv;
    float z;
    bool inside;
    if (point) {
        penumbraCubeFaceCoordinates(v, cube.x, cube.y, sh.w, uv, z);
        inside = z <= 1.0;
    } else {
        rect = spotRect;
        inside = penumbraClipToTile(spotClip, uv, z);
    }
    float visibility = penumbraAtlasCompare(shadowAtlas, rect, uv, z);
    bool shadowed = sc.w >= 0.0;
    visibility = shadowed && inside && rect.z > 0.0 ? visibility : 1.0;
    vec3 shade = mix(vec3(1.0), mix(sc.rgb, vec3(1.0), visibility), sh.y);
#ifdef PENUMBRA_AOV
    if (li + 1u == lightTiles.draws.y) aovV = dot(ng, l) > PENUMBRA_AOV_EDGE_ON ? visibility : 0.0;
#endif
    return cc.rgb * (att * ndotl) * shade;
}

// Whether light `li` adds anything at this pixel: inside its range (the window is exactly 0 at
// and beyond it), in front of the surface (N.L > 0) and, for a spot, inside its outer cone. Cheap
// beside listedLight (no shadow lookup), so a subgroup tests every light its tiles list and shades
// only those some pixel of it needs (the tile test is the range sphere against the tile's side
// planes: it lists a light for pixels in front of and behind the sphere too).
bool listedReaches(uint li, vec3 n) {
#ifdef PENUMBRA_AOV
    if (li + 1u == lightTiles.draws.y) return true;  // the AOV light's V is written wherever its tiles list it
#endif
    vec4 pt = lightList.light[li].positionType;
    vec4 dr = lightList.light[li].directionRange;
    vec3 d = pt.xyz - wsPosition;
    float dist2 = max(dot(d, d), 1e-8);
    bool lit = dot(n, d) > 0.0 && (dr.w <= 0.0 || dist2 * dist2 < dr.w * dr.w * dr.w * dr.w);
    bool inCone = pt.w == float(PENUMBRA_LIGHT_POINT) || dot(dr.xyz, -d) > lightList.light[li].colorCosOuter.w * sqrt(dist2);
    return lit && inCone;
}

// Word `w` of this pixel's lights: the bits its subgroup's tiles list and this draw's bounds
// reach, kept where some pixel of the subgroup needs the light. Uniform across the subgroup.
uint listedWord(uint w, uint base, uint drawBase, vec3 n) {
    uint listed = subgroupOr(lightTiles.data[base + w]) & lightTiles.data[drawBase + w];
    uint kept = 0u;
    while (listed != 0u) {
        uint b = uint(findLSB(listed));
        listed &= listed - 1u;
        kept |= subgroupOr(listedReaches(w * 32u + b, n) ? 1u << b : 0u);
    }
    return kept;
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
    uint words = lightTiles.grid.z;
    uint base = (t.y * lightTiles.grid.x + t.x) * words;
    uint drawBase = lightTiles.draws.x + uint(draw.material.w) * words;
    float aovV = 0.0;
    // One loop over every light some pixel of the subgroup needs: word w's bits, the next
    // word's taken when they run out (each loop's body runs at least once, so the shading is in
    // one loop, and the advance to the next word, cheap, inside it).
    vec3 direct = vec3(0.0);
    uint w = 0u;
    uint bits = listedWord(0u, base, drawBase, n);
    while (bits == 0u && w + 1u < words) bits = listedWord(++w, base, drawBase, n);
    while (bits != 0u) {
        uint li = w * 32u + uint(findLSB(bits));
        bits &= bits - 1u;
        direct += listedLight(li, n, ng, nOffset, aovV);
        while (bits == 0u && w + 1u < words) bits = listedWord(++w, base, drawBase, n);
    }
    outColor = vec4(albedo.rgb * direct, albedo.a);
#ifdef PENUMBRA_AOV
    outPosition = vec4(0.0);
    outNormalV = vec4(0.0, 0.0, 0.0, aovV);
#endif
}
