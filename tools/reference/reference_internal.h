// Internal to the reference (reference.cpp, frame_check.cpp, edges.cpp): helpers they share.
#pragma once

#include "reference.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>
#include <thread>
#include <vector>

namespace penumbra::reference::detail {

// Runs body(i) for i in [0, n) on every core (RayCaster queries are thread-safe).
template <class Body>
void parallelFor(size_t n, const Body& body) {
    const unsigned threads = std::clamp(std::thread::hardware_concurrency(), 1u, 16u);
    std::atomic<size_t> next{0};
    auto work = [&] {
        for (size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) body(i);
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
}

// Whether `light` reaches p at all (range, spot cone): outside, V is not judged (contracts/aov.md).
inline bool inLightsReach(const Light& light, const glm::dvec3& p) {
    if (light.type == LightType::Directional) return true;
    const glm::dvec3 d = p - light.position;
    const double dist = glm::length(d);
    if (light.range > 0 && dist > double(light.range)) return false;
    return !(light.type == LightType::Spot &&
             glm::dot(d / dist, glm::normalize(light.direction)) < std::cos(double(light.outerConeAngle)));
}

inline bool softLight(const Light& light) { return (light.type == LightType::Directional ? light.angularRadius : light.radius) > 0; }


inline glm::dvec3 towardLight(const Light& light, const glm::dvec3& p) {
    return light.type == LightType::Directional ? -glm::normalize(light.direction) : glm::normalize(light.position - p);
}

// The point of Q's tangent plane (normal n) that the light's ray through Q + offset meets.
inline std::optional<glm::dvec3> alongLightOntoPlane(const Light& light, const glm::dvec3& q, const glm::dvec3& n, const glm::dvec3& offset) {
    if (light.type == LightType::Directional) {
        const glm::dvec3 l = -glm::normalize(light.direction);
        const double nl = glm::dot(n, l);
        if (nl <= 1e-6) return std::nullopt;
        return q + offset - l * (glm::dot(n, offset) / nl);
    }
    const glm::dvec3 target = q + offset - light.position;
    const double denom = glm::dot(n, target);
    const double mu = glm::dot(n, q - light.position) / denom;
    if (!(std::abs(denom) > 1e-12) || !(mu > 0)) return std::nullopt;
    return light.position + target * mu;
}

// The distance from q along rays of the pattern `at(r, direction k)` (16 directions) to the nearest
// point whose exact answer differs from `lit`, out to `radius` in steps of `step`, bisected to
// 1/64 step. Returns the distance and the direction, or nothing.
template <class At, class LitAt>
std::optional<std::pair<double, int>> nearestFlip(const At& at, const LitAt& litAt, bool lit, double step, double radius) {
    constexpr int kDirections = 16;
    for (double r = step; r <= radius * (1 + 1e-9); r += step) {
        std::optional<std::pair<double, int>> best;
        for (int k = 0; k < kDirections; ++k) {
            if (const auto flips = litAt(at(r, k)); !flips || *flips == lit) continue;
            double lo = r - step, hi = r;  // the flip lies in (lo, hi]
            for (int it = 0; it < 6; ++it) {
                const double mid = 0.5 * (lo + hi);
                const auto m = litAt(at(mid, k));
                if (m && *m != lit) hi = mid;
                else lo = mid;
            }
            if (!best || hi < best->first) best = std::pair{hi, k};
        }
        if (best) return best;
    }
    return std::nullopt;
}

inline glm::dvec2 directionOf(int k) {
    const double a = 2 * std::numbers::pi * k / 16;
    return {std::cos(a), std::sin(a)};
}


// On q's tangent plane (normal n), offsets across the light's rays in the map's texel axes: the
// nearest point within `radius` texels whose exact answer differs from `lit` (distance in texels,
// direction index), in steps of a quarter texel. A point that q cannot reach along the plane
// without passing through another object (`everything`, any instance but q's own `instance`) is
// beyond a crease between two surfaces (inside the floor a wall stands on) and never counts; a
// curved surface's own bulk does not block (its tangent plane stands in for the surface nearby).
inline std::optional<std::pair<double, int>> searchTangentPlane(const RayCaster& casters, const RayCaster& everything,
                                                                const Light& light, const TexelGrid& g, const glm::dvec3& q,
                                                                const glm::dvec3& n, uint32_t instance, bool lit,
                                                                double radius) {
    const double eps = casters.sceneScale() * 1e-5;
    auto onPlane = [&](double r, int k) {
        const glm::dvec2 e = directionOf(k);
        return alongLightOntoPlane(light, q, n, (g.u * e.x + g.v * e.y) * (r * g.texel));
    };
    auto litOnPlane = [&](const std::optional<glm::dvec3>& p) -> std::optional<bool> {
        if (!p) return std::nullopt;
        const glm::dvec3 from = q + n * eps, to = *p + n * eps;
        const double len = glm::length(to - from);
        if (len > 0)
            if (const auto hit = everything.intersect(from, (to - from) / len, len); hit && hit->instance != instance) return std::nullopt;
        return casters.visibility(light, *p, n, eps, 1) >= 0.5;
    };
    return nearestFlip(onPlane, litOnPlane, lit, 0.25, radius);
}

// The per-pixel tallies of contracts/aov.md from exact visibility (-1: not judged) and V; counts
// the judged pixels with a 4-neighbour of the other exact class into *edgePixels when given.
void tally(const std::vector<float>& exact, const std::vector<float>& normalVisibility, uint32_t w, uint32_t h,
           int boundaryPx, ShadowMetrics& m, size_t* edgePixels);

// What the reference camera's ray through screen point (x, y) meets first.
SurfaceSample castOne(const RayCaster& everything, const CameraModel& cam, double x, double y);

}  // namespace penumbra::reference::detail
