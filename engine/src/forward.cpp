#include <penumbra/forward.h>
#include <penumbra/shader_interface.h>

#include "forward_internal.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace penumbra {

using namespace forward;

namespace {

int shaderLightType(LightType t) {
    return t == LightType::Directional ? PENUMBRA_LIGHT_DIRECTIONAL : t == LightType::Point ? PENUMBRA_LIGHT_POINT : PENUMBRA_LIGHT_SPOT;
}

// std140 mirror of FrameUniforms in shaders/include/penumbra_common.glsl.
struct FrameUniforms {
    glm::mat4 clipFromWorld;
    glm::vec4 lightDirection;
    glm::vec4 lightPosition;
    glm::vec4 lightColor;
    glm::vec4 spotCones;
    glm::vec4 ambient;
    glm::vec4 lightMapParams;
    glm::vec4 planarShade;   // rgb: direct light multiplier in a planar shadow, w: masks on
    glm::vec4 passParams;    // x: mask channel, y: planar opacity, z: 1 in an added light's pass
    ShadowUniforms shadow;
};


}  // namespace

Result<std::unique_ptr<ForwardRenderer>> ForwardRenderer::create(const Context& ctx, const ForwardRendererInfo& info) {
    auto impl = std::make_unique<Impl>(ctx);
    if (auto ok = impl->init(info); !ok) return penumbra::Unexpected(ok.error());
    return std::unique_ptr<ForwardRenderer>(new ForwardRenderer(std::move(impl)));
}

ForwardRenderer::ForwardRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ForwardRenderer::~ForwardRenderer() = default;
Result<void> ForwardRenderer::upload(VkCommandBuffer cmd, const Scene& scene) { return impl_->upload(cmd, scene); }
Result<void> ForwardRenderer::moveInstances(std::span<const InstanceMove> moves) { return impl_->moveInstances(moves); }
void ForwardRenderer::releaseUploads() { impl_->releaseUploads(); }
Result<void> ForwardRenderer::prepare(const ForwardPrepareInfo& info) { return impl_->prepare(info); }
Result<ForwardOutputs> ForwardRenderer::addPasses(RenderGraph& graph, const ForwardFrame& frame) {
    return impl_->addPasses(graph, frame);
}
Result<void> ForwardRenderer::uploadLightMap(VkCommandBuffer cmd, uint32_t width, uint32_t height, std::span<const float> rgba) {
    return impl_->uploadLightMap(cmd, width, height, rgba);
}
size_t ForwardRenderer::textureBytes() const { return impl_->textureBytes_; }
size_t ForwardRenderer::cachedShadowBytes() const { return impl_->cachedShadowBytes(); }
void ForwardRenderer::discardFrame() { impl_->shadowPass_->discardFrame(); }
uint32_t ForwardRenderer::lightPassDrawCalls() const { return impl_->shadowPass_->lightPassDrawCalls(); }
uint32_t ForwardRenderer::mainPassDrawCalls() const { return impl_->mainDrawCalls_.load(std::memory_order_relaxed); }

