// The reference's own view of a frame: camera rays from the scene's Camera, the AOV checked
// against them, and the shadow metrics judged at what the rays find (reference.h).
#include "reference_internal.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

namespace penumbra::reference {

using namespace detail;

// ---- The reference's own view of the frame ------------------------------------------------------

CameraModel CameraModel::of(const Camera& c, uint32_t width, uint32_t height) {
    CameraModel m;
    m.eye = c.position;
    m.forward = glm::normalize(c.target - c.position);
    m.right = glm::normalize(glm::cross(m.forward, c.up));
    m.up = glm::cross(m.right, m.forward);
    m.orthographic = c.projection == Projection::Orthographic;
    m.tanHalfY = std::tan(c.yfov * 0.5);
    m.halfHeight = c.ymag;
    m.aspect = double(width) / double(height);
    m.znear = c.znear;
    m.zfar = c.zfar;
    m.width = width;
    m.height = height;
    return m;
}

void CameraModel::ray(double x, double y, glm::dvec3& origin, glm::dvec3& direction, double& tNear, double& tFar) const {
    const double sx = (x / width * 2 - 1) * aspect, sy = 1 - y / height * 2;  // +y up on screen
    if (orthographic) {
        origin = eye + right * (sx * halfHeight) + up * (sy * halfHeight);
        direction = forward;
        tNear = znear;
        tFar = zfar;
        return;
    }
    const glm::dvec3 d = forward + right * (sx * tanHalfY) + up * (sy * tanHalfY);  // view depth 1
    const double len = glm::length(d);
    origin = eye;
    direction = d / len;
    tNear = znear * len;
    tFar = zfar * len;
}

glm::dvec2 CameraModel::project(const glm::dvec3& p) const {
    const glm::dvec3 v = p - eye;
    const double depth = glm::dot(v, forward);
    const double scale = orthographic ? halfHeight : depth * tanHalfY;
    const double sx = glm::dot(v, right) / scale, sy = glm::dot(v, up) / scale;
    return {(sx / aspect + 1) * 0.5 * width, (1 - sy) * 0.5 * height};
}

double CameraModel::pixelWorld(double depth) const {
    return 2 * (orthographic ? halfHeight : depth * tanHalfY) / height;
}


std::vector<SurfaceSample> castCameraRays(const RayCaster& everything, const CameraModel& cam) {
    std::vector<SurfaceSample> out(size_t(cam.width) * cam.height);
    parallelFor(cam.height, [&](size_t y) {
        for (uint32_t x = 0; x < cam.width; ++x)
            out[y * cam.width + x] = castOne(everything, cam, x + 0.5, double(y) + 0.5);
    });
    return out;
}

std::string AovAgreement::describe() const {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "reference covers %zu, AOV agrees on %zu, %zu outline ties | mismatches: coverage %zu, P %zu, N %zu | "
                  "worst P %.4f px, worst N %.3f deg",
                  referenceCovered, agreeing, ties, coverageMismatches, positionMismatches, normalMismatches, worstPositionPixels,
                  worstNormalDegrees);
    return buf;
}

