// Several lights in one frame, each with its own shadows (a shadow map each, or planar shadows in
// its own mask channel), against the ray-cast reference: for each light selected in turn the
// AOV's V matches that light's exact visibility, and every receiver pixel away from a shadow edge
// has the colour predicted in double from all the lights' exact visibilities: where two lights'
// shadows overlap the receiver loses both lights' direct terms, and nothing else. A blended
// surface takes every light too, over a background that already has them all.
#include "gpu_fixture.h"
#include "extreme_scenes.h"

#include "offscreen.h"
#include "metering.h"
#include "reference.h"
#include "shadow_accuracy.h"

#include <glm/gtc/matrix_transform.hpp>

using namespace penumbra;

namespace {

// Two suns from opposite sides and a point light, over one receiver (instance 0).
Scene threeLights() {
    Scene s;
    s.name = "three_lights";
    test::addBox(s, {0, -0.05, 0}, {6, 0.1, 6}, {0.8f, 0.7f, 0.6f}, true);
    test::addBox(s, {-0.6, 0.6, 0.0}, {0.4, 1.2, 0.4}, {0.7f, 0.3f, 0.2f});
    test::addBox(s, {0.6, 0.6, 0.1}, {0.4, 1.2, 0.4}, {0.2f, 0.5f, 0.7f});
    s.lights.push_back(test::sunFromElevation(55.0, 10.0));
    s.lights.push_back(test::sunFromElevation(40.0, 170.0));
    s.lights.back().color = {1.0f, 0.8f, 0.6f};
    Light point;
    point.type = LightType::Point;
    point.position = {0.4, 2.5, 1.2};
    point.intensity = 8.0f;
    s.lights.push_back(point);
    s.cameras.push_back(test::lookAt({0.5, 6.0, 4.0}, {0.2, 0.0, -0.2}, 0.1, 30.0));
    return s;
}

// More lights than one planar mask holds: a sun, four point lights and three spots, the local
// ones with finite ranges that reach parts of the floor only, over one receiver (instance 0).
Scene eightLights() {
    Scene s;
    s.name = "eight_lights";
    test::addBox(s, {0, -0.05, 0}, {8, 0.1, 8}, {0.8f, 0.7f, 0.6f}, true);
    test::addBox(s, {-1.2, 0.6, -0.8}, {0.4, 1.2, 0.4}, {0.7f, 0.3f, 0.2f});
    test::addBox(s, {1.1, 0.5, 0.9}, {0.5, 1.0, 0.3}, {0.2f, 0.5f, 0.7f});
    test::addBox(s, {0.2, 0.4, -0.2}, {0.3, 0.8, 0.3}, {0.3f, 0.6f, 0.3f});
    test::addBox(s, {1.1, 0.5, -0.6}, {0.3, 1.0, 0.3}, {0.6f, 0.6f, 0.2f});
    test::addBox(s, {-1.0, 0.4, 1.0}, {0.3, 0.8, 0.3}, {0.5f, 0.3f, 0.6f});
    s.lights.push_back(test::sunFromElevation(40.0, 30.0));
    s.lights.back().intensity *= 0.4f;
    const glm::dvec3 points[4] = {{-1.6, 1.6, -1.4}, {1.7, 1.4, -1.2}, {1.5, 1.5, 1.8}, {-1.8, 1.2, 1.5}};
    const glm::vec3 colors[4] = {{1.0f, 0.6f, 0.4f}, {0.5f, 0.8f, 1.0f}, {0.9f, 1.0f, 0.5f}, {1.0f, 0.5f, 0.9f}};
    for (int i = 0; i < 4; ++i) {
        Light p;
        p.type = LightType::Point;
        p.position = points[i];
        p.color = colors[i];
        p.intensity = 3.0f;
        p.range = 2.6f;
        s.lights.push_back(p);
    }
    const glm::dvec3 spots[3] = {{0.0, 2.6, 2.4}, {2.6, 2.4, 0.2}, {-0.4, 2.8, -2.6}};
    for (const glm::dvec3& at : spots) {
        Light l;
        l.type = LightType::Spot;
        l.position = at;
        l.direction = glm::normalize(glm::dvec3(0.0, 0.3, 0.0) - at);
        l.intensity = 8.0f;
        l.range = 4.5f;
        l.outerConeAngle = float(glm::radians(32.0));
        l.innerConeAngle = float(glm::radians(22.0));
        s.lights.push_back(l);
    }
    s.cameras.push_back(test::lookAt({0.4, 7.5, 5.5}, {0.0, 0.0, 0.0}, 0.1, 30.0));
    return s;
}

// Thirty-two shadowed local lights (sixteen spots, sixteen point lights, each reaching 2.4 m)
// over a floor with sixteen half-metre posts, and a dim sun first: one light list pass, every shadow a tile
// of the atlas (at the atlas's default two texels per covered pixel).
Scene thirtyTwoLights() {
    Scene s;
    s.name = "thirty_two_lights";
    test::addBox(s, {0, -0.05, 0}, {10, 0.1, 10}, {0.8f, 0.7f, 0.6f}, true);
    for (int i = 0; i < 16; ++i)
        test::addBox(s, {-3.0 + 2.0 * (i % 4), 0.5, -3.0 + 2.0 * (i / 4)}, {0.5, 1.0, 0.5}, {0.3f + 0.04f * float(i), 0.5f, 0.4f});
    s.lights.push_back(test::sunFromElevation(50.0, 20.0));
    s.lights.back().intensity *= 0.2f;
    for (int k = 0; k < 32; ++k) {
        Light l;
        l.type = k % 2 == 0 ? LightType::Point : LightType::Spot;
        const double x = -3.5 + 7.0 * (double(k % 6) + 0.5) / 6.0 + 0.3 * std::sin(1.7 * k);
        const double z = -3.5 + 7.0 * (double(k / 6) + 0.5) / 6.0 + 0.3 * std::cos(2.3 * k);
        l.position = {x, 1.2 + 0.1 * (k % 5), z};
        l.direction = glm::normalize(glm::dvec3(0.2 * std::cos(k), -1.0, 0.2 * std::sin(k)));
        l.outerConeAngle = float(glm::radians(50.0));
        l.innerConeAngle = float(glm::radians(35.0));
        l.range = 2.4f;
        l.intensity = 1.5f;
        l.color = glm::vec3(0.7f + 0.3f * float(k % 3 == 0), 0.7f + 0.3f * float(k % 3 == 1), 0.7f + 0.3f * float(k % 3 == 2));
        s.lights.push_back(l);
    }
    s.cameras.push_back(test::lookAt({0.3, 9.5, 6.5}, {0.0, 0.0, 0.0}, 0.1, 40.0));
    return s;
}

enum class Technique { ShadowMaps, Planar };

// Each count of the scene's first lights, with each of `selected` (all when empty) as the AOV's.
// The least each check must see, so that it cannot pass on nothing: receiver pixels judged for
// colour, of those in two or more shadows, and shadowed pixels of the selected light.
struct Guards {
    size_t judged = 10000, overlaps = 50, shadowed = 300;
};

// `texelsPerPixel` > 0 sizes each map by its light's screen coverage (ShadowSettings).
void checkSeveralLights(Technique technique, const Scene& full, std::vector<size_t> counts, std::vector<uint32_t> selectedOnly = {},
                        float texelsPerPixel = 0.0f, Guards guards = {}) {
    const bool planar = technique == Technique::Planar;
    const std::string tag = std::string(planar ? "planar" : "maps") + "_" + full.name;
    // Pixels judged for colour: all neighbours within this radius in the same shadows (the 2x2
    // PCF of a map blurs its edge by about a texel; planar edges are exact).
    const int radius = planar ? 1 : 2;
    for (size_t count : counts) {
        Scene s = full;
        s.lights.resize(count);
        constexpr uint32_t kW = 320, kH = 180;
        auto everything = reference::RayCaster::create(s, false);
        auto casters = reference::RayCaster::create(s, true);
        ASSERT_TRUE(everything && casters);
        const glm::vec3 color{0.2f, 0.3f, 0.6f};
        const float opacity = 0.8f, exposure = 0.3f;
        std::vector<uint32_t> selections = selectedOnly;
        if (selections.empty())
            for (uint32_t l = 0; l < count; ++l) selections.push_back(l);
        for (uint32_t selected : selections) {
            if (selected >= count) continue;
            tools::RenderRequest req;
            req.width = kW;
            req.height = kH;
            req.aov = true;
            req.light = selected;
            req.exposure = exposure;
            req.shadows.enabled = !planar;
            req.shadows.texelsPerPixel = texelsPerPixel;
            req.shadows.color = color;
            req.shadows.strength = opacity;
            req.planar.enabled = planar;
            req.planar.color = color;
            req.planar.opacity = opacity;
            req.moreLights = tools::lightsBeside(s, selected);
            auto frame = tools::renderOffscreen(test::device(), s, req);
            ASSERT_TRUE(frame) << frame.error().describe();
            ASSERT_EQ(frame->moreShadows.size(), count - 1);
            if (!planar) {
                EXPECT_TRUE(frame->shadow.rendered) << frame->shadow.reason;
                for (const ShadowPlan& p : frame->moreShadows) EXPECT_TRUE(p.rendered) << p.reason;
            }
            const std::vector<uint32_t> picked = reference::pickInstances(**everything, frame->view, frame->proj, kW, kH);
            std::vector<uint8_t> receiver(picked.size());
            for (size_t i = 0; i < picked.size(); ++i) receiver[i] = picked[i] == 0;
            // The AOV's V is the selected light's: judged against that light's ray cast. Every
            // light's exact visibility per pixel, for the colour check below.
            std::vector<std::vector<float>> exact(count);
            for (uint32_t l = 0; l < count; ++l) {
                const reference::ShadowMetrics m = reference::compareVisibility(frame->aov, **casters, s.lights[l], 1, 2, &exact[l], &receiver);
                if (l != selected) continue;
                std::printf("%s, light %u selected: %s\n", tag.c_str(), l, m.describe().c_str());
                EXPECT_GT(m.shadowed, guards.shadowed) << "light " << l;
                // A planar shadow's V is 1 - opacity (0.2): on the reference's side of 0.5.
                EXPECT_LE(m.mismatch, 0.002) << "light " << l << ": " << m.describe();
                EXPECT_EQ(m.acne + m.leaks, 0u) << "light " << l << ": " << m.describe();
            }
            (void)tools::writePng(test::outDir() + "/several_lights_" + tag + "_" + std::to_string(count) + "_" +
                                      std::to_string(selected) + ".png",
                                  tools::encodeSrgb(frame->linear));
            // Colour: albedo x (ambient + each light's direct term, times the shadow shade where
            // that light is blocked), in double from the lights' own definitions.
            const glm::dvec3 albedo{0.8, 0.7, 0.6}, ambient{FrameView{}.ambient};
            const glm::dvec3 shade = glm::mix(glm::dvec3(1.0), glm::dvec3(color), double(opacity));
            // Each pass is rounded to the 8-bit target before the next is added: half a step per
            // pass, plus one step for the shading's own float error. The selected light's pass,
            // then with shadow maps one pass per added sun and one light list pass for every
            // added spot and point light (ForwardFrame::lightList); planar: a pass per light.
            size_t passes = 1, listed = 0;
            for (uint32_t l = 0; l < count; ++l) {
                if (l == selected) continue;
                if (!planar && s.lights[l].type != LightType::Directional) ++listed;
                else ++passes;
            }
            passes += listed > 0 ? 1 : 0;
            const double tolerance = (0.5 * double(passes) + 1.0) / 255.0;
            size_t judged = 0, wrong = 0, both = 0;
            double worst = 0;
            for (int y = radius; y + radius < int(kH); ++y)
                for (int x = radius; x + radius < int(kW); ++x) {
                    const size_t i = size_t(y) * kW + size_t(x);
                    bool interior = true;
                    for (int dy = -radius; dy <= radius && interior; ++dy)
                        for (int dx = -radius; dx <= radius && interior; ++dx) {
                            const size_t j = size_t(y + dy) * kW + size_t(x + dx);
                            interior = picked[j] == 0;
                            // Out of a light's reach (V not judged, -1) its term is 0: the same as blocked.
                            for (uint32_t l = 0; l < count && interior; ++l)
                                interior = (exact[l][j] > 0.5f) == (exact[l][i] > 0.5f);
                        }
                    if (!interior) continue;
                    const glm::dvec3 p{frame->aov.position[i * 4], frame->aov.position[i * 4 + 1], frame->aov.position[i * 4 + 2]};
                    const glm::dvec3 n{0.0, 1.0, 0.0};
                    glm::dvec3 direct{0.0};
                    int blocked = 0;
                    for (uint32_t l = 0; l < count; ++l) {
                        const Light& L = s.lights[l];
                        const glm::dvec3 e = glm::dvec3(L.color) * double(L.intensity) * double(exposure) * reference::attenuation(L, p);
                        const glm::dvec3 toLight = L.type == LightType::Directional ? -glm::normalize(L.direction)
                                                                                     : glm::normalize(L.position - p);
                        const bool lit = exact[l][i] > 0.5f;
                        blocked += exact[l][i] >= 0 && !lit;
                        direct += e * std::max(glm::dot(n, toLight), 0.0) * (lit ? glm::dvec3(1.0) : shade);
                    }
                    both += blocked >= 2;
                    const glm::dvec3 expected = glm::clamp(albedo * (ambient + direct), 0.0, 1.0);
                    double err = 0;
                    for (int c = 0; c < 3; ++c) err = std::max(err, std::abs(frame->linear.pixels[i * 4 + size_t(c)] / 255.0 - expected[c]));
                    worst = std::max(worst, err);
                    ++judged;
                    wrong += err > tolerance;
                }
            std::printf("%s, %zu lights, selected %u: %zu interior receiver pixels (%zu in two or more shadows), worst colour "
                        "error %.4f (tolerance %.4f)\n",
                        tag.c_str(), count, selected, judged, both, worst, tolerance);
            EXPECT_GT(judged, guards.judged);
            EXPECT_GT(both, guards.overlaps) << "the test needs pixels where two lights' shadows overlap";
            EXPECT_EQ(wrong, 0u) << tag << ", selected light " << selected << ": worst " << worst;
        }
    }
}

}  // namespace

