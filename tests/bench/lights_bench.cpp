// Many shadowed lights: what each added light costs the frame, on the GPU (timestamp queries,
// median of N frames) and on the CPU (declare, compile and record), measured in one run for 1, 8,
// 32 and 128 lights over the same scene and view, each light a spot or point light with a finite
// range that reaches a part of the view only.
//   - frame ms and main-pass ms with the maps cached (nothing moves: no light pass after the
//     first frame), main-pass ms per added light, and the ratio to the one-light frame;
//   - the same frame with the cache off (every map drawn every frame): light-pass ms (light_ms);
//   - shadow bytes (maps and atlas), and how many lights got a shadow: own maps under the 128 MiB
//     budget, or tiles of the 64 MiB atlas;
//   - CPU ms per frame;
//   - while one sphere moves every frame: light-pass ms with the atlas's static cache (each
//     reached light's static tile copied, only the sphere drawn on it) and without (every caster
//     of each reached light drawn again), and the tiles each way draws and copies;
//   - each light's shadow error against the ray cast (a sample of up to 8 lights per count, each
//     selected in turn): as a listed light read from its atlas tile beside all the others, and
//     alone in the scene with the single-light defaults (its own 2048^2 map).
// Run: build/bin/penumbra_bench_lights [--quick] [--frames N] [--counts N,N,...] [--frames-only] [--csv FILE]
//      [--cache-csv FILE] [--accuracy-csv FILE]
// --counts replaces the light counts (1 first: the ratios are to the one-light frame); --frames-only
// stops after the first table (for A/B runs of two builds).
// It asserts what it measures (exit 1, each failure on stderr): every time positive and finite,
// every light with a map or a reason, and (not with --quick) 128 lights costing more main-pass time
// than one.
#include "bench_checks.h"
#include "extreme_scenes.h"
#include "floors.h"
#include "reference.h"

#include <penumbra/standalone.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

using namespace penumbra;

