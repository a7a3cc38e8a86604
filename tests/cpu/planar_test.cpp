// Planar projection matrices against exact line-plane intersection in double precision, over a
// million random points and the edge cases. The matrices are used in float on the GPU, so each
// check applies them in float; tolerances are stated as multiples of float epsilon times the
// magnitudes involved.
#include <penumbra/planar.h>

#include <glm/gtc/matrix_transform.hpp>

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <random>

namespace { constexpr double kEps = double(FLT_EPSILON); }

using namespace penumbra;

namespace {

// The exact shadow of P on plane `pl` from light l = (x, y, z, w): the point where the line from
// the light through P (or along the light's direction) meets the plane.
glm::dvec3 exactShadow(const Plane& pl, const glm::dvec4& l, const glm::dvec3& p) {
    const glm::dvec3 dir = l.w == 0 ? -glm::dvec3(l) : p - glm::dvec3(l) / l.w;  // ray direction
    const double t = -pl.distance(p) / glm::dot(pl.normal, dir);
    return p + dir * t;
}

glm::dvec3 applyFloat(const glm::dmat4& m, const glm::dvec3& p) {
    const glm::vec4 r = glm::mat4(m) * glm::vec4(glm::vec3(p), 1.0f);
    return glm::dvec3(r) / double(r.w);
}

glm::dvec3 applyDouble(const glm::dmat4& m, const glm::dvec3& p) {
    const glm::dvec4 r = m * glm::dvec4(p, 1.0);
    return glm::dvec3(r) / r.w;
}

}  // namespace

TEST(Planar, DirectionalOntoZ0IsTheLecturesFormulaForAMillionPoints) {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-10, 10), h(0, 10);
    const Plane z0{{0, 0, 1}, 0};
    double worst = 0;
    for (int i = 0; i < 1000000; ++i) {
        const glm::dvec3 L(u(rng), u(rng), 0.5 + h(rng));  // toward the light, above the plane
        const glm::dvec3 P(u(rng), u(rng), h(rng));
        const glm::dmat4 m = *planarShadowDirectionalZ0(L);
        const double alpha = P.z / L.z;                      // S = P - alpha L
        const glm::dvec3 S = P - alpha * L;
        ASSERT_NEAR(S.z, 0.0, 1e-12);
        const glm::dvec3 exact = exactShadow(z0, glm::dvec4(L, 0), P);
        ASSERT_LT(glm::length(S - exact), 1e-9 * (1 + glm::length(S)));
        // In float: 8 epsilon of the magnitudes added.
        const double err = glm::length(applyFloat(m, P) - exact) / (glm::length(P) + glm::length(alpha * L));
        worst = std::max(worst, err);
        ASSERT_LE(err, 8 * kEps) << "point " << i;
    }
    std::printf("directional: worst relative error %.2e (tolerance %.2e)\n", worst, 8 * kEps);
}

TEST(Planar, BlinnPointLightMatrixMatchesTheIntersection) {
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> u(-10, 10), h(0, 1);
    const Plane z0{{0, 0, 1}, 0};
    double worst = 0;
    for (int i = 0; i < 1000000; ++i) {
        const glm::dvec3 L(u(rng), u(rng), 1 + 9 * h(rng));
        const glm::dvec3 P(u(rng), u(rng), L.z * 0.95 * h(rng));  // below the light
        const glm::dmat4 m = *planarShadowPointZ0(L);
        const glm::dvec3 exact = exactShadow(z0, glm::dvec4(L, 1), P);
        ASSERT_LT(glm::length(applyDouble(m, P) - exact), 1e-9 * (1 + glm::length(exact)));
        // Float: the division by (lz - z) amplifies rounding by lz / (lz - z) (at most 20 here).
        const double amplification = L.z / (L.z - P.z);
        const double err = glm::length(applyFloat(m, P) - exact) / ((glm::length(exact) + glm::length(L)) * amplification);
        worst = std::max(worst, err);
        ASSERT_LE(err, 16 * kEps) << "point " << i;
    }
    std::printf("point: worst scaled error %.2e (tolerance %.2e)\n", worst, 16 * kEps);
}

