// Light-map baking (issue #8, docs/light-maps.md): view-independent direct irradiance from the
// scene's static lights, shadows included, stored in a light-map atlas. Rays are cast with the
// Embree reference (tools/reference): exact visibility per texel, soft shadows by sampling the
// light's radius or angular radius, chosen over Penumbra's own shadow maps because a bake wants
// exactness and no bias (docs/light-maps.md has the measurement).
//
// Charts: TEXCOORD_1 when a mesh has it (one chart per instance, laid out by it); otherwise
// connected triangles whose normals are within 30 degrees of the chart's first one, projected
// onto that plane. Charts are packed on shelves with `padding` texels around each and dilated so
// bilinear filtering does not bleed across seams. Clustering (Zhukov et al. 1998): a chart whose
// irradiance is uniform within `clusterTolerance` collapses to a 2x2 block of its mean.
//
// Ownership: plain values. Threads: bakeLightMap uses `threads` workers internally; callers may
// call it from any thread. Deterministic: the same input gives the same bytes.
// Failure: Errc::InvalidArgument naming the problem (no static light, impossible texel size,
// nothing static to bake).
#pragma once

#include "offscreen.h"

#include <penumbra/scene.h>

#include <functional>
#include <string>
#include <vector>

namespace penumbra::bake {

struct BakeSettings {
    double texelSize = 0.1;       // metres per texel, > 0
    int samples = 16;             // per light with a radius (rounded to a square)
    int threads = 0;              // 0: hardware concurrency
    int padding = 2;              // texels around each chart
    bool cluster = true;
    double clusterTolerance = 0.02;  // relative spread of a chart's irradiance to collapse it
    uint32_t maxSize = 4096;      // the atlas may not grow past this many texels per side
    std::function<void(size_t done, size_t total)> progress;  // called from one thread
};

struct LightMap {
    uint32_t width = 0, height = 0;
    std::vector<float> irradiance;  // RGB per texel, lux (glTF photometric units)
    std::vector<float> position;    // XYZ per texel, world
    std::vector<float> normal;      // XYZ per texel, unit geometric normal of the front face
    std::vector<float> coverage;    // 1 inside a chart's triangle, 0 in padding and dilated texels
    std::vector<float> visibility;  // light 0's visible fraction (the AOV's V for light-mapped surfaces)
    size_t texelsUnclustered = 0;   // atlas texels before clustering
    size_t chartsClustered = 0, charts = 0;
    double clusterError = 0;        // mean |E_clustered - E| / mean E over covered texels
    double bakeSeconds = 0;
    size_t texelSamples = 0;        // rays cast
};

struct BakedScene {
    Scene scene;  // the input with each baked instance given its own mesh whose uv1 addresses the atlas
    LightMap map;
};

Result<BakedScene> bakeLightMap(const Scene& scene, const BakeSettings& settings);

// The texels ForwardRenderer::uploadLightMap takes: RGBA floats, rgb the irradiance, a the baked
// visibility.
std::vector<float> runtimeTexels(const LightMap& map);

// R G B (irradiance), P.X P.Y P.Z, N.X N.Y N.Z, A (coverage), V (light 0's visibility), all FLOAT.
Result<std::string> encodeLightMapExr(const LightMap& map);

// Irradiance (lux) from one light at p with normal n and visibility v, KHR_lights_punctual's
// falloff: inverse square with the range window max(min(1 - (d/range)^4, 1), 0) / d^2 and the
// squared linear cone ramp.
glm::dvec3 irradiance(const Light& light, const glm::dvec3& p, const glm::dvec3& n);

}  // namespace penumbra::bake
