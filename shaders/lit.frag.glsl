// The main pass: albedo x (ambient + light x attenuation x max(N.L, 0) x shadow), drawn once per
// light (the first with the ambient term, each added light blended on with ONE, ONE).
// N.L gives the attached shadows; with PENUMBRA_SHADOW_2D, PENUMBRA_SHADOW_CUBE or
// PENUMBRA_SHADOW_VIRTUAL, visibility from the shadow map gives the cast ones, tinted toward the shadow colour by the strength. With
// PENUMBRA_AOV the pass also writes what it saw per pixel (contracts/aov.md): camera-relative P
// with coverage, and the geometric normal with the visibility V it used (the first light's).
#extension GL_GOOGLE_include_directive : require
#include "penumbra_common.glsl"

layout(push_constant) uniform Draw {
    vec4 baseColor;
    vec4 material;  // x: alpha cutoff, y: PENUMBRA_ALPHA_*, z: the base colour texture's set, w: 1 light-mapped (litFeatures decide)
    vec4 emission;  // rgb: emissive luminance (cd/m^2), w: the emissive texture's set
} draw;

layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_BASE_COLOR) uniform sampler2D baseColorMap;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_LIGHT_MAP) uniform sampler2D lightMap;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_PLANAR_MASK) uniform sampler2D planarMask;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_EMISSIVE) uniform sampler2D emissiveMap;
#if defined(PENUMBRA_SHADOW_2D)
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_MAP) uniform sampler2DArrayShadow shadowMap;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_DEPTH) uniform sampler2DArray shadowDepth;
// The blurred moments (ShadowFilter::Moments); other filters' pipelines never read it.
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_MOMENTS) uniform sampler2DArray shadowMoments;
#elif defined(PENUMBRA_SHADOW_CUBE)
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_MAP) uniform samplerCubeShadow shadowMap;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_DEPTH) uniform samplerCube shadowDepth;
#elif defined(PENUMBRA_SHADOW_VIRTUAL)
// A sun's virtual shadow map (ShadowPass::planVirtual): the pool, its block and its page table.
#include "penumbra_virtual.glsl"
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_VIRTUAL_POOL) uniform sampler2D virtualPool;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_VIRTUAL_UBO, std140) uniform VirtualBlock { PenumbraVirtual data; } virtualBlock;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_VIRTUAL_TABLE, std430) readonly buffer VirtualTable { uint entries[]; } virtualTable;
#define PENUMBRA_VIRTUAL_DATA virtualBlock.data
#define PENUMBRA_VIRTUAL_TABLE virtualTable.entries
#include "penumbra_virtual.glsl"
#endif

layout(location = 0) in vec3 wsPosition;
layout(location = 1) in vec3 wsNormal;
layout(location = 2) in vec2 texCoord;
layout(location = 3) in vec2 lightMapCoord;
#if defined(PENUMBRA_SHADOW_2D)
layout(location = 4) in vec4 lsClip[4];        // lit.vert.glsl: per layer, without the normal offset,
layout(location = 8) in vec4 lsClipOffset[4];  // and the offset along the vertex normal
#endif
layout(location = 0) out vec4 outColor;
#ifdef PENUMBRA_AOV
layout(location = 1) out vec4 outPosition;  // xyz: camera-relative P, w: 1 (coverage)
layout(location = 2) out vec4 outNormalV;   // xyz: geometric N facing the camera, w: V
#endif

#ifndef PENUMBRA_AOV_EDGE_ON
#define PENUMBRA_AOV_EDGE_ON 0.002
#endif

