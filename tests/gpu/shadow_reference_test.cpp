// Shadow maps against the CPU ray-cast reference (Embree), at the size users render (1280x720):
// the reference casts its own camera rays from each scene's Camera, finds P and N itself, checks
// the AOV against them and judges V there (reference::compareWithReference); edges are measured
// in texels and pixels (reference::measureEdges). The targets and their reasons are in
// tests/gpu/shadow_accuracy.h (Targets) and docs/testing.md; edge_accuracy_test.cpp proves that
// they catch the faults they are meant to.
#include <penumbra/builtin_scenes.h>
#include "extreme_scenes.h"
#include "shadow_accuracy.h"

#include "scene_input.h"

#include <nlohmann/json.hpp>

#include <fstream>

using namespace penumbra;

namespace {

void expectTargets(const test::Judged& j, const test::Targets& t = {}) {
    const auto missed = test::violations(j, t);
    EXPECT_TRUE(missed.empty()) << j.name << " misses:" << test::joined(missed) << test::whereWrong(j);
}

}  // namespace

class ShadowReference : public penumbra::test::GpuTest {};

// The six built-in scenes with hard lights (two of them cube maps) at the defaults.
TEST_F(ShadowReference, BuiltinScenesAtDefaultSettings) {
    for (const char* name : {"default", "cube_on_plane", "spotsoft", "pointroom", "planar", "far"}) {
        Scene s = *builtinScene(name);
        for (Light& l : s.lights) l.radius = 0;  // hard: exact visibility is 0 or 1
        test::Targets t;
        t.minShadowed = 100;
        expectTargets(test::judge(s, name, tools::RenderRequest{}), t);
    }
}

TEST_F(ShadowReference, ExtremeScenesAtDefaultSettings) {
    const std::vector<std::pair<std::string, Scene>> cases = {{"grazing_poles", test::grazingPoles()},
                                                              {"hovering_slab", test::hoveringSlab()},
                                                              {"thin_wall", test::thinWall()},
                                                              {"tiny", test::scaled(*builtinScene("default"), 0.001, "tiny")},
                                                              {"huge", test::scaled(*builtinScene("default"), 1000.0, "huge")},
                                                              {"deep_view", test::deepView()},
                                                              {"seam_room", test::seamRoom()},
                                                              {"edge_on", test::edgeOnBoxes()}};
    for (const auto& [name, scene] : cases) expectTargets(test::judge(scene, name, tools::RenderRequest{}));
}

// A lamp behind the camera: four of its cube faces see no receiver in view and get no light pass,
// and the two that do still meet every target at 1280x720 (their lookups near the culled faces'
// seams included). With culling off the same frame has six passes and the same figures.
TEST_F(ShadowReference, CubeFacesOutOfViewGetNoPass) {
    for (const bool cull : {true, false}) {
        tools::RenderRequest req;
        req.shadows.cullCubeFaces = cull;
        req.timing = true;  // per-pass timings name the passes that ran
        const test::Judged j = test::judge(test::lampBehind(), cull ? "lamp_behind" : "lamp_behind_all_faces", req);
        expectTargets(j);
        size_t passes = 0;
        double lightMs = 0;
        for (const auto& [name, ms] : j.frame.medianMs)
            if (name.rfind("shadow.point.", 0) == 0) ++passes, lightMs += ms;
        std::printf("  %s: %zu light passes, %.2f ms (one frame, lavapipe)\n", j.name.c_str(), passes, lightMs);
        EXPECT_EQ(passes, cull ? 2u : 6u) << j.frame.shadow.reason;
        EXPECT_EQ(j.frame.shadow.faceMask, cull ? 0x11u : 0x3fu) << j.frame.shadow.reason;
    }
}

