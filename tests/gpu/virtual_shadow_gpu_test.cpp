// Virtual shadow maps on the device (ShadowPass::planVirtual, through ForwardFrame::
// virtualShadows): the main pass shadowed by a sun's virtual shadow map, and the G-buffer mask it
// gives, judged against the ray-cast reference exactly as the same view with 4 cascades of
// 2048^2 D32 is (tests/gpu/shadow_accuracy.h), the pool 1024 pages of 128^2 D32: 64 MiB each
// (docs/shadow-maps.md, "Virtual shadow maps").
#include <penumbra/builtin_scenes.h>
#include "extreme_scenes.h"
#include "shadow_accuracy.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cstdio>

using namespace penumbra;

namespace {

// The clipmap the comparison uses: 16 levels from a pixel's footprint at the near plane
// (level0Extent 0), 128^2 pages of 128^2 texels a level, up to 4 texels across a pixel's
// footprint (fewer under page pressure, VirtualShadowOutputs::resolutionBias), a pool of 1024
// pages.
VirtualShadowInfo comparedInfo() {
    VirtualShadowInfo info;
    info.levels = 16;
    info.texelsPerPixel = 4;
    info.level0Extent = 0.0;
    return info;
}

// `frame` judged again with V from its virtual shadow map mask (the G-buffer path).
test::Judged judgedMask(const test::Judged& frame, const Scene& scene, const tools::RenderRequest& req) {
    test::Judged j = frame;
    j.name += "_mask";
    j.edgesMeasured = false;
    EXPECT_EQ(j.frame.virtualMask.size() * 4, j.frame.aov.normalVisibility.size()) << j.name << ": no mask read back";
    if (j.frame.virtualMask.size() * 4 != j.frame.aov.normalVisibility.size()) {
        j.ok = false;
        return j;
    }
    for (size_t i = 0; i < j.frame.virtualMask.size(); ++i) j.frame.aov.normalVisibility[i * 4 + 3] = j.frame.virtualMask[i];
    auto casters = reference::RayCaster::create(scene, true);
    auto everything = reference::RayCaster::create(scene, false);
    const auto camera = reference::CameraModel::of(scene.cameras[req.camera], j.frame.aov.width, j.frame.aov.height);
    j.cmp = reference::compareWithReference(j.frame.aov, **casters, **everything, camera, scene.lights[req.light]);
    (void)tools::writePng(test::outDir() + "/accuracy_" + j.name + "_compare.png", test::comparisonPicture(j));
    std::printf("%-24s %s\n", j.name.c_str(), j.cmp.metrics.describe().c_str());
    return j;
}

}  // namespace

class VirtualShadowGpu : public penumbra::test::GpuTest {};