// What this pipeline's draws use (PENUMBRA_FEATURE_*, set per draw by forward.cpp): a feature
// that is off is constant-folded away when the pipeline is made, so an untextured opaque draw
// pays nothing for textures, alpha, planar masks or light maps. Lavapipe runs both sides of
// every branch a pixel group disagrees on, and a uniform branch is not free either, so these
// are pipeline constants rather than tests (docs/shadow-maps.md, "Where the main pass's time
// goes").
layout(constant_id = PENUMBRA_SPEC_ID_FEATURES) const int litFeatures = 0;
const bool litTextured = (litFeatures & PENUMBRA_FEATURE_TEXTURED) != 0;
const bool litPlanar = (litFeatures & PENUMBRA_FEATURE_PLANAR) != 0;
const bool litLightMapped = (litFeatures & PENUMBRA_FEATURE_LIGHT_MAPPED) != 0;
const bool litOneLayer = (litFeatures & PENUMBRA_FEATURE_ONE_LAYER) != 0;
const bool litEmissive = (litFeatures & PENUMBRA_FEATURE_EMISSIVE) != 0;
const bool litEmissiveTextured = (litFeatures & PENUMBRA_FEATURE_EMISSIVE_TEXTURED) != 0;
const bool litCascadeDither = (litFeatures & PENUMBRA_FEATURE_CASCADE_DITHER) != 0;
const int litAlphaMode = (litFeatures >> PENUMBRA_FEATURE_ALPHA_SHIFT) & 3;

#if defined(PENUMBRA_SHADOW_2D)
// One layer's interpolated coordinates, by selects: an input array indexed per pixel would be
// copied to scratch memory.
#define litPick(a, i) ((i) == 0 ? a[0] : (i) == 1 ? a[1] : (i) == 2 ? a[2] : a[3])
#endif

