// Stability over frames: a camera moving in sub-texel steps must not make shadows shimmer (the
// fraction of world points whose visibility flips between frames), and a slowly moving sun must
// move the shadow edge with the truth at every step. On the animated scene (a ball orbiting under
// one spot, a still spot it never reaches, a turning sun): under a still camera only the pixels
// the ball or its shadows can reach change, each light's map is re-rendered exactly on the frames
// the cache rules say, and a posed frame's shadows match the ray cast. Thresholds are stated with
// each check.
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"
#include "extreme_scenes.h"
#include "shadow_accuracy.h"

#include "offscreen.h"
#include "reference.h"

#include <algorithm>
#include <cmath>
#include <cstring>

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

// ---- The animated scene (docs/scenes-and-viewer.md, "The animated scene") ----
// The truth is recomputed here from the documented formulas, not read from the scene.
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kBallRadius = 0.35;

// The ball's centre at t: one lap of radius 1.1 m at 0.9 m height around (-2, 0.9, 0) in 1.5 s,
// then 0.5 s at rest at the lap's end, every 2 s.
double orbitPhase(double t) { return t - 2.0 * std::floor(t / 2.0); }
glm::dvec3 ballCentre(double t) {
    const double a = 2.0 * kPi * std::min(orbitPhase(t) / 1.5, 1.0);
    return {-2.0 + 1.1 * std::cos(a), 0.9, 1.1 * std::sin(a)};
}
// Whether the ball is at rest at both times (the same rest: both in [1.5, 2) of one period).
bool ballStill(double t0, double t1) {
    return std::floor(t0 / 2.0) == std::floor(t1 / 2.0) && orbitPhase(t0) >= 1.5 && orbitPhase(t1) >= 1.5;
}

// Distance from `c` to the ray from `p` along unit `d` (to p where c is behind it).
double rayDistance(const glm::dvec3& p, const glm::dvec3& d, const glm::dvec3& c) {
    const double along = glm::dot(c - p, d);
    return along <= 0 ? glm::length(c - p) : glm::length(c - (p + along * d));
}
// Distance from `c` to the segment a-b.
double segmentDistance(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 ab = b - a;
    const double s = std::clamp(glm::dot(c - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
    return glm::length(c - (a + s * ab));
}

// Whether the ball at `c` (grown by `margin`) can touch pixel i: its camera ray, or its surface
// point's path to any light.
bool ballCanReach(const tools::RenderResult& r, const std::vector<Light>& lights, size_t i, const glm::dvec3& c, double margin) {
    const uint32_t w = r.aov.width, h = r.aov.height;
    const double reach = kBallRadius + margin;
    const glm::dmat4 worldFromClip = glm::inverse(r.proj * r.view);
    const double x = (double(i % w) + 0.5) / w * 2 - 1, y = (double(i / w) + 0.5) / h * 2 - 1;
    const glm::dvec4 a = worldFromClip * glm::dvec4(x, y, 0.0, 1.0), b = worldFromClip * glm::dvec4(x, y, 1.0, 1.0);
    const glm::dvec3 eye = glm::dvec3(a) / a.w;
    if (rayDistance(eye, glm::normalize(glm::dvec3(b) / b.w - eye), c) < reach) return true;
    if (r.aov.position[i * 4 + 3] < 0.5f) return false;  // sky: nothing to shadow
    const glm::dvec3 p(r.aov.position[i * 4], r.aov.position[i * 4 + 1], r.aov.position[i * 4 + 2]);
    for (const Light& l : lights) {
        const double d = l.type == LightType::Directional ? rayDistance(p, -glm::normalize(l.direction), c)
                                                          : segmentDistance(p, l.position, c);
        if (d < reach) return true;
    }
    return false;
}

// One persistent renderer over frames, as penumbra-view drives it: re-uploaded when the ball moved.
class AnimatedRun {
public:
    AnimatedRun(const Scene& first, uint32_t w, uint32_t h) : scene_(first), w_(w), h_(h) {
        tools::RenderRequest req;
        auto f = tools::FrameRenderer::create(test::device(), first, w, h, true, false, VK_FORMAT_D32_SFLOAT, &req);
        EXPECT_TRUE(f) << (f ? "" : f.error().describe());
        if (f) frames_ = std::move(*f);
    }
    // Renders `posed` with `lights` (the scene's, possibly changed); `uploaded` says whether it had to.
    tools::RenderResult render(const Scene& posed, const std::vector<Light>& lights, bool& uploaded, tools::FrameShadowLog& log) {
        tools::RenderResult r;
        if (!frames_) return r;
        uploaded = tools::poseChanged(scene_, posed);
        if (uploaded) {
            EXPECT_TRUE(frames_->uploadScene(posed));
        }
        scene_ = posed;
        FrameView view;
        view.camera = posed.cameras[0];
        view.width = w_;
        view.height = h_;
        view.exposure = 0.6f;  // fixed: the lit floor stays below 1 (no clamping)
        Result<ForwardOutputs> out;
        EXPECT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) {
            out = frames_->record(cmd, view, lights[0], ShadowSettings{}, true, {}, {}, {}, std::span(lights).subspan(1));
        }));
        EXPECT_TRUE(out) << (out ? "" : out.error().describe());
        if (!out) return r;
        log = tools::shadowLogOf(*out, frames_->graph());
        plans.clear();
        for (const LightOutputs& l : out->lights) plans.push_back(l.plan);
        r.view = out->view;
        r.proj = out->proj;
        EXPECT_TRUE(frames_->readPixels(r, out->origin));
        return r;
    }

    std::vector<ShadowPlan> plans;  // the last frame's, in shading order

