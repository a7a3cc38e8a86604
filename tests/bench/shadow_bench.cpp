// Shadow-map cost, measured on the GPU with timestamp queries (median of N frames), each figure
// beside a floor measured in the same run:
//   1. the light pass per light type, resolution and triangle count, against a bare depth-only
//      pass of the same geometry and projections written as simply as possible here (one merged
//      world-space vertex buffer, one draw per face, no bias, no clamp);
//   2. each filter's cost in the main pass at 1280x720 (main with the filter minus main without
//      shadows), against a bare fullscreen pass doing the same number of compare lookups;
//   3. Sascha Willems' shadowmapping defaults (2048^2 D16, 3x3 PCF, bias 1.25 constant and 1.75
//      slope) beside Penumbra's defaults: cost and error against the ray-cast reference;
//   4. planar shadows beside a shadow map;
//   5. the whole frame (light + main pass) against the frame floor: a bare depth pass plus a bare
//      main pass with a Lambert term, per-vertex light coordinates and the same compare lookups;
//   6. moment shadow maps against PCSS at the same penumbra width: a slab 1 m over the ground under
//      a sun whose angular radius makes the penumbra 9 texels of the map wide, the moments blurred
//      over 9 texels; the error against the ray-cast area light, the light leaking, the cost.
// Run: build/bin/penumbra_bench_shadow [--quick] [--frames N] [--csv FILE] [--frame-only] [--moments-only]
//      [--light-only] [--layers-only] [--scaling-csv FILE]
// It also asserts what it measures (exit 1, each failure on stderr): every time positive and
// finite, a 7x7 box filter costlier than a hard compare, Penumbra's defaults with no acne and at
// most 0.05% leaks against the reference's own view, planar shadows within 0.2% mismatch.
#include "bench_checks.h"
#include "reference.h"
#include "extreme_scenes.h"

#include <penumbra/builtin_scenes.h>
#include <penumbra/resources.h>

#include "floors.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>

using namespace penumbra;

namespace {

struct Options {
    bool quick = false;
    bool frameOnly = false;  // section 5 alone
    bool momentsOnly = false;  // section 6 alone
    bool lightOnly = false;    // section 1 alone
    bool layersOnly = false;   // section 5b alone (the frame floor with cascades and a cube)
    std::string scalingCsv;  // section 5 as triangles,series,frame_ms rows (docs/plot_tradeoffs.py)
    uint32_t frames = 7;
    std::string csv;
};

using bench::lightPassMs;
using bench::positive;
void check(bool ok, const std::string& what) { bench::check("penumbra_bench_shadow", ok, what); }

// The median of rounds (an odd count: the middle one).
double medianOf(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") o.quick = true;
        else if (a == "--frames" && i + 1 < argc) o.frames = uint32_t(std::max(3, std::atoi(argv[++i])));
        else if (a == "--csv" && i + 1 < argc) o.csv = argv[++i];
        else if (a == "--frame-only") o.frameOnly = true;
        else if (a == "--moments-only") o.momentsOnly = true;
        else if (a == "--light-only") o.lightOnly = true;
        else if (a == "--layers-only") o.layersOnly = o.frameOnly = true;
        else if (a == "--scaling-csv" && i + 1 < argc) o.scalingCsv = argv[++i];
        else {
            std::fprintf(stderr, "usage: penumbra_bench_shadow [--quick] [--frames N] [--csv FILE] [--frame-only] [--moments-only] "
                                 "[--light-only] [--layers-only] [--scaling-csv FILE]\n");
            return 2;
        }
    }
    if (o.quick) o.frames = 3;
    auto dev = StandaloneDevice::create({});
    if (!dev) {
        std::fprintf(stderr, "penumbra_bench_shadow: %s\n", dev.error().describe().c_str());
        return 1;
    }
    tools::Floors floors(**dev);
    std::string csv = "section,case,penumbra_ms,floor_ms,ratio,extra\n";
    std::printf("device: %s, median of %u frames\n\n", (*dev)->context().caps().deviceName.c_str(), o.frames);

