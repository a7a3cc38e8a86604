// Edge accuracy: where the rendered shadow boundary lies against the exact one, in texels and
// pixels (reference.h, measureEdges).
#include "reference_internal.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

namespace penumbra::reference {

using namespace detail;

// ---- Edge accuracy -----------------------------------------------------------------------------

TexelGridAt texelGridOf(const ShadowPlan& plan, const Light& light, const CameraModel& cam, double cascadeBlend) {
    auto across = [](const glm::dvec3& axis, TexelGrid& g) {
        const glm::dvec3 helper = std::abs(axis.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
        g.u = glm::normalize(glm::cross(helper, axis));
        g.v = glm::cross(axis, g.u);
    };
    const glm::dvec3 axis = glm::normalize(light.direction), position = light.position;
    if (light.type == LightType::Directional)
        return [=](const glm::dvec3& p) {
            TexelGrid g;
            across(axis, g);
            const double depth = glm::dot(p - cam.eye, cam.forward);
            uint32_t c = 0;
            while (c + 1 < plan.layers && depth > plan.splits[c]) ++c;
            g.texel = plan.texelWorld[c];
            // In the blend zone at the end of cascade c the main pass mixes in cascade c + 1
            // (penumbraShadow2D()): the edge lies between the two, so does its texel.
            if (c + 1 < plan.layers) {
                const double start = c == 0 ? 0.0 : plan.splits[c - 1];
                const double blendStart = plan.splits[c] - (plan.splits[c] - start) * cascadeBlend;
                if (depth > blendStart) {
                    const double t = (depth - blendStart) / std::max(plan.splits[c] - blendStart, 1e-12);
                    g.texel = (1 - t) * plan.texelWorld[c] + t * plan.texelWorld[c + 1];
                }
            }
            return g;
        };
    if (light.type == LightType::Spot)
        return [=](const glm::dvec3& p) {
            TexelGrid g;
            across(axis, g);
            g.texel = plan.texelWorld[0] * glm::dot(p - position, axis);
            return g;
        };
    return [=](const glm::dvec3& p) {
        const glm::dvec3 r = p - position, a = glm::abs(r);
        const int major = a.x >= a.y && a.x >= a.z ? 0 : a.y >= a.z ? 1 : 2;
        TexelGrid g;
        g.u = glm::dvec3(0.0);
        g.v = glm::dvec3(0.0);
        g.u[(major + 1) % 3] = 1;
        g.v[(major + 2) % 3] = 1;
        g.texel = 2 * a[major] / double(plan.resolution);
        return g;
    };
}

std::string EdgeMetrics::describe() const {
    char buf[420];
    std::snprintf(buf, sizeof buf,
                  "edges %zu (%zu unresolved) | signed median %+.3f texels | |d| median %.3f p95 %.3f texels, "
                  "median %.3f p95 %.3f px, coarser median %.3f p95 %.3f | growth %+.3f shift (%+.3f, %+.3f) texels, "
                  "conditioning %.3f, %.2f px per texel",
                  samples, unresolved, medianTexels, medianAbsTexels, p95AbsTexels, medianAbsPixels, p95AbsPixels,
                  medianAbsCoarser, p95AbsCoarser, growthTexels, shiftTexels.x, shiftTexels.y, conditioning, medianPixelsPerTexel);
    return buf;
}

namespace {

struct EdgeSample {
    double texels = 0, pixels = 0, expected = 0;  // signed distance; the normal offset's own share
    glm::dvec2 litNormal{0.0};                    // exact boundary normal toward the lit side, texel axes
    double pixelsPerTexel = 1;                    // sqrt(|det|) of the texel-to-screen Jacobian at q
    bool resolved = false;
};


EdgeSample measureOne(const RayCaster& casters, const RayCaster& everything, const CameraModel& cam, const Light& light,
                      const TexelGrid& g, const glm::dvec3& q, const glm::dvec3& n, uint32_t instance, const glm::dvec2& screen,
                      const EdgeOptions& o) {
    const double eps = casters.sceneScale() * 1e-5;
    const bool lit = casters.visibility(light, q, n, eps, 1) >= 0.5;
    EdgeSample s;
    const auto texelFlip = searchTangentPlane(casters, everything, light, g, q, n, instance, lit, o.searchTexels);
    s.resolved = texelFlip.has_value();
    const double texels = texelFlip ? texelFlip->first : o.searchTexels;
    s.texels = lit ? texels : -texels;
    const glm::dvec2 e = directionOf(texelFlip ? texelFlip->second : 0);
    s.litNormal = lit ? -e : e;
    // In pixels: on screen around the sample, through the reference camera (whatever surface the
    // ray meets, the exact answer there), out to 3 pixels in tenths of a pixel.
    auto onScreen = [&](double r, int k) { return screen + directionOf(k) * r; };
    auto litOnScreen = [&](const glm::dvec2& p) -> std::optional<bool> {
        const SurfaceSample hit = castOne(everything, cam, p.x, p.y);
        if (!hit.hit() || !inLightsReach(light, hit.p)) return std::nullopt;
        return casters.visibility(light, hit.p, hit.n, eps, 1) >= 0.5;
    };
    constexpr double kPixelRadius = 3.0;
    const auto pixelFlip = nearestFlip(onScreen, litOnScreen, lit, 0.1, kPixelRadius);
    const double pixels = pixelFlip ? pixelFlip->first : kPixelRadius;
    s.pixels = lit ? pixels : -pixels;
    // The normal offset slides the lookup by w across the rays: the rendered shadow is the exact
    // one moved by -w, so its boundary moves by -w . n along the lit normal.
    const glm::dvec3 l = towardLight(light, q);
    const glm::dvec3 w = (n - l * glm::dot(n, l)) * o.normalOffsetTexels;  // in texels
    s.expected = -glm::dot(glm::dvec2(glm::dot(w, g.u), glm::dot(w, g.v)), s.litNormal);
    // How many pixels a texel covers here (area scale of the texel-to-screen map).
    const auto pu = alongLightOntoPlane(light, q, n, g.u * g.texel), pv = alongLightOntoPlane(light, q, n, g.v * g.texel);
    if (pu && pv) {
        const glm::dvec2 ju = cam.project(*pu) - cam.project(q), jv = cam.project(*pv) - cam.project(q);
        s.pixelsPerTexel = std::sqrt(std::abs(ju.x * jv.y - ju.y * jv.x));
    }
    return s;
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

}  // namespace

EdgeMetrics measureEdges(const Comparison& c, const tools::AovImages& aov, const RayCaster& casters,
                         const RayCaster& everything, const CameraModel& cam, const Light& light, const TexelGridAt& grid,
                         const EdgeOptions& o) {
    PENUMBRA_CHECK(!softLight(light), "measureEdges: hard lights only");
    const uint32_t w = aov.width, h = aov.height;
    const double cosFlat = std::cos(glm::radians(1.0));
    // Pairs of neighbouring judged pixels on one flat surface, lit side, whose V straddles 0.5.
    struct Crossing { double x, y; uint32_t instance; };
    std::vector<Crossing> crossings;
    // Judged, lit side, and flat: every pixel of the same surface within 2 pixels has the same
    // normal (the searches run on the tangent plane, which a curved receiver leaves).
    auto judgedLitSide = [&](size_t i) {
        const SurfaceSample& s = c.surfaces[i];
        if (c.exact[i] < 0 || glm::dot(s.n, towardLight(light, s.p)) <= 0.02) return false;
        const int x = int(i % w), y = int(i / w);
        for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) {
                if (x + dx < 0 || y + dy < 0 || x + dx >= int(w) || y + dy >= int(h)) continue;
                const SurfaceSample& o2 = c.surfaces[size_t(y + dy) * w + size_t(x + dx)];
                if (o2.instance == s.instance && glm::dot(o2.n, s.n) < cosFlat) return false;
            }
        return true;
    };
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            if (!judgedLitSide(i)) continue;
            for (const auto& [dx, dy] : {std::pair{1u, 0u}, {0u, 1u}}) {
                if (x + dx >= w || y + dy >= h) continue;
                const size_t j = size_t(y + dy) * w + x + dx;
                if (!judgedLitSide(j) || c.surfaces[j].instance != c.surfaces[i].instance ||
                    glm::dot(c.surfaces[i].n, c.surfaces[j].n) < cosFlat)
                    continue;
                const double vi = aov.normalVisibility[i * 4 + 3], vj = aov.normalVisibility[j * 4 + 3];
                if ((vi >= 0.5) == (vj >= 0.5)) continue;
                const double f = std::clamp((0.5 - vi) / (vj - vi), 0.0, 1.0);
                crossings.push_back({x + 0.5 + f * dx, y + 0.5 + f * dy, c.surfaces[i].instance});
            }
        }
    std::vector<EdgeSample> samples(crossings.size());
    std::vector<uint8_t> valid(crossings.size(), 0);
    parallelFor(crossings.size(), [&](size_t k) {
        const SurfaceSample q = castOne(everything, cam, crossings[k].x, crossings[k].y);
        if (q.instance != crossings[k].instance) return;  // the sub-pixel ray slipped off the surface
        samples[k] = measureOne(casters, everything, cam, light, grid(q.p), q.p, q.n, q.instance, {crossings[k].x, crossings[k].y}, o);
        valid[k] = 1;
    });
    EdgeMetrics m;
    std::vector<double> signedT, absT, absP, absC, ppt;
    // Normal equations of residual = growth + shift . n over the resolved samples.
    glm::dmat3 ata(0.0);
    glm::dvec3 atb(0.0);
    for (size_t k = 0; k < samples.size(); ++k) {
        if (!valid[k]) continue;
        const EdgeSample& e = samples[k];
        ++m.samples;
        m.unresolved += !e.resolved;
        signedT.push_back(e.texels);
        absT.push_back(std::abs(e.texels));
        absP.push_back(std::abs(e.pixels));
        absC.push_back(std::min(std::abs(e.texels), std::abs(e.pixels)));
        ppt.push_back(e.pixelsPerTexel);
        if (!e.resolved) continue;
        const glm::dvec3 a(1.0, e.litNormal.x, e.litNormal.y);
        ata += glm::outerProduct(a, a);
        atb += a * (e.texels - e.expected);
    }
    m.medianTexels = quantile(signedT, 0.5);
    m.medianAbsTexels = quantile(absT, 0.5);
    m.p95AbsTexels = quantile(absT, 0.95);
    m.medianAbsPixels = quantile(absP, 0.5);
    m.p95AbsPixels = quantile(absP, 0.95);
    m.medianAbsCoarser = quantile(absC, 0.5);
    m.p95AbsCoarser = quantile(absC, 0.95);
    m.medianPixelsPerTexel = quantile(ppt, 0.5);
    if (m.samples > 0) {
        // The smallest eigenvalue of the normalised normal matrix (symmetric 3x3, by Jacobi sweeps):
        // near 0 when the edges seen have too few directions to tell a slide from a growth.
        glm::dmat3 a = ata / double(m.samples);
        for (int sweep = 0; sweep < 12; ++sweep)
            for (int p = 0; p < 2; ++p)
                for (int q = p + 1; q < 3; ++q) {
                    if (std::abs(a[q][p]) < 1e-15) continue;
                    const double theta = 0.5 * std::atan2(2 * a[q][p], a[q][q] - a[p][p]);
                    glm::dmat3 r(1.0);
                    r[p][p] = r[q][q] = std::cos(theta);
                    r[q][p] = std::sin(theta);
                    r[p][q] = -std::sin(theta);
                    a = glm::transpose(r) * a * r;
                }
        m.conditioning = std::min({a[0][0], a[1][1], a[2][2]});
    }
    if (std::abs(glm::determinant(ata)) > 1e-9) {
        const glm::dvec3 x = glm::inverse(ata) * atb;
        m.growthTexels = x.x;
        m.shiftTexels = {x.y, x.z};
    }
    return m;
}

}  // namespace penumbra::reference
