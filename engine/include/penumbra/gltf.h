// penumbra/gltf.h: glTF 2.0 input (.gltf and .glb) through tinygltf, into a penumbra::Scene.
// A separate library, penumbra::gltf, so that a host with its own scene format never links
// tinygltf.
//
// What is read: every mesh primitive of the default scene's node tree (depth-first, children in
// array order), indexed or not; triangle lists, strips and fans (points and lines are reported in
// the warnings and skipped); matrices or TRS, negative scale included (the renderer flips the
// front face where det < 0); POSITION, NORMAL (flat normals are made when absent), TEXCOORD_0,
// TEXCOORD_1, in any component type the spec allows (normalized integers too); base colour factor
// and texture; emissive factor (times KHR_materials_emissive_strength) and texture; alpha mode,
// cutoff and double-sidedness; perspective and orthographic cameras; KHR_lights_punctual lights
// (intensity in lux or candela, range, cone half-angles). A node extra
// {"penumbra_receiver": true} marks a planar-shadow receiver; on a light's node,
// {"penumbra_casts_shadow": false} turns its shadow off.
// Posed on the CPU at load time (docs/scenes-and-viewer.md, "Instancing, morph targets, skins and
// animation"): EXT_mesh_gpu_instancing places a node's mesh once per instance, at
// nodeWorld * T * R * S; morph targets are applied with the node's weights (else the mesh's) to
// POSITION and NORMAL; skinned meshes (JOINTS_n, WEIGHTS_n, skins) are skinned for the pose the
// node graph gives, the skinned node's own transform ignored as glTF asks; with
// GltfLoadOptions::time, one animation's channels (translation, rotation, scale, weights; LINEAR
// with slerp, STEP, CUBICSPLINE) pose the nodes first. KHR_texture_transform on the base colour
// (and emissive) texture is baked into the primitive's texture coordinates. A primitive posed
// differently by two nodes becomes two meshes.
// Extensions: every one in extensionsUsed or extensionsRequired that Penumbra does not implement
// is named in GltfScene::unsupported and in a warning. Required extensions that encode geometry
// or images Penumbra cannot decode (Draco, meshopt, Basis/KTX2, WebP) are errors; any other
// required extension loads with a warning, since it changes appearance only (KHR_materials_*, ...).
//
// Untrusted input (docs/robustness.md): every file is treated as hostile. Before tinygltf sees a
// byte, Penumbra's own checks bound the file sizes, the GLB chunk lengths and the JSON nesting
// depth, check every accessor against its buffer view and every view against its buffer, check
// every number against the range the spec gives (NaN, infinity and out-of-range values are errors
// naming their JSON path, e.g. "nodes[3].rotation"), and resolve external uris only inside the
// file's own directory (no absolute paths, no "..", no symlinks leading out, regular files of the
// declared length only). The node graph is expanded in linear time: shared children work, deep
// chains work, cycles are named, and the placements and instances are counted against GltfLimits.
// What only the data can show (joint indices within their skin, unit instance and keyframe
// quaternions, strictly increasing keyframe times, posed values within a float's range) is checked
// by the loader as it reads it, named by JSON path the same way.
//
// Ownership: the returned Scene owns copies of all data; nothing refers to the file afterwards.
// Threads: any thread; no shared state.
// Failure: Errc::Io for a missing or unreadable file (or one that is not a regular file),
// Errc::InvalidArgument for a bad GltfLoadOptions value, Errc::ParseError for anything malformed
// or over a limit, each message naming the file and the
// element at fault. Running out of memory is reported the same way (Errc::ParseError, "out of
// memory"), never thrown.
#pragma once

#include <penumbra/scene.h>