TEST_F(VirtualShadowGpu, HalvesTheMismatchOfFourCascadesAtEqualMemory) {
    const std::vector<std::pair<std::string, Scene>> cases = {{"default", *builtinScene("default")},
                                                              {"grazing_poles", test::grazingPoles()},
                                                              {"deep_view", test::deepView()},
                                                              {"huge", test::scaled(*builtinScene("default"), 1000.0, "huge")}};
    for (const auto& [name, input] : cases) {
        Scene scene = input;
        for (Light& l : scene.lights) l.radius = l.angularRadius = 0;  // hard: exact visibility is 0 or 1
        // 1, 2 and 4 cascades at 64 MiB each: 4096^2, 2 x 2896^2 and 4 x 2048^2 D32.
        tools::RenderRequest req;
        size_t cascadeMismatches[3] = {};
        test::Judged cascades;
        for (const auto& [k, side] : {std::pair{1u, 4096u}, {2u, 2896u}, {4u, 2048u}}) {
            req.shadows.cascades = k;
            req.shadows.resolution = side;
            cascades = test::judge(scene, name + "_cascades" + std::to_string(k), req);
            ASSERT_TRUE(cascades.ok) << name << " " << k;
            cascadeMismatches[k / 2] = cascades.cmp.metrics.mismatches;
        }
        // Frame f's marks are read, and their pages drawn, in frame f + 2 (two frames in flight);
        // a pool that overflows at frame 2 reads one level coarser from then on: frame 4 shows it.
        req.frames = 5;
        req.virtualShadows = comparedInfo();
        req.virtualMask = true;
        const test::Judged virt = test::judge(scene, name + "_virtual", req);
        ASSERT_TRUE(virt.ok) << name;
        const test::Judged mask = judgedMask(virt, scene, req);
        ASSERT_TRUE(mask.ok) << name;
        const VirtualShadowMap::Stats& st = virt.frame.frameLog.back().virtualStats;
        std::printf("  %s: mismatches 1 / 2 / 4 cascades %zu / %zu / %zu, virtual %zu (its mask %zu); pages requested %u, drawn %u, "
                    "resident %u, unserved %u, bias %u\n",
                    name.c_str(), cascadeMismatches[0], cascadeMismatches[1], cascadeMismatches[2], virt.cmp.metrics.mismatches,
                    mask.cmp.metrics.mismatches, st.requested, st.drawn, st.resident, st.unserved,
                    virt.frame.frameLog.back().virtualResolutionBias);
        // The target: half the mismatch of four cascades at equal memory; and no acne or
        // leaks beyond the maps' own targets (shadow_accuracy.h), in the main pass and the mask.
        EXPECT_LE(double(virt.cmp.metrics.mismatches), 0.5 * double(cascadeMismatches[2])) << name;
        for (const test::Judged* j : {&virt, &mask}) {
            EXPECT_EQ(j->cmp.metrics.acne, 0u) << j->name;
            EXPECT_LE(j->cmp.metrics.leakFraction, test::Targets{}.leakFraction) << j->name;
        }
        EXPECT_EQ(st.unserved, 0u) << name << ": the pool held every page asked for";
    }
}

