// The floors the benchmarks compare Penumbra with, written as simply as possible: a bare
// depth-only pass (one merged world-space vertex buffer, one draw per face, no bias, no clamp) and
// a bare fullscreen pass doing N compare lookups per pixel. Both timed with graph timestamps.
#pragma once

#include <penumbra/shadows.h>
#include <penumbra/standalone.h>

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

private:
    StandaloneDevice& dev;
    VkPipelineLayout depthLayout = VK_NULL_HANDLE, compareLayout = VK_NULL_HANDLE;
    VkDescriptorSetLayout compareSet = VK_NULL_HANDLE;
    VkPipeline depth = VK_NULL_HANDLE, compare = VK_NULL_HANDLE;
    VkSampler sampler = VK_NULL_HANDLE;
};

}  // namespace penumbra::tools
