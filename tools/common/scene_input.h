// The SCENE argument of the tools: a built-in scene name or a .gltf/.glb path, completed the way
// every tool needs it (a default camera and sun when the file has none, an optional ground plane,
// far planes covering everything).
#pragma once

#include <penumbra/scene.h>

#include <string>
#include <vector>

namespace penumbra::tools {

struct SceneInput {
    bool ground = false;  // add a receiver plane under the scene's bounds
    std::vector<std::string>* unsupported = nullptr;  // when set, receives a glTF file's GltfScene::unsupported
};

// Errors name the input: Errc::Io (missing file), Errc::ParseError (malformed file),
// Errc::InvalidArgument (unknown built-in name). Warnings are appended to `warnings`.
Result<Scene> loadSceneInput(const std::string& nameOrPath, const SceneInput& input, std::vector<std::string>& warnings);

// A built-in scene posed at `t` seconds (penumbra::builtinSceneAt), completed the same way.
// Errc::InvalidArgument for an unknown name or a time that is not finite.
Result<Scene> loadBuiltinSceneAt(const std::string& name, const SceneInput& input, double t);

// Completes a scene as every tool needs it: a default camera and sun when it has none, the ground
// plane when asked, far planes covering everything, then validateScene().
Result<Scene> completeScene(Scene scene, const SceneInput& input);

// A later pose of an animated scene whose first pose `first` completeScene() made: what the
// completion added stays as it was (the default camera and sun when the pose has none, the same
// ground plane: one that followed the bounds would move every frame), so only the file's own
// content changes between frames.
Result<Scene> completePose(Scene pose, const Scene& first, const SceneInput& input);

// True when the argument names a file rather than a built-in scene.
bool isScenePath(const std::string& nameOrPath);

}  // namespace penumbra::tools
