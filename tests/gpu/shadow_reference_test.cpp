// Shadow maps against the CPU ray-cast reference (Embree): per-pixel visibility V from the frame's
// AOVs compared with exact visibility toward the light (contracts/aov.md metrics). Targets at the
// default settings: acne 0 and leaks at most 0.05% of judged pixels on every scene.
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"
#include "extreme_scenes.h"

#include "aov_io.h"
#include "offscreen.h"
#include "reference.h"
#include "scene_input.h"

#include <nlohmann/json.hpp>

#include <fstream>

using namespace penumbra;

namespace {

struct Case {
    std::string name;
    Scene scene;
};

reference::ShadowMetrics check(const Scene& scene, const std::string& name, const ShadowSettings& settings,
                               uint32_t w = 320, uint32_t h = 180) {
    tools::RenderRequest req;
    req.width = w;
    req.height = h;
    req.aov = true;
    req.shadows = settings;
    auto frame = tools::renderOffscreen(test::device(), scene, req);
    EXPECT_TRUE(frame) << name << ": " << (frame ? "" : frame.error().describe());
    if (!frame) return {};
    auto caster = reference::RayCaster::create(scene);
    EXPECT_TRUE(caster);
    if (!caster) return {};
    std::vector<float> exact;
    const reference::ShadowMetrics m = reference::compareVisibility(frame->aov, **caster, scene.lights[0], 64, 2, &exact);
    // A picture of the comparison: grey lit, dark shadowed (exact), red where V says lit but the
    // light is blocked, blue where V says shadowed but the light is visible.
    tools::Rgba8Image cmp{w, h, std::vector<uint8_t>(size_t(w) * h * 4, 255)};
    for (size_t i = 0; i < exact.size(); ++i) {
        uint8_t* px = &cmp.pixels[i * 4];
        if (exact[i] < 0) { px[0] = px[1] = px[2] = 230; continue; }
        const bool lit = exact[i] >= 0.5f, v = frame->aov.normalVisibility[i * 4 + 3] >= 0.5f;
        const uint8_t g = lit ? 170 : 60;
        px[0] = px[1] = px[2] = g;
        if (v && !lit) { px[0] = 255; px[1] = px[2] = 0; }
        if (!v && lit) { px[2] = 255; px[0] = px[1] = 0; }
    }
    (void)tools::writePng(test::outDir() + "/shadowref_" + name + "_compare.png", cmp);
    std::printf("%-22s %-40s %s\n", name.c_str(), frame->shadow.reason.c_str(), m.describe().c_str());
    (void)tools::writePng(test::outDir() + "/shadowref_" + name + ".png", tools::encodeSrgb(frame->linear));
    return m;
}

void expectTargets(const reference::ShadowMetrics& m, const std::string& name) {
    EXPECT_GT(m.judged, 1000u) << name;
    EXPECT_EQ(m.acne, 0u) << name << ": " << m.describe();
    EXPECT_LE(m.leakFraction, 0.0005) << name << ": " << m.describe();
    // Partial acne (a lit surface at V 0.75) passes the 0.5 threshold; the mean error catches it.
    EXPECT_LT(m.meanAbsError, 0.01) << name << ": " << m.describe();
}

}  // namespace

class ShadowReference : public penumbra::test::GpuTest {};

TEST_F(ShadowReference, BuiltinScenesAtDefaultSettings) {
    for (const char* name : {"default", "cube_on_plane", "spotsoft", "pointroom", "planar", "far"}) {
        Scene s = *builtinScene(name);
        for (Light& l : s.lights) l.radius = 0;  // hard: exact visibility is 0 or 1
        const auto m = check(s, name, ShadowSettings{});
        expectTargets(m, name);
        EXPECT_GT(m.shadowed, 100u) << name << ": shadows should be in view";
    }
}

TEST_F(ShadowReference, ExtremeScenesAtDefaultSettings) {
    std::vector<Case> cases = {{"grazing_poles", test::grazingPoles()},
                               {"hovering_slab", test::hoveringSlab()},
                               {"thin_wall", test::thinWall()},
                               {"tiny", test::scaled(*builtinScene("default"), 0.001, "tiny")},
                               {"huge", test::scaled(*builtinScene("default"), 1000.0, "huge")},
                               {"deep_view", test::deepView()}};
    for (const Case& c : cases) {
        const auto m = check(c.scene, c.name, ShadowSettings{});
        expectTargets(m, c.name);
        EXPECT_GT(m.shadowed, 50u) << c.name << ": shadows should be in view";
    }
}

// Every filter and format on one scene: they must render cleanly and stay near the reference
// (wider kernels blur edges, so only the mean error is bounded here; tradeoffs.md has the rest).
TEST_F(ShadowReference, EveryFilterAndFormat) {
    const Scene s = *builtinScene("default");
    for (ShadowFilter f : {ShadowFilter::Hard, ShadowFilter::Bilinear, ShadowFilter::Box, ShadowFilter::Poisson}) {
        for (VkFormat format : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D16_UNORM}) {
            ShadowSettings settings;
            settings.filter = f;
            settings.format = format;
            settings.shaderBilinear = f == ShadowFilter::Bilinear && format == VK_FORMAT_D16_UNORM;
            const std::string name = std::string("filter_") + shadowFilterName(f) + (format == VK_FORMAT_D16_UNORM ? "_d16" : "_d32");
            const auto m = check(s, name, settings);
            EXPECT_EQ(m.acne, 0u) << name << ": " << m.describe();
            EXPECT_LT(m.meanAbsError, 0.02) << name << ": " << m.describe();
        }
    }
    for (uint32_t size : {5u, 7u}) {
        ShadowSettings settings;
        settings.filter = ShadowFilter::Box;
        settings.pcfSize = size;
        const auto m = check(s, "filter_box" + std::to_string(size), settings);
        EXPECT_LT(m.meanAbsError, 0.03) << m.describe();
    }
}

// Soft shadows: PCSS against the visible fraction of the light (64 samples per pixel).
TEST_F(ShadowReference, PcssApproachesTheAreaLightsVisibleFraction) {
    for (const char* name : {"spotsoft", "pointroom", "default"}) {
        Scene s = *builtinScene(name);
        Light& l = s.lights[0];
        if (l.type == LightType::Directional) l.angularRadius = 0.02f;
        else if (l.radius == 0) l.radius = 0.1f;
        ShadowSettings pcss;
        pcss.filter = ShadowFilter::Pcss;
        ShadowSettings hard;
        hard.filter = ShadowFilter::Hard;
        const auto soft = check(s, std::string("pcss_") + name, pcss);
        const auto crisp = check(s, std::string("pcss_hard_") + name, hard);
        // PCSS must be closer to the soft truth than a hard shadow is.
        EXPECT_LT(soft.meanAbsError, crisp.meanAbsError) << name;
        EXPECT_LT(soft.meanAbsError, 0.03) << name << ": " << soft.describe();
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
        const auto metrics = check(*scene, name, ShadowSettings{});
        expectTargets(metrics, name);
    }
}
