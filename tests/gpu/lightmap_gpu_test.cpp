// Light maps at run time, beside a dynamic shadow map: the dynamic ball darkens the light-mapped
// floor through the shadow map, and the static casters' shadows, already baked, are not applied a
// second time (the shadow map holds the dynamic casters only).
#include "gpu_fixture.h"

#include "bake.h"
#include "offscreen.h"
#include "reference.h"

using namespace penumbra;

class LightMapGpu : public penumbra::test::GpuTest {};

TEST_F(LightMapGpu, DynamicShadowsDarkenLightMappedFloorsAndStaticOnesAreNotDoubled) {
    const Scene input = *builtinScene("lightmapped");
    bake::BakeSettings bs;
    bs.texelSize = 0.05;
    auto baked = bake::bakeLightMap(input, bs);
    ASSERT_TRUE(baked) << baked.error().message;
    std::vector<float> texels(size_t(baked->map.width) * baked->map.height * 4);
    for (size_t i = 0; i < size_t(baked->map.width) * baked->map.height; ++i) {
        for (int c = 0; c < 3; ++c) texels[i * 4 + size_t(c)] = baked->map.irradiance[i * 3 + size_t(c)];
        texels[i * 4 + 3] = baked->map.visibility[i];
    }
    auto render = [&](bool dynamicShadows) {
        tools::RenderRequest req;
        req.width = 320;
        req.height = 180;
        req.aov = true;
        req.lightMap.enabled = true;
        req.lightMapWidth = baked->map.width;
        req.lightMapHeight = baked->map.height;
        req.lightMapTexels = &texels;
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
