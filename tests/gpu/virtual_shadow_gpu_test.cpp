// Virtual shadow maps on the device (ShadowPass::planVirtual, through ForwardFrame::
// virtualShadows): the G-buffer mask a frame's virtual shadow map gives, judged against the
// ray-cast reference exactly as the same frame's cascades are (tests/gpu/shadow_accuracy.h),
// with 4 cascades of 2048^2 D32 beside a pool of 1024 pages of 128^2 D32: 64 MiB each
// (docs/shadow-maps.md, "Virtual shadow maps").
#include <penumbra/builtin_scenes.h>
#include "extreme_scenes.h"
#include "shadow_accuracy.h"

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

// `cascades` judged again with V from the frame's virtual shadow map mask.
test::Judged judgedVirtual(const test::Judged& cascades, const Scene& scene, const tools::RenderRequest& req) {
    test::Judged j = cascades;
    j.name += "_virtual";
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

TEST_F(VirtualShadowGpu, TheMaskMatchesTheRayCastBesideFourCascadesAtEqualMemory) {
    const std::vector<std::pair<std::string, Scene>> cases = {{"default", *builtinScene("default")},
                                                              {"grazing_poles", test::grazingPoles()},
                                                              {"deep_view", test::deepView()},
                                                              {"huge", test::scaled(*builtinScene("default"), 1000.0, "huge")}};
    for (const auto& [name, input] : cases) {
        Scene scene = input;
        for (Light& l : scene.lights) l.radius = l.angularRadius = 0;  // hard: exact visibility is 0 or 1
        tools::RenderRequest req;
        req.shadows.cascades = 4;
        // Frame f's marks are read, and their pages drawn, in frame f + 2 (two frames in flight);
        // a pool that overflows at frame 2 reads one level coarser from then on: frame 4 shows it.
        req.frames = 5;
        req.virtualShadows = comparedInfo();
        const test::Judged cascades = test::judge(scene, name + "_cascades4", req);
        ASSERT_TRUE(cascades.ok) << name;
        const test::Judged virt = judgedVirtual(cascades, scene, req);
        ASSERT_TRUE(virt.ok) << name;
        const VirtualShadowMap::Stats& st = cascades.frame.frameLog.back().virtualStats;
        std::printf("  %s: mismatches cascades %zu, virtual %zu; pages requested %u, drawn %u, resident %u, unserved %u, bias %u\n",
                    name.c_str(), cascades.cmp.metrics.mismatches, virt.cmp.metrics.mismatches, st.requested, st.drawn, st.resident,
                    st.unserved, cascades.frame.frameLog.back().virtualResolutionBias);
        // The target: half the mismatch of four cascades at equal memory; and no acne or
        // leaks beyond the maps' own targets (shadow_accuracy.h).
        EXPECT_LE(double(virt.cmp.metrics.mismatches), 0.5 * double(cascades.cmp.metrics.mismatches)) << name;
        EXPECT_EQ(virt.cmp.metrics.acne, 0u) << name;
        EXPECT_LE(virt.cmp.metrics.leakFraction, test::Targets{}.leakFraction) << name;
        EXPECT_EQ(st.unserved, 0u) << name << ": the pool held every page asked for";
    }
}

// A camera walking 1 cm a frame through the deep view (near 1 cm, far 1 km): after the two frames
// the first marks take to come back, at least nine tenths of each frame's requested pages are
// cached and few are drawn; the still camera at the end draws none; and the last frame's mask
// still matches the ray cast from where the camera then stands. Timings compare the page passes
// with the same frame's four cascades (both from the graph's timestamps, one run).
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
    req.virtualShadows = comparedInfo();
    auto frames = tools::FrameRenderer::create(test::device(), scene, w, h, true, true, VK_FORMAT_D32_SFLOAT, &req);
    ASSERT_TRUE(frames) << frames.error().describe();
    const int moving = 24, still = 4;
    double cascadeMs = 0, pagesMs = 0, markMs = 0;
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
        Result<ForwardOutputs> out;
        const bool lastFrame = f + 1 == moving + still;
        ASSERT_TRUE(test::device().submitAndWait(
            [&](VkCommandBuffer cmd) { out = (*frames)->record(cmd, view, scene.lights[0], req.shadows, lastFrame); }));
        ASSERT_TRUE(out) << out.error().describe();
        const VirtualShadowMap::Stats& st = out->virtualStats;
        for (const PassTiming& t : (*frames)->timings()) {
            if (f < 4) continue;  // the first pages and the first maps
            if (t.pass.rfind("shadow.directional", 0) == 0) cascadeMs += t.ms;
            if (t.pass == "shadow.virtual.pages") pagesMs += t.ms;
            if (t.pass == "shadow.virtual.mark") markMs += t.ms;
        }
        if (f >= 4 && f < moving) {
            EXPECT_GE(double(st.cached), 0.9 * double(st.requested)) << "frame " << f << ": " << st.cached << " of " << st.requested;
            drawnWhileMoving += st.drawn;
            requestedWhileMoving += st.requested;
        }
        if (f >= moving + 2) {
            EXPECT_EQ(st.drawn, 0u) << "frame " << f << ": a still camera draws no page";
        }
        if (lastFrame) {
            ASSERT_TRUE((*frames)->readPixels(last, out->origin));
        }
    }
    const double frames4 = double(moving + still - 4);
    std::printf("slow camera: %u pages drawn of %u requested over %d moving frames; per frame: four cascades %.2f ms, "
                "pages %.2f ms, marking %.2f ms\n",
                drawnWhileMoving, requestedWhileMoving, moving - 4, cascadeMs / frames4, pagesMs / frames4, markMs / frames4);
    // The last frame against the reference from where the camera stands now.
    scene.cameras[0] = camera;
    test::Judged j;
    j.name = "deep_view_walked_virtual";
    j.ok = true;
    j.frame = std::move(last);
    for (size_t i = 0; i < j.frame.virtualMask.size(); ++i) j.frame.aov.normalVisibility[i * 4 + 3] = j.frame.virtualMask[i];
    auto casters = reference::RayCaster::create(scene, true);
    auto everything = reference::RayCaster::create(scene, false);
    j.cmp = reference::compareWithReference(j.frame.aov, **casters, **everything, reference::CameraModel::of(camera, w, h), scene.lights[0]);
    std::printf("%-24s %s\n", j.name.c_str(), j.cmp.metrics.describe().c_str());
    EXPECT_EQ(j.cmp.metrics.acne, 0u);
    EXPECT_LE(j.cmp.metrics.leakFraction, test::Targets{}.leakFraction);
}
