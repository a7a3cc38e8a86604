// Compiles and links against the installed package; plans a graph on the CPU to prove it runs.
#include <penumbra/penumbra.h>

#include <cstdio>

int main() {
    penumbra::RenderGraph graph(nullptr);
    penumbra::ImageHandle map;
    graph.addPass("shadow", [&](penumbra::PassBuilder& b) {
        map = b.writeDepth(b.createImage("map", {VK_FORMAT_D32_SFLOAT, 64, 64}));
        b.sideEffect();
    }, nullptr);
    if (!graph.compile()) return 1;
    std::printf("consumer: %u pass(es) planned\n", graph.stats().passes);
    return 0;
}
