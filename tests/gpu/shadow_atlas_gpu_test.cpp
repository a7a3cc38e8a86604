// The shadow atlas (ShadowLightRequest::atlas) on the device: tiles that never overlap and stay
// inside the atlas whatever the lights ask for, lights that do not fit saying so, culled cube
// faces without tiles; and in the forward renderer, a moved caster redrawing the tiles of only the
// lights whose reach it enters or leaves, judged by the test's own sphere-box geometry.
#include "gpu_fixture.h"
#include "extreme_scenes.h"

#include "offscreen.h"

#include <penumbra/shadow_pass.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cstdio>

using namespace penumbra;

namespace {

// Whether two tiles share a texel.
bool overlap(const AtlasRect& a, const AtlasRect& b) {
    return a.x < b.x + b.size && b.x < a.x + a.size && a.y < b.y + b.size && b.y < a.y + a.size;
}

// Distance from `p` to the box [lo, hi] (0 inside).
double distanceToBox(const glm::dvec3& p, const glm::dvec3& lo, const glm::dvec3& hi) {
    return glm::length(p - glm::clamp(p, lo, hi));
}

}  // namespace

class ShadowAtlasGpu : public penumbra::test::GpuTest {};

TEST_F(ShadowAtlasGpu, TilesNeverOverlapStayInsideAndLightsThatDoNotFitSayWhy) {
    const Context& ctx = test::device().context();
    ShadowAtlasInfo info;
    info.size = 1024;  // a mebitexel: forty lights, half of them with five or six faces, cannot all fit
    info.minTile = 128;
    auto pass = ShadowPass::create(ctx, 2, ShadowPass::kDefaultBudgetBytes, info);
    ASSERT_TRUE(pass) << pass.error().describe();
    Scene s = test::casterField(2000, LightType::Spot);
    ShadowScene bounds;
    bounds.casters = s.worldBounds();
    bounds.receivers = s.worldBounds();
    const ShadowView view = shadowView(s.cameras[0], 640, 360);
    ShadowSettings settings;
    settings.resolution = 256;
    RenderGraph graph(&ctx);
    for (uint64_t frame = 1; frame <= 3; ++frame) {
        graph.reset();
        (*pass)->beginFrame(frame);
        std::vector<const ShadowLightOutputs*> outs;
        for (int k = 0; k < 40; ++k) {
            ShadowLightRequest r;
            r.id = uint64_t(k);
            r.light.type = k % 2 ? LightType::Spot : LightType::Point;
            r.light.position = {-8.0 + 0.4 * k, 2.0 + 0.05 * (k % 7), -6.0 + 0.3 * (k % 11)};
            r.light.direction = {0.0, -1.0, 0.0};
            r.light.outerConeAngle = 0.8f;
            r.light.range = 5.0f;
            r.settings = settings;
            r.settings.texelsPerPixel = 4.0f;
            r.scene = bounds;
            r.castersVersion = 1;
            r.atlas = true;
            auto planned = (*pass)->plan(view, r);
            ASSERT_TRUE(planned) << planned.error().describe();
            outs.push_back(*planned);
        }
        (*pass)->placeAtlasTiles();
        std::vector<AtlasRect> all;
        size_t withTiles = 0, without = 0;
        uint64_t area = 0;
        for (const ShadowLightOutputs* o : outs) {
            ASSERT_TRUE(o->inAtlas);
            if (!o->plan.rendered) {
                ++without;
                continue;
            }
            EXPECT_EQ(without, 0u) << "light " << o->id << " has tiles after a more important light went without";
        }
        without = 0;
        for (const ShadowLightOutputs* o : outs) {
            if (!o->plan.rendered) {
                ++without;
                EXPECT_NE(o->plan.reason.find("no room in the shadow atlas"), std::string::npos) << o->plan.reason;
                continue;
            }
            ++withTiles;
            for (uint32_t layer = 0; layer < o->plan.layers; ++layer) {
                const AtlasRect& t = o->tiles[layer];
                const bool drawn = (o->plan.faceMask >> layer) & 1u;
                EXPECT_EQ(t.size != 0, drawn) << "light " << o->id << " layer " << layer;
                if (!t.size) continue;
                EXPECT_EQ(t.size, o->plan.resolution) << "every tile of a light at its plan's side";
                EXPECT_EQ(t.size & (t.size - 1), 0u) << "a power of two";
                EXPECT_GE(t.size, info.minTile);
                EXPECT_LE(t.x + t.size, info.size);
                EXPECT_LE(t.y + t.size, info.size);
                for (const AtlasRect& other : all) EXPECT_FALSE(overlap(t, other)) << "light " << o->id << " layer " << layer;
                all.push_back(t);
                area += uint64_t(t.size) * t.size;
            }
        }
        EXPECT_LE(area, uint64_t(info.size) * info.size);
        EXPECT_GT(withTiles, 10u);
        EXPECT_GT(without, 0u) << "the test needs lights that do not fit";
        EXPECT_EQ((*pass)->atlasBytes(), size_t(info.size) * info.size * 4) << "the atlas is its own budget: D32, made once";
        std::printf("frame %llu: %zu lights with tiles, %zu without, %zu tiles, %.1f%% of the atlas\n", static_cast<unsigned long long>(frame),
                    withTiles, without, all.size(), 100.0 * double(area) / double(info.size * info.size));
        // The tiles are drawn on the device (validation on) the first frame; then kept.
        (*pass)->addPasses(graph);
        EXPECT_EQ((*pass)->atlasTilesDrawn(), frame == 1 ? all.size() : 0u);
        ASSERT_TRUE(graph.compile());
        ASSERT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) { EXPECT_TRUE(graph.execute(cmd)); }));
    }
}

