// The shadow atlas (ShadowLightRequest::atlas) on the device: tiles that never overlap and stay
// inside the atlas whatever the lights ask for, lights that do not fit saying so, culled cube
// faces without tiles; and in the forward renderer, a moved caster redrawing the tiles of only the
// lights whose reach it enters or leaves, judged by the test's own sphere-box geometry, and with
// the static cache, copying their static tiles under it and still casting the ray cast's shadows.
#include "gpu_fixture.h"
#include "extreme_scenes.h"

#include "offscreen.h"
#include "shadow_accuracy.h"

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

// The static cache (ShadowAtlasInfo::staticCache): posts on a floor (static) and a dynamic box
// that moves 0.2 m every frame beside the middle post, under six spot and point lights reaching
// 3 m. Frame 0 draws each light's static tile and its atlas tile; every later frame copies the
// static tile of each light whose reach meets the box (the test's own sphere-box distance) and
// draws only the box on it: no static tile again. The selected spot sees both the post and the
// box: its V at the last frame, read from the copied tile, is judged against the ray cast of the
// last pose (acne 0, leaks at most 0.1%). Without the cache the same lights draw every caster
// again, with the same accuracy.
TEST_F(ShadowAtlasGpu, AStaticTileCopiedUnderAMovingCasterCastsEveryShadow) {
    Scene s;
    s.name = "atlas_static_cache";
    test::addBox(s, {0, -0.05, 0}, {12, 0.1, 12}, {0.8f, 0.8f, 0.8f}, true);
    for (int i = 0; i < 9; ++i) test::addBox(s, {-4.0 + 4.0 * (i % 3), 0.5, -4.0 + 4.0 * (i / 3)}, {0.4, 1.0, 0.4}, {0.5f, 0.5f, 0.6f});
    const uint32_t mover = test::addBox(s, {0.6, 0.3, 0.4}, {0.3, 0.6, 0.3}, {0.9f, 0.3f, 0.2f});
    s.instances[mover].dynamic = true;
    s.lights.push_back(test::sunFromElevation(60.0, 10.0));
    s.lights.back().castsShadow = false;
    s.lights.back().intensity *= 0.1f;
    const glm::dvec3 spots[6] = {{0.7, 2.2, 0.2}, {-2.5, 2.0, 0.5}, {2.8, 2.0, -3.0}, {-3.5, 2.0, -3.5}, {3.5, 2.0, 3.5}, {-0.5, 2.0, -2.6}};
    for (int k = 0; k < 6; ++k) {
        Light l;
        l.type = k % 2 ? LightType::Point : LightType::Spot;
        l.position = spots[k];
        l.direction = {0.0, -1.0, 0.0};
        l.outerConeAngle = 0.8f;
        l.innerConeAngle = 0.6f;
        l.range = 3.0f;
        l.intensity = 3.0f;
        s.lights.push_back(l);
    }
    s.cameras.push_back(test::lookAt({0.5, 7.0, 5.0}, {0.3, 0.0, 0.0}, 0.1, 50.0));
    const glm::dvec3 half{0.15, 0.3, 0.15};
    auto boxAt = [&](int f) { return glm::dvec3(0.6 + 0.2 * f, 0.3, 0.4); };
    constexpr int kFrames = 4;
    auto poseAt = [&](double t) -> Result<Scene> {
        Scene p = s;
        p.instances[mover].worldFromObject = glm::translate(glm::dmat4(1.0), boxAt(int(std::lround(t)))) * glm::scale(glm::dmat4(1.0), 2.0 * half);
        return p;
    };
    const Scene first = *poseAt(0.0), last = *poseAt(kFrames - 1);
    // The lights the box reaches in any of its poses, by the test's own geometry; their tiles.
    size_t reachedTiles = 0, reachedLights = 0, lightsWithTiles = 0;
    for (size_t l = 1; l < s.lights.size(); ++l) {
        double d = 1e9;
        for (int f = 0; f < kFrames; ++f) d = std::min(d, distanceToBox(s.lights[l].position, boxAt(f) - half, boxAt(f) + half));
        if (d <= double(s.lights[l].range)) ++reachedLights;
    }
    for (bool cache : {true, false}) {
        tools::RenderRequest req;
        req.light = 1;  // the spot beside the middle post and the box
        req.moreLights = tools::lightsBeside(first, 1);
        req.listSelectedLight = true;
        req.staticShadowCache = cache;
        req.frames = kFrames;
        req.poseAt = poseAt;
        req.frameSeconds = 1.0;
        test::JudgeOptions o;
        o.width = 640;
        o.height = 360;
        o.truth = &last;
        const test::Judged j = test::judge(first, std::string("static_cache_") + (cache ? "on" : "off"), req, o);
        ASSERT_TRUE(j.ok);
        ASSERT_EQ(j.frame.frameLog.size(), size_t(kFrames));
        const tools::FrameShadowLog& f0 = j.frame.frameLog[0];
        lightsWithTiles = reachedTiles = 0;
        EXPECT_TRUE(f0.inAtlas[0]) << "the selected light is listed";
        for (size_t k = 0; k < f0.lightPasses.size(); ++k) lightsWithTiles += f0.inAtlas[k] && f0.lightPasses[k] > 0;
        // Frame 0: every light's tiles drawn whole; with the cache, the lights with both kinds of
        // caster in reach (those the box reaches, its first pose included) their static tiles too.
        uint32_t tiles0 = 0;
        for (uint32_t t : f0.lightPasses) tiles0 += t;
        EXPECT_EQ(f0.atlas.tilesDrawn, tiles0);
        EXPECT_EQ(f0.atlas.tilesCopied, 0u);
        EXPECT_EQ(f0.atlas.staticTilesDrawn > 0, cache);
        for (int f = 1; f < kFrames; ++f) {
            const tools::FrameShadowLog& log = j.frame.frameLog[size_t(f)];
            uint32_t redrawn = 0, redrawnLights = 0;
            for (size_t k = 0; k < log.lightPasses.size(); ++k) {
                redrawn += log.lightPasses[k];
                redrawnLights += log.lightPasses[k] > 0;
            }
            EXPECT_LE(redrawnLights, reachedLights) << "frame " << f << ": only lights the box reaches redraw";
            EXPECT_GT(redrawnLights, 0u) << "frame " << f;
            EXPECT_EQ(log.atlas.tilesDrawn, redrawn) << "frame " << f;
            EXPECT_EQ(log.atlas.staticTilesDrawn, 0u) << "frame " << f << ": the static casters did not change";
            EXPECT_EQ(log.atlas.tilesCopied, cache ? redrawn : 0u) << "frame " << f;
            if (f == kFrames - 1) reachedTiles = redrawn;
        }
        const reference::ShadowMetrics& m = j.cmp.metrics;
        std::printf("static cache %s: %zu lights with tiles, %zu the box reaches, last frame %zu tiles %s; %s\n", cache ? "on" : "off",
                    lightsWithTiles, reachedLights, reachedTiles, cache ? "copied and overdrawn" : "drawn whole", m.describe().c_str());
        EXPECT_EQ(m.acne, 0u) << m.describe() << test::whereWrong(j);
        EXPECT_LE(m.leakFraction, 0.001) << m.describe() << test::whereWrong(j);
        EXPECT_GT(m.shadowed, 500u) << "the post's and the box's shadows must be in view";
        EXPECT_LT(reachedLights, 6u) << "the test needs lights the box does not reach";
    }
}