namespace {

using bench::lightPassMs;
using bench::positive;
void check(bool ok, const std::string& what) { bench::check("penumbra_bench_lights", ok, what); }

// The caster field (about 50k triangles of spheres on a 24 m floor) lit by `count` local lights
// on a jittered grid 2.2 m above it, alternately spots looking down and point lights, each
// reaching 4 m: a light lights a disc of the floor, not the view.
Scene manyLights(size_t count) {
    Scene s = test::casterField(50000, LightType::Spot);
    s.name = "many_lights";
    s.lights.clear();
    const int side = int(std::ceil(std::sqrt(double(count))));
    const double step = 20.0 / side;
    for (size_t k = 0; k < count; ++k) {
        const int gx = int(k % size_t(side)), gz = int(k / size_t(side));
        Light l;
        l.type = k % 2 == 0 ? LightType::Spot : LightType::Point;
        // A fixed jitter (Weyl sequence) so that no light sits on the spheres' grid.
        const double jx = std::fmod(0.618034 * double(k + 1), 1.0) - 0.5, jz = std::fmod(0.754878 * double(k + 1), 1.0) - 0.5;
        l.position = {-10.0 + step * (gx + 0.5 + 0.4 * jx), 2.2, -10.0 + step * (gz + 0.5 + 0.4 * jz)};
        l.direction = {0.0, -1.0, 0.0};
        l.outerConeAngle = 0.9f;
        l.innerConeAngle = 0.6f;
        l.range = 4.0f;
        l.intensity = 12.0f;
        l.color = glm::vec3(0.6f + 0.4f * float(k % 3 == 0), 0.6f + 0.4f * float(k % 3 == 1), 0.6f + 0.4f * float(k % 3 == 2));
        s.lights.push_back(l);
    }
    return s;
}

// The fraction of the view that the box around a light's range covers on screen (1 when the box
// reaches behind the eye), as the light list bins it.
double screenFraction(const Light& l, const glm::dmat4& clipFromWorld) {
    const double r = double(l.range);
    glm::dvec2 lo(1e30), hi(-1e30);
    for (int i = 0; i < 8; ++i) {
        const glm::dvec4 p = clipFromWorld * glm::dvec4(l.position + glm::dvec3((i & 1) ? r : -r, (i & 2) ? r : -r, (i & 4) ? r : -r), 1.0);
        if (!(p.w > 1e-9)) return 1.0;
        lo = glm::min(lo, glm::dvec2(p) / p.w);
        hi = glm::max(hi, glm::dvec2(p) / p.w);
    }
    lo = glm::clamp(lo, -1.0, 1.0);
    hi = glm::clamp(hi, -1.0, 1.0);
    return std::max(0.0, hi.x - lo.x) * std::max(0.0, hi.y - lo.y) / 4.0;
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false;
    uint32_t frames = 7;
    bool framesOnly = false;
    std::vector<size_t> counts;
    std::string csvPath, cacheCsvPath, accuracyCsvPath;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") quick = true;
        else if (a == "--frames" && i + 1 < argc) frames = uint32_t(std::max(3, std::atoi(argv[++i])));
        else if (a == "--csv" && i + 1 < argc) csvPath = argv[++i];
        else if (a == "--cache-csv" && i + 1 < argc) cacheCsvPath = argv[++i];
        else if (a == "--accuracy-csv" && i + 1 < argc) accuracyCsvPath = argv[++i];
        else if (a == "--frames-only") framesOnly = true;
        else if (a == "--counts" && i + 1 < argc) {
            const std::string list = argv[++i];
            for (size_t at = 0; at <= list.size();) {
                const size_t comma = std::min(list.find(',', at), list.size());
                const std::string item = list.substr(at, comma - at);
                char* end = nullptr;
                const unsigned long v = std::strtoul(item.c_str(), &end, 10);
                if (item.empty() || *end != '\0' || v < 1 || v > 4096 || (counts.empty() && v != 1)) {
                    std::fprintf(stderr, "penumbra_bench_lights: --counts %s: want light counts 1..4096 separated by commas, the first 1\n", list.c_str());
                    return 2;
                }
                counts.push_back(size_t(v));
                at = comma + 1;
            }
        }
        else {
            std::fprintf(stderr, "usage: penumbra_bench_lights [--quick] [--frames N] [--counts N,N,...] [--frames-only] [--csv FILE] [--cache-csv FILE] [--accuracy-csv FILE]\n");
            return 2;
        }
    }
    if (quick) frames = 3;
    auto dev = StandaloneDevice::create({});
    if (!dev) {
        std::fprintf(stderr, "penumbra_bench_lights: %s\n", dev.error().describe().c_str());
        return 1;
    }
    const uint32_t W = quick ? 320 : 1280, H = quick ? 180 : 720;
    std::printf("device: %s, %ux%u, median of %u frames\n\n", (*dev)->context().caps().deviceName.c_str(), W, H, frames);
    std::printf("lights  path        maps  frame ms  main ms  per light  x 1 light  uncached light ms  shadow MiB  cpu ms\n");
    // Columns docs/plot_tradeoffs.py reads as scaling rows (lights, series, frame_ms, main_ms, light_ms).
    std::string csv = "lights,series,maps,frame_ms,main_ms,main_ms_per_added_light,frame_ratio,light_ms,shadow_bytes,cpu_ms\n";
    if (counts.empty()) counts = quick ? std::vector<size_t>{1, 8} : std::vector<size_t>{1, 8, 32, 128};
    {  // warm-up: the first frames of a process pay for lazy driver work
        tools::RenderRequest warm;
        warm.width = W;
        warm.height = H;
        warm.frames = 2;
        warm.moreLights = tools::lightsBeside(manyLights(8), 0);
        (void)tools::renderOffscreen(**dev, manyLights(8), warm);
    }
    // Both ways of adding lights, in alternating order within each count: the light list (one
    // draw per object, shadows in the atlas) and a blended draw per light (its own map).
    struct Mode { const char* name; bool list; double oneFrame = 0, oneMain = 0, lastMain = 0; };
    Mode modes[2] = {{"light list", true}, {"draw each", false}};
    for (size_t n : counts) {
        const Scene scene = manyLights(n);
        for (int m = 0; m < 2; ++m) {
            Mode& mode = modes[(size_t(m) + n) % 2];
            tools::RenderRequest req;
            req.width = W;
            req.height = H;
            req.frames = frames;
            req.timing = true;
            req.exposure = 0.05f;
            req.shadows.texelsPerPixel = 1.0f;  // each map sized by what its light covers on screen
            req.moreLights = tools::lightsBeside(scene, 0);
            req.lightList = mode.list;
            if (std::getenv("PENUMBRA_BENCH_NO_SHADOWS")) req.shadows.enabled = false;  // measurement: the shading alone
            auto cached = tools::renderOffscreen(**dev, scene, req);
            req.shadows.cache = false;
            auto uncached = tools::renderOffscreen(**dev, scene, req);
            if (!cached || !uncached) {
                std::fprintf(stderr, "penumbra_bench_lights: %s\n", (cached ? uncached : cached).error().describe().c_str());
                return 1;
            }
            size_t maps = 0;
            const uint64_t bytes = cached->shadowBytes;
            std::vector<ShadowPlan> plans{cached->shadow};
            plans.insert(plans.end(), cached->moreShadows.begin(), cached->moreShadows.end());
            for (const ShadowPlan& p : plans) {
                check(p.rendered || !p.reason.empty(), std::to_string(n) + " lights: a light without a map gives no reason");
                maps += p.rendered;
            }
            const double frame = cached->frameMs, main = cached->medianMs["main"];
            if (n == 1) {
                mode.oneFrame = frame;
                mode.oneMain = main;
            }
            mode.lastMain = main;
            const double perLight = n > 1 ? (main - mode.oneMain) / double(n - 1) : 0.0;
            const double light = lightPassMs(*uncached);
            std::printf("%6zu  %-10s  %4zu  %8.2f  %7.2f  %9.3f  %8.2fx  %17.2f  %10.1f  %6.3f\n", n, mode.name, maps, frame, main, perLight,
                        frame / mode.oneFrame, light, double(bytes) / (1 << 20), cached->cpuMs);
            check(positive(frame) && positive(main) && (!req.shadows.enabled || positive(light)) && positive(cached->cpuMs),
                  std::to_string(n) + " lights, " + mode.name + ": frame " + std::to_string(frame) + " ms, main " + std::to_string(main) +
                      " ms, light " + std::to_string(light) + " ms, cpu " + std::to_string(cached->cpuMs) + " ms");
            csv += std::to_string(n) + "," + mode.name + "," + std::to_string(maps) + "," + std::to_string(frame) + "," +
                   std::to_string(main) + "," + std::to_string(perLight) + "," + std::to_string(frame / mode.oneFrame) + "," +
                   std::to_string(light) + "," + std::to_string(bytes) + "," + std::to_string(cached->cpuMs) + "\n";
        }
    }
    // A known workload against another, not against a clock: 128 lights, more main-pass work than
    // one (about ten times here). Not in --quick, where 8 lights at 320x180 are within the noise of
    // a shared machine running the other tests beside it.
    for (const Mode& mode : modes) {
        if (quick || counts.back() < 32) continue;
        check(mode.lastMain > mode.oneMain, std::string(mode.name) + ": the main pass with " + std::to_string(counts.back()) + " lights (" +
                                                std::to_string(mode.lastMain) + " ms) is not costlier than with one (" +
                                                std::to_string(mode.oneMain) + " ms)");
    }
    if (!csvPath.empty()) std::ofstream(csvPath) << csv;
    if (framesOnly) {
        bench::checkValidation("penumbra_bench_lights", **dev);
        return bench::failures() ? 1 : 0;
    }

