// The CPU ray-cast reference (Embree 3): exact visibility toward a light, independent of every
// rasterisation path in Penumbra, and the per-pixel shadow metrics of ../shared/contracts/aov.md
// computed from a frame's AOVs.
//
// Precision: triangles are stored in float relative to the scene's bounds centre (so a scene
// 100 km from the origin keeps sub-millimetre positions); rays are given in world doubles.
// Occluders are the instances that cast shadows (castsShadow, and blend materials excluded, as the
// renderer does); alpha-masked materials count as opaque here.
// Ownership: RayCaster owns its Embree device and scene. Threads: occluded()/intersect() may be
// called from any number of threads at once; create() from one. Failure: Errc::MissingFeature
// when Embree cannot start, Errc::InvalidArgument for an empty scene.
#pragma once

#include "offscreen.h"

#include <penumbra/scene.h>

#include <memory>
#include <optional>

namespace penumbra::reference {

struct Hit {
    double t = 0;
    glm::dvec3 normal{0.0};  // unit geometric normal (front face: counter-clockwise)
    uint32_t instance = 0;
};

class RayCaster {
public:
    // `casters` false: every instance is an occluder (for picking what the camera sees).
    static Result<std::unique_ptr<RayCaster>> create(const Scene& scene, bool castersOnly = true);
    ~RayCaster();

    bool occluded(const glm::dvec3& origin, const glm::dvec3& direction, double tMax) const;
    std::optional<Hit> intersect(const glm::dvec3& origin, const glm::dvec3& direction, double tMax = 1e30) const;

    // Visibility of `light` from point p with geometric normal n (facing the viewer): 0 when it
    // faces away from the light; for a hard light 0 or 1; for a light with a radius (or a sun with
    // an angular radius) the visible fraction of the source over `samples` stratified samples.
    // The ray starts `offset` metres along n.
    double visibility(const Light& light, const glm::dvec3& p, const glm::dvec3& n, double offset, int samples = 64) const;

    double sceneScale() const { return scale_; }

private:
    RayCaster() = default;
    struct Impl;
    std::unique_ptr<Impl> impl_;
    double scale_ = 1;
};

struct ShadowMetrics {
    size_t covered = 0;      // pixels with geometry
    size_t judged = 0;       // covered and judged (lit side, inside the spot cone and range)
    size_t shadowed = 0;     // judged pixels exactly in shadow (hard) or visibility < 0.5
    size_t mismatches = 0, acne = 0, leaks = 0;
    double mismatch = 0, acneFraction = 0, leakFraction = 0;  // of judged pixels
    double meanAbsError = 0;
    std::string describe() const;
};

// Compares V in a frame's AOVs with ray-cast visibility toward `light` (contracts/aov.md).
// Acne: exactly lit (visibility >= 0.5 for soft lights) at least `boundaryPx` pixels from an exact
// boundary, yet V < 0.5; leaks the reverse. Also writes the per-pixel exact visibility into
// `exactOut` when given (row-major, -1 where not judged).
// `mask`, when given, limits the judged pixels to those where it is non-zero.
ShadowMetrics compareVisibility(const tools::AovImages& aov, const RayCaster& caster, const Light& light,
                                int softSamples = 64, int boundaryPx = 2, std::vector<float>* exactOut = nullptr,
                                const std::vector<uint8_t>* mask = nullptr);

// Which instance the camera ray through each pixel centre meets first (UINT32_MAX: none), from
// the frame's view and projection: independent of what the renderer wrote.
std::vector<uint32_t> pickInstances(const RayCaster& everything, const glm::dmat4& view, const glm::dmat4& proj,
                                    uint32_t width, uint32_t height);

}  // namespace penumbra::reference
