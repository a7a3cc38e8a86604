// Internal to penumbra_gltf: the loader state gltf.cpp and gltf_pose.cpp share, and the posing done
// on the CPU at load time (gltf_pose.cpp): node poses at a time of one animation (glTF 2.0
// section 3.11 and its Appendix C on interpolation), morph targets (3.7.2.2) and skins (3.7.3)
// baked into vertices, KHR_texture_transform baked into texture coordinates, and the
// EXT_mesh_gpu_instancing transforms. Everything read here was range-checked by the guard
// (gltf_guard.cpp); what only the data can show is checked here and named by JSON path.
#pragma once

#include <penumbra/gltf.h>

#include <tiny_gltf.h>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <array>
#include <compare>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace penumbra::gltf_detail {

namespace tg = tinygltf;

// A node's local transform and morph weights, as the file gives them or an animation poses them.
struct NodePose {
    glm::dvec3 translation{0.0};
    glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
    glm::dvec3 scale{1.0};
    bool hasMatrix = false;  // `matrix` instead of TRS (never animated: the guard refuses that)
    glm::dmat4 matrix{1.0};
    std::vector<double> weights;  // the node's, else its mesh's, else empty; animated when a channel says
};

// A primitive's vertex data as the file gives it, in double precision: read once, posed once per
// distinct pose.
struct PrimitiveData {
    std::string path;                            // "meshes[0].primitives[1]", for messages
    std::vector<glm::dvec3> positions, normals;  // normals empty: flat shading, made after posing
    std::vector<glm::dvec2> uv[2];
    std::vector<std::vector<glm::dvec3>> targetPositions, targetNormals;  // per morph target; empty: no delta
    std::vector<std::vector<glm::dvec4>> joints, weights;  // per JOINTS_n / WEIGHTS_n set
    std::vector<uint32_t> triangles;             // a counter-clockwise triangle list
    bool posable() const { return !targetPositions.empty() || !joints.empty(); }
};

// The skin of one skinned mesh node, posed: the mesh is skinned into an object space that is the
// world translated to `origin` (the first joint), so a skeleton far from the origin keeps its
// precision in the float vertices.
struct SkinPose {
    glm::dvec3 origin{0.0};
    std::vector<glm::dmat4> objectFromBind;  // per joint: translate(-origin) * jointWorld * inverseBind
};

// What one copy of a primitive is posed with.
struct MeshPose {
    const std::vector<double>* weights = nullptr;  // morph weights; null: the base shape
    const SkinPose* skin = nullptr;                // null: not skinned
    int skinIndex = -1;
    std::array<const glm::dmat3*, 2> uvTransform{};  // per set: uv' = M * (u, v, 1); null: as stored
};

// One Scene mesh per distinct (primitive, skin, weights).
struct MeshKey {
    int mesh = -1, primitive = -1, skin = -1;
    std::vector<double> weights;
    auto operator<=>(const MeshKey&) const = default;
};

// The KHR_texture_transform baked into each UV set of a material's primitives (base colour first,
// then emissive; gltf.cpp decides).
struct MaterialUv {
    std::array<bool, 2> transformed{false, false};
    std::array<glm::dmat3, 2> uvFromFile{glm::dmat3(1.0), glm::dmat3(1.0)};
};

// Collects the first error with the input's name in front; holds what one load reads once.
struct Loader {
    std::string name;
    const tg::Model& model;
    const GltfLimits& limits;
    const GltfLoadOptions& options;
    GltfScene out;
    std::map<MeshKey, uint32_t> meshOf;
    std::map<std::pair<int, int>, PrimitiveData> posable;  // decoded primitives kept for more poses
    std::vector<NodePose> pose;                            // per node
    std::vector<bool> animated;                            // per node: a channel of the posed animation moves it (TRS)
    std::vector<glm::dmat4> jointWorld;                    // per node, made on first use by a skin
    std::map<int, SkinPose> skins;
    std::map<int, std::vector<glm::dmat4>> instancesOf;  // per node: EXT_mesh_gpu_instancing T * R * S
    std::vector<MaterialUv> materialUv;                  // per file material
    uint32_t defaultMaterial = UINT32_MAX;
    uint64_t posedVertices = 0;

    Unexpected<Error> fail(const std::string& what) const { return makeError(Errc::ParseError, name + ": " + what); }
    void warn(const std::string& what) { out.warnings.push_back(name + ": " + what); }
};

// Accessor `index` as doubles, `components` per element, every offset checked against its view and
// buffer, sparse blocks applied, every value finite. `what` names it in messages (a JSON path).
Result<std::vector<double>> readAccessor(const Loader& L, int index, size_t components, const std::string& what);

// glTF's component types and sizes (0: not one).
size_t componentBytes(int componentType);

// ---- gltf_pose.cpp ------------------------------------------------------------------------------

// The static pose of every node, then, with options.time, the channels of options.animation
// sampled at that time. Fills L.pose and L.out.animations.
Result<void> poseNodes(Loader& L);

glm::dmat4 localMatrix(const NodePose& pose);

// The skin `skinIndex` at the current pose (cached in L.skins).
Result<const SkinPose*> skinPose(Loader& L, int skinIndex);

// The per-instance transforms of a node with EXT_mesh_gpu_instancing (cached in L.instancesOf);
// empty when the node has none.
Result<const std::vector<glm::dmat4>*> instanceTransforms(Loader& L, int nodeIndex);

// The vertex data of a primitive (attributes, morph targets, joints and weights, triangles).
Result<PrimitiveData> decodePrimitive(const Loader& L, int meshIndex, int primIndex);

// One copy of `data` posed by `pose`, with flat normals made where the file has none.
Result<Mesh> poseMesh(Loader& L, const PrimitiveData& data, const MeshPose& pose);

// KHR_texture_transform's matrix: translation * rotation * scale, rotation counter-clockwise in
// UV space (u right, v down), as the Khronos sample viewer builds it.
glm::dmat3 textureTransform(const glm::dvec2& offset, double rotation, const glm::dvec2& scale);

}  // namespace penumbra::gltf_detail
