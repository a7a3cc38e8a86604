#include "scene_input.h"

#include <penumbra/builtin_scenes.h>
#include <penumbra/gltf.h>

namespace penumbra::tools {

bool isScenePath(const std::string& s) {
    auto endsWith = [&](const char* ext) {
        const std::string e(ext);
        return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
    };
    return s.find('/') != std::string::npos || endsWith(".gltf") || endsWith(".glb");
}

Result<Scene> completeScene(Scene scene, const SceneInput& input) {
    if (scene.cameras.empty()) addDefaultCamera(scene);
    if (scene.lights.empty()) addDefaultLight(scene);
    if (input.ground) addGroundPlane(scene);
    coverSceneWithCameras(scene);
    if (auto ok = validateScene(scene); !ok) return penumbra::Unexpected(ok.error());
    return scene;
}

Result<Scene> loadBuiltinSceneAt(const std::string& name, const SceneInput& input, double t) {
    auto scene = builtinSceneAt(name, t);
    if (!scene) return scene;
    return completeScene(std::move(*scene), input);
}

Result<Scene> loadSceneInput(const std::string& nameOrPath, const SceneInput& input, std::vector<std::string>& warnings) {
    Scene scene;
    if (isScenePath(nameOrPath)) {
        auto loaded = loadGltf(nameOrPath);
        if (!loaded) return penumbra::Unexpected(loaded.error());
        scene = std::move(loaded->scene);
        warnings.insert(warnings.end(), loaded->warnings.begin(), loaded->warnings.end());
        if (input.unsupported) *input.unsupported = loaded->unsupported;
    } else {
        auto builtin = builtinScene(nameOrPath);
        if (!builtin) return penumbra::Unexpected(builtin.error());
        scene = std::move(*builtin);
    }
    return completeScene(std::move(scene), input);
}

}  // namespace penumbra::tools
