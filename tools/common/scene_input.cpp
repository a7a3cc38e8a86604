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

Result<Scene> completePose(Scene pose, const Scene& first, const SceneInput& input) {
    if (pose.cameras.empty()) pose.cameras = first.cameras;
    if (pose.lights.empty()) pose.lights = first.lights;
    if (input.ground && !first.instances.empty()) {  // addGroundPlane() appended it last
        const MeshInstance& g = first.instances.back();
        pose.materials.push_back(first.materials[g.material]);
        pose.meshes.push_back(first.meshes[g.mesh]);
        MeshInstance inst = g;
        inst.material = uint32_t(pose.materials.size() - 1);
        inst.mesh = uint32_t(pose.meshes.size() - 1);
        pose.instances.push_back(inst);
        pose.extraTriangles = first.extraTriangles;
    }
    for (size_t c = 0; c < pose.cameras.size() && c < first.cameras.size(); ++c) {  // the first pose's far planes
        pose.cameras[c].znear = first.cameras[c].znear;
        pose.cameras[c].zfar = first.cameras[c].zfar;
    }
    if (auto ok = validateScene(pose); !ok) return penumbra::Unexpected(ok.error());
    return pose;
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