// The cascade blend band dithered (ShadowSettings::cascadeDither): each pixel in the band reads
// one cascade, the next with the blend's weight. On the deep view (a sun over boxes from 2 m to
// 500 m, 1280x720, four cascades, a band of 0.3 of each) every target holds as at the defaults,
// and the band is in play: the test counts, from the reference's own view depths and the plan's
// splits, the judged pixels inside a band and the exact shadow among them.
TEST_F(ShadowReference, ADitheredCascadeBandMeetsEveryTarget) {
    tools::RenderRequest req;
    req.shadows.cascades = 4;
    req.shadows.cascadeBlend = 0.3f;
    req.shadows.cascadeDither = true;
    const test::Judged j = test::judge(test::deepView(), "deep_view_dithered_band", req);
    ASSERT_TRUE(j.ok);
    expectTargets(j);
    const ShadowPlan& plan = j.frame.shadow;
    ASSERT_EQ(plan.layers, 4u) << plan.reason;
    size_t inBand = 0, shadowedInBand = 0;
    for (size_t i = 0; i < j.cmp.surfaces.size(); ++i) {
        if (!j.cmp.surfaces[i].hit() || j.cmp.exact[i] < 0) continue;
        const double depth = j.cmp.surfaces[i].depth;
        for (uint32_t c = 0; c + 1 < plan.layers; ++c) {
            const double start = c == 0 ? 0.0 : plan.splits[c - 1];
            if (depth > plan.splits[c] - (plan.splits[c] - start) * double(req.shadows.cascadeBlend) && depth <= plan.splits[c]) {
                ++inBand;
                shadowedInBand += j.cmp.exact[i] < 0.5f;
            }
        }
    }
    std::printf("  deep_view, dithered band: %zu judged pixels in a band, %zu of them exactly shadowed\n", inBand, shadowedInBand);
    EXPECT_GT(inBand, 10000u);
    EXPECT_GT(shadowedInBand, 500u);
}

// The cube-map rooms with D16 maps: the format whose rounding left acne along every corner where
// the walls meet (63 pixels in the seam room, 24 in the point room at 1280x720) before the cube
// lookup compared half a texel nearer the light along the face axis (penumbra_shadow.glsl,
// PENUMBRA_CUBE_DEPTH_MARGIN_TEXELS).
TEST_F(ShadowReference, CubeMapRoomsWithD16Maps) {
    for (const auto& [name, scene] : {std::pair<std::string, Scene>{"pointroom", *builtinScene("pointroom")}, {"seam_room", test::seamRoom()}}) {
        tools::RenderRequest req;
        req.shadows.format = VK_FORMAT_D16_UNORM;
        expectTargets(test::judge(scene, name + "_d16", req));
    }
}

// Every filter and format on one scene, with the same acne and leak targets as the defaults
// (a filter that leaks a quarter of the shadow fails the leak bound, not only the mean error).
// Wider kernels soften edges on purpose, so the mean error and edge bounds widen with the kernel
// radius r in texels (1 for 2x2 and 3x3, 2 for 5x5 and the 2-texel disk, 3 for 7x7): mean error
// below 0.01 r, edge median within 0.5 and p95 within 1.5 r of a texel or pixel; the mismatch
// bound and the fitted shift stay (a symmetric kernel moves no edge).
TEST_F(ShadowReference, EveryFilterAndFormat) {
    const Scene s = *builtinScene("default");
    struct Case { ShadowFilter filter; uint32_t pcf; VkFormat format; double radius; };
    std::vector<Case> cases;
    for (ShadowFilter f : {ShadowFilter::Hard, ShadowFilter::Bilinear, ShadowFilter::Box, ShadowFilter::Poisson})
        for (VkFormat format : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D16_UNORM})
            cases.push_back({f, 3, format, f == ShadowFilter::Poisson ? 2.0 : 1.0});
    cases.push_back({ShadowFilter::Box, 5, VK_FORMAT_D32_SFLOAT, 2.0});
    cases.push_back({ShadowFilter::Box, 7, VK_FORMAT_D32_SFLOAT, 3.0});
    for (const Case& c : cases) {
        tools::RenderRequest req;
        req.shadows.filter = c.filter;
        req.shadows.pcfSize = c.pcf;
        req.shadows.format = c.format;
        req.shadows.shaderBilinear = c.filter == ShadowFilter::Bilinear && c.format == VK_FORMAT_D16_UNORM;
        const std::string name = std::string("filter_") + shadowFilterName(c.filter) +
                                 (c.filter == ShadowFilter::Box ? std::to_string(c.pcf) : "") +
                                 (c.format == VK_FORMAT_D16_UNORM ? "_d16" : "_d32");
        test::Targets t;
        t.meanAbsError = 0.01 * c.radius;
        t.edgeP95 = 1.5 * c.radius;
        expectTargets(test::judge(s, name, req), t);
    }
}