private:
    Scene scene_;
    uint32_t w_, h_;
    std::unique_ptr<tools::FrameRenderer> frames_;
};
}  // namespace

// A still camera while the ball orbits (the turning sun held at its t = 1.2 pose, so that every
// light stands still): between consecutive frames, every pixel that neither the ball nor any of
// its shadows can reach at either frame is bit-identical (colour and V); while the ball rests,
// every pixel is. The reachable region is analytic and conservative: the ball's sphere grown by
// 10 cm (3.5 pixels here at the orbit, 37 texels of the orbit spot's map, 15 of the sun's: more
// than the 2x2 filter and the half-texel normal offset reach) against the pixel's
// camera ray and its surface point's path to each light.
TEST_F(Stability, AnimatedSceneUnderAStillCameraChangesOnlyWhereTheBallReaches) {
    const double t0 = 1.2, step = 0.05;
    const Scene first = *builtinSceneAt("animated", t0);
    const Light heldSun = first.lights[2];
    AnimatedRun run(first, 480, 270);
    tools::RenderResult prev;
    size_t compared = 0, reachable = 0, changedInside = 0, changedOutside = 0, restFrames = 0, changedAtRest = 0;
    for (int f = 0; f <= 9; ++f) {
        const double t = t0 + step * f;
        Scene posed = *builtinSceneAt("animated", t);
        std::vector<Light> lights = posed.lights;
        lights[2] = heldSun;
        bool uploaded = false;
        tools::FrameShadowLog log;
        tools::RenderResult cur = run.render(posed, lights, uploaded, log);
        ASSERT_EQ(cur.aov.width, 480u);
        if (f > 0) {
            const double tPrev = t - step;
            const bool still = ballStill(tPrev, t);
            restFrames += still;
            EXPECT_EQ(uploaded, !still) << "frame " << f << ": the scene is re-uploaded exactly when the ball moved";
            for (size_t i = 0; i < size_t(480) * 270; ++i) {
                const bool same = std::memcmp(&cur.linear.pixels[i * 4], &prev.linear.pixels[i * 4], 4) == 0 &&
                                  cur.aov.normalVisibility[i * 4 + 3] == prev.aov.normalVisibility[i * 4 + 3];
                if (still) {
                    changedAtRest += !same;
                    continue;
                }
                const bool reach = ballCanReach(cur, lights, i, ballCentre(t), 0.1) || ballCanReach(prev, lights, i, ballCentre(tPrev), 0.1);
                ++compared;
                reachable += reach;
                (reach ? changedInside : changedOutside) += !same;
            }
        }
        prev = std::move(cur);
    }
    // The margin in texels and pixels: the spots' texels on the ground below them (4 m, 3.5 m
    // away), the sun's, and a pixel's footprint at the orbit (about 9 m from the camera).
    const double pixel = 2.0 * 9.0 * std::tan(first.cameras[0].yfov / 2) / 270.0;
    if (run.plans.size() == 3)
        std::printf("margin 0.1 m: %.0f / %.0f / %.0f texels (orbit spot / still spot / sun), %.1f pixels\n",
                    0.1 / (run.plans[0].texelWorld[0] * 4.0), 0.1 / (run.plans[1].texelWorld[0] * 3.5),
                    0.1 / run.plans[2].texelWorld[0], 0.1 / pixel);
    std::printf("animated, still camera: %zu pixel pairs compared while the ball moved, %zu reachable by it (%zu of those "
                "changed), %zu changed outside; %zu frames at rest, %zu pixels changed there\n",
                compared, reachable, changedInside, changedOutside, restFrames, changedAtRest);
    EXPECT_EQ(restFrames, 3u) << "t = 1.55, 1.6, 1.65 rest at the lap's end";
    EXPECT_EQ(changedOutside, 0u) << "no pixel the ball cannot reach may change (no shimmer)";
    EXPECT_EQ(changedAtRest, 0u) << "with everything still, frames are identical";
    EXPECT_GT(changedInside, 1000u) << "the ball and its shadows did move in view";
    EXPECT_LT(double(reachable), 0.5 * double(compared)) << "the excluded region must leave most of the frame checked";
}

