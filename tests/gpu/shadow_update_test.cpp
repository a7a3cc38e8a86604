// ShadowSettings::updateEveryFrames against the ray-cast reference, on the animated scene's orbit
// spot while the ball moves (docs/shadow-maps.md, "Update rate"): a map drawn every N frames is
// drawn on frames 0, N, 2N, ... only, and the frames between sample it with the plan it was drawn
// with, so their shadows are exactly those of the pose it was drawn at (the reference's casters
// posed at that time, its camera rays at the frame's own time); against the frame's own pose they
// lag, by an error measured and printed for N = 1, 2, 4, 8 at the stalest frame.
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"

#include "offscreen.h"
#include "reference.h"

#include <cmath>
#include <cstdio>

using namespace penumbra;

namespace {

constexpr uint32_t kW = 640, kH = 360;
double timeOf(int frame) { return 0.2 + frame / 60.0; }  // the ball orbits from t = 0 to 1.5

struct Frame {
    tools::RenderResult result;
    tools::FrameShadowLog log;
};

// The orbit spot at frame f: still, or sliding 4 cm a frame along x (its plan changes each frame).
Light spotAt(int f, bool moving) {
    Light l = builtinSceneAt("animated", 0.0)->lights[0];
    if (moving) l.position.x += 0.04 * f;
    return l;
}

// Renders frames 0..count-1 of the animated scene, the orbit spot alone, through one renderer.
std::vector<Frame> run(uint32_t every, int count, bool movingLight) {
    std::vector<Frame> frames;
    const Scene first = *builtinSceneAt("animated", timeOf(0));
    tools::RenderRequest req;
    auto renderer = tools::FrameRenderer::create(test::device(), first, kW, kH, /*aov=*/true, false, VK_FORMAT_D32_SFLOAT, &req);
    EXPECT_TRUE(renderer) << (renderer ? "" : renderer.error().describe());
    if (!renderer) return frames;
    Scene current = first;
    ShadowSettings settings;
    settings.updateEveryFrames = every;
    for (int f = 0; f < count; ++f) {
        const Scene posed = *builtinSceneAt("animated", timeOf(f));
        if (tools::poseChanged(current, posed)) {
            EXPECT_TRUE((*renderer)->uploadScene(posed));
        }
        current = posed;
        FrameView view;
        view.camera = posed.cameras[0];
        view.width = kW;
        view.height = kH;
        view.exposure = 1.0f;
        Result<ForwardOutputs> out;
        EXPECT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) {
            out = (*renderer)->record(cmd, view, spotAt(f, movingLight), settings, true);
        }));
        EXPECT_TRUE(out) << (out ? "" : out.error().describe());
        if (!out) return frames;
        Frame fr;
        fr.log = tools::shadowLogOf(*out, (*renderer)->graph());
        EXPECT_TRUE((*renderer)->readPixels(fr.result, out->origin));
        frames.push_back(std::move(fr));
    }
    return frames;
}

// The frame's V on the ground and the static props (the ball itself excluded: it moved) against
// exact visibility with the casters posed at `castersAt`, the camera rays at the frame's own time.
reference::ShadowMetrics judgeAt(const tools::RenderResult& r, double frameTime, double castersAt, const Light& light) {
    const Scene now = *builtinSceneAt("animated", frameTime), then = *builtinSceneAt("animated", castersAt);
    auto everything = reference::RayCaster::create(now, false);
    auto casters = reference::RayCaster::create(then, true);
    EXPECT_TRUE(everything && casters);
    if (!everything || !casters) return {};
    const auto camera = reference::CameraModel::of(now.cameras[0], kW, kH);
    const auto surfaces = reference::castCameraRays(**everything, camera);
    std::vector<uint8_t> mask(surfaces.size(), 0);
    for (size_t i = 0; i < surfaces.size(); ++i) mask[i] = surfaces[i].hit() && !now.instances[surfaces[i].instance].dynamic;
    reference::CompareOptions co;
    co.softSamples = 1;
    co.mask = &mask;
    return reference::compareWithReference(r.aov, **casters, **everything, camera, light, co).metrics;
}

}  // namespace

class ShadowUpdate : public test::GpuTest {};