    // One sphere moving: the light pass with and without the static cache, in alternating order.
    std::printf("\none sphere moving every frame (cached frames, median of %u)\n", frames);
    // The other way, two lookups (static and dynamic tiles apart, combined in the shader), has no
    // copy but one more compare lookup per pixel for every light with a dynamic caster in reach,
    // in every frame, moving or not: its cost measured as the bare full-screen compare pass with
    // two lookups against one, times the screen share of those lights.
    tools::Floors floors(**dev);
    // Alternating rounds, the median difference (one pass of a shared machine can be off by more
    // than the second lookup costs).
    std::vector<double> ones, twos, extras;
    for (int round = 0; round < 5; ++round) {
        ones.push_back(floors.comparePass(1, W, H, frames));
        twos.push_back(floors.comparePass(2, W, H, frames));
        extras.push_back(twos.back() - ones.back());
    }
    for (auto* v : {&ones, &twos, &extras}) std::sort(v->begin(), v->end());
    const double lookup1 = ones[2], lookup2 = twos[2], extraLookup = extras[2];
    std::printf("the bare compare pass at %ux%u (medians of 5 alternating rounds): one lookup a pixel %.2f ms, two %.2f ms: %.2f ms a second lookup over the view\n", W, H,
                lookup1, lookup2, extraLookup);
    std::printf("lights  static cache  light ms  tiles drawn  static tiles  tiles copied  copy ms  x without  two lookups instead (main ms, every frame)\n");
    std::string cacheCsv = "lights,static_cache,light_ms,tiles_drawn,static_tiles_drawn,tiles_copied,copy_ms,two_lookup_main_ms\n";
    for (size_t n : counts) {
        const Scene scene = manyLights(n);
        // The sphere nearest the middle of the field, on a 1.2 m circle around where it starts.
        uint32_t mover = 1;
        for (uint32_t i = 1; i < scene.instances.size(); ++i)
            if (glm::length(glm::dvec3(scene.instances[i].worldFromObject[3])) < glm::length(glm::dvec3(scene.instances[mover].worldFromObject[3])))
                mover = i;
        Scene moving = scene;
        moving.instances[mover].dynamic = true;
        const glm::dmat4 start = moving.instances[mover].worldFromObject;
        auto poseAt = [&](double t) -> Result<Scene> {
            Scene p = moving;
            const double a = 0.7 * t;
            p.instances[mover].worldFromObject = glm::translate(glm::dmat4(1.0), 1.2 * glm::dvec3(std::cos(a) - 1.0, 0.0, std::sin(a))) * start;
            return p;
        };
        double ms[2] = {0, 0}, copyMs = 0, twoLookups = 0;
        double drawn[2] = {0, 0}, statics[2] = {0, 0}, copied[2] = {0, 0};
        for (int m = 0; m < 2; ++m) {
            const bool cache = (size_t(m) + n) % 2 == 0;
            tools::RenderRequest req;
            req.width = W;
            req.height = H;
            req.frames = frames + 1;
            req.timing = true;
            req.exposure = 0.05f;
            req.shadows.texelsPerPixel = 1.0f;
            req.moreLights = tools::lightsBeside(moving, 0);
            req.staticShadowCache = cache;
            req.poseAt = poseAt;
            req.frameSeconds = 1.0;
            auto r = tools::renderOffscreen(**dev, moving, req);
            if (!r) {
                std::fprintf(stderr, "penumbra_bench_lights: %s\n", r.error().describe().c_str());
                return 1;
            }
            // The moving frames only (the first draws everything): the median of each frame's
            // light passes (a pass that runs in one frame only must not count as a median).
            std::vector<double> perFrame;
            for (size_t f = 1; f < r->frameLog.size(); ++f) perFrame.push_back(r->frameLog[f].lightMs);
            std::sort(perFrame.begin(), perFrame.end());
            ms[cache] = perFrame.size() % 2 ? perFrame[perFrame.size() / 2]
                                            : 0.5 * (perFrame[perFrame.size() / 2 - 1] + perFrame[perFrame.size() / 2]);
            for (size_t f = 1; f < r->frameLog.size(); ++f) {
                drawn[cache] += r->frameLog[f].atlas.tilesDrawn;
                statics[cache] += r->frameLog[f].atlas.staticTilesDrawn;
                copied[cache] += r->frameLog[f].atlas.tilesCopied;
            }
            if (cache) {
                copyMs = r->medianMs.count("shadow.atlas.copy") ? r->medianMs.at("shadow.atlas.copy") : 0.0;
                // The listed lights the sphere reached in some frame (their tiles were redrawn).
                double share = 0;
                for (size_t k = 0; k < r->frameLog[0].inAtlas.size(); ++k) {
                    bool reached = false;
                    for (size_t f = 1; f < r->frameLog.size(); ++f) reached = reached || (r->frameLog[f].inAtlas[k] && r->frameLog[f].lightPasses[k] > 0);
                    if (reached) share += screenFraction(k == 0 ? moving.lights[0] : req.moreLights[k - 1], r->proj * r->view);
                }
                twoLookups = share * extraLookup;
            }
            const double moves = double(r->frameLog.size() - 1);
            drawn[cache] /= moves;
            statics[cache] /= moves;
            copied[cache] /= moves;
            check(positive(ms[cache]), std::to_string(n) + " lights, static cache " + (cache ? "on" : "off") + ": light pass " +
                                           std::to_string(ms[cache]) + " ms while a sphere moves");
        }
        for (int cache = 1; cache >= 0; --cache) {
            char two[32] = "";
            if (cache) std::snprintf(two, sizeof two, "%.2f", twoLookups);
            std::printf("%6zu  %-12s  %8.2f  %11.1f  %12.1f  %12.1f  %7.2f  %8.2fx  %s\n", n, cache ? "on" : "off", ms[cache], drawn[cache],
                        statics[cache], copied[cache], cache ? copyMs : 0.0, ms[cache] / ms[0], two);
            cacheCsv += std::to_string(n) + "," + (cache ? "on" : "off") + "," + std::to_string(ms[cache]) + "," +
                        std::to_string(drawn[cache]) + "," + std::to_string(statics[cache]) + "," + std::to_string(copied[cache]) + "," +
                        std::to_string(cache ? copyMs : 0.0) + "," + std::to_string(cache ? twoLookups : 0.0) + "\n";
        }
        // What each way must do, not how fast: the cache copies every tile it redraws (a light
        // draws its static tile once, when the sphere first enters its reach), without it
        // nothing is copied.
        check(copied[1] == drawn[1] && (statics[1] < drawn[1] || drawn[1] == 0) && copied[0] == 0,
              std::to_string(n) + " lights: while only the sphere moves the cache should copy each redrawn tile (" +
                  std::to_string(copied[1]) + " of " + std::to_string(drawn[1]) + ", " + std::to_string(statics[1]) +
                  " static tiles drawn) and no copy without it (" + std::to_string(copied[0]) + ")");
    }
    if (!cacheCsvPath.empty()) std::ofstream(cacheCsvPath) << cacheCsv;

