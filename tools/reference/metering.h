// Exposure from what the camera sees, the way a camera's meter works: the illuminance of the
// visible surfaces (direct light, shadows included, by ray casting), and the exposure that puts
// a chosen percentile of the lit ones at 1 in display units. Independent of the renderer: it
// reads only the scene, the lights and the view.
//
// Why a percentile of direct illuminance on visible surfaces (and not the old "light at the
// scene's centre" guess): a point light inside a room is infinitely bright at the room's centre,
// which darkened every wall to ambient; a light above a model lit 83% of the picture past white.
// Why the median: it is an incident-light meter averaged over the frame (a lit surface of
// typical brightness shows its base colour); a higher percentile follows the tail instead, and
// point lights have long tails: the lamp model's bulb lights its shade at 28 lux at the 90th
// percentile against 8.8 at the median, and metering the 90th left the floor's shadows below
// what the display can separate (docs/exposure.md has the measurements). The tone mapper after
// it (PBR Neutral) rolls the brighter half off instead of clipping it.
// Threads: any (the ray caster is thread-safe). Failure: none; a view that sees nothing lit
// returns 1.
#pragma once

#include "reference.h"

#include <penumbra/scene.h>

#include <span>

namespace penumbra::reference {

struct MeterResult {
    float exposure = 1.0f;      // display units per lux (or per candela / m^2 at the surface)
    double percentileLux = 0;   // the metered illuminance
    size_t samples = 0, lit = 0;
};

// `percentile` in (0, 1]; `viewFromWorld` and `clipFromView` are the view's matrices (Vulkan clip
// space, any depth mapping); `grid` columns of rays, rows in the image's aspect.
MeterResult meterExposure(const RayCaster& occluders, const RayCaster& everything, std::span<const Light> lights,
                          const glm::dmat4& viewFromWorld, const glm::dmat4& clipFromView, uint32_t width, uint32_t height,
                          double percentile = 0.5, uint32_t grid = 96);

// KHR_lights_punctual attenuation at `p` in double: inverse square with the range window, the
// spot's squared ramp between its cones; 1 for a sun.
double attenuation(const Light& light, const glm::dvec3& p);

// The illuminance `light` alone gives a point with normal `n`, occluders ignored (intensity times
// KHR_lights_punctual attenuation times N.L, luminance of the light's colour): 0 on the far side.
double unoccludedIlluminance(const Light& light, const glm::dvec3& p, const glm::dvec3& n);

}  // namespace penumbra::reference