// A camera walking 1 cm a frame through the deep view (near 1 cm, far 1 km): after the two frames
// the first marks take to come back, at least nine tenths of each frame's requested pages are
// cached and few are drawn; the still camera at the end draws none; and the last frame still
// matches the ray cast from where the camera then stands. The same walk with four cascades gives
// the light pass's cost beside the page passes' (the graph's timestamps, one run, alternating).
TEST_F(VirtualShadowGpu, ASlowCameraFindsNineTenthsOfItsPagesCached) {
    Scene scene = test::deepView();
    for (Light& l : scene.lights) l.angularRadius = 0;
    const uint32_t w = 640, h = 360;
    tools::RenderRequest req;
    req.width = w;
    req.height = h;
    req.aov = true;
    req.timing = true;
    req.shadows.cascades = 4;
    tools::RenderRequest virtualReq = req;
    virtualReq.virtualShadows = comparedInfo();
    auto cascadeFrames = tools::FrameRenderer::create(test::device(), scene, w, h, true, true, VK_FORMAT_D32_SFLOAT, &req);
    auto virtualFrames = tools::FrameRenderer::create(test::device(), scene, w, h, true, true, VK_FORMAT_D32_SFLOAT, &virtualReq);
    ASSERT_TRUE(cascadeFrames && virtualFrames);
    const int moving = 24, still = 4;
    double cascadeMs = 0, pagesMs = 0, markMs = 0, frameMs[2] = {0, 0};
    uint32_t drawnWhileMoving = 0, requestedWhileMoving = 0;
    tools::RenderResult last;
    Camera camera = scene.cameras[0];
    for (int f = 0; f < moving + still; ++f) {
        if (f > 0 && f < moving) {
            camera.position.z -= 0.01;
            camera.target.z -= 0.01;
        }
        FrameView view;
        view.camera = camera;
        view.width = w;
        view.height = h;
        const bool lastFrame = f + 1 == moving + still;
        for (tools::FrameRenderer* fr : {cascadeFrames->get(), virtualFrames->get()}) {
            const bool isVirtual = fr == virtualFrames->get();
            Result<ForwardOutputs> out;
            ASSERT_TRUE(test::device().submitAndWait(
                [&](VkCommandBuffer cmd) { out = fr->record(cmd, view, scene.lights[0], req.shadows, lastFrame && isVirtual); }));
            ASSERT_TRUE(out) << out.error().describe();
            for (const PassTiming& t : fr->timings()) {
                if (f < 4) continue;  // the first pages and the first maps
                if (t.pass.rfind("shadow.directional", 0) == 0) cascadeMs += t.ms;
                if (t.pass == "shadow.virtual.pages") pagesMs += t.ms;
                if (t.pass == "shadow.virtual.mark") markMs += t.ms;
                if (t.pass != "shadow.virtual.mask") frameMs[isVirtual] += t.ms;  // the G-buffer mask is extra
            }
            if (!isVirtual) continue;
            const VirtualShadowMap::Stats& st = out->virtualStats;
            if (f >= 4 && f < moving) {
                EXPECT_GE(double(st.cached), 0.9 * double(st.requested)) << "frame " << f << ": " << st.cached << " of " << st.requested;
                drawnWhileMoving += st.drawn;
                requestedWhileMoving += st.requested;
            }
            if (f >= moving + 2) {
                EXPECT_EQ(st.drawn, 0u) << "frame " << f << ": a still camera draws no page";
            }
            if (lastFrame) {
                ASSERT_TRUE(fr->readPixels(last, out->origin));
            }
        }
    }
    const double timed = double(moving + still - 4);
    std::printf("slow camera: %u pages drawn of %u requested over %d moving frames; per frame: four cascades %.2f ms, "
                "pages %.2f ms, marking %.2f ms; whole frame %.2f ms with cascades, %.2f ms virtual\n",
                drawnWhileMoving, requestedWhileMoving, moving - 4, cascadeMs / timed, pagesMs / timed, markMs / timed,
                frameMs[0] / timed, frameMs[1] / timed);
    // The last frame against the reference from where the camera stands now.
    scene.cameras[0] = camera;
    auto casters = reference::RayCaster::create(scene, true);
    auto everything = reference::RayCaster::create(scene, false);
    const auto cmp = reference::compareWithReference(last.aov, **casters, **everything, reference::CameraModel::of(camera, w, h),
                                                     scene.lights[0]);
    std::printf("deep_view walked, virtual: %s\n", cmp.metrics.describe().c_str());
    EXPECT_GT(cmp.metrics.shadowed, 500u);
    EXPECT_EQ(cmp.metrics.acne, 0u);
    EXPECT_LE(cmp.metrics.leakFraction, test::Targets{}.leakFraction);
}