Result<void> ForwardRenderer::Impl::init(const ForwardRendererInfo& info) {
    info_ = info;
    PENUMBRA_CHECK(info.framesInFlight >= 1, "ForwardRendererInfo::framesInFlight must be at least 1");
    if (info.aov && !ctx_.caps().independentBlend)
        return makeError(Errc::MissingFeature, "ForwardRendererInfo::aov needs the independentBlend feature (enabled by the host)");
    if (info.aov) {  // ForwardFrame::listAovLight adds the listed AOV light's V into the AOV target
        VkFormatProperties props{};
        ctx_.vk().vkGetPhysicalDeviceFormatProperties(ctx_.physicalDevice(), VK_FORMAT_R32G32B32A32_SFLOAT, &props);
        aovBlend_ = (props.optimalTilingFeatures & VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT) != 0;
    }
    Error err;
    setLayoutLit_ = take(createSetLayout(ctx_, true, false, "penumbra.forward.set"), err);
    setLayoutShadowed_ = take(createSetLayout(ctx_, true, true, "penumbra.forward.set.shadowed"), err);
    const VkShaderStageFlags both = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    layoutLit_ = take(createLayout(ctx_, setLayoutLit_, sizeof(DrawPush), both, "penumbra.forward.layout"), err);
    layoutShadowed_ = take(createLayout(ctx_, setLayoutShadowed_, sizeof(DrawPush), both, "penumbra.forward.layout.shadowed"), err);
    if (err.message.empty()) {  // the light list pass: frame block, texture, atlas, and its three buffers
        const VkShaderStageFlags frag = VK_SHADER_STAGE_FRAGMENT_BIT;
        const VkDescriptorSetLayoutBinding bindings[] = {
            {PENUMBRA_BINDING_FRAME_UBO, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, both, nullptr},
            {PENUMBRA_BINDING_BASE_COLOR, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {PENUMBRA_BINDING_SHADOW_ATLAS, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {PENUMBRA_BINDING_ATLAS_TILES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, frag, nullptr},
            {PENUMBRA_BINDING_LIGHT_LIST, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, frag, nullptr},
            {PENUMBRA_BINDING_LIGHT_TILES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, frag, nullptr}};
        setLayoutClustered_ = take(createPushSetLayout(ctx_, bindings, "penumbra.forward.set.clustered"), err);
        if (setLayoutClustered_)
            layoutClustered_ = take(createLayout(ctx_, setLayoutClustered_, sizeof(DrawPush), both, "penumbra.forward.layout.clustered"), err);
    }
    if (err.message.empty()) {  // a sun's virtual shadow map: the frame set, then the pool, its block and its page table
        const VkShaderStageFlags frag = VK_SHADER_STAGE_FRAGMENT_BIT;
        const VkDescriptorSetLayoutBinding pool[] = {
            {PENUMBRA_BINDING_VIRTUAL_POOL, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {PENUMBRA_BINDING_VIRTUAL_UBO, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, frag, nullptr},
            {PENUMBRA_BINDING_VIRTUAL_TABLE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, frag, nullptr}};
        setLayoutVirtual_ = take(createSetLayout(ctx_, true, false, "penumbra.forward.set.virtual", pool), err);
        if (setLayoutVirtual_)
            layoutVirtual_ = take(createLayout(ctx_, setLayoutVirtual_, sizeof(DrawPush), both, "penumbra.forward.layout.virtual"), err);
    }
    textureSampler_ = take(createTextureSampler(ctx_, "penumbra.texture.sampler"), err);
    if (info.toneMapper != ToneMapper::None && err.message.empty())
        if (auto ok = createToneMapPipeline(); !ok) err = ok.error();
    if (!err.message.empty()) return penumbra::Unexpected(err);

    const auto align = static_cast<uint32_t>(ctx_.caps().limits.minUniformBufferOffsetAlignment);
    uniforms_.stride = (static_cast<uint32_t>(sizeof(FrameUniforms)) + align - 1) / align * align;
    if (auto ok = reserve(uniforms_, 2, "penumbra.forward.uniforms"); !ok) return ok;  // one light, and light maps
    auto shadowPass = ShadowPass::create(ctx_, info.framesInFlight, ShadowPass::kDefaultBudgetBytes, info.shadowAtlas);
    if (!shadowPass) return penumbra::Unexpected(shadowPass.error());
    shadowPass_ = std::move(*shadowPass);
    return {};
}

VkFormat ForwardRenderer::Impl::mainColorFormat() const {
    return info_.toneMapper == ToneMapper::None ? info_.colorFormat : info_.hdrFormat;
}

ForwardRenderer::Impl::~Impl() {
    const VulkanFunctions& vk = ctx_.vk();
    const VkDevice dev = ctx_.device();
    releaseUploads();
    for (Buffer* b : {&positions_, &attributes_, &indices_, &uniforms_.buffer, &lightList_.buffer, &instanceRing_.buffer, &mergedCasters_})
        destroyBuffer(ctx_, *b);
    for (Retired& r : retired_) destroyBuffer(ctx_, r.buffer);
    for (Image& t : textures_) destroyImage(ctx_, t);
    destroyImage(ctx_, white_);
    shadowPass_.reset();
    for (MaskPipelines& p : maskPipes_) destroyMaskPipelines(p);
    for (VkPipelineLayout l : {layoutPlanar_, layoutMaskDepth_}) if (l) vk.vkDestroyPipelineLayout(dev, l, nullptr);
    if (setLayoutPlanar_) vk.vkDestroyDescriptorSetLayout(dev, setLayoutPlanar_, nullptr);
    destroyBuffer(ctx_, planarUniforms_.buffer);
    for (auto& [key, p] : main_) vk.vkDestroyPipeline(dev, p, nullptr);
    for (VkPipelineLayout l : {layoutLit_, layoutShadowed_, layoutClustered_, layoutVirtual_})
        if (l) vk.vkDestroyPipelineLayout(dev, l, nullptr);
    for (VkDescriptorSetLayout l : {setLayoutLit_, setLayoutShadowed_, setLayoutClustered_, setLayoutVirtual_})
        if (l) vk.vkDestroyDescriptorSetLayout(dev, l, nullptr);
    if (textureSampler_) vk.vkDestroySampler(dev, textureSampler_, nullptr);
    if (toneMap_) vk.vkDestroyPipeline(dev, toneMap_, nullptr);
    if (layoutToneMap_) vk.vkDestroyPipelineLayout(dev, layoutToneMap_, nullptr);
    if (setLayoutToneMap_) vk.vkDestroyDescriptorSetLayout(dev, setLayoutToneMap_, nullptr);
    for (VkSampler s : lightMapSamplers_) if (s) vk.vkDestroySampler(dev, s, nullptr);
    destroyImage(ctx_, lightMap_);
}

size_t ForwardRenderer::Impl::cachedShadowBytes() const {
    return shadowPass_->mapBytes() + shadowPass_->atlasBytes() + shadowPass_->staticAtlasBytes() + shadowPass_->virtualBytes();
}

Result<void> ForwardRenderer::Impl::prepare(const ForwardPrepareInfo& info) {
    PENUMBRA_CHECK(info.lights >= 1, "ForwardRenderer::prepare: lights must be at least 1");
    const bool additive = info.lights > 1;
    if (auto ok = reserve(uniforms_, info.lights + 1, "penumbra.forward.uniforms"); !ok) return ok;
    if (auto ok = ensureMainPipelines(Unshadowed, -1, additive); !ok) return penumbra::Unexpected(ok.error());
    if (additive && ctx_.caps().subgroupFragmentArithmetic)
        if (auto ok = ensureMainPipelines(Clustered, -1, true); !ok) return penumbra::Unexpected(ok.error());
    for (const ShadowSettings& s : info.shadows) {
        const int code = mainShadowCode(s);
        for (LightType type : info.lightTypes)
            for (Variant v : shadowVariants(type, s))
                if (auto ok = ensureMainPipelines(v, code, additive); !ok) return penumbra::Unexpected(ok.error());
    }
    if (info.planar)
        if (auto ok = ensurePlanarPipelines(info.lights); !ok) return ok;
    if (info.virtualShadows)
        if (auto ok = ensureMainPipelines(ShadowVirtual, -1, false); !ok) return penumbra::Unexpected(ok.error());
    return {};
}

namespace {
// What the frame's view gives: matrices and the camera-relative origin.
struct ViewSetup {
    glm::dmat4 view{1.0}, proj{1.0};
    glm::dvec3 origin{0.0};
    ShadowView shadowView;
};
ViewSetup viewSetup(const FrameView& v) {
    ViewSetup out;
    if (v.matrices) {
        out.view = v.matrices->viewFromWorld;
        out.proj = v.matrices->clipFromView;
        out.shadowView.viewFromWorld = out.view;
        out.shadowView.clipFromView = out.proj;
        out.shadowView.width = v.width;
        out.shadowView.height = v.height;
        out.shadowView.maxShadowDistance = v.matrices->maxShadowDistance;
    } else {
        out.shadowView = shadowView(v.camera, v.width, v.height);
        out.view = out.shadowView.viewFromWorld;
        out.proj = out.shadowView.clipFromView;
    }
    const ViewFrustum f = viewFrustum(out.shadowView);
    out.origin = f.position;
    return out;
}
}  // namespace

Result<ForwardOutputs> ForwardRenderer::Impl::addPasses(RenderGraph& graph, const ForwardFrame& frame) {
    const FrameView& view = frame.view;
    const ShadowSettings& settings = frame.shadows;
    const PlanarSettings& planar = frame.planar;
    const LightMapSettings& lightMap = frame.lightMap;
    const AovTargets* aov = info_.aov ? &frame.aov : nullptr;
    PENUMBRA_CHECK(!lightMap.enabled || lightMap_.image, "ForwardRenderer::addPasses: light maps need uploadLightMap() first");
    PENUMBRA_CHECK(view.width > 0 && view.height > 0, "ForwardRenderer::addPasses: empty view");
    PENUMBRA_CHECK(positions_.buffer != VK_NULL_HANDLE, "ForwardRenderer::addPasses: upload() a scene first");
    PENUMBRA_CHECK(frame.color.valid(), "ForwardRenderer::addPasses: no colour target");
    PENUMBRA_CHECK(!info_.aov || (frame.aov.position.valid() && frame.aov.normalVisibility.valid()),
                   "ForwardRenderer::addPasses: give AOV targets exactly when ForwardRendererInfo::aov");
    PENUMBRA_CHECK(!frame.lights.empty(), "ForwardRenderer::addPasses: no lights");
    PENUMBRA_CHECK(frame.aovLight < frame.lights.size(), "ForwardRenderer::addPasses: aovLight is out of range");
    PENUMBRA_CHECK(!frame.listAovLight || !info_.aov || aovBlend_,
                   "ForwardRenderer::addPasses: listAovLight with AOVs needs blending on R32G32B32A32_SFLOAT, which this device lacks");
    PENUMBRA_CHECK(frame.lightIds.empty() || frame.lightIds.size() == frame.lights.size(),
                   "ForwardRenderer::addPasses: lightIds must be empty or one per light");
    for (const Light& x : frame.lights) {
        const double sum = x.position.x + x.position.y + x.position.z + glm::length(x.direction) + double(x.intensity);
        const bool finite = std::isfinite(sum) && glm::length(x.direction) > 0.0;  // NaN or inf anywhere makes the sum so
        PENUMBRA_CHECK(finite, "ForwardRenderer::addPasses: a light has a non-finite or zero position, direction or intensity");
    }
    ++frame_;
    freeRetired();
    if (auto ok = reserve(uniforms_, frame.lights.size() + 1, "penumbra.forward.uniforms"); !ok) return penumbra::Unexpected(ok.error());
    ForwardOutputs out;
    const ViewSetup setup = viewSetup(view);
    out.origin = setup.origin;
    out.view = setup.view;
    out.proj = setup.proj;
    const glm::dmat4 toWorld = glm::translate(glm::dmat4(1.0), out.origin);  // camera-relative -> world
    // The AOV light is drawn first (ambient, depth and AOVs); the others are added on.
    std::vector<size_t> order{frame.aovLight};
    for (size_t i = 0; i < frame.lights.size(); ++i)
        if (i != frame.aovLight) order.push_back(i);
    std::vector<Light> lights;
    for (size_t i : order) lights.push_back(frame.lights[i]);
    auto lightId = [&](size_t k) { return frame.lightIds.empty() ? uint64_t(order[k]) : frame.lightIds[order[k]]; };
    out.lights.resize(frame.lights.size());
    const bool masks = planar.enabled && !receivers_.empty();
    for (size_t g = 0; masks && g < maskGroups(lights.size()); ++g)
        if (!maskPipes_[maskFormatIndex(maskGroupLights(lights.size(), g))].depth)
            return makeError(Errc::InvalidArgument, "ForwardRenderer::addPasses: planar masks for " + std::to_string(lights.size()) +
                                                        " light(s) were not prepared (prepare() with planar and lights)");
    if (masks)
        if (auto ok = reserve(planarUniforms_, lights.size() * kMaxReceivers, "penumbra.planar.uniforms"); !ok)
            return penumbra::Unexpected(ok.error());

    // Per light: its shadow map (each light plans its own: no pass and no memory where it cannot
    // shadow the view; kept while unchanged), its pipelines and its uniforms: one draw set each.
    // With light maps, light-mapped (static) draws take the first light from the map and only
    // dynamic casters' shadows from a map of the dynamic casters (static shadows are baked);
    // the other draws (dynamic objects) take every light with every caster's shadow.
    const uint32_t slot = static_cast<uint32_t>(frame_ % info_.framesInFlight);
    // Each draw's transform, camera-relative, at instance k of the frame's slot (drawMain).
    instanceRing_.stride = sizeof(glm::mat4);
    if (auto ok = reserve(instanceRing_, std::max<size_t>(draws_.size(), 1), "penumbra.forward.instances", VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
        !ok)
        return penumbra::Unexpected(ok.error());
    const VkBuffer instanceBuffer = instanceRing_.buffer.buffer;
    const VkDeviceSize instanceOffset = instanceRing_.offset(slot, 0);
    {
        const glm::dmat4 relative = glm::translate(glm::dmat4(1.0), -out.origin);
        auto* transforms = reinterpret_cast<glm::mat4*>(static_cast<char*>(instanceRing_.buffer.mapped) + instanceOffset);
        for (size_t k = 0; k < draws_.size(); ++k) transforms[k] = glm::mat4(relative * draws_[k].worldFromObject);
    }
    mainDrawCalls_.store(0, std::memory_order_relaxed);
    struct DrawSet {
        bool first = true;  // the first light: ambient, depth and AOVs; else blended on
        Variant variant = Unshadowed;
        std::vector<VkPipeline> pipelines;  // per draw (null: not in this set), all prepared
        const ShadowLightOutputs* shadow = nullptr;  // its map: the handle is filled by addPasses()
        ImageHandle map;
        VkImageView mapView = VK_NULL_HANDLE;
        ImageHandle moments;  // ShadowFilter::Moments: the map's blurred moments
        VkImageView momentsView = VK_NULL_HANDLE;
        VkImageView poolView = VK_NULL_HANDLE;  // ShadowVirtual: the pool, its block and its table
        VkDescriptorBufferInfo virtualUbo{}, virtualTable{};
        VkDescriptorBufferInfo ubo{};
        size_t light = 0;  // index into `lights`
        Light lightValue;  // an added light culls the draws it cannot reach
        VkRect2D scissor{};  // and the pixels outside its range
    };
    std::vector<DrawSet> sets;
    const int filterCode = mainShadowCode(settings);
    shadowPass_->beginFrame(frame_);
    std::vector<bool> reported(lights.size(), false);
    std::vector<ListEntry> listEntries;
    std::vector<size_t> listIndices;  // into `lights`
    // ForwardFrame::virtualShadows: a directional first light reads a virtual shadow map, not cascades.
    const bool virtualMap = frame.virtualShadows && lights[0].type == LightType::Directional && settings.enabled && !lightMap.enabled;
    const VirtualShadowOutputs* virtualOut = nullptr;
    if (virtualMap && info_.depthFormat != VK_FORMAT_D32_SFLOAT && info_.depthFormat != VK_FORMAT_D16_UNORM)
        return makeError(Errc::InvalidArgument, "ForwardRenderer::addPasses: virtual shadow maps mark pages from the main depth, which must "
                                                "be D32_SFLOAT or D16_UNORM (ForwardRendererInfo::depthFormat)");
    if (virtualMap) {
        auto planned = planVirtualSun(*frame.virtualShadows, frame.virtualPoolInAtlas, lights[0], lightId(0), setup.shadowView, settings);
        if (!planned) return penumbra::Unexpected(planned.error());
        virtualOut = *planned;
        out.virtualStats = virtualOut->stats;
        out.virtualResolutionBias = virtualOut->resolutionBias;
        out.virtualPoolBlock = virtualOut->poolBlock;
    }
    Error failure;
    auto addSet = [&](size_t i, bool dynamicCastersOnly, Subset subset) {
        if (!failure.message.empty()) return;
        const Light& l = lights[i];
        ShadowLightRequest request;
        request.id = lightId(i) * 2 + (dynamicCastersOnly ? 1 : 0);
        request.light = l;
        request.settings = settings;
        request.scene = dynamicCastersOnly ? dynamicShadowScene_ : shadowScene_;
        // An added spot or point light joins the light list: its shadow in the atlas, no draw set.
        const bool listed = frame.lightList && ctx_.caps().subgroupFragmentArithmetic && !masks && !lightMap.enabled &&
                            (i > 0 || frame.listAovLight) && l.type != LightType::Directional;
        request.atlas = listed;
        request.casters = dynamicCastersOnly ? dynamicCasters_ : casters_;
        request.castersVersion = castersVersionFor(l, dynamicCastersOnly);
        // A listed light keeps its static casters apart from its dynamic ones (the atlas's
        // static cache); a light with a finite range draws only the casters within its reach,
        // one draw each (the merged static draw would put every caster in every tile).
        std::vector<ShadowCaster> reached, reachedDynamic;
        const bool reach = !dynamicCastersOnly && l.type != LightType::Directional && l.range > 0;
        if (reach)
            for (const auto& [instance, c] : everyCaster_)
                if (reaches(l, instances_[instance].world)) {
                    auto& to = listed && instances_[instance].dynamic ? reachedDynamic : reached;
                    to.push_back(c);
                    to.back().worldFromObject = instances_[instance].worldFromObject;
                }
        if (reach) request.casters = reached;
        if (listed) {
            if (!reach) request.casters = staticCasters_;
            request.dynamicCasters = reach ? std::span<const ShadowCaster>(reachedDynamic) : std::span<const ShadowCaster>(dynamicCasters_);
            request.dynamicCastersVersion = request.castersVersion;  // only dynamic instances enter it
            request.castersVersion = uploadGeneration_;              // the static casters change only with the scene
        }
        if (virtualMap && i == 0) request.settings.enabled = false;  // its shadow is the virtual map's
        request.name = i == 0 ? std::string("shadow") : "shadow" + std::to_string(i);
        if (dynamicCastersOnly) request.name += ".dynamic";
        auto planned = shadowPass_->plan(setup.shadowView, request);
        if (!planned) {
            failure = planned.error();
            return;
        }
        const ShadowLightOutputs& shadow = **planned;
        if (!reported[i]) {  // a light's first draw set reports its map
            out.lights[order[i]].plan = shadow.plan;
            out.lights[order[i]].cached = shadow.cached;
        }
        if (listed) {
            listEntries.push_back({&lights[i], &shadow, i == 0});
            listIndices.push_back(i);
            reported[i] = true;
            if (i > 0) return;
        }
        // A listed AOV light's first pass: the ambient term, depth and AOVs, no light (its V
        // comes from the light list pass).
        const bool ambientOnly = listed;
        DrawSet ds;
        ds.first = i == 0;
        ds.variant = ambientOnly || !shadow.plan.rendered   ? Unshadowed
                     : shadow.plan.type == LightType::Point ? ShadowCube
                     : shadow.plan.layers == 1              ? Shadow2DOneLayer
                                                            : Shadow2D;
        if (virtualMap && i == 0) {
            ds.variant = ShadowVirtual;
            ds.poolView = virtualOut->poolView;
            ds.virtualUbo = virtualOut->uniforms;
            ds.virtualTable = virtualOut->table;
            out.lights[order[i]].plan.reason = "a virtual shadow map (ForwardFrame::virtualShadows)";
        }
        ds.shadow = ambientOnly ? &noShadow_ : &shadow;
        ds.mapView = shadow.view;
        ds.momentsView = ambientOnly ? VK_NULL_HANDLE : shadow.momentsView;
        // Every pipeline was made before the frame (upload(), prepare()).
        if (auto pipes = mainPipelinesFor(ds.variant, filterCode, !ds.first, subset, masks, lightMap.enabled); pipes) {
            ds.pipelines = std::move(*pipes);
        } else {
            failure = Error{Errc::InvalidArgument, VK_SUCCESS,
                            "ForwardRenderer::addPasses: " + pipes.error().message + " for filter '" + shadowFilterName(settings.filter) +
                                "' were not prepared: call prepare() with these lights and settings first"};
            return;
        }

        FrameUniforms u{};
        u.clipFromWorld = glm::mat4(out.proj * out.view * toWorld);
        u.lightDirection = glm::vec4(glm::vec3(glm::normalize(l.direction)), 0.0f);
        u.lightPosition = glm::vec4(glm::vec3(l.position - out.origin), float(shaderLightType(l.type)));
        u.lightColor = glm::vec4(ambientOnly ? glm::vec3(0.0f) : l.color * l.intensity * view.exposure, l.range);
        u.spotCones = glm::vec4(std::cos(l.outerConeAngle), std::cos(l.innerConeAngle), 0.0f, 0.0f);
        u.ambient = glm::vec4(view.ambient, 1.0f);
        u.lightMapParams = glm::vec4(view.exposure, lightMap.enabled ? 1.0f : 0.0f, float(int(lightMap.view)), 0.0f);
        u.planarShade = glm::vec4(glm::mix(glm::vec3(1.0f), planar.color, planar.opacity), masks ? 1.0f : 0.0f);
        u.passParams = glm::vec4(float(i % kMaskChannels), planar.opacity, i > 0 ? 1.0f : 0.0f, ambientOnly ? 1.0f : 0.0f);
        u.shadow = ambientOnly ? noShadow_.uniforms : shadow.uniforms;
        if (ds.variant == ShadowVirtual) {  // the block applies the strength; the shade takes the colour
            u.shadow.params.x = 1.0f;
            u.shadow.color = glm::vec4(settings.color, u.shadow.color.w);
        }
        const VkDeviceSize offset = uniforms_.offset(slot, sets.size());
        std::memcpy(static_cast<char*>(uniforms_.buffer.mapped) + offset, &u, sizeof u);
        ds.ubo = {uniforms_.buffer.buffer, offset, sizeof(FrameUniforms)};
        ds.light = i;
        ds.lightValue = l;
        ds.scissor = lightScissor(l, out.proj * out.view, view.width, view.height);
        reported[i] = true;
        sets.push_back(ds);
    };
    if (!lightMap.enabled) {
        for (size_t i = 0; i < lights.size(); ++i) addSet(i, false, Subset::All);
    } else {
        if (hasLightMapped_) addSet(0, true, Subset::LightMapped);
        if (hasUnmapped_)
            for (size_t i = 0; i < lights.size(); ++i) addSet(i, false, Subset::Unmapped);
    }
    if (!failure.message.empty()) {
        shadowPass_->discardFrame();  // what was planned will not be drawn
        return penumbra::Unexpected(failure);
    }
    if (!listEntries.empty())
        if (auto ok = shadowPass_->reserveAtlas(); !ok) return penumbra::Unexpected(ok.error());
    shadowPass_->addPasses(graph);
    out.atlas = {shadowPass_->atlasTilesDrawn(), shadowPass_->atlasStaticTilesDrawn(), shadowPass_->atlasTilesCopied()};
    // The light list, once the atlas tiles are placed (a light may have lost its shadow there).
    ListedLights listed;
    std::vector<VkPipeline> listPipes;
    if (!listEntries.empty()) {
        for (size_t k = 0; k < listEntries.size(); ++k) {
            LightOutputs& lo = out.lights[order[listIndices[k]]];
            const ShadowLightOutputs& so = *listEntries[k].shadow;
            lo.plan = so.plan;
            lo.cached = so.cached;
            lo.inAtlas = true;
            if (lo.plan.rendered) lo.map = so.map;
            for (const AtlasRect& t : so.tiles) lo.atlasTiles += t.size ? 1 : 0;
            lo.tiles = so.tiles;
        }
        auto built = buildLightList(listEntries, settings, out.proj * out.view, out.origin, view.exposure, view.width, view.height, slot);
        if (!built) {
            shadowPass_->discardFrame();  // its passes will not run
            return penumbra::Unexpected(built.error());
        }
        listed = std::move(*built);
        listed.atlas = shadowPass_->atlasMap();
        listed.instances = instanceBuffer;
        listed.instanceOffset = instanceOffset;
        if (listed.any) {
            auto pipes = mainPipelinesFor(Clustered, -1, true, Subset::All, false, false);
            if (!pipes) {
                shadowPass_->discardFrame();  // its passes will not run
                return makeError(Errc::InvalidArgument, "ForwardRenderer::addPasses: " + pipes.error().message +
                                                            " were not prepared: call prepare() with lights of 2 or more first");
            }
            listPipes = std::move(*pipes);
        }
    }
    for (DrawSet& ds : sets) {
        if (ds.shadow->plan.rendered) ds.map = ds.shadow->map;
        if (ds.momentsView) ds.moments = ds.shadow->moments;
        LightOutputs& lo = out.lights[order[ds.light]];
        if (!lo.inAtlas && (ds.first || !lo.map.valid())) lo.map = ds.map;
    }
    for (size_t i = 0; i < lights.size(); ++i) {  // light-mapped surfaces only: baked
        if (reported[i]) continue;
        ShadowPlan none;
        none.reason = "no draw takes this light: every surface is light-mapped (baked)";
        out.lights[order[i]].plan = none;
    }

    // Planar shadows: mask passes before the main pass mark, per light (one channel each, four a
    // mask), where flattened casters cover a receiver the camera sees; the receivers read them in
    // the main pass.
    std::vector<ImageHandle> planarMasks;
    for (size_t g = 0; masks && g < maskGroups(lights.size()); ++g) {
        const size_t first = g * kMaskChannels, count = maskGroupLights(lights.size(), g);
        const std::string suffix = g == 0 ? "" : std::to_string(g);
        struct MaskData { ImageHandle mask, depth; };
        const auto& maskPass = graph.addPass<MaskData>(
            "planar.mask" + suffix,
            [&](PassBuilder& b, MaskData& d) {
                AttachmentOptions zero;
                zero.clear.color = {{0.0f, 0.0f, 0.0f, 0.0f}};
                // One channel per light: R8 for one, RG8 for two, RGBA8 for three or four.
                d.mask = b.writeColor(b.createImage("planar.mask" + suffix, {planarMaskFormat(count), view.width, view.height}), zero);
                AttachmentOptions depthAtt;
                depthAtt.clear.depthStencil = {info_.reversedDepth ? 0.0f : 1.0f, 0};
                depthAtt.store = virtualMap;  // the virtual map's marking reads it after the pass
                d.depth = b.writeDepth(b.createImage("planar.mask.depth" + suffix, {info_.depthFormat, view.width, view.height}), depthAtt);
            },
            [this, lights, first, count, planar, slot, origin = out.origin,
             clipRel = out.proj * out.view * toWorld](PassContext& ctx, const MaskData&) {
                setFullViewport(ctx.context().vk(), ctx.cmd(), ctx.renderArea());
                drawPlanarMasks(ctx.cmd(), origin, clipRel, lights, first, count, planar, slot);
            });
        planarMasks.push_back(maskPass.mask);
    }

    struct MainData {
        ImageHandle color, depth, position, normalV;
        std::vector<ImageHandle> masks;   // per four lights
        std::vector<ImageHandle> shadow;  // per draw set
        std::vector<ImageHandle> moments; // per draw set (ShadowFilter::Moments)
        ImageHandle atlas;                // the listed lights' shadows
        ImageHandle pool;                 // the virtual shadow map's pages (ForwardFrame::virtualShadows)
    };
    const auto& main = graph.addPass<MainData>(
        "main",
        [&](PassBuilder& b, MainData& d) {
            AttachmentOptions colorAtt;
            colorAtt.clear.color = {{view.clearColor.r, view.clearColor.g, view.clearColor.b, view.clearColor.a}};
            const ImageHandle target = info_.toneMapper == ToneMapper::None
                                           ? frame.color
                                           : b.createImage("main.hdr", {info_.hdrFormat, view.width, view.height});
            d.color = b.writeColor(target, colorAtt);
            if (aov) {
                AttachmentOptions zero;
                zero.clear.color = {{0.0f, 0.0f, 0.0f, 0.0f}};
                d.position = b.writeColor(aov->position, zero);
                d.normalV = b.writeColor(aov->normalVisibility, zero);
            }
            d.depth = b.createImage("main.depth", {info_.depthFormat, view.width, view.height});
            AttachmentOptions depthAtt;
            depthAtt.clear.depthStencil = {info_.reversedDepth ? 0.0f : 1.0f, 0};  // the far end
            depthAtt.store = false;
            d.depth = b.writeDepth(d.depth, depthAtt);
            d.shadow.resize(sets.size());
            for (size_t i = 0; i < sets.size(); ++i)
                if (sets[i].map.valid()) d.shadow[i] = b.read(sets[i].map, ImageRead::CompareSampled, kStageFragment);
            d.moments.resize(sets.size());
            for (size_t i = 0; i < sets.size(); ++i)
                if (sets[i].moments.valid()) d.moments[i] = b.read(sets[i].moments, ImageRead::Sampled, kStageFragment);
            for (ImageHandle m : planarMasks) d.masks.push_back(b.read(m, ImageRead::Sampled, kStageFragment));
            if (listed.any && listed.atlas.valid()) d.atlas = b.read(listed.atlas, ImageRead::CompareSampled, kStageFragment);
            if (virtualOut) d.pool = b.read(virtualOut->poolMap, ImageRead::Sampled, kStageFragment);
        },
        [this, sets, compare = shadowPass_->compareSampler(settings), instanceBuffer, instanceOffset, lightMapLinear = lightMap.linear,
         listed = std::move(listed), listPipes = std::move(listPipes)](PassContext& ctx, const MainData& d) {
            const VulkanFunctions& vk = ctx.context().vk();
            setFullViewport(vk, ctx.cmd(), ctx.renderArea());
            // The first light draws the scene with the ambient term; each further light adds its
            // own direct light over the same depth, and the light list all the listed ones at
            // once. Opaque surfaces take every light first, then blended ones do, so a blended
            // surface's background already has all its light.
            for (size_t k = 0; k < (sets.size() + 1) * (hasBlend_ ? 2 : 1); ++k) {
                const bool blendPhase = k >= sets.size() + 1;
                const size_t i = k % (sets.size() + 1);
                if (i == sets.size()) {
                    if (listed.any) drawLightList(ctx, listed, listPipes, sets.front().ubo, d.atlas, blendPhase);
                    continue;
                }
                const DrawSet& ld = sets[i];
                if (!ld.first && (ld.scissor.extent.width == 0 || ld.scissor.extent.height == 0)) continue;  // off screen
                const VkPipelineLayout layout = layoutFor(ld.variant);
                std::array<VkWriteDescriptorSet, 8> writes{};
                uint32_t count = 0;
                auto add = [&](uint32_t binding, VkDescriptorType type) -> VkWriteDescriptorSet& {
                    VkWriteDescriptorSet& w = writes[count++];
                    w = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
                    w.dstBinding = binding;
                    w.descriptorCount = 1;
                    w.descriptorType = type;
                    return w;
                };
                add(PENUMBRA_BINDING_FRAME_UBO, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER).pBufferInfo = &ld.ubo;
                VkDescriptorImageInfo compareInfo{}, depthInfo{}, momentsInfo{}, poolInfo{};
                if (ld.variant == ShadowVirtual) {
                    poolInfo = {shadowPass_->depthSampler(), ld.poolView, VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
                    add(PENUMBRA_BINDING_VIRTUAL_POOL, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER).pImageInfo = &poolInfo;
                    add(PENUMBRA_BINDING_VIRTUAL_UBO, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER).pBufferInfo = &ld.virtualUbo;
                    add(PENUMBRA_BINDING_VIRTUAL_TABLE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER).pBufferInfo = &ld.virtualTable;
                } else if (ld.variant != Unshadowed) {
                    const VkImageView mapView = ld.mapView;  // persistent: the same view every frame
                    compareInfo = {compare, mapView, VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
                    depthInfo = {shadowPass_->depthSampler(), mapView, VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
                    add(PENUMBRA_BINDING_SHADOW_MAP, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER).pImageInfo = &compareInfo;
                    add(PENUMBRA_BINDING_SHADOW_DEPTH, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER).pImageInfo = &depthInfo;
                    // 2D maps: the moments, or the map again where the pipeline never reads them.
                    if (ld.variant != ShadowCube) {
                        momentsInfo = ld.momentsView ? VkDescriptorImageInfo{shadowPass_->momentSampler(), ld.momentsView,
                                                                             VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL}
                                                     : depthInfo;
                        add(PENUMBRA_BINDING_SHADOW_MOMENTS, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER).pImageInfo = &momentsInfo;
                    }
                }
                // The light map and the planar mask: white placeholders when there are none (the
                // shader then never reads them).
                const VkSampler lightMapSampler = lightMapSamplers_[lightMapLinear ? 1 : 0];
                const VkDescriptorImageInfo lightMapInfo{lightMapSampler ? lightMapSampler : textureSampler_,
                                                         lightMap_.image ? lightMap_.view : white_.view,
                                                         VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
                add(PENUMBRA_BINDING_LIGHT_MAP, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER).pImageInfo = &lightMapInfo;
                const size_t group = ld.light / kMaskChannels;
                const bool masked = group < d.masks.size();
                const VkDescriptorImageInfo maskInfo =
                    masked ? VkDescriptorImageInfo{textureSampler_, ctx.view(d.masks[group]), VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL}
                           : VkDescriptorImageInfo{textureSampler_, white_.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
                add(PENUMBRA_BINDING_PLANAR_MASK, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER).pImageInfo = &maskInfo;
                vk.vkCmdPushDescriptorSetKHR(ctx.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, layout, PENUMBRA_SET_FRAME, count, writes.data());
                MainDraw how;
                how.pipelines = &ld.pipelines;
                how.blendPhase = blendPhase;
                how.planarMask = masked;
                how.instances = instanceBuffer;
                how.instanceOffset = instanceOffset;
                if (!ld.first) {
                    how.reach = &ld.lightValue;
                    vk.vkCmdSetScissor(ctx.cmd(), 0, 1, &ld.scissor);
                }
                drawMain(ctx.cmd(), ld.variant, how);
                if (!ld.first) setFullViewport(vk, ctx.cmd(), ctx.renderArea());
            }
        });
    out.color = main.color;
    if (info_.toneMapper != ToneMapper::None) {
        struct ToneData { ImageHandle hdr, color; };
        const auto& tone = graph.addPass<ToneData>(
            "tonemap",
            [&](PassBuilder& b, ToneData& t) {
                t.hdr = b.read(main.color, ImageRead::Sampled, kStageFragment);
                AttachmentOptions load;
                load.load = LoadOp::DontCare;  // every pixel is written
                t.color = b.writeColor(frame.color, load);
            },
            [this](PassContext& ctx, const ToneData& t) {
                const VulkanFunctions& vk = ctx.context().vk();
                setFullViewport(vk, ctx.cmd(), ctx.renderArea());
                const VkDescriptorImageInfo image{textureSampler_, ctx.view(t.hdr), VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
                VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
                w.dstBinding = 0;
                w.descriptorCount = 1;
                w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
                w.pImageInfo = &image;
                vk.vkCmdBindPipeline(ctx.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, toneMap_);
                vk.vkCmdSetCullMode(ctx.cmd(), VK_CULL_MODE_NONE);  // dynamic state: the main pass left back-face culling on
                vk.vkCmdSetFrontFace(ctx.cmd(), VK_FRONT_FACE_COUNTER_CLOCKWISE);
                vk.vkCmdPushDescriptorSetKHR(ctx.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, layoutToneMap_, 0, 1, &w);
                vk.vkCmdDraw(ctx.cmd(), 3, 1, 0, 0);
            });
        out.color = tone.color;
    }
    out.depth = main.depth;
    if (aov) out.aov = {main.position, main.normalV};
    if (virtualMap) {
        shadowPass_->addVirtualMarking(graph, lightId(0), main.depth, info_.reversedDepth);
        if (aov && frame.virtualMask) out.virtualMask = shadowPass_->addVirtualMask(graph, lightId(0), main.position, main.normalV);
    }
    return out;
}

}  // namespace penumbra
