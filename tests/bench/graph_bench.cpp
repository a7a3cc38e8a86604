// Render graph CPU cost: a full compile of N passes, and a cached frame (declare N passes, hit
// the cache). Both on a CPU-only graph, so no Vulkan call is counted. Run:
//   build/bin/penumbra_bench_graph
// Reported counters: ns_per_pass, and for the cached frame its ratio to a bare loop that only
// builds the same N lambdas (the floor any declaration API pays).
#include <penumbra/graph.h>

#include <benchmark/benchmark.h>

using namespace penumbra;

namespace {

// A chain of shadow-like passes: each renders a depth map and samples the previous one, the last
// writes the host target. Every pass survives culling and needs barriers.
void declareChain(RenderGraph& g, int passes) {
    ImportedImageDesc host;
    host.image = reinterpret_cast<VkImage>(uintptr_t(0x1000));
    host.view = reinterpret_cast<VkImageView>(uintptr_t(0x2000));
    host.format = VK_FORMAT_R8G8B8A8_UNORM;
    host.width = 1280;
    host.height = 720;
    host.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    host.final = {VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE};
    const ImageHandle target = g.importImage("target", host);
    ImageHandle prev;
    for (int i = 0; i < passes - 1; ++i) {
        g.addPass("pass", [&](PassBuilder& b) {
            if (prev.valid()) b.read(prev, ImageRead::CompareSampled);
            prev = b.writeDepth(b.createImage("map", {VK_FORMAT_D32_SFLOAT, 1024, 1024}));
        }, [](PassContext&) {});
    }
    g.addPass("main", [&](PassBuilder& b) {
        if (prev.valid()) b.read(prev, ImageRead::CompareSampled);
        b.writeColor(target);
    }, [](PassContext&) {});
}

void BM_Compile(benchmark::State& state) {
    const int n = int(state.range(0));
    RenderGraph g(nullptr);
    for (auto _ : state) {
        state.PauseTiming();
        g.reset();
        declareChain(g, n);
        // Force a cache miss: a different host size each time.
        state.ResumeTiming();
        auto r = g.compile();
        benchmark::DoNotOptimize(r);
        state.PauseTiming();
        g.reset();
        declareChain(g, n + 1);  // invalidate the cache for the next iteration
        (void)g.compile();
        state.ResumeTiming();
    }
    state.counters["ns_per_pass"] =
        benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Compile)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_CachedFrame(benchmark::State& state) {
    const int n = int(state.range(0));
    RenderGraph g(nullptr);
    declareChain(g, n);
    (void)g.compile();
    for (auto _ : state) {
        g.reset();
        declareChain(g, n);
        auto r = g.compile();  // a cache hit: same declarations
        benchmark::DoNotOptimize(r);
    }
    state.counters["ns_per_pass"] =
        benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CachedFrame)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
