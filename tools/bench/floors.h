// The floors the benchmarks compare Penumbra with, written as simply as possible: a bare
// depth-only pass (one merged world-space vertex buffer, one draw per face, no bias, no clamp) and
// a bare fullscreen pass doing N compare lookups per pixel. Both timed with graph timestamps.
#pragma once

#include <penumbra/shadows.h>
#include <penumbra/standalone.h>

#include <map>

namespace penumbra::tools {

class Floors {
public:
    explicit Floors(StandaloneDevice& device);
    ~Floors();
    Floors(const Floors&) = delete;
    Floors& operator=(const Floors&) = delete;

    // Median GPU ms of the bare depth pass over every layer of `plan`, for `scene`'s triangles.
    double depthPass(const Scene& scene, const ShadowPlan& plan, uint32_t frames);
    // Median GPU ms of `taps` comparison lookups per pixel of a width x height target.
    double comparePass(uint32_t taps, uint32_t width, uint32_t height, uint32_t frames);
    // The frame floor for a spot light's one-layer `plan`: the bare depth pass into a map of
    // `format`, then a main pass that draws the same triangles from `clipFromWorld` (depth-tested,
    // back faces culled: the scene's surfaces are closed and single-sided)
    // with a Lambert term toward `lightPosition`, the light clip coordinates per vertex and `taps`
    // comparison lookups per pixel (1 with `linear`: the 2x2 filtered compare; else nearest, taps
    // a square). Median GPU ms of both passes together.
    double framePass(const Scene& scene, const ShadowPlan& plan, VkFormat format, const glm::dmat4& clipFromWorld,
                     const glm::dvec3& lightPosition, uint32_t taps, bool linear, uint32_t width, uint32_t height, uint32_t frames);

    // The frame floor for a light of several layers: a sun's cascades (`plan.layers` 1..4, each
    // pixel in the cascade whose far end, plan.splits, is the first beyond its view depth, from
    // per-vertex coordinates of every cascade; Lambert toward the sun) or a point light's cube
    // (each pixel in the face of its direction's major axis, projected per pixel; Lambert toward
    // the light). The bare depth pass draws every layer of plan.faceMask into a 2D-array map of
    // `format`; `viewFromWorld` gives the view depth. Otherwise as framePass().
    double layersPass(const Scene& scene, const ShadowPlan& plan, VkFormat format, const glm::dmat4& clipFromWorld,
                      const glm::dmat4& viewFromWorld, const Light& light, uint32_t taps, bool linear, uint32_t width, uint32_t height,
                      uint32_t frames);

    // The draw floor (how copies of one mesh reach the GPU): a depth-only pass into a width x
    // height D32 target drawing `mesh` once per matrix of `worldFromObject` through
    // `clipFromWorld`: `instanced` one vkCmdDrawIndexed of them all, the matrices from an
    // instance-rate vertex buffer; else one vkCmdDrawIndexed per copy with its matrix pushed.
    // Median GPU ms.
    double drawsPass(const Mesh& mesh, std::span<const glm::dmat4> worldFromObject, const glm::dmat4& clipFromWorld, bool instanced,
                     uint32_t width, uint32_t height, uint32_t frames);
    // The skinning floor: a depth-only pass into a size x size D32 map over `vertices` (a
    // triangle list in bind pose, each with four joint weights and indices into two joints),
    // `skinned`: blended on the GPU from the two joints' clip-from-bind matrices (four
    // influences a vertex, as glTF skins); else the same vertices taken as already posed, one
    // matrix (what CPU skinning leaves the GPU to do). Median GPU ms.
    struct SkinnedVertex {
        glm::vec3 position;
        glm::vec4 weights;
        uint8_t joints[4];
    };
    double skinnedPass(std::span<const SkinnedVertex> vertices, const glm::dmat4 (&clipFromBind)[2], bool skinned, uint32_t size,
                       uint32_t frames);

private:
    StandaloneDevice& dev;
    VkPipeline instancedPipe = VK_NULL_HANDLE, skinnedPipe = VK_NULL_HANDLE, skinPlainPipe = VK_NULL_HANDLE;
    VkPipelineLayout skinLayout = VK_NULL_HANDLE;
    VkPipelineLayout depthLayout = VK_NULL_HANDLE, compareLayout = VK_NULL_HANDLE, mainLayout = VK_NULL_HANDLE;
    VkDescriptorSetLayout compareSet = VK_NULL_HANDLE, mainSet = VK_NULL_HANDLE;
    VkPipeline depth = VK_NULL_HANDLE, compare = VK_NULL_HANDLE;
    VkSampler sampler = VK_NULL_HANDLE, nearestSampler = VK_NULL_HANDLE;
    std::map<VkFormat, std::pair<VkPipeline, VkPipeline>> framePipes;  // depth (stride 24), main, per map format
    VkPipeline cascadesPipe = VK_NULL_HANDLE, cubePipe = VK_NULL_HANDLE;  // layersPass()'s main passes
};

}  // namespace penumbra::tools
