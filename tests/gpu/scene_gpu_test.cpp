// Scenes on the GPU: every shared glTF model (with a ground plane) and every built-in scene
// renders with zero validation messages, and mutated glTF files that load go all the way to GPU
// buffers cleanly.
#include "gpu_fixture.h"
#include "gltf_builder.h"

#include "offscreen.h"
#include "scene_input.h"

#include <penumbra/builtin_scenes.h>
#include <penumbra/forward.h>
#include <penumbra/gltf.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <random>

using namespace penumbra;

class SceneGpu : public penumbra::test::GpuTest {};

namespace {
void renderChecked(const Scene& scene, const std::string& name) {
    tools::RenderRequest req;
    req.width = 192;
    req.height = 108;
    req.aov = true;
    auto frame = tools::renderOffscreen(test::device(), scene, req);
    ASSERT_TRUE(frame) << name << ": " << frame.error().describe();
    size_t covered = 0;
    for (size_t i = 3; i < frame->aov.position.size(); i += 4) covered += frame->aov.position[i] > 0.5f;
    EXPECT_GT(covered, size_t(req.width) * req.height / 20) << name << ": the scene should fill part of the view";
    ASSERT_TRUE(tools::writePng(test::outDir() + "/scene_" + name + ".png", tools::encodeSrgb(frame->linear)));
}
}  // namespace

TEST_F(SceneGpu, EverySharedModelRendersWithAGroundPlane) {
    std::ifstream in(std::string(PENUMBRA_ASSETS_DIR) + "/manifest.json");
    ASSERT_TRUE(in);
    const nlohmann::json manifest = nlohmann::json::parse(in);
    for (const auto& [name, m] : manifest["models"].items()) {
        std::vector<std::string> warnings;
        tools::SceneInput input;
        input.ground = true;
        auto scene = tools::loadSceneInput(std::string(PENUMBRA_ASSETS_DIR) + "/" + m["main_file"].get<std::string>(), input, warnings);
        ASSERT_TRUE(scene) << scene.error().message;
        renderChecked(*scene, name);
    }
}

TEST_F(SceneGpu, EveryBuiltinSceneRenders) {
    for (const std::string& name : builtinSceneNames()) {
        auto scene = builtinScene(name);
        ASSERT_TRUE(scene) << scene.error().message;
        renderChecked(*scene, name);
    }
}

// The fuzz corpus's path from bytes to GPU buffers: what loads is uploaded and drawn.
TEST_F(SceneGpu, MutatedFilesThatLoadUploadAndDrawCleanly) {
    penumbra::test::GltfBuilder b;
    b.quad();
    b.node({{"mesh", 0}});
    b.node({{"mesh", 0}, {"translation", {0.5, 0.0, 0.5}}, {"scale", {1.0, -1.0, 1.0}}});
    const std::vector<uint8_t> seed = b.glb();
    std::mt19937 rng(777);
    size_t drawn = 0;
    for (int i = 0; i < 150; ++i) {
        std::vector<uint8_t> bytes = seed;
        for (int k = 0; k < 3; ++k) {
            const size_t p = rng() % bytes.size();
            if (bytes[p] >= '0' && bytes[p] <= '9') bytes[p] = uint8_t('0' + rng() % 10);
            else if (i % 3 == 0) bytes[p] ^= uint8_t(1u << (rng() % 8));
        }
        auto g = loadGltfFromMemory(bytes, "fuzz.glb");
        if (!g) continue;
        Scene& s = g->scene;
        addDefaultCamera(s);
        addDefaultLight(s);
        tools::RenderRequest req;
        req.width = 32;
        req.height = 32;
        req.shadows.resolution = 64;
        auto frame = tools::renderOffscreen(test::device(), s, req);
        if (frame) ++drawn;
        else EXPECT_NE(frame.error().message.find("fuzz.glb"), std::string::npos) << frame.error().message;
    }
    std::printf("fuzz to GPU: %zu mutated files drawn\n", drawn);
    EXPECT_GT(drawn, 20u);
}
