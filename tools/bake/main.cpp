// penumbra-bake SCENE --out FILE.exr [--texel-size METRES] [--samples N] [--threads T]
//               [--no-cluster] [--ground]
// Bakes the static lights' direct irradiance, shadows included, into a light-map atlas
// (docs/light-maps.md). A progress bar with an ETA goes to a terminal; nothing when not a TTY.
// Exit status (docs/robustness.md): 0 ok, 2 bad input (missing scene, no static light, bad option,
// unwritable output), 1 other failure.
#include "args.h"
#include "cli.h"
#include "bake.h"
#include "image_io.h"
#include "scene_input.h"

#include <chrono>
#include <cstdio>
#include <unistd.h>

using namespace penumbra;

namespace {
constexpr const char* kTool = "penumbra-bake";

int run(int argc, char** argv) {
    auto fail = [](int code, const std::string& m) { return tools::fail(kTool, code, m); };
    auto args = tools::Args::parse(argc, argv, {"no-cluster", "ground", "help"}, {"out", "texel-size", "samples", "threads"});
    if (!args) return fail(2, args.error().message);
    if (args->flag("help")) {
        std::fputs("usage: penumbra-bake SCENE --out FILE.exr [--texel-size METRES] [--samples N] [--threads T] [--no-cluster] [--ground]\n",
                   stdout);
        return 0;
    }
    auto positional = tools::onePositional(args->positional(), "SCENE");
    if (!positional) return tools::fail(kTool, positional.error());
    tools::currentInput() = *positional;
    if (!args->has("out")) return fail(2, "missing --out FILE.exr (see --help)");
    bake::BakeSettings s;
    auto texel = args->number("texel-size", s.texelSize, 1e-4, 1e3);
    auto samples = args->integer("samples", s.samples, 1, 4096);
    auto threads = args->integer("threads", 0, 0, 256);
    if (!texel) return fail(2, texel.error().message);
    if (!samples) return fail(2, samples.error().message);
    if (!threads) return fail(2, threads.error().message);
    s.texelSize = *texel;
    s.samples = int(*samples);
    s.threads = int(*threads);
    s.cluster = !args->flag("no-cluster");
    const std::string out = args->string("out");
    if (auto ok = tools::checkOutputs({{"--out", out}}); !ok) return tools::fail(kTool, ok.error());
    std::vector<std::string> warnings;
    tools::SceneInput input;
    input.ground = args->flag("ground");
    auto scene = tools::loadSceneInput(*positional, input, warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "penumbra-bake: warning: %s\n", w.c_str());
    if (!scene) return tools::fail(kTool, scene.error());
    const auto start = std::chrono::steady_clock::now();
    if (isatty(2)) {
        s.progress = [start](size_t done, size_t total) {
            const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            const double eta = done ? t / double(done) * double(total - done) : 0;
            const int filled = total ? int(30 * done / total) : 30;
            std::fprintf(stderr, "\r[%s%s] %zu/%zu texels  %.1fs  ETA %.1fs ", std::string(size_t(filled), '#').c_str(),
                         std::string(size_t(30 - filled), '.').c_str(), done, total, t, eta);
            if (done == total) std::fputc('\n', stderr);
        };
    }
    auto baked = bake::bakeLightMap(*scene, s);
    if (!baked) return tools::fail(kTool, baked.error());
    auto exr = bake::encodeLightMapExr(baked->map);
    if (!exr) return fail(1, exr.error().message);
    if (auto w = tools::writeFileAtomic(out, *exr); !w) return tools::fail(kTool, w.error());
    const bake::LightMap& m = baked->map;
    std::printf("%ux%u atlas (%zu texels before clustering), %zu charts, %zu collapsed (error %.4f), %zu rays in %.2fs\n",
                m.width, m.height, m.texelsUnclustered, m.charts, m.chartsClustered, m.clusterError, m.texelSamples, m.bakeSeconds);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return tools::runTool(kTool, [&] { return run(argc, argv); });
}