namespace {
// Pixel centres sample the exact answer too coarsely near a shadow thinner than a pixel (the
// sliver behind a cabinet's edge comes and goes between centres): a pixel counted as acne or leak
// by its neighbours' centres stays so only if no point within boundaryPx of its centre (a grid of
// 1/4 pixel) sees the other exact answer either.
void confirmAcneAndLeaks(Comparison& c, const tools::AovImages& aov, const RayCaster& casters, const RayCaster& everything,
                         const CameraModel& cam, const Light& light, const CompareOptions& o) {
    if (softLight(light) || (c.metrics.acne == 0 && c.metrics.leaks == 0)) return;
    const uint32_t w = aov.width, h = aov.height;
    const double eps = casters.sceneScale() * 1e-5;
    std::vector<size_t> candidates;
    auto exactClass = [&](int x, int y) -> int {
        if (x < 0 || y < 0 || x >= int(w) || y >= int(h)) return -1;
        const float e = c.exact[size_t(y) * w + size_t(x)];
        return e < 0 ? -1 : e >= 0.5f ? 1 : 0;
    };
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            const int lit = exactClass(int(x), int(y));
            if (lit < 0 || (aov.normalVisibility[i * 4 + 3] >= 0.5f) == (lit == 1)) continue;
            bool boundary = false;
            for (int dy = -o.boundaryPx; dy <= o.boundaryPx && !boundary; ++dy)
                for (int dx = -o.boundaryPx; dx <= o.boundaryPx && !boundary; ++dx) {
                    const int l = exactClass(int(x) + dx, int(y) + dy);
                    boundary = l >= 0 && l != lit;
                }
            if (!boundary) candidates.push_back(i);
        }
    std::vector<uint8_t> confirmed(candidates.size(), 1);
    const int steps = 4 * o.boundaryPx;
    parallelFor(candidates.size(), [&](size_t k) {
        const size_t i = candidates[k];
        const bool lit = c.exact[i] >= 0.5f;
        for (int sy = -steps; sy <= steps && confirmed[k]; ++sy)
            for (int sx = -steps; sx <= steps && confirmed[k]; ++sx) {
                const SurfaceSample s = castOne(everything, cam, double(i % w) + 0.5 + sx * 0.25, double(i / w) + 0.5 + sy * 0.25);
                if (!s.hit() || !inLightsReach(light, s.p)) continue;
                if ((casters.visibility(light, s.p, s.n, eps, 1) >= 0.5) != lit) confirmed[k] = 0;
            }
        // An exact boundary within boundaryTexels across the light's rays: where a texel spans
        // many pixels, a wrong pixel that far from it is an edge error (measureEdges), not acne.
        if (confirmed[k] && o.grid && o.boundaryTexels > 0) {
            const SurfaceSample& s = c.surfaces[i];
            if (searchTangentPlane(casters, everything, light, o.grid(s.p), s.p, s.n, s.instance, lit, o.boundaryTexels)) confirmed[k] = 0;
        }
    });
    for (size_t k = 0; k < candidates.size(); ++k) {
        const bool acne = c.exact[candidates[k]] >= 0.5f;
        if (confirmed[k]) (acne ? c.acnePixels : c.leakPixels).push_back(candidates[k]);
        else if (acne) --c.metrics.acne;
        else --c.metrics.leaks;
    }
    if (c.metrics.judged) {
        c.metrics.acneFraction = double(c.metrics.acne) / double(c.metrics.judged);
        c.metrics.leakFraction = double(c.metrics.leaks) / double(c.metrics.judged);
    }
}
}  // namespace

namespace {
// How the AOV's pixel i agrees with one camera-ray hit s: 0 agrees, 1 coverage differs, 2 position
// beyond the tolerance, 3 normal beyond the tolerance. Sets the errors when both cover.
int agreement(const tools::AovImages& aov, size_t i, const SurfaceSample& s, const glm::dvec3& rayDir, const CameraModel& cam,
              const CompareOptions& o, double& positionPx, double& normalDeg) {
    const bool covered = aov.position[i * 4 + 3] >= 0.5f;
    if (s.hit() != covered) return 1;
    if (!covered) return 0;
    const std::vector<float>& src = aov.relative.empty() ? aov.position : aov.relative;
    const glm::dvec3 p = glm::dvec3(src[i * 4], src[i * 4 + 1], src[i * 4 + 2]) + (aov.relative.empty() ? glm::dvec3(0.0) : aov.origin);
    const double cosView = std::max(std::abs(glm::dot(s.n, rayDir)), 1e-3);
    positionPx = glm::length(p - s.p) * cosView / cam.pixelWorld(s.depth);
    if (!(positionPx <= o.positionTolerancePixels)) return 2;
    const glm::dvec3 n(aov.normalVisibility[i * 4], aov.normalVisibility[i * 4 + 1], aov.normalVisibility[i * 4 + 2]);
    const double cosN = glm::dot(glm::normalize(n), s.n);
    normalDeg = glm::degrees(std::acos(std::clamp(cosN, -1.0, 1.0)));
    return cosN >= std::cos(glm::radians(o.normalToleranceDegrees)) ? 0 : 3;
}
}  // namespace

namespace {
constexpr double kAovEdgeOn = 0.002;  // shaders/lit.frag.glsl PENUMBRA_AOV_EDGE_ON
}  // namespace

