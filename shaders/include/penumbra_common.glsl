// penumbra_common.glsl: the frame block, light attenuation and shadow lookups of Penumbra's
// forward pass. Installed for hosts (include/penumbra/glsl/) so a host's own main pass can use
// Penumbra's shadow maps. Positions are camera-relative world space ("ws" below): world minus the
// camera position, so that floats keep their precision far from the origin.
#ifndef PENUMBRA_COMMON_GLSL
#define PENUMBRA_COMMON_GLSL

#extension GL_GOOGLE_include_directive : require
#include "penumbra/shader_interface.h"

#include "penumbra_shadow_types.glsl"

layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_FRAME_UBO, std140) uniform FrameUniforms {
    mat4 clipFromWorld;       // camera view-projection (Vulkan clip, depth 0..1), camera-relative
    vec4 lightDirection;      // xyz: unit direction the light travels
    vec4 lightPosition;       // xyz: camera-relative position (point, spot); w: PENUMBRA_LIGHT_*
    vec4 lightColor;          // rgb: colour x intensity x exposure; w: range (0: infinite)
    vec4 spotCones;           // x: cos(outer), y: cos(inner)
    vec4 ambient;             // rgb
    vec4 lightMapParams;      // x: exposure (lux to display), y: 1 when light maps are on,
                              // z: view (0 both, 1 light map only, 2 base colour only)
    vec4 planarShade;         // rgb: direct light multiplier in a planar shadow, w: 1 when planar masks are on
    vec4 passParams;          // x: this light's planar mask channel, y: planar opacity,
                              // z: 1 in an added light's pass (its direct light only, added)
    PenumbraShadow shadow;    // the selected light's shadow map
} frame;

#define PENUMBRA_SHADOW_DATA frame.shadow
#include "penumbra_shadow.glsl"

#include "penumbra_lights.glsl"

// The frame block's light, through penumbra_lights.glsl.
vec3 penumbraToLight(vec3 wsPos) {
    return penumbraLightToLight(int(frame.lightPosition.w), frame.lightDirection.xyz, frame.lightPosition.xyz, wsPos);
}

float penumbraAttenuation(vec3 wsPos) {
    return penumbraLightAttenuation(int(frame.lightPosition.w), frame.lightDirection.xyz, frame.lightPosition.xyz,
                                    frame.lightColor.w, frame.spotCones.x, frame.spotCones.y, wsPos);
}

#endif
