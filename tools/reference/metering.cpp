#include "metering.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace penumbra::reference {

// KHR_lights_punctual attenuation (the renderer's penumbra_lights.glsl, here in double).
double attenuation(const Light& l, const glm::dvec3& p) {
    if (l.type == LightType::Directional) return 1.0;
    const glm::dvec3 d = l.position - p;
    const double dist2 = std::max(glm::dot(d, d), 1e-8);
    double att = 1.0 / dist2;
    if (l.range > 0) att *= std::clamp(1.0 - dist2 * dist2 / std::pow(double(l.range), 4.0), 0.0, 1.0);
    if (l.type == LightType::Spot) {
        const double cd = glm::dot(glm::normalize(l.direction), -glm::normalize(d));
        const double co = std::cos(double(l.outerConeAngle)), ci = std::cos(double(l.innerConeAngle));
        const double t = std::clamp((cd - co) / std::max(ci - co, 1e-4), 0.0, 1.0);
        att *= t * t;
    }
    return att;
}

double unoccludedIlluminance(const Light& l, const glm::dvec3& p, const glm::dvec3& n) {
    const glm::dvec3 toLight = l.type == LightType::Directional ? -glm::normalize(l.direction) : glm::normalize(l.position - p);
    const double ndotl = glm::dot(n, toLight);
    if (ndotl <= 0) return 0.0;
    const double luminance = 0.2126 * double(l.color.r) + 0.7152 * double(l.color.g) + 0.0722 * double(l.color.b);
    return double(l.intensity) * luminance * attenuation(l, p) * ndotl;
}

MeterResult meterExposure(const RayCaster& occluders, const RayCaster& everything, std::span<const Light> lights,
                          const glm::dmat4& viewFromWorld, const glm::dmat4& clipFromView, uint32_t width, uint32_t height,
                          double percentile, uint32_t grid) {
    MeterResult out;
    const glm::dmat4 worldFromClip = glm::inverse(clipFromView * viewFromWorld);
    const glm::dvec3 eye(glm::inverse(viewFromWorld)[3]);
    const uint32_t gx = grid, gy = std::max(1u, uint32_t(std::lround(double(grid) * height / width)));
    std::vector<double> lux;
    for (uint32_t y = 0; y < gy; ++y) {
        for (uint32_t x = 0; x < gx; ++x) {
            const glm::dvec2 ndc(2.0 * (x + 0.5) / gx - 1.0, 2.0 * (y + 0.5) / gy - 1.0);
            // Two points on the pixel's ray (clip depths 1/4 and 3/4: finite for any projection).
            glm::dvec4 a = worldFromClip * glm::dvec4(ndc, 0.25, 1.0), b = worldFromClip * glm::dvec4(ndc, 0.75, 1.0);
            const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
            glm::dvec3 dir = pb - pa;
            const glm::dvec3 origin = std::abs(glm::dot(glm::normalize(dir), glm::normalize(pa - eye))) > 0.999999 ? eye : pa;
            dir = glm::normalize(dir);
            const auto hit = everything.intersect(origin, dir);
            if (!hit) continue;
            ++out.samples;
            const glm::dvec3 p = origin + dir * hit->t;
            const glm::dvec3 n = glm::dot(hit->normal, dir) < 0 ? hit->normal : -hit->normal;
            double e = 0;
            for (const Light& l : lights) {
                const double unoccluded = unoccludedIlluminance(l, p, n);
                if (unoccluded <= 0) continue;
                const glm::dvec3 toLight = l.type == LightType::Directional ? -glm::normalize(l.direction) : glm::normalize(l.position - p);
                const double reach = l.type == LightType::Directional ? 1e30 : glm::length(l.position - p);
                const double offset = 1e-4 * std::max(1.0, occluders.sceneScale());
                if (l.castsShadow && occluders.occluded(p + n * offset, toLight, reach - offset)) continue;
                e += unoccluded;
            }
            if (e > 0) {
                ++out.lit;
                lux.push_back(e);
            }
        }
    }
    if (lux.empty()) return out;
    const size_t k = std::min(lux.size() - 1, size_t(std::ceil(std::clamp(percentile, 1e-6, 1.0) * double(lux.size()))) - 1);
    std::nth_element(lux.begin(), lux.begin() + long(k), lux.end());
    out.percentileLux = lux[k];
    out.exposure = float(1.0 / lux[k]);
    return out;
}

}  // namespace penumbra::reference