    // Each light's error against the ray cast: listed (its atlas tile, all the others shaded
    // beside it) and alone with the single-light defaults (its own map).
    const uint32_t AW = quick ? 320 : 640, AH = quick ? 180 : 360;
    std::printf("\neach light's shadow against the ray cast, %ux%u: a sample of the lights, each selected in turn\n", AW, AH);
    std::printf("lights  sampled  way                 mean mismatch  worst mismatch  acne  leaks  tile or map side\n");
    std::string accuracyCsv = "lights,light,way,resolution,judged,mismatch,acne,leaks\n";
    for (size_t n : counts) {
        const Scene scene = manyLights(n);
        auto casters = reference::RayCaster::create(scene, true);
        auto everything = reference::RayCaster::create(scene, false);
        if (!casters || !everything) {
            std::fprintf(stderr, "penumbra_bench_lights: the ray caster could not be made\n");
            return 1;
        }
        const auto camera = reference::CameraModel::of(scene.cameras[0], AW, AH);
        const size_t samples = std::min<size_t>(n, quick ? 2 : 8);
        struct Way { const char* name; double sum = 0, worst = 0; size_t acne = 0, leaks = 0, judgedLights = 0; double side = 0; };
        Way ways[2] = {{"listed (atlas tile)"}, {"alone (defaults)"}};
        for (size_t k = 0; k < samples; ++k) {
            const uint32_t light = uint32_t(samples == 1 ? 0 : k * (n - 1) / (samples - 1));
            for (int w = 0; w < 2; ++w) {
                tools::RenderRequest req;
                req.width = AW;
                req.height = AH;
                req.aov = true;
                req.exposure = 0.05f;
                Scene alone = scene;
                if (w == 0) {
                    req.light = light;
                    req.moreLights = tools::lightsBeside(scene, light);
                    req.listSelectedLight = true;
                    req.shadows.texelsPerPixel = 1.0f;  // as in the frames above
                } else {
                    alone.lights = {scene.lights[light]};
                }
                auto r = tools::renderOffscreen(**dev, w == 0 ? scene : alone, req);
                if (!r) {
                    std::fprintf(stderr, "penumbra_bench_lights: %s\n", r.error().describe().c_str());
                    return 1;
                }
                reference::CompareOptions co;
                if (r->shadow.rendered) co.grid = reference::texelGridOf(r->shadow, scene.lights[light], camera);
                const reference::Comparison c = reference::compareWithReference(r->aov, **casters, **everything, camera, scene.lights[light], co);
                const reference::ShadowMetrics& m = c.metrics;
                if (m.judged == 0) continue;  // the light reaches nothing in view
                Way& way = ways[w];
                way.sum += m.mismatch;
                way.worst = std::max(way.worst, m.mismatch);
                way.acne += m.acne;
                way.leaks += m.leaks;
                way.side += double(r->shadow.resolution);
                ++way.judgedLights;
                accuracyCsv += std::to_string(n) + "," + std::to_string(light) + "," + (w == 0 ? "listed" : "alone") + "," +
                               std::to_string(r->shadow.resolution) + "," + std::to_string(m.judged) + "," + std::to_string(m.mismatch) +
                               "," + std::to_string(m.acne) + "," + std::to_string(m.leaks) + "\n";
            }
        }
        for (const Way& way : ways) {
            const double lights = double(std::max<size_t>(way.judgedLights, 1));
            std::printf("%6zu  %7zu  %-18s  %12.4f%%  %13.4f%%  %4zu  %5zu  %16.0f\n", n, way.judgedLights, way.name, 100.0 * way.sum / lights,
                        100.0 * way.worst, way.acne, way.leaks, way.side / lights);
            check(way.judgedLights > 0, std::to_string(n) + " lights, " + way.name + ": no sampled light reaches the view");
        }
    }
    if (!accuracyCsvPath.empty()) std::ofstream(accuracyCsvPath) << accuracyCsv;
    bench::checkValidation("penumbra_bench_lights", **dev);
    if (bench::failures()) std::fprintf(stderr, "penumbra_bench_lights: %d check(s) failed\n", bench::failures());
    return bench::failures() ? 1 : 0;
}