class SeveralLights : public penumbra::test::GpuTest {};

// Three lights (planar: an RGBA8 mask), then the first two alone (RG8).
TEST_F(SeveralLights, ShadowMapsEachLightItsOwnMapAndOverlapsLoseBothLights) {
    checkSeveralLights(Technique::ShadowMaps, threeLights(), {3, 2});
}

TEST_F(SeveralLights, PlanarEachLightItsOwnChannelAndOverlapsLoseBothLights) {
    checkSeveralLights(Technique::Planar, threeLights(), {3, 2});
}

// Eight lights, more than one planar mask holds (planar: RGBA8 and RGBA8), each added local
// light drawn only over the instances and pixels its range reaches; the AOV's V judged for the
// sun, a point light and the last spot (drawn first, the sun then added over it). Each map is
// sized by what its light covers on screen (three texels a pixel): at the 2048^2 default four cube
// maps alone would be 384 MiB, over the 128 MiB budget.
TEST_F(SeveralLights, EightLightsWithFiniteRangesEachShadeAndShadowWhereTheyReach) {
    checkSeveralLights(Technique::ShadowMaps, eightLights(), {8}, {0, 2, 7}, 3.0f);
    checkSeveralLights(Technique::Planar, eightLights(), {8, 5}, {0, 7});
}

