// Internal: the Vulkan helpers every Penumbra module builds its pipelines with (the light pass,
// the forward renderer): pipeline, layout and sampler construction, shader modules from embedded
// SPIR-V, and the light pass's own shaders. Below both the light pass and the forward renderer.
#pragma once

#include <penumbra/context.h>

#include <span>
#include <string>

namespace penumbra::detail {

struct PipelineDesc {
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE;
    uint32_t colorCount = 0;   // 1, or 3 with AOV targets
    VkFormat color = VK_FORMAT_UNDEFINED, depth = VK_FORMAT_UNDEFINED;
    bool depthBias = false, depthClamp = false;
    bool attributes = true;    // binding 1 (normal, uv0, uv1); false: positions only
    bool vertexInput = true;   // false: no vertex buffers at all (full-screen passes)
    bool uvOnly = false;       // binding 1 holds only uv0 at offset 0 (alpha-masked light pass)
    bool dynamicStride = false;  // vertex strides come from vkCmdBindVertexBuffers2
    bool instanced = false;    // binding 2: a mat4 per instance at PENUMBRA_LOCATION_INSTANCE (main pass)
    bool depthTest = true, depthWrite = true;
    bool reversedDepth = false;  // near maps to depth 1: the greater depth wins (main pass, planar masks)
    int filterSpec = -1;       // fragment specialization constant PENUMBRA_SPEC_ID_FILTER (the shadow filter), -1: none
    int featuresSpec = -1;     // fragment specialization constant PENUMBRA_SPEC_ID_FEATURES (main pass; the moment passes' radius), -1: none
    VkColorComponentFlags writeMask = 0xf;  // colour attachment 0 (planar masks write one channel)
    bool blend = false;        // alpha blending on attachment 0, no depth writes, AOVs masked off
    bool additive = false;     // an added light: + src (with blend: + src·a), no depth writes, AOVs masked off
    bool addsAovVisibility = false;  // additive, opaque: attachment 2's alpha (the AOV's V) takes + src.a too
};

// Vertex stream 1: the shading attributes.
struct Attributes {
    float normal[3];
    float uv0[2];
    float uv1[2];
};

Result<VkPipeline> createPipeline(const Context& ctx, const PipelineDesc& d, const std::string& name);
// A compute pipeline of one shader module (entry point main), named.
Result<VkPipeline> createComputePipeline(const Context& ctx, VkPipelineLayout layout, VkShaderModule module, const std::string& name);
// Set 0 with the frame UBO (when `ubo`), the shadow map (when `shadowMap`) and the base colour
// texture, all pushed (VK_KHR_push_descriptor).
// `extra` bindings follow (a main-pass variant's own).
Result<VkDescriptorSetLayout> createSetLayout(const Context& ctx, bool ubo, bool shadowMap, const char* name,
                                              std::span<const VkDescriptorSetLayoutBinding> extra = {});
// A push-descriptor set layout of `bindings`, named.
// Pushes one descriptor into set PENUMBRA_SET_FRAME of `layout` (VK_KHR_push_descriptor): a
// combined image sampler, or a uniform buffer range.
void pushImage(const Context& ctx, VkCommandBuffer cmd, VkPipelineLayout layout, uint32_t binding, const VkDescriptorImageInfo& image);
// Viewport and scissor over the whole of `area` (a pass's render area), depth 0..1.
void setFullViewport(const VulkanFunctions& vk, VkCommandBuffer cmd, VkExtent2D area);
void pushUniform(const Context& ctx, VkCommandBuffer cmd, VkPipelineLayout layout, uint32_t binding, const VkDescriptorBufferInfo& buffer);
Result<VkDescriptorSetLayout> createPushSetLayout(const Context& ctx, std::span<const VkDescriptorSetLayoutBinding> bindings,
                                                  const char* name);
Result<VkPipelineLayout> createLayout(const Context& ctx, VkDescriptorSetLayout set, uint32_t pushBytes,
                                      VkShaderStageFlags pushStages, const char* name);
Result<VkSampler> createShadowSampler(const Context& ctx, bool linear, const char* name);
Result<VkSampler> createTextureSampler(const Context& ctx, const char* name);
Result<VkSampler> createDepthSampler(const Context& ctx, const char* name);  // nearest, no compare
Result<VkSampler> createMomentSampler(const Context& ctx, const char* name);  // linear, clamped, no compare

// Keeps the first error of a sequence of calls; returns the value or T{}.
template <class T>
T take(Result<T>&& r, Error& err) {
    if (!r) {
        if (err.message.empty()) err = r.error();
        return T{};
    }
    return *r;
}

// A shader module from SPIR-V words (embedded at build time), named for debuggers.
Result<VkShaderModule> createModule(const Context& ctx, std::span<const uint32_t> words, const char* name);

// The light pass's shaders (shaders/depth*.{vert,frag}), embedded in the core library.
enum class CoreShader {
    DepthVert, DepthMaskedVert, DepthMaskedFrag, DepthInstancedVert, DepthMaskedInstancedVert, FullscreenVert, MomentsRowsFrag,
    MomentsColumnsFrag, VirtualMarkComp, VirtualMaskComp
};
std::span<const uint32_t> spirv(CoreShader id);
inline Result<VkShaderModule> createModule(const Context& ctx, CoreShader id, const char* name) {
    return createModule(ctx, spirv(id), name);
}

}  // namespace penumbra::detail
