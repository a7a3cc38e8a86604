// penumbra_common.glsl: the frame block and shadow lookups of Penumbra's forward pass. Installed
// for hosts (include/penumbra/glsl/) so a host's own main pass can use Penumbra's shadow maps.
#ifndef PENUMBRA_COMMON_GLSL
#define PENUMBRA_COMMON_GLSL

#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_FRAME_UBO, std140) uniform FrameUniforms {
    mat4 clipFromWorld;       // camera view-projection (Vulkan clip, depth 0..1)
    mat4 lightClipFromWorld;  // shadow map projection; its xy map to [-1, 1], z to [0, 1]
    vec4 wsLightDir;          // xyz: unit direction the light travels
    vec4 lightColor;          // rgb: colour x intensity
    vec4 ambient;             // rgb
    vec4 shadowParams;        // x: strength 0..1, y: normal offset (world units), z: texel size (world)
    vec4 shadowColor;         // rgb: colour shadows tint towards
} frame;

// Light-space texture coordinate and depth of a world position for the shadow map.
vec3 penumbraShadowCoord(vec3 wsPos) {
    vec4 cs = frame.lightClipFromWorld * vec4(wsPos, 1.0);
    vec3 ndc = cs.xyz / cs.w;
    return vec3(ndc.xy * 0.5 + 0.5, ndc.z);
}

// Visibility 0..1 through a comparison sampler (hardware 2x2 PCF where linear filtering is on).
// Points outside the map are lit.
float penumbraShadowVisibility(sampler2DShadow map, vec3 wsPos, vec3 wsNormal) {
    vec3 offsetPos = wsPos + wsNormal * frame.shadowParams.y;
    vec3 ts = penumbraShadowCoord(offsetPos);
    if (any(lessThan(ts, vec3(0.0))) || any(greaterThan(ts, vec3(1.0)))) return 1.0;
    return texture(map, ts);
}

#endif
