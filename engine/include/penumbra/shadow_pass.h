// penumbra/shadow_pass.h: the light pass on its own, for a host that draws its own main pass.
// It plans the light's map (shadows.h), adds one depth-only render-graph pass per face or
// cascade that draws the host's casters from the host's buffers, keeps unchanged maps cached, and
// hands back what the host's shader needs: the map, the two samplers to bind it with, and the
// PenumbraShadow uniform block (shaders/include/penumbra_shadow.glsl). docs/embedding.md.
//
// Ownership: ShadowPass owns its pipelines, samplers and cached maps; the host owns the caster
// buffers, which must stay alive until the graph has executed. Destroy the ShadowPass only once
// the GPU is done with its frames.
// Threads: one thread at a time.
// Failure: create() returns Errc::VulkanCall or Errc::MissingFeature; addPasses() checks its
// arguments with PENUMBRA_CHECK (an unknown format, a caster without buffers).
#pragma once

#include <penumbra/context.h>
#include <penumbra/graph.h>
#include <penumbra/resources.h>
#include <penumbra/shadows.h>

#include <map>
#include <memory>
#include <span>
#include <string_view>

namespace penumbra {

// One draw of the host's geometry into the light pass. Positions are R32G32B32_SFLOAT at
// `positionsOffset` with any stride (interleaved vertices work).
struct ShadowCaster {
    VkBuffer positions = VK_NULL_HANDLE;
    VkDeviceSize positionsOffset = 0;
    uint32_t positionStride = 12;
    VkBuffer indices = VK_NULL_HANDLE;  // null: non-indexed
    VkDeviceSize indicesOffset = 0;
    VkIndexType indexType = VK_INDEX_TYPE_UINT32;
    uint32_t count = 0;                 // indices, or vertices when non-indexed
    uint32_t firstIndex = 0;
    int32_t vertexOffset = 0;
    glm::dmat4 worldFromObject{1.0};
    // Alpha-masked casters: R32G32_SFLOAT uvs and the texture whose alpha (x `alpha`) is tested.
    VkImageView alphaTexture = VK_NULL_HANDLE;
    VkSampler alphaSampler = VK_NULL_HANDLE;
    VkBuffer uvs = VK_NULL_HANDLE;
    VkDeviceSize uvsOffset = 0;
    uint32_t uvStride = 8;
    float alphaCutoff = 0.5f;
    float alpha = 1.0f;
};

struct ShadowPassOutputs {
    ShadowPlan plan;
    ImageHandle map;          // invalid when the plan has no map; read it as CompareSampled
    bool cached = false;      // kept from an earlier frame: no light pass ran
    ShadowUniforms uniforms;  // for the host's uniform buffer (camera-relative to the camera given)
    VkImageView cachedView = VK_NULL_HANDLE;  // the view to bind when cached; else PassContext::view(map)
};

class ShadowPass {
public:
    static Result<std::unique_ptr<ShadowPass>> create(const Context& ctx, uint32_t framesInFlight = 2);
    ~ShadowPass();
    ShadowPass(const ShadowPass&) = delete;
    ShadowPass& operator=(const ShadowPass&) = delete;

    // Plans the map of `light` for the camera's view and adds its light passes. `castersVersion`
    // changes whenever the casters moved or changed: a cached map is kept only while the plan,
    // the depth knobs and this version are all the same. Call it once per shadowed light per
    // frame (after graph.reset()); each light keeps its own cached map. Use one RenderGraph per
    // ShadowPass: a call with another graph counts as a new frame. `name` prefixes the passes
    // and the map ("shadow.point.+X", "shadow.map"): give each light its own for readable
    // graphs and timings.
    ShadowPassOutputs addPasses(RenderGraph& graph, const Light& light, const ShadowScene& scene, const Camera& camera,
                                uint32_t viewWidth, uint32_t viewHeight, const ShadowSettings& settings,
                                std::span<const ShadowCaster> casters, uint64_t castersVersion,
                                std::string_view name = "shadow");

    // Samplers to bind the map with: the comparison sampler the filter wants (binding
    // PENUMBRA_BINDING_SHADOW_MAP) and the plain nearest one (PENUMBRA_BINDING_SHADOW_DEPTH).
    VkSampler compareSampler(const ShadowSettings& settings) const;
    VkSampler depthSampler() const { return depthSampler_; }
    VkImageView view(const PassContext& ctx, const ShadowPassOutputs& out, ImageHandle read) const {
        return out.cachedView ? out.cachedView : ctx.view(read);
    }
    size_t cachedBytes() const;

private:
    explicit ShadowPass(const Context& ctx) : ctx_(ctx) {}
    Result<void> init(uint32_t framesInFlight);
    Result<void> createPipelines(VkFormat format);
    void draw(VkCommandBuffer cmd, const glm::dmat4& lightClip, VkFormat format, std::span<const ShadowCaster> casters) const;
    struct CachedMap {
        Image image{};
        VkImageView sampledView = VK_NULL_HANDLE;
        uint64_t lastFrame = 0;
    };
    CachedMap* cachedMap(uint64_t key, const ShadowPlan& plan, VkFormat format, bool& reuse);
    void destroyCached(CachedMap& m);
    void collectGarbage();

    const Context& ctx_;
    uint32_t framesInFlight_ = 2;
    uint64_t frame_ = 0;                     // frames seen (graph frames, not calls)
    uint64_t lastGraphFrame_ = ~uint64_t(0);
    const RenderGraph* lastGraph_ = nullptr;
    VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    std::map<VkFormat, std::pair<VkPipeline, VkPipeline>> pipes_;  // opaque, alpha-masked
    VkSampler compareLinear_ = VK_NULL_HANDLE, compareNearest_ = VK_NULL_HANDLE, depthSampler_ = VK_NULL_HANDLE;
    std::map<uint64_t, CachedMap> cache_;
    std::vector<std::pair<uint64_t, CachedMap>> graveyard_;
};

}  // namespace penumbra