TEST_F(ShadowAtlasGpu, AMovedCasterRedrawsOnlyTheTilesOfTheLightsItReaches) {
    // Posts on a floor, 24 point and spot lights reaching 2 m over them, and one dynamic box
    // that moves 0.6 m between the third and fourth frames.
    Scene s;
    s.name = "atlas_motion";
    test::addBox(s, {0, -0.05, 0}, {12, 0.1, 12}, {0.8f, 0.8f, 0.8f}, true);
    for (int i = 0; i < 9; ++i) test::addBox(s, {-4.0 + 4.0 * (i % 3), 0.5, -4.0 + 4.0 * (i / 3)}, {0.4, 1.0, 0.4}, {0.5f, 0.5f, 0.6f});
    const uint32_t mover = test::addBox(s, {0.6, 0.3, 0.4}, {0.3, 0.6, 0.3}, {0.9f, 0.3f, 0.2f});
    s.instances[mover].dynamic = true;
    s.lights.push_back(test::sunFromElevation(60.0, 10.0));
    s.lights.back().castsShadow = false;  // the selected light; the atlas lights are the others
    for (int k = 0; k < 24; ++k) {
        Light l;
        l.type = k % 2 ? LightType::Spot : LightType::Point;
        l.position = {-5.0 + 10.0 * (double(k % 6) + 0.5) / 6.0, 1.5, -5.0 + 10.0 * (double(k / 6) + 0.5) / 4.0};
        l.direction = {0.0, -1.0, 0.0};
        l.outerConeAngle = 1.2f;  // wide: a spot near the box sees it, the test's geometry judges by range
        l.range = 2.0f;
        l.intensity = 2.0f;
        s.lights.push_back(l);
    }
    s.cameras.push_back(test::lookAt({0.5, 12.0, 8.0}, {0.0, 0.0, 0.0}, 0.1, 50.0));
    tools::RenderRequest req;
    req.moreLights = tools::lightsBeside(s, 0);
    auto renderer = tools::FrameRenderer::create(test::device(), s, 320, 180, false, false, VK_FORMAT_D32_SFLOAT, &req);
    ASSERT_TRUE(renderer) << renderer.error().describe();
    const glm::dvec3 half{0.15, 0.3, 0.15};
    const glm::dvec3 before{0.6, 0.3, 0.4}, after{1.2, 0.3, 0.4};
    std::vector<tools::FrameShadowLog> logs;
    for (int f = 0; f < 5; ++f) {
        Scene posed = s;
        posed.instances[mover].worldFromObject = glm::translate(glm::dmat4(1.0), f >= 3 ? after : before) *
                                                 glm::scale(glm::dmat4(1.0), 2.0 * half);
        if (f == 0) s.instances[mover].worldFromObject = posed.instances[mover].worldFromObject;
        ASSERT_TRUE((*renderer)->uploadScene(posed));
        FrameView view;
        view.camera = s.cameras[0];
        view.width = 320;
        view.height = 180;
        Result<ForwardOutputs> out;
        ASSERT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) {
            out = (*renderer)->record(cmd, view, s.lights[0], ShadowSettings{}, false, {}, {}, {}, req.moreLights);
        }));
        ASSERT_TRUE(out) << out.error().describe();
        logs.push_back(tools::shadowLogOf(*out, (*renderer)->graph()));
    }
    // Frame 0 draws every light's tiles, frames 1 and 2 none; frame 3 (the move) those of the
    // lights whose range meets the box before or after it moved, frame 4 none again.
    size_t reached = 0, redrawn = 0;
    for (size_t l = 1; l < s.lights.size(); ++l) {
        const Light& L = s.lights[l];
        const double d = std::min(distanceToBox(L.position, before - half, before + half), distanceToBox(L.position, after - half, after + half));
        const bool inReach = d <= double(L.range);
        ASSERT_TRUE(logs[0].mapped[l]) << "light " << l;
        EXPECT_FALSE(logs[0].cached[l]);
        for (int f : {1, 2, 4}) EXPECT_TRUE(logs[size_t(f)].cached[l]) << "frame " << f << " light " << l;
        // The renderer's reach is conservative for spots (their cone, widened), exact for range.
        if (!inReach) {
            EXPECT_TRUE(logs[3].cached[l]) << "light " << l << " is " << d << " m from the box, beyond its range";
        } else if (L.type == LightType::Point) {
            EXPECT_FALSE(logs[3].cached[l]) << "light " << l << " reaches the box";
        }
        reached += inReach;
        redrawn += !logs[3].cached[l];
    }
    std::printf("the move: %zu of %zu lights reach the box, %zu redrew their tiles\n", reached, s.lights.size() - 1, redrawn);
    EXPECT_GT(reached, 0u);
    EXPECT_LT(reached, 6u) << "the test needs most lights out of the box's reach";
    EXPECT_EQ(redrawn, reached);
}
