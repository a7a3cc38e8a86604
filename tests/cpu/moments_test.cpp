// The moment shadow map reconstruction (shaders/include/penumbra_moments.glsl), run on the CPU:
// the shader's own text compiled as C++ over GLM, judged against depth distributions whose
// occluded fraction is known exactly (moments summed in double precision here).
#include <glm/glm.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace msm {
using glm::mix;
using glm::vec4;
// GLSL's float literals are doubles in C++: the overloads the shader's calls then need.
inline float clamp(float x, double lo, double hi) { return float(std::clamp(double(x), lo, hi)); }
inline float max(float a, double b) { return float(std::max(double(a), b)); }
inline float sqrt(float x) { return std::sqrt(x); }
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wfloat-conversion"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#include "penumbra_moments.glsl"
#pragma GCC diagnostic pop
}  // namespace msm

namespace {

struct Atom {
    double z, weight;
};

// The filtered moments of a depth distribution: each depth's moments as the moment pass makes
// them (penumbraMomentsOf), averaged in double as a blur over that many texels would.
glm::vec4 momentsOf(const std::vector<Atom>& atoms) {
    double sum = 0;
    glm::dvec4 m(0.0);
    for (const Atom& a : atoms) {
        sum += a.weight;
        m += a.weight * glm::dvec4(msm::penumbraMomentsOf(float(a.z)));
    }
    return glm::vec4(m / sum);
}

constexpr float kBias = 3e-7f;  // ShadowSettings::momentBias's default

}  // namespace

// One occluder over part of a receiver's filter footprint, the receiver's own surface the rest:
// the moments of two depths determine the occluded fraction exactly, and the reconstruction
// gives it back at the receiver (just in front of its own depth, as the light pass's slope bias
// and the normal offset place it).
TEST(MomentShadowMaps, TwoDepthsGiveTheOccludedFractionBack) {
    double worst = 0;
    for (double z1 : {0.05, 0.3, 0.6})
        for (double gap : {0.05, 0.2, 0.35})
            for (double p : {0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0}) {
                const double z2 = z1 + gap;
                const glm::vec4 b = momentsOf({{z1, p}, {z2, 1 - p}});
                const float v = msm::penumbraMomentVisibility(b, float(z2 - 1e-4), kBias, 0.0f);
                ASSERT_TRUE(std::isfinite(v)) << z1 << " " << gap << " " << p;
                worst = std::max(worst, std::abs(double(v) - (1 - p)));
                EXPECT_NEAR(v, 1 - p, 0.03) << "occluder at " << z1 << " over " << p << " of a receiver at " << z2;
            }
    std::printf("two depths: worst |V - (1 - p)| %.4f\n", worst);
}

// A receiver behind a single depth is in its umbra (no light leaks through), one in front of
// every depth is lit, and a flat region (one depth everywhere: the singular Hankel matrix the
// bias exists for, the cleared far plane included) is neither NaN nor dark on its own surface.
TEST(MomentShadowMaps, UmbraStaysDarkAndLitStaysLit) {
    for (double z : {0.0, 0.01, 0.2, 0.5, 0.9, 0.99, 1.0}) {
        const glm::vec4 b = momentsOf({{z, 1}});
        const float self = msm::penumbraMomentVisibility(b, float(z), kBias, 0.0f);
        EXPECT_TRUE(std::isfinite(self)) << z;
        EXPECT_GT(self, 0.99f) << "a flat surface at " << z << " darkens itself";
        for (double behind : {0.0035, 0.05, 0.1, 0.5}) {  // 0.0035: 5 cm over a sun's 15 m depth range
            if (z + behind > 1.0) continue;
            const float v = msm::penumbraMomentVisibility(b, float(z + behind), kBias, 0.0f);
            EXPECT_LT(v, 0.02f) << "light leaks " << behind << " behind an occluder at " << z;
        }
        if (z >= 0.05) {
            EXPECT_GT(msm::penumbraMomentVisibility(b, float(z - 0.05), kBias, 0.0f), 0.999f) << z;
        }
    }
}

// Light bleeding reduction maps visibility v to (v - c) / (1 - c), clamped; and more moment
// bias leaks more light at a close receiver (the trade the knob makes, docs/shadow-maps.md).
TEST(MomentShadowMaps, BleedReductionAndBiasAreTheTradesTheyClaim) {
    const glm::vec4 half = momentsOf({{0.3, 0.5}, {0.6, 0.5}});
    const float v = msm::penumbraMomentVisibility(half, 0.6f - 1e-4f, kBias, 0.0f);
    const float cut = msm::penumbraMomentVisibility(half, 0.6f - 1e-4f, kBias, 0.25f);
    EXPECT_NEAR(cut, (v - 0.25f) / 0.75f, 1e-5f);
    EXPECT_EQ(msm::penumbraMomentVisibility(momentsOf({{0.3, 1}}), 0.7f, kBias, 0.25f), 0.0f);
    const glm::vec4 one = momentsOf({{0.5, 1}});
    const float tight = msm::penumbraMomentVisibility(one, 0.505f, 1e-6f, 0.0f);
    const float loose = msm::penumbraMomentVisibility(one, 0.505f, 1e-4f, 0.0f);
    EXPECT_LT(tight, 0.01f) << "a receiver 0.005 of the depth range behind its occluder";
    EXPECT_LT(tight, loose) << "more bias must leak more light behind a close occluder";
}

// A perspective map's stored depth back to linear depth between its planes, within what a
// float's rounding of the stored depth allows (a few ulps of z are d^2 / (n (f - n)) of t each).
TEST(MomentShadowMaps, PerspectiveDepthIsLinearised) {
    for (double n : {0.01, 0.5})
        for (double f : {10.0, 1000.0})
            for (double t : {0.0, 0.001, 0.25, 0.5, 0.99, 1.0}) {
                const double d = n + (f - n) * t;
                const double stored = f * (d - n) / ((f - n) * d);  // Vulkan's 0..1 perspective depth
                const double tolerance = 1e-5 + 4.0 * 6e-8 * d * d / (n * (f - n));
                EXPECT_NEAR(msm::penumbraMomentLinear(float(stored), float(n), float(f)), t, tolerance) << n << " " << f << " " << t;
            }
}