// A caster that moves redraws only the pages its old and new places reach (ForwardRenderer
// passes each moved dynamic instance's bounds), and the frames after it still match the ray cast
// of the moved scene: the box in the default scene slides 2 cm a frame for six frames.
TEST_F(VirtualShadowGpu, AMovingCasterRedrawsOnlyThePagesItReaches) {
    Scene scene = *builtinScene("default");
    for (Light& l : scene.lights) l.angularRadius = 0;
    size_t moving = scene.instances.size();
    for (size_t i = 0; i < scene.instances.size() && moving == scene.instances.size(); ++i)
        if (scene.instances[i].castsShadow && !scene.instances[i].receiver) moving = i;
    ASSERT_LT(moving, scene.instances.size());
    scene.instances[moving].dynamic = true;
    const uint32_t w = 640, h = 360;
    tools::RenderRequest req;
    req.width = w;
    req.height = h;
    req.aov = true;
    req.virtualShadows = comparedInfo();
    auto frames = tools::FrameRenderer::create(test::device(), scene, w, h, true, false, VK_FORMAT_D32_SFLOAT, &req);
    ASSERT_TRUE(frames);
    FrameView view;
    view.camera = scene.cameras[0];
    view.width = w;
    view.height = h;
    uint32_t drawnMoving = 0, residentMoving = 0;
    tools::RenderResult last;
    const int settle = 5, slide = 6, after = 4;
    for (int f = 0; f < settle + slide + after; ++f) {
        if (f >= settle && f < settle + slide) {
            scene.instances[moving].worldFromObject = glm::translate(glm::dmat4(1.0), glm::dvec3(0.02, 0.0, 0.0)) *
                                                      scene.instances[moving].worldFromObject;
            ASSERT_TRUE((*frames)->uploadScene(scene, &req));
            ASSERT_TRUE((*frames)->lastUploadMoved()) << "the box is moved, not uploaded again";
        }
        Result<ForwardOutputs> out;
        const bool lastFrame = f + 1 == settle + slide + after;
        ASSERT_TRUE(test::device().submitAndWait(
            [&](VkCommandBuffer cmd) { out = (*frames)->record(cmd, view, scene.lights[0], req.shadows, lastFrame); }));
        ASSERT_TRUE(out) << out.error().describe();
        const VirtualShadowMap::Stats& st = out->virtualStats;
        if (f >= settle && f < settle + slide) {
            EXPECT_GT(st.drawn, 0u) << "frame " << f << ": the moved box's pages are drawn again";
            drawnMoving += st.drawn;
            residentMoving += st.resident;
        }
        if (f == settle - 1 || f >= settle + slide + 2) {
            EXPECT_EQ(st.drawn, 0u) << "frame " << f << ": nothing moved";
        }
        if (lastFrame) {
            ASSERT_TRUE((*frames)->readPixels(last, out->origin));
        }
    }
    std::printf("moving box: %u pages drawn over %d frames of %u resident (%.1f%%)\n", drawnMoving, slide, residentMoving,
                100.0 * drawnMoving / std::max(residentMoving, 1u));
    EXPECT_LT(double(drawnMoving), 0.25 * double(residentMoving)) << "a moved box redraws only the pages it reaches";
    auto casters = reference::RayCaster::create(scene, true);
    auto everything = reference::RayCaster::create(scene, false);
    const auto cmp = reference::compareWithReference(last.aov, **casters, **everything,
                                                     reference::CameraModel::of(scene.cameras[0], w, h), scene.lights[0]);
    std::printf("default, box moved, virtual: %s\n", cmp.metrics.describe().c_str());
    EXPECT_GT(cmp.metrics.shadowed, 1000u);
    EXPECT_EQ(cmp.metrics.acne, 0u);
    EXPECT_LE(cmp.metrics.leakFraction, test::Targets{}.leakFraction);
    EXPECT_LT(cmp.metrics.mismatch, 0.001) << "the shadow follows the box";
}

