// Pictures that show their light (docs/exposure.md): every
// built-in scene and every shared model, metered from what the camera sees and tone-mapped with
// PBR Neutral as penumbra-view renders them, must
//   - show each light's shadows: of the pixels the ray-cast reference finds in its shadow (2 px
//     from any boundary) on surfaces the light lights well (its unoccluded illuminance there at
//     least a quarter of the median over the pixels it exactly lights: a choice independent of
//     the exposure), at least 90% come out at most 0.8 of their 8-bit luminance with the shadow
//     off (the same exposure, strength 0): a shadow a viewer can see, not one the exposure
//     washed out, clipped or crushed;
//   - clip at most 5% of the covered pixels to white (every channel 255) and at most 2% to black
//     (every channel 0), with all the scene's shaded lights on.
// The pictures go to the build tree (exposure_*.png).
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"
#include "extreme_scenes.h"

#include "metering.h"
#include "offscreen.h"
#include "reference.h"
#include "scene_input.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>

using namespace penumbra;

namespace {

struct Named {
    std::string name;
    Scene scene;
};

std::vector<Named> scenesToCheck() {
    std::vector<Named> out;
    for (const char* name : {"default", "cube_on_plane", "planar", "planar_lights", "pointroom", "spotsoft", "far", "animated"})
    {
        Named named;
        named.name = name;
        named.scene = *builtinScene(name);
        out.push_back(std::move(named));
    }
    std::ifstream in(std::string(PENUMBRA_ASSETS_DIR) + "/manifest.json");
    EXPECT_TRUE(in) << "no shared models in " << PENUMBRA_ASSETS_DIR;
    if (!in) return out;
    const nlohmann::json manifest = nlohmann::json::parse(in);
    for (const auto& [name, m] : manifest["models"].items()) {
        std::vector<std::string> warnings;
        tools::SceneInput input;
        input.ground = true;
        const std::string file = std::string(PENUMBRA_ASSETS_DIR) + "/" + m["main_file"].get<std::string>();
        auto scene = tools::loadSceneInput(file, input, warnings);
        if (!scene) {
            ADD_FAILURE() << file << ": " << scene.error().message;
            continue;
        }
        Named named;
        named.name = name;
        named.scene = std::move(*scene);
        out.push_back(std::move(named));
    }
    return out;
}

double luminance8(const uint8_t* px) {
    // The encoded picture as a viewer sees it: sRGB-encoded 8-bit, luma weights.
    return 0.2126 * px[0] + 0.7152 * px[1] + 0.0722 * px[2];
}

}  // namespace

class Exposure : public penumbra::test::GpuTest {};