// Thirty-two spots and points in one light list pass, each shadow read from its atlas tile,
// against each light's ray-cast visibility: with the dim sun selected (every local light listed)
// and with a point light selected (the sun then added in its own pass). Thirty-three lights'
// shadow edges leave fewer interior pixels, and a point light reaching 2.4 m shadows fewer.
TEST_F(SeveralLights, ThirtyTwoListedLightsEachShadowFromItsAtlasTile) {
    Guards guards;
    guards.judged = 8000;
    guards.shadowed = 150;
    checkSeveralLights(Technique::ShadowMaps, thirtyTwoLights(), {33}, {0, 5}, 0.0f, guards);
}

// Each of the thirty-two listed lights selected in turn, its V in the AOV read from its own atlas
// tile (ForwardFrame::listAovLight) exactly as the light list pass reads it beside the other 31
// (and the dim sun): judged against the ray cast at the reference's own camera rays. Targets
// (issue 16): acne 0, leaks at most 0.1% of the judged pixels.
TEST_F(SeveralLights, EachOfThirtyTwoListedLightsShadowsFromItsTileWithoutAcneOrLeaks) {
    const Scene s = thirtyTwoLights();
    test::JudgeOptions o;
    o.width = 640;
    o.height = 360;
    size_t worstLeaks = 0, judgedLeast = SIZE_MAX, shadowedTotal = 0;
    double worstLeakFraction = 0;
    for (uint32_t l = 1; l < s.lights.size(); ++l) {
        tools::RenderRequest req;
        req.light = l;
        req.moreLights = tools::lightsBeside(s, l);
        req.listSelectedLight = true;
        const test::Judged j = test::judge(s, "listed_light_" + std::to_string(l), req, o);
        ASSERT_TRUE(j.ok);
        EXPECT_TRUE(j.frame.shadow.rendered) << "light " << l << ": " << j.frame.shadow.reason;
        ASSERT_FALSE(j.frame.frameLog.empty());
        EXPECT_TRUE(j.frame.frameLog.back().inAtlas[0]) << "light " << l << " should be a listed light with an atlas tile";
        const reference::ShadowMetrics& m = j.cmp.metrics;
        EXPECT_EQ(m.acne, 0u) << "light " << l << ": " << m.describe() << test::whereWrong(j);
        EXPECT_LE(m.leakFraction, 0.001) << "light " << l << ": " << m.describe() << test::whereWrong(j);
        EXPECT_GT(m.judged, 2000u) << "light " << l << " judges too little to prove anything";
        EXPECT_LT(double(j.cmp.aov.mismatches()), 1e-4 * double(j.cmp.aov.referenceCovered)) << j.cmp.aov.describe();
        worstLeaks = std::max(worstLeaks, m.leaks);
        worstLeakFraction = std::max(worstLeakFraction, m.leakFraction);
        judgedLeast = std::min(judgedLeast, m.judged);
        shadowedTotal += m.shadowed;
    }
    std::printf("32 listed lights, each selected: least judged %zu pixels, %zu shadowed in all, worst leaks %zu (%.4f%%), acne 0 expected\n",
                judgedLeast, shadowedTotal, worstLeaks, worstLeakFraction * 100);
    EXPECT_GT(shadowedTotal, 32u * 100u) << "the lights' shadows must be in view";
}

