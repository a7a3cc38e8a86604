// Many shadowed lights: what each added light costs the frame, on the GPU (timestamp queries,
// median of N frames) and on the CPU (declare, compile and record), measured in one run for 1, 8,
// 32 and 128 lights over the same scene and view, each light a spot or point light with a finite
// range that reaches a part of the view only.
//   - frame ms and main-pass ms with the maps cached (nothing moves: no light pass after the
//     first frame), main-pass ms per added light, and the ratio to the one-light frame;
//   - the same frame with the cache off (every map drawn every frame): light-pass ms (light_ms);
//   - shadow bytes (maps and atlas), and how many lights got a shadow: own maps under the 128 MiB
//     budget, or tiles of the 64 MiB atlas;
//   - CPU ms per frame.
// Run: build/bin/penumbra_bench_lights [--quick] [--frames N] [--csv FILE]
// It asserts what it measures (exit 1, each failure on stderr): every time positive and finite,
// every light with a map or a reason, and (not with --quick) 128 lights costing more main-pass time
// than one.
#include "bench_checks.h"
#include "extreme_scenes.h"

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

}  // namespace

int main(int argc, char** argv) {
    bool quick = false;
    uint32_t frames = 7;
    std::string csvPath;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") quick = true;
        else if (a == "--frames" && i + 1 < argc) frames = uint32_t(std::max(3, std::atoi(argv[++i])));
        else if (a == "--csv" && i + 1 < argc) csvPath = argv[++i];
        else {
            std::fprintf(stderr, "usage: penumbra_bench_lights [--quick] [--frames N] [--csv FILE]\n");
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
    const std::vector<size_t> counts = quick ? std::vector<size_t>{1, 8} : std::vector<size_t>{1, 8, 32, 128};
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
        if (quick) continue;
        check(mode.lastMain > mode.oneMain, std::string(mode.name) + ": the main pass with " + std::to_string(counts.back()) + " lights (" +
                                                std::to_string(mode.lastMain) + " ms) is not costlier than with one (" +
                                                std::to_string(mode.oneMain) + " ms)");
    }
    if (!csvPath.empty()) std::ofstream(csvPath) << csv;
    if (bench::failures()) std::fprintf(stderr, "penumbra_bench_lights: %d check(s) failed\n", bench::failures());
    return bench::failures() ? 1 : 0;
}
