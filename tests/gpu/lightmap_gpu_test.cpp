// Light maps at run time, beside a dynamic shadow map: the dynamic ball darkens the light-mapped
// floor through the shadow map, and the static casters' shadows, already baked, are not applied a
// second time (the shadow map holds the dynamic casters only).
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"

#include "bake.h"
#include "offscreen.h"
#include "reference.h"

#include <glm/gtc/matrix_transform.hpp>

using namespace penumbra;

namespace {
// A 320x180 frame with AOVs and the light map on.
tools::RenderRequest lightMapRequest(const bake::LightMap& map, const std::vector<float>& texels) {
    tools::RenderRequest req;
    req.width = 320;
    req.height = 180;
    req.aov = true;
    req.lightMap.enabled = true;
    req.lightMapWidth = map.width;
    req.lightMapHeight = map.height;
    req.lightMapTexels = &texels;
    return req;
}
}  // namespace

class LightMapGpu : public penumbra::test::GpuTest {};

TEST_F(LightMapGpu, DynamicShadowsDarkenLightMappedFloorsAndStaticOnesAreNotDoubled) {
    const Scene input = *builtinScene("lightmapped");
    bake::BakeSettings bs;
    bs.texelSize = 0.05;
    auto baked = bake::bakeLightMap(input, bs);
    ASSERT_TRUE(baked) << baked.error().message;
    const std::vector<float> texels = bake::runtimeTexels(baked->map);
    auto render = [&](bool dynamicShadows) {
        tools::RenderRequest req = lightMapRequest(baked->map, texels);
        req.shadows.enabled = dynamicShadows;
        auto r = tools::renderOffscreen(test::device(), baked->scene, req);
        EXPECT_TRUE(r) << (r ? "" : r.error().describe());
        return r ? std::move(*r) : tools::RenderResult{};
    };
    const tools::RenderResult with = render(true), without = render(false);
    (void)tools::writePng(test::outDir() + "/lightmap_dynamic.png", tools::encodeSrgb(with.linear));
    // The exact shadow of the dynamic ball alone, on the floor.
    Scene ballOnly = baked->scene;
    ballOnly.instances.clear();
    for (const MeshInstance& i : baked->scene.instances)
        if (i.dynamic) ballOnly.instances.push_back(i);
    auto ball = reference::RayCaster::create(ballOnly);
    ASSERT_TRUE(ball);
    const Light& lamp = baked->scene.lights[0];
    size_t inBallShadow = 0, darker = 0, elsewhere = 0, changed = 0;
    for (size_t i = 0; i < size_t(with.aov.width) * with.aov.height; ++i) {
        if (with.aov.position[i * 4 + 3] < 0.5f || with.aov.normalVisibility[i * 4 + 1] < 0.99f) continue;  // floor-like, facing up
        const glm::dvec3 p(with.aov.position[i * 4], with.aov.position[i * 4 + 1], with.aov.position[i * 4 + 2]);
        if (p.y > 0.01) continue;
        // Well inside or well outside the ball's shadow (10 cm from its edge).
        const double v = ball.value()->visibility(lamp, p, {0, 1, 0}, 1e-4, 1);
        bool nearEdge = false;
        for (const glm::dvec3& o : {glm::dvec3(0.1, 0, 0), glm::dvec3(-0.1, 0, 0), glm::dvec3(0, 0, 0.1), glm::dvec3(0, 0, -0.1)})
            nearEdge |= ball.value()->visibility(lamp, p + o, {0, 1, 0}, 1e-4, 1) != v;
        if (nearEdge) continue;
        const int a = with.linear.pixels[i * 4 + 1], b = without.linear.pixels[i * 4 + 1];
        if (v < 0.5) {
            ++inBallShadow;
            darker += a < b;
        } else {
            ++elsewhere;
            changed += std::abs(a - b) > 1;
        }
    }
    std::printf("ball shadow: %zu floor pixels, %zu darker with the dynamic map; elsewhere %zu pixels, %zu changed\n",
                inBallShadow, darker, elsewhere, changed);
    EXPECT_GT(inBallShadow, 100u);
    EXPECT_EQ(darker, inBallShadow) << "the dynamic ball must shadow the light-mapped floor";
    EXPECT_GT(elsewhere, 2000u);
    EXPECT_EQ(changed, 0u) << "the static shadows are in the light map only: the shadow map must not darken them again";
}

// A dynamic object does not take its lighting from the light map: it must still receive the
// static casters' shadows. The ball, moved behind the pillar as seen from the lamp, is shadowed
// exactly where the ray cast against every caster says; the light-mapped floor still takes only
// the dynamic casters from its shadow map (the test above).
TEST_F(LightMapGpu, DynamicObjectsReceiveTheStaticCastersShadows) {
    Scene input = *builtinScene("lightmapped");
    input.lights[0].radius = 0.0f;  // a hard lamp: visibility 0 or 1
    uint32_t ballIndex = UINT32_MAX;
    for (uint32_t i = 0; i < input.instances.size(); ++i)
        if (input.instances[i].dynamic) ballIndex = i;
    ASSERT_NE(ballIndex, UINT32_MAX);
    // Behind the pillar (at x 1.3, z -1.2) on the line from the lamp (above the origin).
    input.instances[ballIndex].worldFromObject = glm::translate(glm::dmat4(1.0), {1.75, 0.3, -1.6});
    bake::BakeSettings bs;
    bs.texelSize = 0.1;
    auto baked = bake::bakeLightMap(input, bs);
    ASSERT_TRUE(baked) << baked.error().message;
    const std::vector<float> texels = bake::runtimeTexels(baked->map);
    const tools::RenderRequest req = lightMapRequest(baked->map, texels);
    auto frame = tools::renderOffscreen(test::device(), baked->scene, req);
    ASSERT_TRUE(frame) << frame.error().describe();
    (void)tools::writePng(test::outDir() + "/lightmap_ball_behind_pillar.png", tools::encodeSrgb(frame->linear));
    auto everything = reference::RayCaster::create(baked->scene, false);
    auto casters = reference::RayCaster::create(baked->scene, true);
    ASSERT_TRUE(everything && casters);
    const auto picked = reference::pickInstances(**everything, frame->view, frame->proj, req.width, req.height);
    std::vector<uint8_t> ball(picked.size());
    for (size_t i = 0; i < picked.size(); ++i) ball[i] = picked[i] == ballIndex;
    const reference::ShadowMetrics m = reference::compareVisibility(frame->aov, **casters, baked->scene.lights[0], 1, 2, nullptr, &ball);
    std::printf("the dynamic ball behind the static pillar: %s\n", m.describe().c_str());
    EXPECT_GT(m.judged, 300u);
    EXPECT_GT(m.shadowed, 100u) << "the ball must be partly in the pillar's shadow, else the test proves nothing";
    EXPECT_EQ(m.leaks, 0u) << "static casters' shadows must fall on dynamic objects: " << m.describe();
    EXPECT_EQ(m.acne, 0u) << m.describe();
    EXPECT_LE(m.mismatch, 0.02) << m.describe();
}