TEST_F(Exposure, EveryScenesShadowsShowAndLittleIsClipped) {
    const uint32_t W = 320, H = 180;
    std::vector<Named> scenes = scenesToCheck();
    for (Named& n : scenes) {
        Scene& s = n.scene;
        for (Light& l : s.lights) l.radius = l.angularRadius = 0;  // hard: exact shadow membership
        auto occluders = reference::RayCaster::create(s, true);
        auto everything = reference::RayCaster::create(s, false);
        ASSERT_TRUE(occluders && everything) << n.name;
        const Camera& cam = s.cameras[0];
        const size_t shaded = s.lights.size();  // every light
        const std::vector<Light> lights = s.lights;
        const reference::MeterResult metered =
            reference::meterExposure(**occluders, **everything, lights, viewMatrix(cam), projectionMatrix(cam, double(W) / H), W, H);
        // Clipping, with every shaded light on.
        tools::RenderRequest all;
        all.width = W;
        all.height = H;
        all.aov = true;
        all.exposure = metered.exposure;
        all.toneMapper = ToneMapper::PbrNeutral;
        for (size_t li = 1; li < shaded; ++li) all.moreLights.push_back(lights[li]);
        auto frame = tools::renderOffscreen(test::device(), s, all);
        ASSERT_TRUE(frame) << n.name << ": " << frame.error().describe();
        const tools::Rgba8Image picture = tools::encodeSrgb(frame->linear);
        (void)tools::writePng(test::outDir() + "/exposure_" + n.name + ".png", picture);
        // A material black by itself (an untextured base colour of luminance below 0.04, such as
        // the sofa's navy velvet at 0.01, whose look is its sheen) may well show black: only the
        // others count toward clipping to black. Which instance each pixel sees comes from the
        // reference's own camera rays.
        const std::vector<uint32_t> seen =
            reference::pickInstances(**everything, viewMatrix(cam), projectionMatrix(cam, double(W) / H), W, H);
        auto blackMaterial = [&](uint32_t instance) {
            if (instance >= s.instances.size()) return false;
            const Material& m = s.materials[s.instances[instance].material];
            return m.baseColorTexture < 0 && 0.2126 * double(m.baseColor.r) + 0.7152 * double(m.baseColor.g) + 0.0722 * double(m.baseColor.b) < 0.04;
        };
        size_t covered = 0, white = 0, black = 0, blackByMaterial = 0;
        for (size_t i = 0; i < size_t(W) * H; ++i) {
            if (frame->aov.position[i * 4 + 3] < 0.5f) continue;
            const uint8_t* px = &picture.pixels[i * 4];
            ++covered;
            white += px[0] == 255 && px[1] == 255 && px[2] == 255;
            if (px[0] == 0 && px[1] == 0 && px[2] == 0) (blackMaterial(seen[i]) ? blackByMaterial : black) += 1;
        }
        std::printf("%-22s all lights: white %zu, black %zu (and %zu of black materials) of %zu\n", n.name.c_str(), white, black,
                    blackByMaterial, covered);
        ASSERT_GT(covered, 1000u) << n.name;
        EXPECT_LE(double(white), 0.05 * double(covered)) << n.name << ": " << white << " of " << covered << " pixels clipped to white";
        EXPECT_LE(double(black), 0.02 * double(covered)) << n.name << ": " << black << " of " << covered << " pixels clipped to black";
        // Each light's shadows, that light alone: shadowed pixels against the same pixels unshadowed.
        struct Brightest {
            double first = 0;  // exposure times the median illuminance it gives the pixels it lights
            size_t judged = 0, wellLitShadow = 0;
        } brightest;
        for (size_t li = 0; li < shaded; ++li) {
            if (!s.lights[li].castsShadow) continue;
            tools::RenderRequest one;
            one.width = W;
            one.height = H;
            one.aov = true;
            one.light = uint32_t(li);
            one.exposure = metered.exposure;
            one.toneMapper = ToneMapper::PbrNeutral;
            auto withShadow = tools::renderOffscreen(test::device(), s, one);
            one.shadows.strength = 0.0f;
            auto without = tools::renderOffscreen(test::device(), s, one);
            // Where the shading takes the light at all: scene-referred (no tone mapping), the frame
            // with the shadow off must be at least 1.5 times the frame with the light's intensity at
            // zero (the ambient term alone). Not so on a surface dark by itself (a black texel of
            // the lamp's iron) or one whose normal map turns it from the light: no exposure shows a
            // shadow there. A channel clipped at 1 only lowers the lit side, so a pixel that passes
            // with clipping passes without.
            one.toneMapper = ToneMapper::None;
            auto withoutLinear = tools::renderOffscreen(test::device(), s, one);
            Scene unlit = s;
            unlit.lights[li].intensity = 0.0f;
            auto ambientOnly = tools::renderOffscreen(test::device(), unlit, one);
            ASSERT_TRUE(withShadow && without && withoutLinear && ambientOnly) << n.name;
            std::vector<float> exact;
            (void)reference::compareVisibility(withShadow->aov, **occluders, s.lights[li], 1, 2, &exact);
            const tools::Rgba8Image a = tools::encodeSrgb(withShadow->linear), b = tools::encodeSrgb(without->linear);
            // Where the light matters: its unoccluded illuminance E at the pixel is at least a
            // quarter of the median over the pixels it exactly lights (a well-lit surface, not a
            // grazing one or the far end of a fall-off), and exposure times E is at least 0.25 of
            // display white (about the ambient term: a weaker light among bright ones is rightly
            // lost in them). The brightest light's well-lit shadow must not fall wholly outside the
            // second condition: that is an exposure hiding the scene's main shadow.
            auto unoccluded = [&](size_t i) {
                const float* p = &withShadow->aov.position[i * 4];
                const float* nv = &withShadow->aov.normalVisibility[i * 4];
                return reference::unoccludedIlluminance(s.lights[li], glm::dvec3(p[0], p[1], p[2]),
                                                         glm::normalize(glm::dvec3(nv[0], nv[1], nv[2])));
            };
            std::vector<double> litLux;
            for (size_t i = 0; i < exact.size(); ++i)
                if (exact[i] == 1.0f) litLux.push_back(unoccluded(i));
            if (litLux.empty()) continue;
            std::nth_element(litLux.begin(), litLux.begin() + long(litLux.size() / 2), litLux.end());
            const double wellLit = 0.25 * litLux[litLux.size() / 2];
            size_t judged = 0, visible = 0, wellLitShadow = 0;
            for (size_t i = 0; i < exact.size(); ++i) {
                if (exact[i] != 0.0f) continue;  // judged (lit side, reach) and exactly in shadow
                // ... and rendered in shadow: the map's own errors are the accuracy tests' business.
                if (withShadow->aov.normalVisibility[i * 4 + 3] >= 0.5f) continue;
                const double e = unoccluded(i);
                if (e < wellLit) continue;
                ++wellLitShadow;
                if (double(metered.exposure) * e < 0.25) continue;
                if (luminance8(&withoutLinear->linear.pixels[i * 4]) < 1.5 * luminance8(&ambientOnly->linear.pixels[i * 4]) + 0.5)
                    continue;
                const double lit = luminance8(&b.pixels[i * 4]), dark = luminance8(&a.pixels[i * 4]);
                ++judged;
                visible += dark <= 0.8 * lit;
            }
            std::printf("%-22s light %zu: exposure %.4g (median lit %.4g lux), %zu of %zu shadow pixels visible "
                        "(%zu well lit by it)\n",
                        n.name.c_str(), li, double(metered.exposure), metered.percentileLux, visible, judged, wellLitShadow);
            if (double(metered.exposure) * 4.0 * wellLit > brightest.first) brightest = {double(metered.exposure) * 4.0 * wellLit, judged, wellLitShadow};
            if (judged < 50) continue;  // this light casts no shadow this view can judge
            EXPECT_GE(double(visible), 0.9 * double(judged))
                << n.name << " light " << li << ": only " << visible << " of " << judged << " shadowed pixels visibly darker";
        }
        if (brightest.wellLitShadow >= 50) {
            EXPECT_GE(double(brightest.judged), 0.5 * double(brightest.wellLitShadow))
                << n.name << ": the brightest light's shadow is too dark to judge: exposure " << metered.exposure;
        }
    }
}

