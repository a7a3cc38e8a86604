// penumbra_common.glsl: the frame block, light attenuation and shadow lookups of Penumbra's
// forward pass. Installed for hosts (include/penumbra/glsl/) so a host's own main pass can use
// Penumbra's shadow maps. Positions are camera-relative world space ("ws" below): world minus the
// camera position, so that floats keep their precision far from the origin.
#ifndef PENUMBRA_COMMON_GLSL
#define PENUMBRA_COMMON_GLSL

#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_FRAME_UBO, std140) uniform FrameUniforms {
    mat4 clipFromWorld;       // camera view-projection (Vulkan clip, depth 0..1), camera-relative
    mat4 lightClipFromWorld;  // shadow map projection; its xy map to [-1, 1], z to [0, 1]
    vec4 lightDirection;      // xyz: unit direction the light travels
    vec4 lightPosition;       // xyz: camera-relative position (point, spot); w: PENUMBRA_LIGHT_*
    vec4 lightColor;          // rgb: colour x intensity x exposure; w: range (0: infinite)
    vec4 spotCones;           // x: cos(outer), y: cos(inner)
    vec4 ambient;             // rgb
    vec4 shadowParams;        // x: strength 0..1, y: normal offset (world units), z: texel size (world)
    vec4 shadowColor;         // rgb: colour shadows tint towards
} frame;

// Unit vector toward the light and the light's attenuation at a position (KHR_lights_punctual:
// inverse square with the recommended range window, and the squared linear cone ramp).
vec3 penumbraToLight(vec3 wsPos) {
    if (int(frame.lightPosition.w) == PENUMBRA_LIGHT_DIRECTIONAL) return -frame.lightDirection.xyz;
    return normalize(frame.lightPosition.xyz - wsPos);
}

float penumbraAttenuation(vec3 wsPos) {
    int type = int(frame.lightPosition.w);
    if (type == PENUMBRA_LIGHT_DIRECTIONAL) return 1.0;
    vec3 d = frame.lightPosition.xyz - wsPos;
    float dist2 = max(dot(d, d), 1e-8);
    float att = 1.0 / dist2;
    float range = frame.lightColor.w;
    if (range > 0.0) {
        float r = dist2 * dist2 / (range * range * range * range);
        att *= clamp(1.0 - r, 0.0, 1.0);
    }
    if (type == PENUMBRA_LIGHT_SPOT) {
        float cd = dot(frame.lightDirection.xyz, -normalize(d));
        float t = clamp((cd - frame.spotCones.x) / max(frame.spotCones.y - frame.spotCones.x, 1e-4), 0.0, 1.0);
        att *= t * t;
    }
    return att;
}

// Light-space texture coordinate and depth of a world position for the shadow map.
vec3 penumbraShadowCoord(vec3 wsPos) {
    vec4 cs = frame.lightClipFromWorld * vec4(wsPos, 1.0);
    vec3 ndc = cs.xyz / cs.w;
    return vec3(ndc.xy * 0.5 + 0.5, ndc.z);
}

// Visibility 0..1 through a comparison sampler (hardware 2x2 PCF where linear filtering is on).
// The receiver moves along its normal by shadowParams.y first. Points outside the map are lit.
float penumbraShadowVisibility(sampler2DShadow map, vec3 wsPos, vec3 wsNormal) {
    vec3 offsetPos = wsPos + wsNormal * frame.shadowParams.y;
    vec3 ts = penumbraShadowCoord(offsetPos);
    if (any(lessThan(ts, vec3(0.0))) || any(greaterThan(ts, vec3(1.0)))) return 1.0;
    return texture(map, ts);
}

#endif
