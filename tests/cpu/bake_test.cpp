// Light-map baking against independent truth: a plane under a point light against the analytic
// irradiance I cos(theta) / r^2; a box on the plane against an exact segment-box test written here;
// chart seams; determinism across thread counts; bad input.
#include "bake.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <map>

using namespace penumbra;

namespace {

Scene planeUnderLamp(bool withBox) {
    Scene s;
    s.name = withBox ? "box_on_plane" : "plane";
    s.meshes.push_back(makePlane(2.0f));
    s.materials.push_back(Material{});
    MeshInstance plane;
    s.instances.push_back(plane);
    if (withBox) {
        s.meshes.push_back(makeBox({0.3f, 0.3f, 0.3f}));
        MeshInstance box;
        box.mesh = 1;
        box.worldFromObject = glm::translate(glm::dmat4(1.0), {0.4, 0.3, -0.2});
        s.instances.push_back(box);
    }
    Light l;
    l.type = LightType::Point;
    l.position = {0.1, 1.5, 0.05};
    l.intensity = 10.0f;
    s.lights.push_back(l);
    return s;
}

// Exact: does the segment p -> q cross the box [lo, hi]? (slab method)
bool segmentHitsBox(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& lo, const glm::dvec3& hi) {
    const glm::dvec3 d = q - p;
    double t0 = 1e-9, t1 = 1 - 1e-9;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-15) {
            if (p[a] < lo[a] || p[a] > hi[a]) return false;
            continue;
        }
        double ta = (lo[a] - p[a]) / d[a], tb = (hi[a] - p[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return false;
    }
    return true;
}

}  // namespace

TEST(Bake, PlaneTexelsEqualTheAnalyticIrradiance) {
    const Scene s = planeUnderLamp(false);
    bake::BakeSettings settings;
    settings.texelSize = 0.05;
    settings.cluster = false;
    auto baked = bake::bakeLightMap(s, settings);
    ASSERT_TRUE(baked) << baked.error().message;
    const bake::LightMap& m = baked->map;
    const Light& l = s.lights[0];
    size_t checked = 0;
    double worst = 0;
    for (size_t i = 0; i < m.coverage.size(); ++i) {
        if (m.coverage[i] < 1) continue;
        const glm::dvec3 p(m.position[i * 3], m.position[i * 3 + 1], m.position[i * 3 + 2]);
        ASSERT_NEAR(p.y, 0.0, 1e-6);
        const glm::dvec3 d = l.position - p;
        const double r2 = glm::dot(d, d);
        const double expected = double(l.intensity) * (d.y / std::sqrt(r2)) / r2;  // I cos(theta) / r^2
        const double rel = std::abs(double(m.irradiance[i * 3]) - expected) / expected;
        worst = std::max(worst, rel);
        ++checked;
    }
    std::printf("plane: %zu texels, worst relative error %.2e (tolerance 1%%)\n", checked, worst);
    EXPECT_GT(checked, 5000u);
    EXPECT_LE(worst, 0.01);
}

