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
// Untrusted input (docs/robustness.md): every file is treated as hostile. Before tinygltf sees a
// byte, Penumbra's own checks bound the file sizes, the GLB chunk lengths and the JSON nesting
// depth, check every accessor against its buffer view and every view against its buffer, check
// every number against the range the spec gives (NaN, infinity and out-of-range values are errors
// naming their JSON path, e.g. "nodes[3].rotation"), and resolve external uris only inside the
// file's own directory (no absolute paths, no "..", no symlinks leading out, regular files of the
// declared length only). The node graph is expanded in linear time: shared children work, deep
// chains work, cycles are named, and the placements are counted against GltfLimits.
//
// Ownership: the returned Scene owns copies of all data; nothing refers to the file afterwards.
// Threads: any thread; no shared state.
// Failure: Errc::Io for a missing or unreadable file (or one that is not a regular file),
// Errc::ParseError for anything malformed or over a limit, each message naming the file and the
// element at fault. Running out of memory is reported the same way (Errc::ParseError, "out of
// memory"), never thrown.
#pragma once

#include <penumbra/scene.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace penumbra {

// Caps on what one file may make Penumbra read, decode or allocate. The defaults take every
// Khronos sample model with room to spare; a host may lower them for untrusted uploads.
struct GltfLimits {
    uint64_t maxFileBytes = uint64_t(1) << 30;    // the .gltf/.glb and each external file: 1 GiB
    uint64_t maxTotalBytes = uint64_t(2) << 30;   // all files of one scene together: 2 GiB
    uint32_t maxJsonDepth = 64;                   // nesting of JSON arrays and objects
    uint64_t maxAccessorBytes = uint64_t(1) << 30;  // what the primitives' accessors decode to, summed
    uint64_t maxNodePlacements = uint64_t(1) << 20;  // nodes placed once shared children are expanded
    uint64_t maxImagePixels = uint64_t(1) << 26;  // width x height of one image (8192 x 8192)
};

struct GltfScene {
    Scene scene;
    std::vector<std::string> warnings;  // skipped primitives, ignored extensions, ...
};

// Loads a file (cameras' far planes then cover the whole scene: coverSceneWithCameras()); `.glb` or the binary magic selects the binary container.
Result<GltfScene> loadGltf(const std::string& path, const GltfLimits& limits = {});

// Loads from memory. `name` names the input in messages; `baseDir` is the only directory external
// uris may resolve in (empty: no external file may be referenced).
Result<GltfScene> loadGltfFromMemory(std::span<const uint8_t> bytes, const std::string& name,
                                     const std::string& baseDir = {}, const GltfLimits& limits = {});

}  // namespace penumbra
