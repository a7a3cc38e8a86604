// Stability over frames: a camera moving in sub-texel steps must not make shadows shimmer (the
// fraction of world points whose visibility flips between frames), and a slowly moving sun must
// move the shadow edge with the truth at every step. Thresholds are stated with each check.
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"
#include "extreme_scenes.h"

#include "offscreen.h"
#include "reference.h"

using namespace penumbra;

namespace {
tools::RenderResult render(const Scene& s) {
    tools::RenderRequest req;
    req.width = 320;
    req.height = 180;
    req.aov = true;
    req.shadows.cache = false;
    auto r = tools::renderOffscreen(test::device(), s, req);
    EXPECT_TRUE(r) << (r ? "" : r.error().describe());
    return r ? std::move(*r) : tools::RenderResult{};
}
}  // namespace

class Stability : public penumbra::test::GpuTest {};

TEST_F(Stability, SubTexelCameraStepsDoNotShimmer) {
    Scene s = *builtinScene("default");
    ShadowSettings probe;
    const ShadowPlan plan = planShadow(s.lights[0], {s.worldBounds(), s.worldBounds()}, s.cameras[0], 320, 180, probe, true);
    const double texel = plan.texelWorld[0];
    tools::RenderResult prev = render(s);
    size_t compared = 0, flipped = 0;
    for (int step = 1; step <= 8; ++step) {
        const glm::dvec3 d(0.3 * texel, 0.0, 0.17 * texel);
        s.cameras[0].position += d;
        s.cameras[0].target += d;
        tools::RenderResult cur = render(s);
        const glm::dmat4 prevClip = prev.proj * prev.view;
        const uint32_t w = cur.aov.width, h = cur.aov.height;
        for (size_t i = 0; i < size_t(w) * h; ++i) {
            if (cur.aov.relative[i * 4 + 3] < 0.5f) continue;
            const glm::dvec3 p = glm::dvec3(cur.aov.relative[i * 4], cur.aov.relative[i * 4 + 1], cur.aov.relative[i * 4 + 2]) + cur.aov.origin;
            const glm::dvec4 c = prevClip * glm::dvec4(p, 1.0);
            const int x = int((c.x / c.w + 1) * 0.5 * w), y = int((c.y / c.w + 1) * 0.5 * h);
            if (x < 0 || y < 0 || x >= int(w) || y >= int(h)) continue;
            const size_t j = size_t(y) * w + size_t(x);
            const glm::dvec3 q = glm::dvec3(prev.aov.relative[j * 4], prev.aov.relative[j * 4 + 1], prev.aov.relative[j * 4 + 2]) + prev.aov.origin;
            if (prev.aov.relative[j * 4 + 3] < 0.5f || glm::length(p - q) > 0.25 * texel) continue;  // the same surface point
            ++compared;
            flipped += (cur.aov.normalVisibility[i * 4 + 3] >= 0.5f) != (prev.aov.normalVisibility[j * 4 + 3] >= 0.5f);
        }
        prev = std::move(cur);
    }
    const double shimmer = double(flipped) / double(std::max<size_t>(compared, 1));
    std::printf("shimmer: %zu of %zu world points flipped visibility over 8 sub-texel steps (%.4f%%)\n", flipped, compared, shimmer * 100);
    EXPECT_GT(compared, 10000u);
    EXPECT_LE(shimmer, 0.001) << "at most 0.1% of points may flip (resampling at the shadow edge)";
}

TEST_F(Stability, ASlowlyMovingSunMovesTheEdgeWithTheTruth) {
    Scene s = *builtinScene("cube_on_plane");
    auto caster = reference::RayCaster::create(s);
    ASSERT_TRUE(caster);
    long prevRendered = -1, prevExact = -1;
    double worstStep = 0;
    for (int step = 0; step <= 10; ++step) {
        s.lights[0] = test::sunFromElevation(55.0 + 0.05 * step, 30.0);
        const tools::RenderResult r = render(s);
        const auto m = reference::compareVisibility(r.aov, **caster, s.lights[0]);
        long shadowed = 0;
        for (size_t i = 0; i < size_t(r.aov.width) * r.aov.height; ++i)
            shadowed += r.aov.position[i * 4 + 3] > 0.5f && r.aov.normalVisibility[i * 4 + 3] < 0.5f;
        const long exact = long(m.shadowed);
        // The edge follows the truth at every step: mismatch at most 0.2%, no acne, no leak.
        EXPECT_LE(m.mismatch, 0.002) << "step " << step << ": " << m.describe();
        EXPECT_EQ(m.acne + m.leaks, 0u) << "step " << step;
        if (prevRendered >= 0) {
            // And it moves as the truth moves: per step, the change in shadowed pixels differs from
            // the exact change by at most 25 pixels (a 0.05-degree step moves the edge ~1 px).
            worstStep = std::max(worstStep, double(std::labs((shadowed - prevRendered) - (exact - prevExact))));
        }
        prevRendered = shadowed;
        prevExact = exact;
    }
    std::printf("slow sun: worst per-step difference from the exact change: %.0f px\n", worstStep);
    EXPECT_LE(worstStep, 25.0);
}
