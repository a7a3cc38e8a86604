// A C++20 host with its own conventions: it includes Vulkan with prototypes and calls the loader,
// uses GLM's default clip depth (-1..1), and links only penumbra::penumbra. It plans a shadow and
// a render graph on the CPU, and checks that Penumbra changed none of its conventions and that its
// shader compiled against Penumbra's GLSL.
#include <vulkan/vulkan.h>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <penumbra/penumbra.h>

#include <cstdio>
#include <fstream>

int main() {
    int failures = 0;
    auto check = [&](bool ok, const char* what) {
        std::printf("consumer: %s: %s\n", what, ok ? "ok" : "FAILED");
        failures += ok ? 0 : 1;
    };
    // The host's Vulkan prototypes work: Penumbra did not define VK_NO_PROTOTYPES for it.
    uint32_t version = 0;
    check(vkEnumerateInstanceVersion(&version) == VK_SUCCESS, "vkEnumerateInstanceVersion through the host's loader");
    // The host's glm::perspective keeps GLM's default: the near plane maps to clip z = -w.
    const glm::vec4 nearPoint = glm::perspective(1.0f, 1.0f, 1.0f, 10.0f) * glm::vec4(0.0f, 0.0f, -1.0f, 1.0f);
    check(nearPoint.z / nearPoint.w < -0.999f, "GLM's own depth convention is unchanged (-1..1)");

    penumbra::RenderGraph graph(nullptr);
    graph.addPass("shadow", [&](penumbra::PassBuilder& b) {
        b.writeDepth(b.createImage("map", {VK_FORMAT_D32_SFLOAT, 64, 64}));
        b.sideEffect();
    }, nullptr);
    check(bool(graph.compile()), "a render graph compiles");

    penumbra::Light sun;
    sun.direction = glm::normalize(glm::dvec3(-1.0, -2.0, -1.0));
    penumbra::Bounds world;
    world.add(glm::dvec3(-5.0, 0.0, -5.0));
    world.add(glm::dvec3(5.0, 2.0, 5.0));
    penumbra::Camera camera;
    const penumbra::ShadowPlan plan = penumbra::planShadow(sun, {world, world}, camera, 640, 360, {}, false);
    check(plan.rendered && plan.layers >= 1, "planShadow gives the sun a map");

    std::ifstream spv(CONSUMER_SPIRV, std::ios::binary);
    uint32_t magic = 0;
    spv.read(reinterpret_cast<char*>(&magic), sizeof magic);
    check(magic == 0x07230203u, "the host's shader compiled against Penumbra's GLSL (penumbra_add_glsl)");
    return failures == 0 ? 0 : 1;
}