// Soft shadows: PCSS against the visible fraction of the light (64 source samples per pixel, so
// at 320x180: at 1280x720 the reference alone would cast 60 million rays per frame).
TEST_F(ShadowReference, PcssApproachesTheAreaLightsVisibleFraction) {
    test::JudgeOptions small;
    small.width = 320;
    small.height = 180;
    for (const char* name : {"spotsoft", "pointroom", "default"}) {
        Scene s = *builtinScene(name);
        Light& l = s.lights[0];
        if (l.type == LightType::Directional) l.angularRadius = 0.02f;
        else if (l.radius == 0) l.radius = 0.1f;
        tools::RenderRequest pcss, hard;
        pcss.shadows.filter = ShadowFilter::Pcss;
        hard.shadows.filter = ShadowFilter::Hard;
        const auto soft = test::judge(s, std::string("pcss_") + name, pcss, small);
        const auto crisp = test::judge(s, std::string("pcss_hard_") + name, hard, small);
        ASSERT_TRUE(soft.ok && crisp.ok);
        EXPECT_EQ(soft.cmp.aov.mismatches(), 0u) << name << ": " << soft.cmp.aov.describe();
        // PCSS must be closer to the soft truth than a hard shadow is.
        EXPECT_LT(soft.cmp.metrics.meanAbsError, crisp.cmp.metrics.meanAbsError) << name;
        EXPECT_LT(soft.cmp.metrics.meanAbsError, 0.03) << name << ": " << soft.cmp.metrics.describe();
    }
}

TEST_F(ShadowReference, SharedModelsOnAGroundPlane) {
    std::ifstream in(std::string(PENUMBRA_ASSETS_DIR) + "/manifest.json");
    ASSERT_TRUE(in);
    const nlohmann::json manifest = nlohmann::json::parse(in);
    for (const auto& [name, m] : manifest["models"].items()) {
        if (name == "AlphaBlendModeTest") continue;  // alpha-masked casters: the reference treats them as opaque
        std::vector<std::string> warnings;
        tools::SceneInput input;
        input.ground = true;
        auto scene = tools::loadSceneInput(std::string(PENUMBRA_ASSETS_DIR) + "/" + m["main_file"].get<std::string>(), input, warnings);
        ASSERT_TRUE(scene) << scene.error().message;
        // The default sun, so every model gets the same light (point lights come from the file's own).
        scene->lights.insert(scene->lights.begin(), defaultSun());
        expectTargets(test::judge(*scene, name, tools::RenderRequest{}));
    }
}

namespace {

// Light in the umbra, away from its edges: pixels the ray cast finds fully shadowed whose every
// judged neighbour within `radius` pixels is fully shadowed too (the blur's footprint, and more,
// lies in the umbra), with the rendered V there.
struct UmbraLeak {
    size_t pixels = 0, leaking = 0;  // leaking: V > 0.1
    double meanV = 0, maxV = 0;
};
UmbraLeak umbraLeak(const test::Judged& j, int radius) {
    UmbraLeak u;
    const int w = int(j.frame.aov.width), h = int(j.frame.aov.height);
    auto exact = [&](int x, int y) { return j.cmp.exact[size_t(y) * size_t(w) + size_t(x)]; };
    for (int y = radius; y < h - radius; ++y)
        for (int x = radius; x < w - radius; ++x) {
            if (exact(x, y) != 0.0f) continue;
            bool deep = true;
            for (int dy = -radius; dy <= radius && deep; ++dy)
                for (int dx = -radius; dx <= radius && deep; ++dx) deep = exact(x + dx, y + dy) <= 0.0f;
            if (!deep) continue;
            const double v = j.frame.aov.normalVisibility[(size_t(y) * size_t(w) + size_t(x)) * 4 + 3];
            ++u.pixels;
            u.leaking += v > 0.1 ? 1 : 0;
            u.meanV += v;
            u.maxV = std::max(u.maxV, v);
        }
    if (u.pixels) u.meanV /= double(u.pixels);
    return u;
}

}  // namespace

