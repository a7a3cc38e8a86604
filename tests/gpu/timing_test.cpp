// Pass timings compared between known workloads of the same frame (no absolute durations: speed
// is never a timed assert): the main pass with a 7x7 box filter (49 compares per pixel) must cost
// more than with one hard compare, and the main pass with shadows more than without.
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"

#include "offscreen.h"

#include <cstdio>

using namespace penumbra;

class Timing : public penumbra::test::GpuTest {};

TEST_F(Timing, MoreShadowTapsCostMoreMainPassTime) {
    const Scene scene = *builtinScene("default");
    auto mainMs = [&](const ShadowSettings& s) {
        tools::RenderRequest req;
        req.width = 640;
        req.height = 360;
        req.frames = 7;  // the median of seven frames (the first pays for lazy driver work)
        req.timing = true;
        req.shadows = s;
        auto r = tools::renderOffscreen(test::device(), scene, req);
        EXPECT_TRUE(r) << (r ? "" : r.error().describe());
        return r ? r->medianMs["main"] : -1.0;
    };
    ShadowSettings none;
    none.enabled = false;
    ShadowSettings hard;
    hard.filter = ShadowFilter::Hard;
    ShadowSettings box7;
    box7.filter = ShadowFilter::Box;
    box7.pcfSize = 7;
    const double noneMs = mainMs(none), hardMs = mainMs(hard), boxMs = mainMs(box7);
    std::printf("main pass at 640x360: no shadows %.3f ms, hard %.3f ms, box 7x7 %.3f ms\n", noneMs, hardMs, boxMs);
    EXPECT_GT(hardMs, 0.0);
    EXPECT_GT(boxMs, hardMs) << "49 compares per pixel must cost more than one";
    EXPECT_GT(boxMs, noneMs) << "a 7x7 filter must cost more than no shadows";
}
