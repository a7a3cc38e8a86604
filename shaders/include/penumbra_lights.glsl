// penumbra_lights.glsl: the light terms Penumbra's main pass uses, as functions of explicit
// parameters, for a host's shaders with their own light data (no Penumbra block is read).
// KHR_lights_punctual: inverse-square falloff with the recommended range window, and the squared
// linear ramp between the spot cone's outer and inner half-angles. Positions in any one space
// (Penumbra uses camera-relative world space).
#ifndef PENUMBRA_LIGHTS_GLSL
#define PENUMBRA_LIGHTS_GLSL

#include "penumbra/shader_interface.h"

// Unit vector from `pos` toward the light. `type`: PENUMBRA_LIGHT_*; `direction`: the unit
// direction light travels (directional and spot); `lightPos`: point and spot.
vec3 penumbraLightToLight(int type, vec3 direction, vec3 lightPos, vec3 pos) {
    if (type == PENUMBRA_LIGHT_DIRECTIONAL) return -direction;
    return normalize(lightPos - pos);
}

// Distance and cone attenuation at `pos` (1 for a directional light). `range` 0: infinite;
// `cosOuter`, `cosInner`: cosines of the spot cone's half-angles.
float penumbraLightAttenuation(int type, vec3 direction, vec3 lightPos, float range, float cosOuter, float cosInner,
                               vec3 pos) {
    if (type == PENUMBRA_LIGHT_DIRECTIONAL) return 1.0;
    vec3 d = lightPos - pos;
    float dist2 = max(dot(d, d), 1e-8);
    float att = 1.0 / dist2;
    if (range > 0.0) {
        float r = dist2 * dist2 / (range * range * range * range);
        att *= clamp(1.0 - r, 0.0, 1.0);
    }
    if (type == PENUMBRA_LIGHT_SPOT) {
        float cd = dot(direction, -normalize(d));
        float t = clamp((cd - cosOuter) / max(cosInner - cosOuter, 1e-4), 0.0, 1.0);
        att *= t * t;
    }
    return att;
}

#endif