TEST_F(SeveralLights, BlendedSurfacesTakeEveryLightOverAFullyLitBackground) {
    // A floor and, above it, a half-transparent sheet; two suns, no shadows: wherever the camera
    // looks through the sheet the colour is (1 - a) x floor + a x sheet, each lit by both suns.
    Scene s;
    s.name = "blended_sheet";
    test::addMesh(s, makePlane(3.0f), glm::dmat4(1.0), {0.8f, 0.7f, 0.6f}, true);
    const uint32_t sheet = test::addMesh(s, makePlane(0.8f), glm::translate(glm::dmat4(1.0), {0.0, 0.6, 0.0}), {0.2f, 0.4f, 0.9f});
    Material& m = s.materials[s.instances[sheet].material];
    m.alphaMode = AlphaMode::Blend;
    m.baseColor.a = 0.5f;
    m.doubleSided = true;
    s.lights.push_back(test::sunFromElevation(60.0, 30.0));
    s.lights.push_back(test::sunFromElevation(35.0, 200.0));
    s.lights.back().color = {1.0f, 0.7f, 0.5f};
    s.cameras.push_back(test::lookAt({0.3, 3.5, 2.5}, {0.0, 0.3, 0.0}, 0.1, 30.0));
    constexpr uint32_t kW = 320, kH = 180;
    const float exposure = 0.4f;
    tools::RenderRequest req;
    req.width = kW;
    req.height = kH;
    req.exposure = exposure;
    req.shadows.enabled = false;
    req.moreLights = tools::lightsBeside(s, 0);
    auto frame = tools::renderOffscreen(test::device(), s, req);
    ASSERT_TRUE(frame) << frame.error().describe();
    (void)tools::writePng(test::outDir() + "/several_lights_blended.png", tools::encodeSrgb(frame->linear));
    auto everything = reference::RayCaster::create(s, false);
    ASSERT_TRUE(everything);
    const std::vector<uint32_t> picked = reference::pickInstances(**everything, frame->view, frame->proj, kW, kH);
    // Both surfaces face up: each sun gives E sin(elevation), the same everywhere.
    glm::dvec3 direct{0.0};
    for (const Light& l : s.lights) direct += glm::dvec3(l.color) * double(l.intensity) * double(exposure) * std::max(-l.direction.y, 0.0);
    const glm::dvec3 light = glm::dvec3(FrameView{}.ambient) + direct;
    const glm::dvec3 floor = glm::dvec3(0.8, 0.7, 0.6) * light, tint = glm::dvec3(0.2, 0.4, 0.9) * light;
    const glm::dvec3 expected = glm::clamp(0.5 * glm::clamp(floor, 0.0, 1.0) + 0.5 * tint, 0.0, 1.0);
    // Rounded to 8 bits after each of the floor's two draws and the sheet's two.
    const double tolerance = (0.5 * 4.0 + 1.0) / 255.0;
    size_t judged = 0, wrong = 0;
    double worst = 0;
    for (uint32_t y = 1; y + 1 < kH; ++y)
        for (uint32_t x = 1; x + 1 < kW; ++x) {
            bool inside = true;  // the sheet here and at every neighbour: away from its edge
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) inside &= picked[size_t(int(y) + dy) * kW + size_t(int(x) + dx)] == sheet;
            if (!inside) continue;
            const size_t i = size_t(y) * kW + x;
            double err = 0;
            for (int c = 0; c < 3; ++c) err = std::max(err, std::abs(frame->linear.pixels[i * 4 + size_t(c)] / 255.0 - expected[c]));
            worst = std::max(worst, err);
            ++judged;
            wrong += err > tolerance;
        }
    std::printf("blended sheet under two suns: %zu pixels, worst colour error %.4f (tolerance %.4f)\n", judged, worst, tolerance);
    EXPECT_GT(judged, 2000u);
    EXPECT_EQ(wrong, 0u) << "worst " << worst;
}
