// penumbra/builtin_scenes.h: the sample scenes that need no files (samples/README.md shows each),
// part of penumbra::forward: default, cube_on_plane, planar, planar_lights, pointroom, spotsoft,
// lightmapped, far.
//
// Ownership: each call returns a new Scene the caller owns. Threads: any; no shared state.
// Failure: builtinScene() returns Errc::InvalidArgument naming the unknown scene and listing the
// known ones.
#pragma once

#include <penumbra/scene.h>

#include <string>
#include <vector>

namespace penumbra {

Result<Scene> builtinScene(const std::string& name);
std::vector<std::string> builtinSceneNames();

}  // namespace penumbra
