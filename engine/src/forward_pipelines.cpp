// The forward renderer's pipelines: the main pass's, one per shadow variant, filter, feature set
// of the scene's draws and added light, all made before the frame (upload(), prepare()) and looked
// up per draw in addPasses() (docs/shadow-maps.md, "Where the main pass's time goes"); and the
// tone mapper's (docs/exposure.md).
#include "forward_internal.h"

#include <penumbra/shader_interface.h>

#include <algorithm>

namespace penumbra {

using namespace forward;

namespace {

// What a draw's main-pass pipeline is specialised for (PENUMBRA_FEATURE_*, the alpha mode).
uint32_t mainFeatures(const ForwardRenderer::Impl::DrawItem& d, bool planar, bool lightMapped) {
    static_assert(int(AlphaMode::Blend) == PENUMBRA_ALPHA_BLEND && int(AlphaMode::Mask) == PENUMBRA_ALPHA_MASK);
    const bool emissive = d.emissive != glm::vec3(0.0f);
    return (d.texture >= 0 ? PENUMBRA_FEATURE_TEXTURED : 0u) | (planar ? PENUMBRA_FEATURE_PLANAR : 0u) |
           (lightMapped ? PENUMBRA_FEATURE_LIGHT_MAPPED : 0u) | (uint32_t(d.alphaMode) << PENUMBRA_FEATURE_ALPHA_SHIFT) |
           (emissive ? PENUMBRA_FEATURE_EMISSIVE : 0u) | (emissive && d.emissiveTexture >= 0 ? PENUMBRA_FEATURE_EMISSIVE_TEXTURED : 0u);
}

}  // namespace

// The shadowed variants a light may take with these settings: a sun's cascade count is the
// view's unless the settings fix it.
std::vector<ForwardRenderer::Impl::Variant> ForwardRenderer::Impl::shadowVariants(LightType type, const ShadowSettings& settings) {
    if (type == LightType::Point) return {ShadowCube};
    if (type == LightType::Spot || settings.cascades == 1) return {Shadow2DOneLayer};
    if (settings.cascades > 1) return {Shadow2D};
    return {Shadow2D, Shadow2DOneLayer};
}

int forward::mainShadowCode(const ShadowSettings& s) {
    return shaderFilterCode(s.filter, s.shaderBilinear, true) | (s.cascadeDither && s.cascadeBlend > 0.0f ? kCascadeDitherCode : 0);
}

namespace {
// The shadow code a variant's pipelines are keyed by: none without a map of its own, the dither
// only where cascades blend.
int variantShadowCode(ForwardRenderer::Impl::Variant variant, int code) {
    using Impl = ForwardRenderer::Impl;
    if (variant == Impl::Unshadowed || variant == Impl::Clustered || variant == Impl::ShadowVirtual) return -1;
    return variant == Impl::Shadow2D ? code : code & ~kCascadeDitherCode;
}
}  // namespace

Result<void> ForwardRenderer::Impl::ensureMainPipelines(Variant variant, int filterCode, bool additive) {
    filterCode = variantShadowCode(variant, filterCode);
    using Id = forward::Shader;
    const Id fragIds[2][VariantCount] = {
        {Id::LitFrag, Id::LitShadow2dFrag, Id::LitShadow2dFrag, Id::LitShadowCubeFrag, Id::LitClusteredFrag, Id::LitShadowVirtualFrag},
        {Id::LitAovFrag, Id::LitShadow2dAovFrag, Id::LitShadow2dAovFrag, Id::LitShadowCubeAovFrag, Id::LitClusteredAovFrag,
         Id::LitShadowVirtualAovFrag}};
    Error err;
    // A 2D map's light clip coordinates come from the vertices (lit.vert.glsl).
    VkShaderModule vert = variant == Shadow2D || variant == Shadow2DOneLayer ? take(forward::createModule(ctx_, Id::LitShadow2dVert, "lit_shadow2d.vert"), err)
                                              : take(forward::createModule(ctx_, Id::LitVert, "lit.vert"), err);
    VkShaderModule frag = take(forward::createModule(ctx_, fragIds[info_.aov][variant], "lit.frag"), err);
    for (uint32_t features : featureSets_)
        for (bool added : {false, true}) {
            const MainKey key{variant, filterCode, features, added};
            if ((added && !additive) || !err.message.empty() || main_.count(key)) continue;
            // The light list pass only adds light, and never to planar receivers' masks or
            // light-mapped draws (frames with those take a draw per light).
            if (variant == Clustered && (!added || (features & (PENUMBRA_FEATURE_PLANAR | PENUMBRA_FEATURE_LIGHT_MAPPED)))) continue;
            if (VkPipeline p = take(createMainPipeline(key, vert, frag), err)) main_[key] = p;
        }
    for (VkShaderModule mod : {vert, frag})
        if (mod) ctx_.vk().vkDestroyShaderModule(ctx_.device(), mod, nullptr);
    if (!err.message.empty()) return penumbra::Unexpected(err);
    return {};
}

Result<VkPipeline> ForwardRenderer::Impl::createMainPipeline(const MainKey& key, VkShaderModule vert, VkShaderModule frag) {
    static const char* const variantNames[VariantCount] = {"", ".shadow2d", ".shadow2d1", ".shadowcube", ".clustered", ".shadowvirtual"};
    const bool blend = (key.features >> PENUMBRA_FEATURE_ALPHA_SHIFT) == uint32_t(PENUMBRA_ALPHA_BLEND);
    PipelineDesc d;
    d.layout = layoutFor(key.variant);
    d.vert = vert;
    d.frag = frag;
    d.colorCount = info_.aov ? 3 : 1;
    d.color = mainColorFormat();
    d.depth = info_.depthFormat;
    d.reversedDepth = info_.reversedDepth;
    const bool dither = key.filter >= 0 && (key.filter & kCascadeDitherCode) != 0;
    d.filterSpec = key.filter < 0 ? -1 : key.filter & ~kCascadeDitherCode;
    d.featuresSpec = int(key.features | (key.variant == Shadow2DOneLayer ? PENUMBRA_FEATURE_ONE_LAYER : 0u) |
                         (dither ? PENUMBRA_FEATURE_CASCADE_DITHER : 0u));
    d.blend = blend;
    d.additive = key.additive;
    d.addsAovVisibility = key.variant == Clustered && key.additive && !blend && aovBlend_;
    d.instanced = true;  // the transforms come per instance (drawMain)
    const std::string name = std::string("penumbra.forward") + variantNames[key.variant] + (info_.aov ? ".aov" : "") +
                             (key.filter >= 0 ? ".f" + std::to_string(d.filterSpec) : std::string()) + (dither ? ".dither" : "") + ".m" +
                             std::to_string(key.features) + (key.additive ? ".added" : "") + (blend ? ".blend" : "");
    return createPipeline(ctx_, d, name);
}

VkPipeline ForwardRenderer::Impl::findMainPipeline(const MainKey& key) const {
    const auto it = main_.find(key);
    return it == main_.end() ? VK_NULL_HANDLE : it->second;
}

// Every feature set a draw can take: planar masks and light maps are frame settings, so a
// receiver or a light-mapped draw gets a pipeline with and one without.
void ForwardRenderer::Impl::findFeatureSets() {
    featureSets_.clear();
    for (const DrawItem& d : draws_)
        for (bool planar : {false, d.receiver})
            for (bool mapped : {false, d.lightmapped})
                featureSets_.push_back(mainFeatures(d, planar, mapped));
    std::sort(featureSets_.begin(), featureSets_.end());
    featureSets_.erase(std::unique(featureSets_.begin(), featureSets_.end()), featureSets_.end());
}

Result<std::vector<VkPipeline>> ForwardRenderer::Impl::mainPipelinesFor(Variant variant, int filterCode, bool additive, Subset subset,
                                                                        bool planarMasks, bool lightMaps) const {
    filterCode = variantShadowCode(variant, filterCode);
    std::vector<VkPipeline> pipes(draws_.size(), VK_NULL_HANDLE);
    for (size_t k = 0; k < draws_.size(); ++k) {
        const DrawItem& d = draws_[k];
        if ((subset == Subset::LightMapped && !d.lightmapped) || (subset == Subset::Unmapped && d.lightmapped)) continue;
        const uint32_t features = mainFeatures(d, planarMasks && d.receiver, lightMaps && d.lightmapped);
        pipes[k] = findMainPipeline({variant, filterCode, features, additive});
        if (!pipes[k]) {
            static const char* const names[VariantCount] = {"unshadowed", "2D shadow map", "one-layer 2D shadow map", "cube shadow map",
                                                            "light list", "virtual shadow map"};
            const bool dither = filterCode >= 0 && (filterCode & kCascadeDitherCode) != 0;
            return makeError(Errc::InvalidArgument,
                             std::string("the ") + names[variant] + " pipelines" + (additive ? " (added light)" : "") + " of features " +
                                 std::to_string(features) +
                                 (filterCode >= 0 ? " and filter " + std::to_string(filterCode & ~kCascadeDitherCode) : std::string()) +
                                 (dither ? " with the dithered cascade band" : "") +
                                 " were not prepared (ForwardRenderer::prepare with these ShadowSettings)");
        }
    }
    return pipes;
}

// The tone mapper: a full-screen pass from the HDR main target into the host's colour format.
Result<void> ForwardRenderer::Impl::createToneMapPipeline() {
    const VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    auto set = createPushSetLayout(ctx_, std::span(&binding, 1), "penumbra.tonemap.set");
    if (!set) return penumbra::Unexpected(set.error());
    setLayoutToneMap_ = *set;
    VkPipelineLayoutCreateInfo layout{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout.setLayoutCount = 1;
    layout.pSetLayouts = &setLayoutToneMap_;
    if (VkResult r = ctx_.vk().vkCreatePipelineLayout(ctx_.device(), &layout, nullptr, &layoutToneMap_); r != VK_SUCCESS)
        return vulkanError(r, "vkCreatePipelineLayout(penumbra.tonemap.layout)");
    Error err;
    VkShaderModule vert = take(detail::createModule(ctx_, CoreShader::FullscreenVert, "fullscreen.vert"), err);
    VkShaderModule frag = take(forward::createModule(ctx_, forward::Shader::ToneMapFrag, "tonemap.frag"), err);
    if (err.message.empty()) {
        PipelineDesc d;
        d.layout = layoutToneMap_;
        d.vert = vert;
        d.frag = frag;
        d.colorCount = 1;
        d.color = info_.colorFormat;
        d.vertexInput = false;
        d.depthTest = d.depthWrite = false;
        toneMap_ = take(createPipeline(ctx_, d, "penumbra.tonemap.pbr_neutral"), err);
    }
    for (VkShaderModule m : {vert, frag})
        if (m) ctx_.vk().vkDestroyShaderModule(ctx_.device(), m, nullptr);
    if (!err.message.empty()) return penumbra::Unexpected(err);
    return {};
}

}  // namespace penumbra