// The general matrix against the light ray itself: for random planes, suns and point lights, the
// shadow of P must be where the ray from the light through P (or along the sun's direction) meets
// the plane, solved here in double with no help from the module (exactShadow), and it must lie on
// that ray: on the plane, and collinear with the light and P. In float (as the GPU applies it) the
// error is bounded by 16 epsilon of the magnitudes, amplified near a point light as in Blinn's
// matrix by |l - p| / distance(P to the light along n) (<= 10 here: P stays 10% short of the light).
TEST(Planar, GeneralMatrixPutsEveryShadowWhereTheLightRayMeetsThePlane) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    double worstDouble = 0, worstFloat = 0;
    size_t checked = 0;
    for (int i = 0; i < 2000; ++i) {
        const Plane pl = *makePlane({u(rng), u(rng), u(rng)}, {5 * u(rng), 5 * u(rng), 5 * u(rng)});
        for (int kind = 0; kind < 2; ++kind) {
            glm::dvec4 light;
            if (kind == 0) light = glm::dvec4(pl.normal * 2.0 + glm::dvec3(u(rng), u(rng), u(rng)) * 0.5, 0.0);
            else light = glm::dvec4(-pl.normal * pl.d + pl.normal * (1.0 + std::abs(u(rng))) * 3.0 + glm::dvec3(u(rng), u(rng), u(rng)), 1.0);
            const glm::dmat4 general = *planarShadowMatrix(pl, light);
            for (int k = 0; k < 20; ++k) {
                const glm::dvec3 p(5 * u(rng), 5 * u(rng), 5 * u(rng));
                // P on the light's side of the plane and, for a point light, 10% short of it.
                const double h = pl.distance(p), hl = kind == 1 ? pl.distance(glm::dvec3(light)) : 1.0;
                if (h <= 0 || (kind == 1 && h >= hl * 0.9) || (kind == 0 && glm::dot(pl.normal, glm::dvec3(light)) <= 0)) continue;
                const glm::dvec3 exact = exactShadow(pl, light, p);
                ASSERT_NEAR(pl.distance(exact), 0.0, 1e-9 * (1 + glm::length(exact)));
                // On the ray: the direction from P to its shadow is the light ray's.
                const glm::dvec3 ray = kind == 0 ? -glm::dvec3(light) : p - glm::dvec3(light);
                ASSERT_LT(glm::length(glm::cross(glm::normalize(exact - p), glm::normalize(ray))), 1e-9);
                const double scale = glm::length(exact) + glm::length(p) + glm::length(glm::dvec3(light));
                const double amplification = kind == 1 ? hl / (hl - h) : 1.0;
                const double errD = glm::length(applyDouble(general, p) - exact) / scale;
                const double errF = glm::length(applyFloat(general, p) - exact) / (scale * amplification);
                worstDouble = std::max(worstDouble, errD);
                worstFloat = std::max(worstFloat, errF);
                ASSERT_LE(errD, 1e-12) << "plane " << i << " kind " << kind;
                ASSERT_LE(errF, 16 * kEps) << "plane " << i << " kind " << kind;
                ++checked;
            }
        }
    }
    EXPECT_GT(checked, 20000u);
    std::printf("general: %zu points, worst relative error %.2e in double, %.2e in float (tolerance %.2e)\n", checked,
                worstDouble, worstFloat, 16 * kEps);
}

TEST(Planar, EdgeCases) {
    const Plane ground = *makePlane({0, 1, 0}, {0, 0, 0});
    // Points at or above a point light would give anti-shadows: the clip distance rejects them.
    const glm::dvec4 bulb(0.2, 2.0, 0.1, 1.0);
    const PlanarClip clip = clipDistances(ground, bulb);
    EXPECT_GT(glm::dot(clip.beyondLight, glm::dvec4(0, 1.0, 0, 1)), 0.0);
    EXPECT_NEAR(glm::dot(clip.beyondLight, glm::dvec4(5, 2.0, 3, 1)), 0.0, 1e-12);  // at the light's height
    EXPECT_LT(glm::dot(clip.beyondLight, glm::dvec4(0, 2.5, 0, 1)), 0.0);          // above it
    EXPECT_LT(glm::dot(clip.lightSide, glm::dvec4(0, -0.5, 0, 1)), 0.0);           // under the receiver
    // A light on the plane is rejected; a light below it has the lit side below.
    EXPECT_FALSE(planarShadowMatrix(ground, {1, 0, 2, 1}));
    const PlanarClip below = clipDistances(ground, {0, -3, 0, 1});
    EXPECT_GT(glm::dot(below.lightSide, glm::dvec4(0, -1, 0, 1)), 0.0);
    // A sun 0.001 rad above the horizon: still exact, shadows 1000 times longer than tall.
    const glm::dvec3 grazing(std::cos(0.001), std::sin(0.001), 0);
    const glm::dmat4 g = *planarShadowMatrix(ground, glm::dvec4(grazing, 0));
    const glm::dvec3 top(0, 1, 0);
    const glm::dvec3 s = applyDouble(g, top);
    EXPECT_NEAR(s.x, -1.0 / std::tan(0.001), 1e-6);
    EXPECT_NEAR(applyFloat(g, top).x, s.x, 8 * kEps * std::abs(s.x));
    // A point light 1 mm above the tallest caster (1 m): the shadow of its top is 1000 times as far out.
    const glm::dvec4 close(0, 1.001, 0, 1);
    const glm::dvec3 tip = applyFloat(*planarShadowMatrix(ground, close), {0.01, 1.0, 0});
    EXPECT_NEAR(tip.x, 0.01 * 1.001 / 0.001, 0.01 * 1.001 / 0.001 * 1e-3);
    // A plane 100 km from the origin, camera-relative: millimetre-exact in float near the camera.
    const glm::dvec3 far(100000.0, 0.0, 100000.0);
    const Plane remote = *makePlane({0, 1, 0}, far);
    const glm::dvec4 sun(0.3, 1.0, 0.2, 0.0);
    const glm::dmat4 world = *planarShadowMatrix(remote, sun);
    const glm::dvec3 camera = far + glm::dvec3(3, 2, 4), p = far + glm::dvec3(0.5, 1.0, -0.25);
    const glm::dvec3 exact = exactShadow(remote, sun, p);
    const glm::dvec3 rel = applyFloat(cameraRelative(world, camera), p - camera) + camera;
    EXPECT_LT(glm::length(rel - exact), 1e-5);
    EXPECT_GT(glm::length(applyFloat(world, p) - exact), 1e-4) << "world-space floats are not enough there";
    // Degenerate input.
    EXPECT_FALSE(planarShadowDirectionalZ0({0, 0, 0}));
    EXPECT_FALSE(planarShadowDirectionalZ0({1, 1, 0}));
    EXPECT_FALSE(planarShadowPointZ0({std::nan(""), 0, 1}));
    EXPECT_FALSE(makePlane({0, 0, 0}, {0, 0, 0}));
    EXPECT_FALSE(planarShadowMatrix(ground, {0, 0, 0, 0}));
    EXPECT_NE(planarShadowMatrix(ground, {1, 0, 2, 1}).error().message.find("lies in the receiver plane"), std::string::npos);
}