// With the spot still (its plan the same every frame) and with it sliding 4 cm a frame (a new
// plan every frame: the stale frames must use the drawn one, or their lookups miss the map).
TEST_F(ShadowUpdate, AMapDrawnEveryNFramesIsSampledWithThePlanItWasDrawnWith) {
    for (const bool moving : {false, true})
    for (const uint32_t every : {1u, 2u, 4u, 8u}) {
        const int count = int(every) + 1;  // frames 0 .. N: the map drawn at 0 and at N
        const std::vector<Frame> frames = run(every, count, moving);
        ASSERT_EQ(frames.size(), size_t(count));
        for (int f = 0; f < count; ++f) {
            ASSERT_FALSE(frames[size_t(f)].log.lightPasses.empty());
            const bool drawn = f % int(every) == 0;
            EXPECT_EQ(frames[size_t(f)].log.lightPasses[0] > 0, drawn) << "every " << every << ", frame " << f;
        }
        // The stalest frame, N - 1: exactly the pose and light the map was drawn with (frame 0) ...
        const int stalest = int(every) - 1;
        const double t = timeOf(stalest);
        const reference::ShadowMetrics drawnPose = judgeAt(frames[size_t(stalest)].result, t, timeOf(0), spotAt(0, moving));
        // ... and, against its own pose and light, the lag.
        const reference::ShadowMetrics ownPose = judgeAt(frames[size_t(stalest)].result, t, t, spotAt(stalest, moving));
        std::printf("%s spot, every %u frame(s): frame %d (%.1f ms stale) against the drawn pose: %s\n"
                    "                                 against its own pose:                     %s\n",
                    moving ? "moving" : "still", every, stalest, 1000.0 * (t - timeOf(0)), drawnPose.describe().c_str(),
                    ownPose.describe().c_str());
        EXPECT_GT(drawnPose.shadowed, 1000u);
        EXPECT_EQ(drawnPose.acne, 0u) << drawnPose.describe();
        EXPECT_LE(drawnPose.leakFraction, 0.0005) << drawnPose.describe();
        EXPECT_LE(drawnPose.mismatch, 0.002) << "the stale frame must show the drawn pose's shadows: " << drawnPose.describe();
        if (every >= 4) {
            EXPECT_GT(ownPose.mismatch, drawnPose.mismatch) << "a ball 3 frames on must leave its shadow behind";
        }
    }
}

// ForwardRenderer::moveInstances refuses what cannot move, naming the instance, and moves nothing
// then: an index past the scene, a static instance, a planar receiver, a NaN transform.
TEST_F(ShadowUpdate, MovingInstancesRefusesWhatCannotMove) {
    Scene s = *builtinSceneAt("animated", 0.0);
    s.instances[0].dynamic = true;  // the ground: a receiver, so still refused
    tools::RenderRequest req;
    auto renderer = tools::FrameRenderer::create(test::device(), s, 160, 90, false, false, VK_FORMAT_D32_SFLOAT, &req);
    ASSERT_TRUE(renderer) << renderer.error().describe();
    const uint32_t ball = uint32_t(s.instances.size() - 1);
    ASSERT_TRUE(s.instances[ball].dynamic);
    ForwardRenderer& r = (*renderer)->renderer();
    auto refused = [&](ForwardRenderer::InstanceMove m, const std::string& needle) {
        const std::vector<ForwardRenderer::InstanceMove> moves = {{ball, glm::dmat4(1.0)}, m};
        auto ok = r.moveInstances(moves);
        ASSERT_FALSE(ok) << needle;
        EXPECT_EQ(ok.error().code, Errc::InvalidArgument);
        EXPECT_NE(ok.error().message.find(needle), std::string::npos) << ok.error().message;
    };
    refused({uint32_t(s.instances.size()), glm::dmat4(1.0)}, "instance " + std::to_string(s.instances.size()) + " is out of range");
    refused({1, glm::dmat4(1.0)}, "instance 1 is not dynamic");
    refused({0, glm::dmat4(1.0)}, "instance 0 is a planar receiver");
    glm::dmat4 nan(1.0);
    nan[3][1] = std::nan("");
    refused({ball, nan}, "a non-finite transform");
    EXPECT_TRUE(r.moveInstances(std::vector<ForwardRenderer::InstanceMove>{{ball, glm::dmat4(1.0)}}));
}
