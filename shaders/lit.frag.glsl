// The main pass: albedo x (ambient + light x attenuation x max(N.L, 0) x shadow), drawn once per
// light (the first with the ambient term, each added light blended on with ONE, ONE).
// N.L gives the attached shadows; with PENUMBRA_SHADOW_2D or PENUMBRA_SHADOW_CUBE, visibility from
// the shadow map gives the cast ones, tinted toward the shadow colour by the strength. With
// PENUMBRA_AOV the pass also writes what it saw per pixel (contracts/aov.md): camera-relative P
// with coverage, and the geometric normal with the visibility V it used (the first light's).
#extension GL_GOOGLE_include_directive : require
#include "penumbra_common.glsl"

layout(push_constant) uniform Draw {
    mat4 worldFromObject;
    vec4 baseColor;
    vec4 material;  // x: alpha cutoff, y: PENUMBRA_ALPHA_*, z: texture set (-1: none)
} draw;

layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_BASE_COLOR) uniform sampler2D baseColorMap;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_LIGHT_MAP) uniform sampler2D lightMap;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_PLANAR_MASK) uniform sampler2D planarMask;
#if defined(PENUMBRA_SHADOW_2D)
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_MAP) uniform sampler2DArrayShadow shadowMap;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_DEPTH) uniform sampler2DArray shadowDepth;
#elif defined(PENUMBRA_SHADOW_CUBE)
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_MAP) uniform samplerCubeShadow shadowMap;
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_DEPTH) uniform samplerCube shadowDepth;
#endif

layout(location = 0) in vec3 wsPosition;
layout(location = 1) in vec3 wsNormal;
layout(location = 2) in vec2 texCoord;
layout(location = 3) in vec2 lightMapCoord;
layout(location = 0) out vec4 outColor;
#ifdef PENUMBRA_AOV
layout(location = 1) out vec4 outPosition;  // xyz: camera-relative P, w: 1 (coverage)
layout(location = 2) out vec4 outNormalV;   // xyz: geometric N facing the camera, w: V
#endif

#ifndef PENUMBRA_AOV_EDGE_ON
#define PENUMBRA_AOV_EDGE_ON 0.002
#endif

void main() {
    vec4 albedo = draw.baseColor;
    if (draw.material.z > -0.5) albedo *= texture(baseColorMap, texCoord);
    int alphaMode = int(draw.material.y);
    if (alphaMode == PENUMBRA_ALPHA_MASK && albedo.a < draw.material.x) discard;
    if (alphaMode != PENUMBRA_ALPHA_BLEND) albedo.a = 1.0;

    vec3 n = normalize(wsNormal);
    if (!gl_FrontFacing) n = -n;  // double-sided surfaces light their back faces too
    vec3 l = penumbraToLight(wsPosition);
    float ndotl = max(dot(n, l), 0.0);
    // Geometric normal facing the camera (at the origin of camera-relative space).
    vec3 ng = normalize(cross(dFdx(wsPosition), dFdy(wsPosition)));
    if (dot(ng, -wsPosition) < 0.0) ng = -ng;
    float visibility = 1.0;
#if defined(PENUMBRA_SHADOW_2D)
    if (ndotl > 0.0 || dot(ng, l) > 0.0)
        visibility = penumbraShadow2D(shadowMap, shadowDepth, wsPosition, dot(n, ng) > 0.0 ? n : ng, gl_FragCoord.xy);
#elif defined(PENUMBRA_SHADOW_CUBE)
    if (ndotl > 0.0 || dot(ng, l) > 0.0)
        visibility = penumbraShadowCube(shadowMap, shadowDepth, wsPosition, dot(n, ng) > 0.0 ? n : ng, gl_FragCoord.xy);
#endif
    vec3 shade = mix(vec3(1.0), mix(frame.shadow.color.rgb, vec3(1.0), visibility), frame.shadow.params.x);
    vec3 direct = frame.lightColor.rgb * penumbraAttenuation(wsPosition) * ndotl * shade;
    // contracts/aov.md: V = 0 where the surface faces away from the light. Edge-on (|N.L| about
    // 0) the sign of N.L is float noise in the derivative normal, and the map's answer there is
    // noise too, so V is 0 up to PENUMBRA_AOV_EDGE_ON (0.002: a tenth of a degree past edge-on;
    // docs/shadow-maps.md, "The AOV at edge-on surfaces"). The shading is not changed: its N.L
    // is as small there.
    float aovVisibility = dot(ng, l) > PENUMBRA_AOV_EDGE_ON ? visibility : 0.0;
    int flags = int(draw.material.w + 0.5);  // 1: light-mapped, 2: planar receiver
    // Planar shadows: the mask pass marked, in this light's channel, where a flattened caster
    // covers this receiver; writing 1 twice is still 1, so overlaps never darken twice.
    if ((flags & 2) != 0 && frame.planarShade.w > 0.5) {
        float covered = texelFetch(planarMask, ivec2(gl_FragCoord.xy), 0)[int(frame.passParams.x)];
        direct *= mix(vec3(1.0), frame.planarShade.rgb, covered);
        aovVisibility *= 1.0 - covered * frame.passParams.y;  // y: opacity
    }
    if ((flags & 1) != 0 && frame.lightMapParams.y > 0.5) {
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
#ifdef PENUMBRA_AOV
    outPosition = vec4(wsPosition, 1.0);
    outNormalV = vec4(ng, aovVisibility);
#endif
}