// The pool as a block of the shadow atlas (VirtualShadowRequest::poolInAtlas): 256 pages of
// 128^2 in a 2048^2 block of the 4096^2 D32 atlas, beside three spot lights that swing every
// frame, so that their tiles are cleared and drawn again around pages already drawn. No tile
// ever meets the block, and the sun's shadow read from it meets the own pool's target against
// the ray cast at equal memory (half the mismatch of four 1024^2 cascades, 16 MiB; no acne, no
// leaks) in the main pass and in the G-buffer mask.
TEST_F(VirtualShadowGpu, APoolInTheAtlasKeepsItsBlockBesideSwingingSpotTiles) {
    Scene scene = *builtinScene("default");
    for (Light& l : scene.lights) l.radius = l.angularRadius = 0;
    ASSERT_EQ(scene.lights[0].type, LightType::Directional);
    tools::RenderRequest req;
    req.shadows.cascades = 4;
    req.shadows.resolution = 1024;  // 16 MiB in D32, as the pool's 256 pages
    const test::Judged cascades = test::judge(scene, "default_cascades4_1024", req);
    ASSERT_TRUE(cascades.ok);
    auto posed = [scene](double t) {
        Scene s = scene;
        for (int k = 0; k < 3; ++k) {
            Light l;
            l.type = LightType::Spot;
            const double a = 2.1 * k + 0.4 * t * 60.0;  // 0.4 rad a frame
            l.position = {1.8 * std::cos(a), 2.6, 1.8 * std::sin(a)};
            l.direction = glm::normalize(glm::dvec3(0.3 * std::cos(a + 1.0), 0.0, 0.3 * std::sin(a + 1.0)) - l.position);
            l.intensity = 4.0f;
            l.range = 5.0f;
            l.outerConeAngle = float(glm::radians(35.0));
            l.innerConeAngle = float(glm::radians(25.0));
            s.lights.push_back(l);
        }
        return s;
    };
    VirtualShadowInfo info = comparedInfo();
    info.physicalPages = 256;
    req = {};
    req.frames = 8;
    req.virtualShadows = info;
    req.virtualPoolInAtlas = true;
    req.virtualMask = true;
    req.poseAt = [posed](double t) -> Result<Scene> { return posed(t); };
    req.moreLights = tools::lightsBeside(posed(0.0), 0);
    ASSERT_EQ(req.moreLights.size(), 3u);
    const Scene first = posed(0.0);
    test::JudgeOptions o;
    o.truth = &scene;  // the sun's shadow: the spots cast nothing and light only
    const test::Judged virt = test::judge(first, "default_virtual_in_atlas", req, o);
    ASSERT_TRUE(virt.ok);
    const test::Judged mask = judgedMask(virt, scene, req);
    ASSERT_TRUE(mask.ok);
    const uint32_t atlasSide = ShadowAtlasInfo{}.size;
    uint32_t tilesDrawnAfterPages = 0;
    for (size_t f = 0; f < virt.frame.frameLog.size(); ++f) {
        const tools::FrameShadowLog& log = virt.frame.frameLog[f];
        const AtlasRect& b = log.virtualPoolBlock;
        ASSERT_EQ(b.size, 2048u) << "frame " << f << ": the smallest power-of-two block that holds 16 x 16 pages of 128^2";
        EXPECT_LE(b.x + b.size, atlasSide);
        EXPECT_LE(b.y + b.size, atlasSide);
        for (size_t k = 1; k < log.tiles.size(); ++k) {
            EXPECT_TRUE(log.inAtlas[k]) << "frame " << f << ": spot " << k << " is a listed light";
            for (const AtlasRect& t : log.tiles[k]) {
                if (!t.size) continue;
                const bool apart = t.x + t.size <= b.x || b.x + b.size <= t.x || t.y + t.size <= b.y || b.y + b.size <= t.y;
                EXPECT_TRUE(apart) << "frame " << f << ": spot " << k << "'s tile " << t.size << "^2 at (" << t.x << ", " << t.y
                                   << ") meets the pool's block";
            }
        }
        if (f >= 3) tilesDrawnAfterPages += log.atlas.tilesDrawn;
    }
    const VirtualShadowMap::Stats& st = virt.frame.frameLog.back().virtualStats;
    std::printf("pool in the atlas: mismatches 4 cascades %zu, virtual %zu (its mask %zu); pages requested %u, resident %u, "
                "unserved %u, bias %u; spot tiles drawn after the first pages %u\n",
                cascades.cmp.metrics.mismatches, virt.cmp.metrics.mismatches, mask.cmp.metrics.mismatches, st.requested, st.resident,
                st.unserved, virt.frame.frameLog.back().virtualResolutionBias, tilesDrawnAfterPages);
    EXPECT_GE(tilesDrawnAfterPages, 5u * 3u) << "the spots' tiles are drawn again while the pages stay";
    EXPECT_LE(double(virt.cmp.metrics.mismatches), 0.5 * double(cascades.cmp.metrics.mismatches));
    for (const test::Judged* j : {&virt, &mask}) {
        EXPECT_EQ(j->cmp.metrics.acne, 0u) << j->name;
        EXPECT_LE(j->cmp.metrics.leakFraction, test::Targets{}.leakFraction) << j->name;
    }
}
