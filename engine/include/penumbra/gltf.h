// penumbra/gltf.h: glTF 2.0 input (.gltf and .glb) through tinygltf, into a penumbra::Scene.
// A separate library, penumbra::gltf, so that a host with its own scene format never links
// tinygltf.
//
// What is read: every mesh primitive of the default scene's node tree (depth-first, children in
// array order), indexed or not; triangle lists, strips and fans (points and lines are reported in
// the warnings and skipped); matrices or TRS, negative scale included (the renderer flips the
// front face where det < 0); POSITION, NORMAL (flat normals are made when absent), TEXCOORD_0,
// TEXCOORD_1, in any component type the spec allows (normalized integers too); base colour factor
// and texture; alpha mode, cutoff and double-sidedness; perspective and orthographic cameras;
// KHR_lights_punctual lights (intensity in lux or candela, range, cone half-angles). A node extra
// {"penumbra_receiver": true} marks a planar-shadow receiver; on a light's node,
// {"penumbra_casts_shadow": false} turns its shadow off.
// Required extensions: those that encode geometry or images Penumbra cannot decode (Draco,
// meshopt, Basis/KTX2, WebP) are errors; any other required extension loads with a warning, since
// it changes appearance only (KHR_materials_*, KHR_texture_transform, ...).
//
// Ownership: the returned Scene owns copies of all data; nothing refers to the file afterwards.
// Threads: any thread; no shared state.
// Failure: Errc::Io for a missing or unreadable file, Errc::ParseError for anything malformed, each
// message naming the file and the element (accessor, buffer view, node, light, ...) at fault.
#pragma once

#include <penumbra/scene.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace penumbra {

struct GltfScene {
    Scene scene;
    std::vector<std::string> warnings;  // skipped primitives, ignored extensions, ...
};

// Loads a file (cameras' far planes then cover the whole scene: coverSceneWithCameras()); `.glb` or the binary magic selects the binary container.
Result<GltfScene> loadGltf(const std::string& path);

// Loads from memory. `name` names the input in messages; `baseDir` resolves external URIs
// (empty: none may be referenced).
Result<GltfScene> loadGltfFromMemory(std::span<const uint8_t> bytes, const std::string& name,
                                     const std::string& baseDir = {});

}  // namespace penumbra