    if (!o.frameOnly && !o.momentsOnly) {  // sections 1 to 4
    // 1. Light pass vs the bare depth pass.
    std::printf("light pass                   penumbra ms   bare ms   ratio   per-draw ms   ratio\n");
    struct LightCase { LightType type; uint32_t res; size_t tris; };
    std::vector<LightCase> lightCases;
    for (LightType t : {LightType::Directional, LightType::Spot, LightType::Point}) {
        if (o.quick) {
            lightCases.push_back({t, 512, 1000});
            continue;
        }
        for (uint32_t res : {512u, 1024u, 2048u, 4096u}) lightCases.push_back({t, res, 10000});
        for (size_t tris : {1000ul, 100000ul, 1000000ul}) lightCases.push_back({t, 2048, tris});
    }
    for (const LightCase& c : lightCases) {
        const Scene scene = test::casterField(c.tris, c.type);
        tools::RenderRequest req;
        req.width = 320;
        req.height = 180;
        req.frames = o.frames;
        req.timing = true;
        req.shadows.resolution = c.res;
        req.shadows.cache = false;
        req.shadows.cascades = 1;
        // Five rounds (one when quick) of the three (Penumbra, one draw per instance, the bare
        // pass), each round starting with the next of them so that none is always first after a
        // cell's setup; medians of the rounds: on a shared machine a single round of small maps
        // moves by a factor of two. The plan the bare pass draws comes from one untimed frame.
        std::vector<double> oursMs, bareMs, splitMs;
        tools::RenderRequest once = req;
        once.frames = 1;
        auto planned = tools::renderOffscreen(**dev, scene, once);
        if (!planned) {
            std::fprintf(stderr, "%s\n", planned.error().describe().c_str());
            return 1;
        }
        const ShadowPlan plan = planned->shadow;
        auto penumbraMs = [&](bool merged) -> double {
            req.mergeStaticCasters = merged;  // off: one draw per instance (ForwardRendererInfo::mergeStaticCasters)
            auto r = tools::renderOffscreen(**dev, scene, req);
            if (!r) {
                std::fprintf(stderr, "%s\n", r.error().describe().c_str());
                return -1;
            }
            return lightPassMs(*r);
        };
        const int rounds = o.quick ? 1 : 5;
        for (int round = 0; round < rounds; ++round)
            for (int k = 0; k < 3; ++k) {
                switch ((round + k) % 3) {
                    case 0: oursMs.push_back(penumbraMs(true)); break;
                    case 1: splitMs.push_back(penumbraMs(false)); break;
                    default: bareMs.push_back(floors.depthPass(scene, plan, o.frames)); break;
                }
            }
        const double ours = medianOf(oursMs), bare = medianOf(bareMs), split = medianOf(splitMs);
        char name[96];
        std::snprintf(name, sizeof name, "%s %u^2 %zu tris", lightTypeName(c.type), c.res, scene.triangleCount());
        std::printf("%-28s %8.2f  %8.2f   %5.2fx   %8.2f   %5.2fx\n", name, ours, bare, ours / bare, split, split / bare);
        check(positive(ours) && positive(bare) && positive(split),
              std::string(name) + ": light pass " + std::to_string(ours) + " ms, per-draw " + std::to_string(split) + " ms, bare " +
                  std::to_string(bare) + " ms");
        csv += std::string("light,") + name + "," + std::to_string(ours) + "," + std::to_string(bare) + "," + std::to_string(ours / bare) +
               ",per-draw " + std::to_string(split / bare) + "\n";
    }

    if (!o.lightOnly) {  // sections 2 to 4
    // 2. Filters at 1280x720: main-pass cost over no shadows, against the bare compare pass.
    std::printf("\nfilter (1280x720)      main ms  filter ms  taps  bare ms   ratio\n");
    const Scene def = *builtinScene("default");
    auto mainMs = [&](const ShadowSettings& s) {
        tools::RenderRequest req;
        req.width = o.quick ? 320 : 1280;
        req.height = o.quick ? 180 : 720;
        req.frames = o.frames;
        req.timing = true;
        req.shadows = s;
        auto r = tools::renderOffscreen(**dev, def, req);
        return r ? r->medianMs["main"] : -1.0;
    };
    ShadowSettings none;
    none.enabled = false;
    (void)mainMs(none);  // warm-up: the first frames of a process pay for lazy driver work
    const double base = mainMs(none);
    check(positive(base), "main pass without shadows: " + std::to_string(base) + " ms");
    std::map<std::string, double> filterMs;
    struct FilterCase { const char* name; ShadowFilter f; uint32_t size; bool shader; uint32_t taps; };
    const FilterCase filters[] = {{"hard", ShadowFilter::Hard, 3, false, 1},      {"pcf 2x2 (sampler)", ShadowFilter::Bilinear, 3, false, 1},
                                  {"pcf 2x2 (shader)", ShadowFilter::Bilinear, 3, true, 4}, {"box 3x3", ShadowFilter::Box, 3, false, 9},
                                  {"box 5x5", ShadowFilter::Box, 5, false, 25},   {"box 7x7", ShadowFilter::Box, 7, false, 49},
                                  {"poisson 16", ShadowFilter::Poisson, 3, false, 16}, {"pcss 16+32", ShadowFilter::Pcss, 3, false, 48}};
    for (const FilterCase& f : filters) {
        ShadowSettings s;
        s.filter = f.f;
        s.pcfSize = f.size;
        s.shaderBilinear = f.shader;
        const double m = mainMs(s), cost = std::max(m - base, 0.0);
        const double bare = floors.comparePass(f.taps, o.quick ? 320 : 1280, o.quick ? 180 : 720, o.frames);
        std::printf("%-20s %8.2f  %8.2f  %4u  %7.2f  %5.2fx\n", f.name, m, cost, f.taps, bare, cost / bare);
        check(positive(m) && positive(bare), std::string(f.name) + ": main " + std::to_string(m) + " ms, bare " + std::to_string(bare) + " ms");
        filterMs[f.name] = m;
        csv += std::string("filter,") + f.name + "," + std::to_string(cost) + "," + std::to_string(bare) + "," +
               std::to_string(cost / bare) + ",main " + std::to_string(m) + "\n";
    }

    // Known workloads against each other, not against a clock: 49 compares per pixel cost more
    // than one.
    check(filterMs["box 7x7"] > filterMs["hard"], "box 7x7 (" + std::to_string(filterMs["box 7x7"]) + " ms) not costlier than hard (" +
                                                      std::to_string(filterMs["hard"]) + " ms)");

    // 3. Sascha Willems' shadowmapping defaults beside Penumbra's.
    std::printf("\nscene            settings        light ms  main ms  mismatch   acne     leaks    mae\n");
    ShadowSettings willems;
    willems.resolution = 2048;
    willems.format = VK_FORMAT_D16_UNORM;
    willems.filter = ShadowFilter::Box;
    willems.pcfSize = 3;
    willems.biasConstant = 1.25f;
    willems.biasSlope = 1.75f;
    willems.normalOffsetTexels = 0.0f;
    willems.cache = false;
    ShadowSettings ours;
    ours.cache = false;
    std::vector<std::pair<std::string, Scene>> scenes = {{"default", def}, {"hovering_slab", test::hoveringSlab()}};
    if (!o.quick) scenes.push_back({"grazing_poles", test::grazingPoles()});
    for (const auto& [name, scene] : scenes) {
        auto caster = reference::RayCaster::create(scene);
        auto everything = reference::RayCaster::create(scene, false);
        for (const auto& [label, s] : {std::pair<const char*, ShadowSettings>{"willems", willems}, {"penumbra", ours}}) {
            tools::RenderRequest req;
            req.width = 640;
            req.height = 360;
            req.frames = o.frames;
            req.timing = true;
            req.aov = true;
            req.shadows = s;
            auto r = tools::renderOffscreen(**dev, scene, req);
            if (!r || !caster || !everything) return 1;
            const auto camera = reference::CameraModel::of(scene.cameras[0], req.width, req.height);
            const auto m = reference::compareWithReference(r->aov, **caster, **everything, camera, scene.lights[0]).metrics;
            if (std::string(label) == "penumbra")
                check(m.acne == 0 && m.leakFraction <= 0.0005, name + ", Penumbra's defaults: " + m.describe());
            std::printf("%-16s %-14s %8.2f %8.2f  %7.3f%%  %6.3f%%  %6.3f%%  %.4f\n", name.c_str(), label, lightPassMs(*r),
                        r->medianMs["main"], m.mismatch * 100, m.acneFraction * 100, m.leakFraction * 100, m.meanAbsError);
            csv += "peer," + name + " " + label + "," + std::to_string(lightPassMs(*r) + r->medianMs["main"]) + ",,," +
                   "mismatch " + std::to_string(m.mismatch) + " acne " + std::to_string(m.acneFraction) + " leak " +
                   std::to_string(m.leakFraction) + " mae " + std::to_string(m.meanAbsError) + "\n";
        }
    }
    // 4. Planar projected shadows beside a shadow map on the same scene with one receiver, and the
    //    two offset paths beside each other (whole frame: light pass + main pass).
    std::printf("\nplanar (%s, 640x360)     frame ms  main ms  mask ms  mismatch on the receiver\n", "planar scene");
    const Scene planarScene = *builtinScene("planar");
    auto everything = reference::RayCaster::create(planarScene, false);
    auto occluders = reference::RayCaster::create(planarScene, true);
    struct PlanarCase { const char* name; bool planar; PlanarOffset offset; size_t moreLights; };
    for (const PlanarCase& c : {PlanarCase{"shadow map (cube, pcf)", false, PlanarOffset::DepthBias, 0},
                                PlanarCase{"planar, depth bias", true, PlanarOffset::DepthBias, 0},
                                PlanarCase{"planar, ordering", true, PlanarOffset::Ordering, 0},
                                PlanarCase{"planar, bias, 2 lights", true, PlanarOffset::DepthBias, 1},
                                PlanarCase{"planar, bias, 4 lights", true, PlanarOffset::DepthBias, 3},
                                PlanarCase{"shadow maps, 4 lights", false, PlanarOffset::DepthBias, 3}}) {
        tools::RenderRequest req;
        req.width = 640;
        req.height = 360;
        req.frames = o.frames;
        req.timing = true;
        req.aov = true;
        req.shadows.cache = false;
        req.shadows.enabled = !c.planar;
        req.planar.enabled = c.planar;
        req.planar.offset = c.offset;
        for (size_t k = 0; k < c.moreLights; ++k) req.moreLights.push_back(test::sunFromElevation(40.0 + 10.0 * double(k), 60.0 + 90.0 * double(k)));
        auto r = tools::renderOffscreen(**dev, planarScene, req);
        if (!r || !everything || !occluders) return 1;
        const auto camera = reference::CameraModel::of(planarScene.cameras[0], req.width, req.height);
        const auto surfaces = reference::castCameraRays(**everything, camera);
        std::vector<uint8_t> mask(surfaces.size());
        for (size_t i = 0; i < surfaces.size(); ++i)
            mask[i] = surfaces[i].hit() && planarScene.instances[surfaces[i].instance].receiver;
        reference::CompareOptions co;
        co.mask = &mask;
        const auto m = reference::compareWithReference(r->aov, **occluders, **everything, camera, planarScene.lights[0], co).metrics;
        if (c.planar) check(m.mismatch <= 0.002, std::string(c.name) + ": receiver mismatch " + m.describe());
        std::printf("%-26s %8.2f %8.2f %8.2f  %7.3f%%\n", c.name, r->frameMs, r->medianMs["main"], r->medianMs["planar.mask"],
                    m.mismatch * 100);
        csv += std::string("planar,") + c.name + "," + std::to_string(r->frameMs) + ",,," + "mismatch " + std::to_string(m.mismatch) + "\n";
    }
    }  // sections 2 to 4
    }  // sections 1 to 4
    // 6. Moment shadow maps against PCSS at the same penumbra width. The penumbra of a sun of
    //    angular radius a behind a caster d along the light is 2 d tan(a) wide; a is chosen so that
    //    it is kWidth texels of the one-cascade map, and the moments' box blur is kWidth texels
    //    (r = 4). Three alternating rounds, medians.
    if (!o.frameOnly && !o.lightOnly) {
        constexpr double kWidth = 9.0, kHeight = 1.0, kElevation = 60.0;
        Scene slab;
        slab.name = "penumbra_slab";
        test::addBox(slab, {0, -0.05, 0}, {20, 0.1, 20}, {0.8f, 0.8f, 0.8f}, true);
        test::addBox(slab, {0, kHeight + 0.025, 0}, {2.0, 0.05, 2.0}, {0.3f, 0.5f, 0.8f});
        slab.lights.push_back(test::sunFromElevation(kElevation, 210.0));
        slab.cameras.push_back(test::lookAt({3.5, 3.0, 3.5}, {-0.6, 0.0, -0.4}, 0.1, 30.0));
        ShadowSettings base;
        base.cache = false;
        base.cascades = 1;
        const uint32_t W = o.quick ? 320 : 640, H = o.quick ? 180 : 360;
        const ShadowPlan plan = planShadow(slab.lights[0], {slab.worldBounds(), slab.worldBounds()}, slab.cameras[0], W, H, base, true);
        const double d = kHeight / std::sin(kElevation * 3.141592653589793 / 180.0);
        slab.lights[0].angularRadius = float(std::atan(kWidth * plan.texelWorld[0] / (2.0 * d)));
        auto occluders = reference::RayCaster::create(slab, true);
        if (!occluders) return 1;
        struct MomentCase { const char* name; ShadowFilter filter; uint32_t taps; uint32_t radius; uint32_t downsample; };
        const MomentCase cases[] = {{"pcss 8+16", ShadowFilter::Pcss, 8, 0, 1}, {"pcss 16+32", ShadowFilter::Pcss, 16, 0, 1},
                                    {"moments r4 (9 texels)", ShadowFilter::Moments, 0, 4, 1},
                                    {"moments r3 (7 texels)", ShadowFilter::Moments, 0, 3, 1},
                                    {"moments half, r2 (10 texels)", ShadowFilter::Moments, 0, 2, 2},
                                    {"pcf 2x2 (hard edge)", ShadowFilter::Bilinear, 0, 0, 1}};
        std::map<std::string, std::vector<double>> light, main, frame;
        std::map<std::string, reference::ShadowMetrics> metrics;
        for (int round = 0; round < 3; ++round)
            for (const MomentCase& c : cases) {
                tools::RenderRequest req;
                req.width = W;
                req.height = H;
                req.frames = o.frames;
                req.timing = true;
                req.aov = true;
                req.shadows = base;
                req.shadows.filter = c.filter;
                req.shadows.pcssBlockerTaps = std::max(4u, c.taps);
                req.shadows.pcssFilterTaps = std::max(4u, 2 * c.taps);
                req.shadows.momentBlurTexels = c.radius;
                req.shadows.momentDownsample = c.downsample;
                auto r = tools::renderOffscreen(**dev, slab, req);
                if (!r) {
                    std::fprintf(stderr, "%s\n", r.error().describe().c_str());
                    return 1;
                }
                light[c.name].push_back(lightPassMs(*r));
                main[c.name].push_back(r->medianMs["main"]);
                frame[c.name].push_back(lightPassMs(*r) + r->medianMs["main"]);
                if (round == 0) metrics[c.name] = reference::compareVisibility(r->aov, **occluders, slab.lights[0], 64);
            }
        std::printf("\nmoments vs pcss, penumbra %.0f texels (sun %.4f rad, %ux%u)   light ms  main ms  frame ms   mae     leaks\n", kWidth,
                    double(slab.lights[0].angularRadius), W, H);
        for (const MomentCase& c : cases) {
            const reference::ShadowMetrics& m = metrics[c.name];
            const double l = medianOf(light[c.name]), mm = medianOf(main[c.name]), f = medianOf(frame[c.name]);
            check(positive(l) && positive(mm), std::string(c.name) + ": times");
            std::printf("%-46s %8.2f %8.2f %8.2f   %.4f  %6.3f%%\n", c.name, l, mm, f, m.meanAbsError, m.leakFraction * 100);
            csv += std::string("moments,") + c.name + "," + std::to_string(f) + ",,," + "light " + std::to_string(l) + " main " +
                   std::to_string(mm) + " mae " + std::to_string(m.meanAbsError) + " leak " + std::to_string(m.leakFraction) + "\n";
        }
        // Both soft filters must be closer to the area light than the hard edge is.
        check(metrics["moments r4 (9 texels)"].meanAbsError < metrics["pcf 2x2 (hard edge)"].meanAbsError,
              "moments at the penumbra's width are no closer to the area light than a hard edge");
    }
    // 5. The whole frame against the frame floor (light pass + main pass, cache off), on a scene
    //    like the peer's own sample: the caster field of about 50k triangles (and 10k, 1M), one spot
    //    light, a 2048^2 D16 map, 1280x720; hard, 2x2 and 3x3. The floor is the bare depth pass
    //    plus a bare main pass drawing the same triangles with a Lambert term, the light clip
    //    coordinates per vertex and the same compare lookups (tools/bench/floors.cpp).
    if (!o.momentsOnly && !o.lightOnly && !o.layersOnly)
        std::printf("\nframe (%ux%u, spot, 2048^2 D16)      frame ms  floor ms   ratio  target\n", o.quick ? 320u : 1280u,
                    o.quick ? 180u : 720u);
    std::string scaling = "triangles,series,frame_ms\n";
    struct FrameCase { const char* name; ShadowFilter filter; uint32_t taps; bool linear; double target; };
    const FrameCase frameCases[] = {{"hard", ShadowFilter::Hard, 1, false, 1.3},
                                    {"pcf 2x2 (sampler)", ShadowFilter::Bilinear, 1, true, 1.3},
                                    {"box 3x3", ShadowFilter::Box, 9, false, 1.5}};
    const std::vector<size_t> fields = o.momentsOnly || o.lightOnly || o.layersOnly ? std::vector<size_t>{} : o.quick ? std::vector<size_t>{10000}
                                                                                     : std::vector<size_t>{10000, 50000, 1000000};
    // Rounds of Penumbra then the floor, each the median of its frames; the medians of the
    // rounds (a shared machine's slow spell lands on both sides), printed in a column of
    // `width`, checked and added to the CSV. Returns {frame, floor} ms, or {-1, -1} on an error.
    auto frameAgainstFloor = [&](const Scene& field, const tools::RenderRequest& req, const FrameCase& c, const std::string& name,
                                 int width, const std::function<double(const tools::RenderResult&)>& floorOf) -> std::pair<double, double> {
        std::vector<double> frames, floorsMs;
        for (int round = 0; round < (o.quick ? 1 : 3); ++round) {
            auto r = tools::renderOffscreen(**dev, field, req);
            if (!r) {
                std::fprintf(stderr, "%s\n", r.error().describe().c_str());
                return {-1, -1};
            }
            frames.push_back(lightPassMs(*r) + r->medianMs["main"]);
            floorsMs.push_back(floorOf(*r));
        }
        const double frame = medianOf(frames), floorMs = medianOf(floorsMs);
        std::printf("%-*s %8.2f  %8.2f  %5.2fx  %4.1fx %s\n", width, name.c_str(), frame, floorMs, frame / floorMs, c.target,
                    frame / floorMs <= c.target ? "met" : "not met");
        check(positive(frame) && positive(floorMs), name + ": frame " + std::to_string(frame) + " ms, floor " + std::to_string(floorMs) + " ms");
        csv += "frame," + name + "," + std::to_string(frame) + "," + std::to_string(floorMs) + "," + std::to_string(frame / floorMs) +
               ",target " + std::to_string(c.target) + "\n";
        return {frame, floorMs};
    };
    for (size_t tris : fields) {
        const Scene field = test::casterField(tris, LightType::Spot);
        for (const FrameCase& c : frameCases) {
            tools::RenderRequest req;
            req.width = o.quick ? 320 : 1280;
            req.height = o.quick ? 180 : 720;
            req.frames = o.frames;
            req.timing = true;
            req.shadows.resolution = 2048;
            req.shadows.format = VK_FORMAT_D16_UNORM;
            req.shadows.filter = c.filter;
            req.shadows.pcfSize = 3;
            req.shadows.cache = false;
            char name[96];
            std::snprintf(name, sizeof name, "%zu tris, %s", field.triangleCount(), c.name);
            const auto [frame, floorMs] = frameAgainstFloor(field, req, c, name, 36, [&](const tools::RenderResult& r) {
                return floors.framePass(field, r.shadow, VK_FORMAT_D16_UNORM, r.proj * r.view, field.lights[0].position, c.taps, c.linear,
                                        req.width, req.height, o.frames);
            });
            if (frame < 0) return 1;
            std::string series = c.name;  // short enough for the plot's legend
            if (const size_t cut = series.find(" ("); cut != std::string::npos) series.resize(cut);
            scaling += std::to_string(field.triangleCount()) + ",Penumbra " + series + "," + std::to_string(frame) + "\n";
            scaling += std::to_string(field.triangleCount()) + ",floor " + series + "," + std::to_string(floorMs) + "\n";
        }
    }
    // 5b. The same frame for the lights of several layers, on the peer-like field (10k when
    //     quick): the sun's cascades (blend 0, so that each pixel makes one cascade's lookups, as
    //     the floor does; and the default blend band beside it) and a point light's own cube map
    //     (lightList off), 2048^2 D16 a layer. The floor draws every layer Penumbra draws and
    //     picks each pixel's cascade by view depth or its face by major axis (Floors::layersPass).
    if (!o.momentsOnly && !o.lightOnly) {
        std::printf("\nframe, several layers (%ux%u, 2048^2 D16)               frame ms  floor ms   ratio  target\n", o.quick ? 320u : 1280u,
                    o.quick ? 180u : 720u);
        struct LayersCase { const char* name; LightType type; uint32_t cascades; float blend; size_t filter; bool dither = false; };
        std::vector<LayersCase> layersCases;
        for (size_t c = 0; c < 3; ++c) {
            layersCases.push_back({"sun, 2 cascades", LightType::Directional, 2, 0.0f, c});
            layersCases.push_back({"point, cube", LightType::Point, 1, 0.0f, c});
        }
        layersCases.push_back({"sun, 4 cascades", LightType::Directional, 4, 0.0f, 1});
        layersCases.push_back({"sun, 2 cascades, blend 0.1", LightType::Directional, 2, 0.1f, 1});
        layersCases.push_back({"sun, 2 cascades, blend 0.1 dithered", LightType::Directional, 2, 0.1f, 1, true});
        if (o.quick) layersCases = {layersCases[1], layersCases[2]};  // 2x2 on the cube, hard on the cascades
        const size_t tris = o.quick ? 10000 : 50000;
        for (const LayersCase& lc : layersCases) {
            const FrameCase& c = frameCases[lc.filter];
            const Scene field = test::casterField(tris, lc.type);
            tools::RenderRequest req;
            req.width = o.quick ? 320 : 1280;
            req.height = o.quick ? 180 : 720;
            req.frames = o.frames;
            req.timing = true;
            req.lightList = false;  // the point light's own cube map
            req.shadows.resolution = 2048;
            req.shadows.format = VK_FORMAT_D16_UNORM;
            req.shadows.filter = c.filter;
            req.shadows.pcfSize = 3;
            req.shadows.cache = false;
            req.shadows.cascades = lc.cascades;
            req.shadows.cascadeBlend = lc.blend;
            req.shadows.cascadeDither = lc.dither;
            char name[96];
            std::snprintf(name, sizeof name, "%zu tris, %s, %s", field.triangleCount(), lc.name, c.name);
            const auto [frame, floorMs] = frameAgainstFloor(field, req, c, name, 58, [&](const tools::RenderResult& r) {
                return floors.layersPass(field, r.shadow, VK_FORMAT_D16_UNORM, r.proj * r.view, r.view, field.lights[0], c.taps, c.linear,
                                         req.width, req.height, o.frames);
            });
            if (frame < 0) return 1;
        }
    }
    if (!o.csv.empty()) std::ofstream(o.csv) << csv;
    if (!o.scalingCsv.empty()) std::ofstream(o.scalingCsv) << scaling;
    bench::checkValidation("penumbra_bench_shadow", **dev);
    if (bench::failures()) std::fprintf(stderr, "penumbra_bench_shadow: %d check(s) failed\n", bench::failures());
    return bench::failures() ? 1 : 0;
}