namespace {

// Khronos PBR Neutral, in double, from the specification's reference code (KhronosGroup/
// ToneMapping, PBR_Neutral): the truth the tone-mapping pass is held to.
std::array<double, 3> pbrNeutral(std::array<double, 3> c) {
    const double startCompression = 0.8 - 0.04, desaturation = 0.15;
    const double x = std::min({c[0], c[1], c[2]});
    const double offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    for (double& v : c) v -= offset;
    const double peak = std::max({c[0], c[1], c[2]});
    if (peak < startCompression) return c;
    const double d = 1.0 - startCompression;
    const double newPeak = 1.0 - d * d / (peak + d - startCompression);
    const double g = 1.0 - 1.0 / (desaturation * (peak - newPeak) + 1.0);
    for (double& v : c) v = (v * newPeak / peak) * (1.0 - g) + newPeak * g;
    return c;
}

}  // namespace

// The tone-mapping pass against the curve in double: each pixel the untone-mapped frame renders
// below white (8-bit linear, so its input is known to half a step) must come out of PBR Neutral
// within 2/255 of the curve applied to that input (half a step of input, at the curve's largest
// slope of 1, plus the output's own rounding).
TEST_F(Exposure, ToneMapperFollowsPbrNeutral) {
    Scene s = *builtinScene("default");
    tools::RenderRequest req;
    req.width = 160;
    req.height = 90;
    req.exposure = 1.0f;  // a wide spread: shadows near the toe, the lit floor past the shoulder's start
    auto plain = tools::renderOffscreen(test::device(), s, req);
    req.toneMapper = ToneMapper::PbrNeutral;
    auto mapped = tools::renderOffscreen(test::device(), s, req);
    ASSERT_TRUE(plain && mapped);
    size_t checked = 0, shoulder = 0, toe = 0;
    double worst = 0;
    for (size_t i = 0; i < size_t(req.width) * req.height; ++i) {
        const uint8_t* in = &plain->linear.pixels[i * 4];
        const uint8_t* out = &mapped->linear.pixels[i * 4];
        if (std::max({in[0], in[1], in[2]}) == 255) continue;  // clipped: the input is unknown
        const std::array<double, 3> want = pbrNeutral({in[0] / 255.0, in[1] / 255.0, in[2] / 255.0});
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(want[size_t(c)] - out[c] / 255.0));
        ++checked;
        shoulder += std::max({in[0], in[1], in[2]}) / 255.0 > 0.8;
        toe += std::min({in[0], in[1], in[2]}) / 255.0 < 0.08;
    }
    std::printf("tone map: %zu pixels checked (%zu in the shoulder, %zu in the toe), worst |error| %.4f\n", checked, shoulder,
                toe, worst);
    EXPECT_GT(shoulder, 100u) << "the frame does not reach the curve's shoulder";
    EXPECT_GT(toe, 100u) << "the frame does not reach the curve's toe";
    EXPECT_LE(worst, 2.0 / 255.0);
}