TEST(Bake, ShadowedTexelsMatchAnExactSegmentBoxTest) {
    const Scene s = planeUnderLamp(true);
    bake::BakeSettings settings;
    settings.texelSize = 0.02;
    settings.cluster = false;
    auto baked = bake::bakeLightMap(s, settings);
    ASSERT_TRUE(baked) << baked.error().message;
    const bake::LightMap& m = baked->map;
    const glm::dvec3 lo(0.1, 0.0, -0.5), hi(0.7, 0.6, 0.1), light = s.lights[0].position;
    size_t judged = 0, wrong = 0, shadowed = 0;
    for (size_t i = 0; i < m.coverage.size(); ++i) {
        if (m.coverage[i] < 1 || m.normal[i * 3 + 1] < 0.99f) continue;  // the plane's texels
        const glm::dvec3 p(m.position[i * 3], m.position[i * 3 + 1], m.position[i * 3 + 2]);
        if (p.y > 1e-6) continue;  // the box's top face
        const bool blocked = segmentHitsBox(p, light, lo, hi);
        // Away from the shadow's edge: the same answer one texel to either side.
        bool edge = false;
        for (const glm::dvec3& o : {glm::dvec3(0.02, 0, 0), glm::dvec3(-0.02, 0, 0), glm::dvec3(0, 0, 0.02), glm::dvec3(0, 0, -0.02)})
            edge |= segmentHitsBox(p + o, light, lo, hi) != blocked;
        const bool insideBox = p.x > lo.x - 0.02 && p.x < hi.x + 0.02 && p.z > lo.z - 0.02 && p.z < hi.z + 0.02;
        if (edge || insideBox) continue;
        ++judged;
        shadowed += blocked;
        wrong += (m.visibility[i] < 0.5f) != blocked;
        if (blocked) {
            EXPECT_EQ(m.irradiance[i * 3], 0.0f);
        }
    }
    std::printf("box: %zu plane texels judged, %zu in shadow, %zu wrong\n", judged, shadowed, wrong);
    EXPECT_GT(shadowed, 200u);
    EXPECT_EQ(wrong, 0u);
}

TEST(Bake, ChartSeamsAgreeAndBakesAreDeterministic) {
    Scene s = planeUnderLamp(false);
    s.meshes.push_back(makeSphere(0.4f, 24, 12));
    MeshInstance ball;
    ball.mesh = 1;
    ball.worldFromObject = glm::translate(glm::dmat4(1.0), {0.0, 0.6, 0.0});
    s.instances.push_back(ball);
    bake::BakeSettings settings;
    settings.texelSize = 0.02;
    settings.threads = 1;
    auto a = bake::bakeLightMap(s, settings);
    settings.threads = 4;
    auto b = bake::bakeLightMap(s, settings);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(*bake::encodeLightMapExr(a->map), *bake::encodeLightMapExr(b->map)) << "same input, same bytes";
    EXPECT_GT(a->map.charts, 4u) << "the sphere splits into several charts";
    // Seams: bilinear filtering at a chart's edge reads the padding texels next to it; each of
    // those must hold a value within the range of the chart texels around it (no bleeding from
    // another chart or from the empty atlas), within 1e-6 relative.
    const bake::LightMap& m = a->map;
    size_t border = 0, bleeding = 0;
    for (uint32_t y = 1; y + 1 < m.height; ++y)
        for (uint32_t x = 1; x + 1 < m.width; ++x) {
            const size_t i = size_t(y) * m.width + x;
            if (m.coverage[i] > 0) continue;
            double lo = 1e300, hi = -1e300;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const size_t j = size_t(int(y) + dy) * m.width + size_t(int(x) + dx);
                    if (m.coverage[j] < 1) continue;
                    lo = std::min(lo, double(m.irradiance[j * 3]));
                    hi = std::max(hi, double(m.irradiance[j * 3]));
                }
            if (lo > hi) continue;  // not next to a chart
            ++border;
            const double v = m.irradiance[i * 3], tol = 1e-6 * std::max(1.0, hi);
            bleeding += v < lo - tol || v > hi + tol;
        }
    std::printf("seams: %zu padding texels beside charts, %zu outside their chart's range\n", border, bleeding);
    EXPECT_GT(border, 1000u);
    EXPECT_EQ(bleeding, 0u);
}

TEST(Bake, BadInputIsAClearError) {
    Scene s = planeUnderLamp(false);
    s.lights.clear();
    auto r = bake::bakeLightMap(s, {});
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("no static light"), std::string::npos);
    bake::BakeSettings bad;
    bad.texelSize = 0;
    EXPECT_FALSE(bake::bakeLightMap(planeUnderLamp(false), bad));
    bad.texelSize = 1e-5;
    bad.maxSize = 256;
    auto big = bake::bakeLightMap(planeUnderLamp(false), bad);
    ASSERT_FALSE(big);
    EXPECT_NE(big.error().message.find("do not fit"), std::string::npos);
}