// Moment shadow maps (ShadowFilter::Moments) against the ray cast: a sun's cascades (orthographic,
// linear depth) and a spot (perspective depth made linear). At a 3-texel blur the hard-light
// targets hold with the tolerances of a filter of radius 2 texels (3 at half-resolution moments,
// whose 3 moment texels are 6 of the map's); the umbra, from where the blur's whole footprint
// lies in it, must stay dark: V > 0.1 on under 0.5% of its pixels, mean V under 0.02; and with a
// 9-texel blur too. (A receiver close behind its occluder, where a moment
// bound leaks most, is tests/cpu/moments_test.cpp's; the bench's hovering_slab row measures it.)
TEST_F(ShadowReference, MomentShadowMapsMatchTheRayCastAndKeepTheUmbraDark) {
    Scene spot = *builtinScene("spotsoft");
    spot.lights[0].radius = 0.0f;  // a hard spot: the targets are the hard-light ones
    const std::vector<std::pair<std::string, Scene>> scenes = {{"default", *builtinScene("default")}, {"spot", spot}};
    for (const auto& [label, scene] : scenes) {
        double pixelsPerTexel = 0;  // measured on the 3-texel blur's edges
        struct Case { uint32_t radius, downsample; };
        for (const Case c : {Case{1, 1}, Case{4, 1}, Case{1, 2}}) {
            const uint32_t radius = c.radius;
            tools::RenderRequest req;
            req.shadows.filter = ShadowFilter::Moments;
            req.shadows.momentBlurTexels = radius;
            req.shadows.momentDownsample = c.downsample;
            const std::string name = "moments_r" + std::to_string(radius) + (c.downsample > 1 ? "_half_" : "_") + label;
            const auto j = test::judge(scene, name, req);
            ASSERT_TRUE(j.ok) << name;
            if (j.edgesMeasured && j.edges.samples > 0 && pixelsPerTexel == 0) pixelsPerTexel = j.edges.medianPixelsPerTexel;
            ASSERT_GT(pixelsPerTexel, 0.0) << name << ": the edges were not measured";
            // The footprint: the box's r texels, the bilinear tap's one and the normal offset's half,
            // at the median texel size on screen, and 2 pixels for texels larger than the median.
            const int inset = std::max(4, int(std::ceil((double(radius * c.downsample + c.downsample) + 0.5) * pixelsPerTexel)) + 2);
            const UmbraLeak u = umbraLeak(j, inset);
            std::printf("  umbra %d px in: %zu pixels, V > 0.1 on %zu (%.3f%%), mean V %.4f, max %.3f\n", inset, u.pixels, u.leaking,
                        u.pixels ? 100.0 * double(u.leaking) / double(u.pixels) : 0.0, u.meanV, u.maxV);
            EXPECT_GT(u.pixels, 200u) << name << ": no umbra in view";
            EXPECT_LT(double(u.leaking), 0.005 * double(u.pixels)) << name;
            EXPECT_LT(u.meanV, 0.02) << name;
            if (radius == 1) {
                test::Targets t;
                t.meanAbsError = 0.01 * (c.downsample + 1);
                t.edgeP95 = 1.5 * (c.downsample + 1);
                expectTargets(j, t);
            }
        }
    }
}