// Counting each light's map renders over 60 frames at 60 fps (t = 1 + (f + 0.5) / 60: half a lap,
// then the rest), against the truth from the formulas and the cache rule: a map is kept when its
// light's plan, the depth knobs and the casters within its reach are unchanged (the ball is
// moved, not uploaded: ForwardRenderer::moveInstances, and a light's casters version follows the
// dynamic casters its range and cone reach). The ball stays inside the static casters' bounds
// (checked here), so no plan moves with it:
// - orbit spot (the ball inside its cone): rendered on frame 0 and each frame the ball moved: 31;
// - still spot (the ball never within a metre of its cone, checked here): frame 0 only: 1;
// - turning sun: its direction changes every frame: 60.
TEST_F(Stability, AnimatedSceneRendersEachLightsMapWhenTheCacheRulesSay) {
    const int count = 60;
    auto timeOf = [](int f) { return 1.0 + (f + 0.5) / 60.0; };
    // The analytic claims the counts rest on, over the whole orbit.
    const Light still = builtinSceneAt("animated", 0.0)->lights[1];
    double closestToStillCone = 1e300, lowest = 1e300, highest = -1e300, widest = 0;
    for (int k = 0; k < 720; ++k) {
        const glm::dvec3 c = ballCentre(1.5 * k / 720.0);
        lowest = std::min(lowest, c.y - kBallRadius);
        highest = std::max(highest, c.y + kBallRadius);
        widest = std::max({widest, std::abs(c.x) + kBallRadius, std::abs(c.z) + kBallRadius});
        // The still spot points straight down; its map's cone is the outer angle plus a texel.
        const double below = still.position.y - c.y, off = glm::length(glm::dvec2(c.x - still.position.x, c.z - still.position.z));
        const double coneRadius = below * std::tan(double(still.outerConeAngle) * 1.01 + 1e-3);
        closestToStillCone = std::min(closestToStillCone, off - coneRadius - kBallRadius);
    }
    EXPECT_GE(lowest, 0.0);
    EXPECT_LE(highest, 2.0) << "inside the static casters' bounds: y up to the 2 m pillar";
    EXPECT_LE(widest, 5.0) << "inside the static casters' bounds: the 10 m ground";
    EXPECT_GT(closestToStillCone, 1.0) << "the ball never comes within a metre of the still spot's cone";
    int expected[3] = {0, 0, 0};
    for (int f = 0; f < count; ++f) {
        const bool moved = f == 0 || !ballStill(timeOf(f - 1), timeOf(f));
        expected[0] += moved;
        expected[1] += f == 0;
        expected[2] += 1;
    }
    ASSERT_EQ(expected[0], 31);

    AnimatedRun run(*builtinSceneAt("animated", timeOf(0)), 160, 90);
    int rendered[3] = {0, 0, 0}, passes[3] = {0, 0, 0}, layers[3] = {1, 1, 1};
    std::string firstWrong;
    std::vector<ShadowPlan> firstPlans;
    int spotPlansChanged = 0;
    for (int f = 0; f < count; ++f) {
        const Scene posed = *builtinSceneAt("animated", timeOf(f));
        bool uploaded = false;
        tools::FrameShadowLog log;
        run.render(posed, posed.lights, uploaded, log);
        ASSERT_EQ(log.cached.size(), 3u);
        const bool moved = f == 0 || !ballStill(timeOf(f - 1), timeOf(f));
        // The spots stand still and the bounds do not move: their projections are the same on
        // every frame, so only the casters within their reach make them render.
        if (f == 0) firstPlans = run.plans;
        for (int l = 0; l < 2 && run.plans.size() == 3; ++l)
            spotPlansChanged += run.plans[size_t(l)].clipFromWorld[0] != firstPlans[size_t(l)].clipFromWorld[0] ||
                                run.plans[size_t(l)].resolution != firstPlans[size_t(l)].resolution;
        for (int l = 0; l < 3; ++l) {
            ASSERT_TRUE(log.mapped[size_t(l)]) << "light " << l << " frame " << f;
            const bool r = !log.cached[size_t(l)];
            rendered[l] += r;
            passes[l] += int(log.lightPasses[size_t(l)]);
            if (r && log.lightPasses[size_t(l)] > 0) layers[l] = int(log.lightPasses[size_t(l)]);
            if (!r) {
                EXPECT_EQ(log.lightPasses[size_t(l)], 0u) << "a cached map has no light pass (light " << l << ", frame " << f << ")";
            }
            const bool truth = l == 2 || (l == 0 ? moved : f == 0);
            if (r != truth && firstWrong.empty())
                firstWrong = "light " + std::to_string(l) + " frame " + std::to_string(f) + (r ? " rendered" : " cached");
        }
    }
    std::printf("animated, 60 frames: map renders orbit spot %d, still spot %d, turning sun %d (light passes %d, %d, %d); "
                "expected %d, %d, %d\n", rendered[0], rendered[1], rendered[2], passes[0], passes[1], passes[2], expected[0],
                expected[1], expected[2]);
    EXPECT_TRUE(firstWrong.empty()) << "first frame against the truth: " << firstWrong;
    EXPECT_EQ(spotPlansChanged, 0) << "the still lights' projections must not move with the ball";
    for (int l = 0; l < 3; ++l) {
        EXPECT_EQ(rendered[l], expected[l]) << "light " << l;
        EXPECT_EQ(passes[l], expected[l] * layers[l]) << "light " << l << ": one pass per layer per render";
    }
}

// One posed frame (t = 0.6 s: the ball mid-lap, the sun turned 10.8 degrees) against the ray-cast
// reference, each light alone, at the accuracy tests' size and targets (shadow_accuracy.h).
TEST_F(Stability, AnAnimatedFramesShadowsMatchTheRayCast) {
    const Scene posed = *builtinSceneAt("animated", 0.6);
    const glm::dvec3 c = ballCentre(0.6);
    const glm::dmat4 ball = posed.instances.back().worldFromObject;
    EXPECT_LT(glm::length(glm::dvec3(ball[3]) - c), 1e-12) << "the scene poses the ball where the formula says";
    for (uint32_t l = 0; l < 3; ++l) {
        tools::RenderRequest req;
        req.light = l;
        const test::Judged j = test::judge(posed, "animated_t0.6_light" + std::to_string(l), req);
        const auto missed = test::violations(j);
        EXPECT_TRUE(missed.empty()) << "light " << l << ":" << test::joined(missed) << test::whereWrong(j);
    }
}