// Emission against its definition: a surface of emissive luminance L (cd/m^2) shows pi L x
// exposure over its lit colour (a white Lambertian surface of luminance L has illuminance pi L),
// in the first light's pass only. Three boxes whose front faces no light reaches (a sun and a
// lamp behind them): one emissive, one emissive times a 1x1 sRGB texture, one not; each front
// face must be albedo x ambient + pi x exposure x L x texture, in double, within 2/255 (the
// target's rounding and the shading's float error). A second light proves it is added once.
TEST_F(Exposure, EmissionShowsOnceAsPiTimesExposureTimesItsLuminance) {
    Scene s;
    s.name = "emission";
    test::addBox(s, {0, -0.05, 0}, {8, 0.1, 8}, {0.5f, 0.5f, 0.5f}, true);
    const glm::vec3 albedo{0.1f, 0.1f, 0.1f};
    const uint32_t plain = test::addBox(s, {-1.2, 0.6, 0.0}, {0.8, 0.8, 0.05}, albedo);
    const uint32_t glowing = test::addBox(s, {0.0, 0.6, 0.0}, {0.8, 0.8, 0.05}, albedo);
    const uint32_t textured = test::addBox(s, {1.2, 0.6, 0.0}, {0.8, 0.8, 0.05}, albedo);
    const glm::vec3 luminance{0.05f, 0.02f, 0.01f}, luminanceTextured{0.04f, 0.04f, 0.04f};
    s.materials[s.instances[glowing].material].emissive = luminance;
    s.textures.push_back({"emissive", 1, 1, {200, 100, 50, 255}, true});
    Material& t = s.materials[s.instances[textured].material];
    t.emissive = luminanceTextured;
    t.emissiveTexture = 0;
    // The lamp first, so the sun is added in a draw of its own (an added spot or point would be
    // in the light list, which adds no emission anyway).
    Light lamp;
    lamp.type = LightType::Point;
    lamp.position = {0.0, 1.5, -2.0};
    lamp.intensity = 3.0f;
    s.lights.push_back(lamp);
    s.lights.push_back(test::sunFromElevation(35.0, 270.0));  // from -z: the +z faces are unlit
    s.cameras.push_back(test::lookAt({0.0, 0.8, 4.0}, {0.0, 0.6, 0.0}, 0.1, 30.0));
    tools::RenderRequest req;
    req.width = 320;
    req.height = 180;
    req.aov = true;
    req.exposure = 2.0f;
    req.moreLights = tools::lightsBeside(s, 0);
    auto frame = tools::renderOffscreen(test::device(), s, req);
    ASSERT_TRUE(frame) << frame.error().describe();
    (void)tools::writePng(test::outDir() + "/emission.png", tools::encodeSrgb(frame->linear));
    auto everything = reference::RayCaster::create(s, false);
    ASSERT_TRUE(everything);
    const std::vector<uint32_t> picked = reference::pickInstances(**everything, frame->view, frame->proj, req.width, req.height);
    auto srgbToLinear = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
    const glm::dvec3 texel{srgbToLinear(200 / 255.0), srgbToLinear(100 / 255.0), srgbToLinear(50 / 255.0)};
    const glm::dvec3 ambient{FrameView{}.ambient};
    const double pi = 3.14159265358979;
    struct Expect { uint32_t instance; glm::dvec3 colour; size_t judged = 0; double worst = 0; };
    Expect boxes[3] = {{plain, glm::dvec3(albedo) * ambient},
                       {glowing, glm::dvec3(albedo) * ambient + pi * double(req.exposure) * glm::dvec3(luminance)},
                       {textured, glm::dvec3(albedo) * ambient + pi * double(req.exposure) * glm::dvec3(luminanceTextured) * texel}};
    for (uint32_t y = 1; y + 1 < req.height; ++y)
        for (uint32_t x = 1; x + 1 < req.width; ++x) {
            const size_t i = size_t(y) * req.width + x;
            if (frame->aov.normalVisibility[i * 4 + 2] < 0.99f) continue;  // the +z faces only
            for (Expect& e : boxes) {
                bool inside = true;  // away from the face's edge
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) inside &= picked[size_t(int(y) + dy) * req.width + size_t(int(x) + dx)] == e.instance;
                if (!inside) continue;
                for (int c = 0; c < 3; ++c)
                    e.worst = std::max(e.worst, std::abs(frame->linear.pixels[i * 4 + size_t(c)] / 255.0 - std::min(e.colour[c], 1.0)));
                ++e.judged;
            }
        }
    for (const Expect& e : boxes) {
        std::printf("box %u: %zu front-face pixels, expected (%.4f %.4f %.4f), worst |error| %.4f\n", e.instance, e.judged, e.colour.r,
                    e.colour.g, e.colour.b, e.worst);
        EXPECT_GT(e.judged, 500u) << "box " << e.instance;
        EXPECT_LE(e.worst, 2.0 / 255.0) << "box " << e.instance;
    }
}