void main() {
    // PENUMBRA_SKIPS: measurement only (penumbra_shadow.glsl); bits here: 1 the texture, 2 the
    // alpha modes, 4 the planar mask, 8 the light map, 16 the derivative normal.
    vec4 albedo = draw.baseColor;
    if (!PENUMBRA_SKIPS(1) && litTextured) albedo *= texture(baseColorMap, draw.material.z > 0.5 ? lightMapCoord : texCoord);
#if !PENUMBRA_SKIPS(2)
    if (litAlphaMode == PENUMBRA_ALPHA_MASK && albedo.a < draw.material.x) discard;
    if (litAlphaMode != PENUMBRA_ALPHA_BLEND) albedo.a = 1.0;
#endif

    vec3 n = normalize(wsNormal);
    if (!gl_FrontFacing) n = -n;  // double-sided surfaces light their back faces too
    vec3 l = penumbraToLight(wsPosition);
    float ndotl = max(dot(n, l), 0.0);
    // Geometric normal facing the camera (at the origin of camera-relative space).
#if PENUMBRA_SKIPS(16)
    vec3 ng = n;
#else
    vec3 ng = normalize(cross(dFdx(wsPosition), dFdy(wsPosition)));
    if (dot(ng, -wsPosition) < 0.0) ng = -ng;
#endif
    float visibility = 1.0;
#if defined(PENUMBRA_SHADOW_2D)
    // The vertices' light clip coordinates, the normal offset on the side the face shows; a
    // sun's cascade (and the next one where they blend) is picked per pixel by view depth.
    if (ndotl > 0.0 || dot(ng, l) > 0.0) {
        vec3 nOffset = dot(n, ng) > 0.0 ? n : ng;
        float side = gl_FrontFacing ? 1.0 : -1.0;
        if (litOneLayer) {
            visibility = penumbraLayer2DFromClip(shadowMap, shadowDepth, shadowMoments, lsClip[0] + side * lsClipOffset[0],
                                                 wsPosition, nOffset, 0, gl_FragCoord.xy);
        } else {
            float blend;
            int c = penumbraCascade(wsPosition, blend);
            if (litCascadeDither) {
                // In the band, the next cascade with probability `blend`: the blend's mean, one lookup.
                c = blend > penumbraNoise(gl_FragCoord.xy) ? min(c + 1, 3) : c;
                blend = 0.0;
            }
            visibility = penumbraLayer2DFromClip(shadowMap, shadowDepth, shadowMoments,
                                                 litPick(lsClip, c) + side * litPick(lsClipOffset, c), wsPosition, nOffset, c,
                                                 gl_FragCoord.xy);
            if (!litCascadeDither && blend > 0.0) {
                int d = min(c + 1, 3);
                visibility = mix(visibility,
                                 penumbraLayer2DFromClip(shadowMap, shadowDepth, shadowMoments,
                                                         litPick(lsClip, d) + side * litPick(lsClipOffset, d), wsPosition, nOffset, d,
                                                         gl_FragCoord.xy),
                                 blend);
            }
        }
    }
#elif defined(PENUMBRA_SHADOW_CUBE)
    if (ndotl > 0.0 || dot(ng, l) > 0.0)
        visibility = penumbraShadowCube(shadowMap, shadowDepth, wsPosition, dot(n, ng) > 0.0 ? n : ng, gl_FragCoord.xy);
#elif defined(PENUMBRA_SHADOW_VIRTUAL)
    // The page table finds each pixel's page (the strength is the block's: frame.shadow.params.x is 1).
    if (ndotl > 0.0 || dot(ng, l) > 0.0) visibility = penumbraVirtualShadow(virtualPool, wsPosition, dot(n, ng) > 0.0 ? n : ng);
#endif
    vec3 shade = mix(vec3(1.0), mix(frame.shadow.color.rgb, vec3(1.0), visibility), frame.shadow.params.x);
    vec3 direct = frame.lightColor.rgb * penumbraAttenuation(wsPosition) * ndotl * shade;
    // contracts/aov.md: V = 0 where the surface faces away from the light. Edge-on (|N.L| about
    // 0) the sign of N.L is float noise in the derivative normal, and the map's answer there is
    // noise too, so V is 0 up to PENUMBRA_AOV_EDGE_ON (0.002: a tenth of a degree past edge-on;
    // docs/shadow-maps.md, "The AOV at edge-on surfaces"). The shading is not changed: its N.L
    // is as small there.
    float aovVisibility = dot(ng, l) > PENUMBRA_AOV_EDGE_ON ? visibility : 0.0;
    // A listed AOV light (ForwardFrame::listAovLight): this ambient-only pass writes V = 0 and the
    // light list pass adds the light's V from its atlas tile.
    if (frame.passParams.w > 0.5) aovVisibility = 0.0;
    // Planar shadows: the mask pass marked, in this light's channel, where a flattened caster
    // covers this receiver; writing 1 twice is still 1, so overlaps never darken twice.
    if (!PENUMBRA_SKIPS(4) && litPlanar) {
        float covered = texelFetch(planarMask, ivec2(gl_FragCoord.xy), 0)[int(frame.passParams.x)];
        direct *= mix(vec3(1.0), frame.planarShade.rgb, covered);
        aovVisibility *= 1.0 - covered * frame.passParams.y;  // y: opacity
    }
    if (!PENUMBRA_SKIPS(8) && litLightMapped) {
        // Light-mapped (static): the baked irradiance of every static light, shadows included,
        // darkened only by dynamic casters' shadow map (static shadows are in the map already).
        vec4 baked = texture(lightMap, lightMapCoord);
        direct = baked.rgb * frame.lightMapParams.x * shade;
        aovVisibility = baked.a * visibility;
        int lightMapView = int(frame.lightMapParams.z);
        if (lightMapView == 1) albedo.rgb = vec3(1.0);                  // the light map alone
        if (lightMapView == 2) direct = vec3(1.0) - frame.ambient.rgb;  // the base colour alone
    }
    // The first light's pass adds the ambient term; each added light's pass only its own light.
    vec3 ambient = frame.passParams.z > 0.5 ? vec3(0.0) : frame.ambient.rgb;
    outColor = vec4(albedo.rgb * (ambient + direct), albedo.a);
    // Emission, in the first light's pass only: luminance L (cd/m^2) shows as pi L x exposure,
    // as a white Lambertian surface of that luminance would (it has illuminance pi L), so
    // emission and lit surfaces share one exposure (docs/exposure.md, "Emission").
    if (litEmissive && frame.passParams.z <= 0.5) {
        vec3 e = draw.emission.rgb;
        if (litEmissiveTextured) e *= texture(emissiveMap, draw.emission.w > 0.5 ? lightMapCoord : texCoord).rgb;
        outColor.rgb += 3.14159265 * frame.lightMapParams.x * e;
    }
#ifdef PENUMBRA_AOV
    outPosition = vec4(wsPosition, 1.0);
    outNormalV = vec4(ng, aovVisibility);
#endif
}
