// penumbra/builtin_scenes.h: the sample scenes that need no files (samples/README.md shows each),
// part of penumbra::forward: default, cube_on_plane, planar, planar_lights, pointroom, spotsoft,
// lightmapped, far, and one that moves: animated (docs/scenes-and-viewer.md, "The animated scene").
//
// Ownership: each call returns a new Scene the caller owns. Threads: any; no shared state.
// Failure: builtinScene() and builtinSceneAt() return Errc::InvalidArgument naming the unknown
// scene and listing the known ones; builtinSceneAt() also for a time that is not finite.
#pragma once

#include <penumbra/scene.h>

#include <string>
#include <vector>

namespace penumbra {

Result<Scene> builtinScene(const std::string& name);  // an animated scene at t = 0
std::vector<std::string> builtinSceneNames();

// `name` posed at `t` seconds (any finite t, negative included): a pure function of t, the same t
// giving the same scene bit for bit, with the same meshes, materials, instances and lights in the
// same order at every t; only instance transforms and light positions and directions move.
// A static scene is the same at every t. A host animating the scene calls this per frame and
// re-uploads only when an instance moved (lights are passed per frame).
Result<Scene> builtinSceneAt(const std::string& name, double t);
bool builtinSceneAnimated(const std::string& name);  // true for "animated"; false for static and unknown names

}  // namespace penumbra