Comparison compareWithReference(const tools::AovImages& aov, const RayCaster& casters, const RayCaster& everything,
                                const CameraModel& cam, const Light& light, const CompareOptions& o) {
    PENUMBRA_CHECK(aov.width == cam.width && aov.height == cam.height, "compareWithReference: AOV and camera sizes differ");
    const uint32_t w = aov.width, h = aov.height;
    Comparison c;
    c.surfaces = castCameraRays(everything, cam);
    c.exact.assign(size_t(w) * h, -1.0f);
    const bool soft = softLight(light);
    // Per pixel: 0 agrees, 1-3 the centre's disagreement (agreement()), +4 a tie.
    std::vector<uint8_t> state(size_t(w) * h, 0);
    std::vector<double> positionPx(size_t(w) * h, 0.0), normalDeg(size_t(w) * h, 0.0);
    parallelFor(h, [&](size_t y) {
        for (uint32_t x = 0; x < w; ++x) {
            const size_t i = y * w + x;
            const SurfaceSample& s = c.surfaces[i];
            glm::dvec3 o3, dir;
            double t0, t1;
            cam.ray(x + 0.5, double(y) + 0.5, o3, dir, t0, t1);
            state[i] = uint8_t(agreement(aov, i, s, dir, cam, o, positionPx[i], normalDeg[i]));
            if (state[i] != 0) {
                // A tie: the rasteriser's and the ray's answers differ only by rounding at the
                // centre (vertices snap to 1/256 pixel), so a ray 1/32 pixel away agrees.
                for (int k = 0; k < 8 && state[i] < 4; ++k) {
                    const double a = k * std::numbers::pi / 4;
                    const double ox = x + 0.5 + std::cos(a) / 32, oy = double(y) + 0.5 + std::sin(a) / 32;
                    cam.ray(ox, oy, o3, dir, t0, t1);
                    double pp = 0, nd = 0;
                    if (agreement(aov, i, castOne(everything, cam, ox, oy), dir, cam, o, pp, nd) == 0) state[i] = uint8_t(state[i] + 4);
                }
                continue;
            }
            if (!s.hit()) continue;
            if (o.mask && !(*o.mask)[i]) continue;
            if (!inLightsReach(light, s.p)) continue;
            // Edge-on: the renderer writes V = 0 where its N.L is at most kAovEdgeOn (0.002, the
            // main pass's PENUMBRA_AOV_EDGE_ON), its normal from float screen derivatives. So V
            // must be 0 where the exact N.L is at most half that, and is not judged within half of
            // it on either side of kAovEdgeOn, where float rounding of the normal decides.
            const double ndotl = glm::dot(s.n, towardLight(light, s.p));
            if (ndotl <= 0.5 * kAovEdgeOn) {
                c.exact[i] = 0.0f;
                continue;
            }
            if (ndotl < 1.5 * kAovEdgeOn) continue;
            // Offset: 1e-5 of the scene's size, far below any feature the tests resolve.
            c.exact[i] = float(casters.visibility(light, s.p, s.n, casters.sceneScale() * 1e-5, soft ? o.softSamples : 1));
        }
    });
    for (size_t i = 0; i < state.size(); ++i) {
        c.aov.referenceCovered += c.surfaces[i].hit();
        if (state[i] >= 4) {
            ++c.aov.ties;
            continue;
        }
        c.aov.coverageMismatches += state[i] == 1;
        c.aov.positionMismatches += state[i] == 2;
        c.aov.normalMismatches += state[i] == 3;
        if (state[i] != 0 || !c.surfaces[i].hit()) continue;
        ++c.aov.agreeing;
        c.aov.worstPositionPixels = std::max(c.aov.worstPositionPixels, positionPx[i]);
        c.aov.worstNormalDegrees = std::max(c.aov.worstNormalDegrees, normalDeg[i]);
        if (!o.mask || (*o.mask)[i]) ++c.metrics.covered;
    }
    tally(c.exact, aov.normalVisibility, w, h, o.boundaryPx, c.metrics, &c.exactEdgePixels);
    confirmAcneAndLeaks(c, aov, casters, everything, cam, light, o);
    return c;
}

}  // namespace penumbra::reference