#include <cstdint>
#include <memory>
#include <optional>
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
    uint64_t maxAccessorBytes = uint64_t(1) << 30;  // what the loader decodes (primitives, morph targets, skins,
                                                    // instances, keyframes), as doubles, summed
    uint64_t maxNodePlacements = uint64_t(1) << 20;  // nodes placed once shared children are expanded
    uint64_t maxImagePixels = uint64_t(1) << 26;  // width x height of one image (8192 x 8192)
    // Mesh instances the scene gets: each placement of a mesh node counts its primitives times its
    // EXT_mesh_gpu_instancing instances (1 without the extension). Counted from the node graph
    // before anything is placed. 2^22 MeshInstances take about 600 MiB.
    uint64_t maxInstances = uint64_t(1) << 22;
    // Vertices made by posing (morph targets, skins), summed over every posed copy of a primitive;
    // each morph target applied to a copy counts the copy's vertices again. 2^25 posed vertices
    // take about 1.3 GiB as Mesh data (position, normal, two UV sets).
    uint64_t maxPosedVertices = uint64_t(1) << 25;
};

// Which pose of the file the loader bakes into the scene.
struct GltfLoadOptions {
    // Seconds into `animation`, clamped to each of its samplers' keyframe range. Empty: the static
    // pose, i.e. the nodes' own TRS, matrices and weights with no animation applied (what the file
    // says without playing anything; glTF viewers that play animations show time 0 instead, which
    // is `time = 0`). Must be finite and >= 0.
    std::optional<double> time;
    // Which of the file's animations `time` samples; must be one the file has, except that a file
    // with no animations accepts 0 and is returned in its static pose.
    int32_t animation = 0;
};

// One animation of the file: its name and the time range of its samplers' keyframes, seconds.
struct GltfAnimation {
    std::string name;
    double start = 0.0, end = 0.0;
};

struct GltfScene {
    Scene scene;
    std::vector<std::string> warnings;  // skipped primitives, ignored extensions, ...
    // The extensions of extensionsUsed and extensionsRequired that Penumbra does not implement,
    // in file order, each also named in `warnings`.
    std::vector<std::string> unsupported;
    std::vector<GltfAnimation> animations;  // every animation of the file, posed or not
};

// Loads a file (cameras' far planes then cover the whole scene: coverSceneWithCameras()); `.glb` or the binary magic selects the binary container.
// A bad `options` value (a time that is NaN, infinite or negative; an animation the file does not
// have) is Errc::InvalidArgument naming the input and the option.
Result<GltfScene> loadGltf(const std::string& path, const GltfLimits& limits = {}, const GltfLoadOptions& options = {});

// Loads from memory. `name` names the input in messages; `baseDir` is the only directory external
// uris may resolve in (empty: no external file may be referenced).
Result<GltfScene> loadGltfFromMemory(std::span<const uint8_t> bytes, const std::string& name,
                                     const std::string& baseDir = {}, const GltfLimits& limits = {},
                                     const GltfLoadOptions& options = {});

// A glTF file read, guarded and parsed once, then posed at any time of its animations without
// reading it again (penumbra-view plays one in --window and over --frames). at(t, a) is what
// loadGltf(path, limits, {t, a}) returns, the scene posed on the CPU in double; the instances that
// animation a moves (a translation, rotation or scale channel on their node or an ancestor) are
// MeshInstance::dynamic, so a renderer can move them (ForwardRenderer::moveInstances) rather than
// upload the scene again. Skinned and morphed meshes change their vertices with the pose.
// Ownership: the player owns the parsed file, its decoded images included.
// Threads: one thread at a time.
// Failure: open() returns what loadGltf() would for the static pose; at() returns
// Errc::InvalidArgument for a bad time or animation, as loadGltf() does.
class GltfPlayer {
public:
    static Result<std::unique_ptr<GltfPlayer>> open(const std::string& path, const GltfLimits& limits = {});
    ~GltfPlayer();
    GltfPlayer(const GltfPlayer&) = delete;
    GltfPlayer& operator=(const GltfPlayer&) = delete;

    const std::vector<GltfAnimation>& animations() const;
    Result<GltfScene> at(double time, int32_t animation) const;

    struct Impl;

private:
    explicit GltfPlayer(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra
