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

#include <cstdint>
#include <functional>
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
    // The first hit along the ray between tMin and tMax (direction unit, distances in metres).
    // `cullBackFaces`: skip the back faces of single-sided materials, as the main pass culls them
    // (camera rays); shadow rays and occluded() see both faces, as the light pass draws them.
    std::optional<Hit> intersect(const glm::dvec3& origin, const glm::dvec3& direction, double tMax = 1e30,
                                 double tMin = 0.0, bool cullBackFaces = false) const;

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

// Compares V in a frame's AOVs with ray-cast visibility toward `light` (contracts/aov.md),
// judged at the AOV's own P and N: the viewer's quick --check and the benchmarks. Tests use
// compareWithReference() below, which finds P and N itself.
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

// ---- The reference's own view of the frame ------------------------------------------------------
// Everything below finds what each pixel sees by casting its own camera rays from the scene's
// Camera (glTF conventions), in double, without any matrix, position or normal the renderer made;
// the AOV is then checked against it rather than trusted.

// A camera as glTF and contracts/aov.md define it: at `position` looking at `target` with `up`,
// vertical field of view yfov (perspective) or half-height ymag (orthographic), aspect W/H, only
// what lies between the near and far planes (view depth) visible. Pixel (0, 0) is the top-left
// corner of the image; pixel centres are at +0.5.
struct CameraModel {
    glm::dvec3 eye{0.0}, forward{0.0, 0.0, -1.0}, right{1.0, 0.0, 0.0}, up{0.0, 1.0, 0.0};
    bool orthographic = false;
    double tanHalfY = 0.0, halfHeight = 0.0;  // perspective: tan(yfov / 2); orthographic: ymag
    double aspect = 1.0, znear = 0.05, zfar = 100.0;
    uint32_t width = 0, height = 0;

    static CameraModel of(const Camera& camera, uint32_t width, uint32_t height);
    // The ray through screen point (x, y) in pixels: origin, unit direction, and the distances
    // along it where the near and far planes cut it.
    void ray(double x, double y, glm::dvec3& origin, glm::dvec3& direction, double& tNear, double& tFar) const;
    // Where a world point lands, in pixels (same convention as ray()).
    glm::dvec2 project(const glm::dvec3& p) const;
    // The world size of one pixel at view depth `depth` (perspective) or anywhere (orthographic).
    double pixelWorld(double depth) const;
};

// What the camera ray through one pixel centre meets first.
struct SurfaceSample {
    glm::dvec3 p{0.0};  // world position
    glm::dvec3 n{0.0};  // unit geometric normal, turned to face the camera
    double depth = 0;   // view depth (along forward)
    uint32_t instance = UINT32_MAX;  // UINT32_MAX: the ray meets nothing
    bool hit() const { return instance != UINT32_MAX; }
};

// One camera ray per pixel centre against `everything` (RayCaster::create(scene, false)).
std::vector<SurfaceSample> castCameraRays(const RayCaster& everything, const CameraModel& camera);

// How well the AOV describes what the reference camera sees. A pixel agrees when both cover it or
// neither does, P lies within the position tolerance of the ray's hit and N within the angle
// tolerance of its normal. One that does not, but agrees with a ray 1/32 pixel from its centre, is
// a tie (its centre within rounding of an outline or a crease); anything else is a mismatch: the
// AOV describes something the camera does not see there. Only agreeing pixels are judged.
struct AovAgreement {
    size_t referenceCovered = 0;  // pixels whose camera ray hits the scene
    size_t agreeing = 0;          // covered and agreeing
    size_t ties = 0;
    size_t coverageMismatches = 0;  // A says covered and no ray near the centre hits, or the reverse
    size_t positionMismatches = 0;  // both covered, P beyond the tolerance
    size_t normalMismatches = 0;    // P agrees, N beyond the tolerance
    double worstPositionPixels = 0;  // among agreeing pixels, in the tolerance's units
    double worstNormalDegrees = 0;   // among agreeing pixels
    size_t mismatches() const { return coverageMismatches + positionMismatches + normalMismatches; }
    std::string describe() const;
};

// The map's texel grid around a world point: two unit axes across the light's rays (the map's own
// axes for cube faces) and the world size of one texel there.
struct TexelGrid {
    glm::dvec3 u{1.0, 0.0, 0.0}, v{0.0, 1.0, 0.0};
    double texel = 1.0;
};
using TexelGridAt = std::function<TexelGrid(const glm::dvec3& p)>;

struct CompareOptions {
    int softSamples = 64;  // source samples per pixel for a light with a radius
    int boundaryPx = 2;    // acne and leaks count only this far from an exact boundary
    const std::vector<uint8_t>* mask = nullptr;  // judge only where non-zero
    // |P_aov - P_ref| allowed, in pixels of world size at that depth times the cosine of the view
    // angle (at least 0.001): the rasteriser snaps vertices to 1/256 pixel, which slides the hit
    // along a grazing surface by about 1/512 pixel / cos; 0.05 pixel is 25 times that.
    double positionTolerancePixels = 0.05;
    double normalToleranceDegrees = 0.5;  // dFdx/dFdy normals are exact per plane up to float
    // With the map's texel grid (texelGridOf), acne and leaks also stay this many texels from any
    // exact boundary, measured across the light's rays: where a texel covers many pixels the 2 px
    // margin is narrower than the edge's own half-texel uncertainty.
    TexelGridAt grid;
    double boundaryTexels = 1.0;
};

struct Comparison {
    ShadowMetrics metrics;              // V against visibility at the reference's own P and N
    AovAgreement aov;
    std::vector<SurfaceSample> surfaces;  // per pixel, the reference camera's hits
    std::vector<float> exact;           // per pixel exact visibility, -1 where not judged
    size_t exactEdgePixels = 0;         // judged pixels with a 4-neighbour of the other exact class
    std::vector<size_t> acnePixels, leakPixels;  // row-major indices of the pixels metrics counts
};

// The metrics of compareVisibility(), each pixel judged at the point and normal the reference's
// own camera ray finds (`everything`: every instance; `casters`: the shadow casters), the faces-
// away decision taken with the reference's normal, and the AOV's P and N checked against them.
// Pixels edge-on to the light (|N.L| < 0.002) are not judged: which way they face is rounding.
Comparison compareWithReference(const tools::AovImages& aov, const RayCaster& casters, const RayCaster& everything,
                                const CameraModel& camera, const Light& light, const CompareOptions& options = {});

// ---- Edge accuracy -----------------------------------------------------------------------------
// Where the rendered shadow boundary lies against the exact one, in shadow-map texels and screen
// pixels. Sampled where the rendered V crosses 0.5 between two neighbouring pixels on one flat
// surface (the same normal over 5x5 pixels; sub-pixel, by linear interpolation of V), lit side
// only (N.L > 0.02); at each such point
// Q the nearest exact boundary is searched twice, each in 16 directions and bisected: on Q's
// tangent plane across the light's rays, in texels (out to EdgeOptions::searchTexels, steps of a
// quarter texel), and on screen through the reference camera, in pixels (out to 3 pixels, steps
// of a tenth). The two are separate distances: a grazing view squeezes texels in one direction
// only, so the texel-nearest boundary point need not be the pixel-nearest. The signed distance is
// positive where the rendered shadow reaches into exactly lit surface, negative where light
// reaches into exact shadow. Hard lights only.

// The grid of a planned map (the unit only: the planner's texel sizes, cascade by view depth;
// axes from the light alone): directional, texelWorld of the cascade the point's view depth
// selects (mixed with the next one's across the blend zone, as the main pass mixes them, for
// ShadowSettings::cascadeBlend); spot, texelWorld times the depth along the axis; point,
// 2 m / resolution in the face plane, m the point's major-axis distance from the light.
TexelGridAt texelGridOf(const ShadowPlan& plan, const Light& light, const CameraModel& camera, double cascadeBlend = 0.1);

struct EdgeOptions {
    // Farther than this from any exact boundary: "unresolved", counted at this distance (and at 3
    // pixels for the pixel distance).
    double searchTexels = 6.0;
    // The receiver normal offset the frame was documented to use (ShadowSettings default 0.5): it
    // slides the lookup across the light's rays by offset x texel x |N x L|, which moves edges by
    // that much by design. The fitted shift is what remains after removing it.
    double normalOffsetTexels = 0.5;
};

struct EdgeMetrics {
    size_t samples = 0, unresolved = 0;
    double medianTexels = 0;     // signed
    double medianAbsTexels = 0, p95AbsTexels = 0;
    double medianAbsPixels = 0, p95AbsPixels = 0;
    // |d| in the coarser unit at each sample, min(|d| texels, |d| pixels): where a pixel covers
    // several texels (a cube map seen from afar, the horizon) the image cannot place an edge better
    // than half a pixel, where a texel covers several pixels the map cannot better half a texel.
    double medianAbsCoarser = 0, p95AbsCoarser = 0;
    // Least-squares fit of the residual d - (normal offset's own displacement) = growth + shift . n
    // over the samples (n: the exact boundary's unit normal toward the lit side, in texel axes):
    // growth > 0 is shadow grown uniformly, |shift| a systematic slide of the lookup.
    double growthTexels = 0;
    glm::dvec2 shiftTexels{0.0};
    // The fit's smallest eigenvalue per sample (0..1): below ~0.05 the edges in view run in too
    // few directions to separate growth from shift, and the fit says little.
    double conditioning = 0;
    double medianPixelsPerTexel = 0;  // how magnified the map is on screen where the edges are
    std::string describe() const;
};

EdgeMetrics measureEdges(const Comparison& comparison, const tools::AovImages& aov, const RayCaster& casters,
                         const RayCaster& everything, const CameraModel& camera, const Light& light, const TexelGridAt& grid,
                         const EdgeOptions& options = {});

}  // namespace penumbra::reference
