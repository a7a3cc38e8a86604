#include <penumbra/shadow_pass.h>
#include <penumbra/shader_interface.h>

#include "pipelines.h"

#include <algorithm>
#include <cstring>

namespace penumbra {

using namespace detail;

namespace {

struct DepthPush {
    glm::mat4 lightClipFromObject;
    glm::vec4 material;  // x alpha cutoff, y alpha, z 1: textured
};
static_assert(sizeof(DepthPush) == PENUMBRA_DEPTH_PUSH_CONSTANT_BYTES);

// FNV-1a over the values that decide a shadow map's contents.
struct KeyHash {
    uint64_t h = 1469598103934665603ull;
    template <class T>
    void add(const T& v) {
        const auto* p = reinterpret_cast<const unsigned char*>(&v);
        for (size_t i = 0; i < sizeof v; ++i) h = (h ^ p[i]) * 1099511628211ull;
    }
};

}  // namespace

const ShadowPlan& ShadowPass::planCached(uint64_t id, int slot, const Light& light, const ShadowScene& scene, const ShadowView& view,
                                         const ShadowSettings& settings) {
    PlanMemo& m = planMemo_[{id, slot}];
    if (m.lastFrame == 0 || !(m.light == light && m.scene == scene && m.view == view && m.settings == settings)) {
        m.light = light;
        m.scene = scene;
        m.view = view;
        m.settings = settings;
        m.plan = planShadow(light, scene, view, settings, ctx_.caps().depthClamp);
    }
    m.lastFrame = frame_ + 1;  // never 0 once used
    return m.plan;
}

uint64_t ShadowPass::contentKeyOf(const ShadowPlan& plan, const ShadowSettings& settings, uint64_t castersVersion) {
    KeyHash key;
    for (uint32_t i = 0; i < plan.layers; ++i) key.add(plan.clipFromWorld[i]);
    key.add(plan.faceMask);  // a face that joins must be drawn
    key.add(settings.format);
    key.add(settings.biasConstant);
    key.add(settings.biasSlope);
    if (settings.filter == ShadowFilter::Moments) {  // the moments' blur and resolution
        key.add(settings.momentBlurTexels);
        key.add(settings.momentDownsample);
    }
    key.add(castersVersion);
    return key.h | 1;  // never 0, the "nothing yet" key
}

Result<std::unique_ptr<ShadowPass>> ShadowPass::create(const Context& ctx, uint32_t framesInFlight, uint64_t budgetBytes,
                                                      const ShadowAtlasInfo& atlas) {
    PENUMBRA_CHECK(budgetBytes > 0, "ShadowPass::create: the budget must be positive");
    PENUMBRA_CHECK(atlas.size >= 64 && atlas.size <= 16384 && (atlas.size & (atlas.size - 1)) == 0,
                   "ShadowAtlasInfo::size must be a power of two in 64..16384");
    PENUMBRA_CHECK(atlas.minTile >= 16 && atlas.minTile <= atlas.size && (atlas.minTile & (atlas.minTile - 1)) == 0,
                   "ShadowAtlasInfo::minTile must be a power of two in 16..size");
    std::unique_ptr<ShadowPass> p(new ShadowPass(ctx));
    p->budget_ = budgetBytes;
    p->atlasInfo_ = atlas;
    if (auto ok = p->init(framesInFlight); !ok) return penumbra::Unexpected(ok.error());
    return p;
}

Result<void> ShadowPass::init(uint32_t framesInFlight) {
    PENUMBRA_CHECK(framesInFlight >= 1, "ShadowPass: framesInFlight must be at least 1");
    framesInFlight_ = framesInFlight;
    Error err;
    setLayout_ = take(createSetLayout(ctx_, false, false, "penumbra.depth.set"), err);
    layout_ = take(createLayout(ctx_, setLayout_, sizeof(DepthPush), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                                "penumbra.depth.layout"), err);
    compareLinear_ = take(createShadowSampler(ctx_, true, "penumbra.shadow.sampler.linear"), err);
    compareNearest_ = take(createShadowSampler(ctx_, false, "penumbra.shadow.sampler.nearest"), err);
    depthSampler_ = take(createDepthSampler(ctx_, "penumbra.shadow.sampler.depth"), err);
    if (!err.message.empty()) return penumbra::Unexpected(err);
    // Light-pass pipelines for every depth format the device can render, made up front.
    for (const FormatCaps* caps : {&ctx_.caps().d32, &ctx_.caps().d16}) {
        if (!caps->attachment) continue;
        if (auto ok = createPipelines(caps->format); !ok) return ok;
    }
    return createMomentLayout();
}

Result<void> ShadowPass::createMomentLayout() {
    VkFormatProperties props{};
    ctx_.vk().vkGetPhysicalDeviceFormatProperties(ctx_.physicalDevice(), kMomentFormat, &props);
    const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT |
                                      VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
    momentsSupported_ = (props.optimalTilingFeatures & need) == need;
    if (!momentsSupported_) return {};
    Error err;
    const VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    momentSetLayout_ = take(createPushSetLayout(ctx_, std::span(&binding, 1), "penumbra.moments.set"), err);
    if (err.message.empty())
        momentLayout_ = take(createLayout(ctx_, momentSetLayout_, sizeof(glm::vec4), VK_SHADER_STAGE_FRAGMENT_BIT, "penumbra.moments.layout"), err);
    momentSampler_ = take(createMomentSampler(ctx_, "penumbra.shadow.sampler.moments"), err);
    if (!err.message.empty()) return penumbra::Unexpected(err);
    return {};
}

Result<void> ShadowPass::ensureMomentPipelines(uint32_t radius, uint32_t downsample) {
    const uint32_t key = momentKey(radius, downsample);
    if (momentPipes_.count(key)) return {};
    Error err;
    VkShaderModule vert = take(createModule(ctx_, CoreShader::FullscreenVert, "fullscreen.vert"), err);
    VkShaderModule rows = take(createModule(ctx_, CoreShader::MomentsRowsFrag, "moments_rows.frag"), err);
    VkShaderModule columns = take(createModule(ctx_, CoreShader::MomentsColumnsFrag, "moments_columns.frag"), err);
    MomentPipelines pipes;
    if (err.message.empty()) {
        PipelineDesc d;
        d.layout = momentLayout_;
        d.vert = vert;
        d.colorCount = 1;
        d.color = kMomentFormat;
        d.vertexInput = false;
        d.depthTest = d.depthWrite = false;
        d.featuresSpec = int(key);  // moments_rows.frag: the radius in bits 0..4, the downsample above
        const std::string r = ".r" + std::to_string(radius) + (downsample > 1 ? ".d" + std::to_string(downsample) : "");
        d.frag = rows;
        pipes.rows = take(createPipeline(ctx_, d, "penumbra.moments.rows" + r), err);
        d.frag = columns;
        pipes.columns = take(createPipeline(ctx_, d, "penumbra.moments.columns" + r), err);
    }
    for (VkShaderModule m : {vert, rows, columns})
        if (m) ctx_.vk().vkDestroyShaderModule(ctx_.device(), m, nullptr);
    if (!err.message.empty()) {
        for (VkPipeline p : {pipes.rows, pipes.columns}) if (p) ctx_.vk().vkDestroyPipeline(ctx_.device(), p, nullptr);
        return penumbra::Unexpected(err);
    }
    momentPipes_[key] = pipes;
    return {};
}

Result<void> ShadowPass::createPipelines(VkFormat format) {
    Error err;
    VkShaderModule vert = take(createModule(ctx_, CoreShader::DepthVert, "depth.vert"), err);
    VkShaderModule maskedVert = take(createModule(ctx_, CoreShader::DepthMaskedVert, "depth_masked.vert"), err);
    VkShaderModule runVert = take(createModule(ctx_, CoreShader::DepthInstancedVert, "depth_instanced.vert"), err);
    VkShaderModule maskedRunVert = take(createModule(ctx_, CoreShader::DepthMaskedInstancedVert, "depth_masked_instanced.vert"), err);
    VkShaderModule maskedFrag = take(createModule(ctx_, CoreShader::DepthMaskedFrag, "depth_masked.frag"), err);
    DepthPipelines pipes;
    if (err.message.empty()) {
        const std::string f = formatName(format);
        PipelineDesc d;
        d.layout = layout_;
        d.depth = format;
        d.depthBias = true;
        d.dynamicStride = true;  // the host's vertex layout
        // With clamp (pancaking: casters in front of the near plane still cast) where the device
        // clamps, and without.
        for (const bool clamp : {false, true}) {
            if (clamp && !ctx_.caps().depthClamp) continue;
            d.depthClamp = clamp;
            DepthPipelineSet& set = pipes.set[clamp];
            const std::string c = clamp ? ".clamp" : "";
            for (const bool run : {false, true}) {
                d.instanced = run;  // each copy's transform in its run (draw())
                d.vert = run ? runVert : vert;
                d.frag = VK_NULL_HANDLE;
                d.attributes = d.uvOnly = false;  // positions only
                (run ? set.opaqueRun : set.opaque) = take(createPipeline(ctx_, d, "penumbra.depth." + f + c + (run ? ".run" : "")), err);
                d.vert = run ? maskedRunVert : maskedVert;
                d.frag = maskedFrag;
                d.attributes = d.uvOnly = true;
                (run ? set.maskedRun : set.masked) =
                    take(createPipeline(ctx_, d, "penumbra.depth.masked." + f + c + (run ? ".run" : "")), err);
            }
        }
    }
    for (VkShaderModule m : {vert, maskedVert, runVert, maskedRunVert, maskedFrag})
        if (m) ctx_.vk().vkDestroyShaderModule(ctx_.device(), m, nullptr);
    pipes_[format] = pipes;
    if (!err.message.empty()) return penumbra::Unexpected(err);
    return {};
}

ShadowPass::~ShadowPass() {
    const VulkanFunctions& vk = ctx_.vk();
    const VkDevice dev = ctx_.device();
    recordGraph_.reset();
    for (auto& [id, m] : maps_) destroyMap(m);
    for (auto& [f, m] : retired_) destroyMap(m);
    for (auto& [id, v] : virtualLights_) destroyVirtual(v);
    for (auto& [f, v] : retiredVirtual_) destroyVirtual(v);
    for (VkPipeline pipe : {virtualMark_, virtualMask_}) if (pipe) vk.vkDestroyPipeline(dev, pipe, nullptr);
    destroyBuffer(ctx_, instanceRing_);
    for (auto& [f, b] : retiredBuffers_) destroyBuffer(ctx_, b);
    for (VkImageView v : {atlasView_, atlasPoolView_}) if (v) vk.vkDestroyImageView(dev, v, nullptr);
    destroyImage(ctx_, atlas_);
    destroyImage(ctx_, staticAtlas_);
    for (auto& [f, p] : pipes_)
        for (const DepthPipelineSet& s : p.set)
            for (VkPipeline pipe : {s.opaque, s.masked, s.opaqueRun, s.maskedRun}) if (pipe) vk.vkDestroyPipeline(dev, pipe, nullptr);
    for (auto& [r, p] : momentPipes_)
        for (VkPipeline pipe : {p.rows, p.columns}) if (pipe) vk.vkDestroyPipeline(dev, pipe, nullptr);
    for (VkPipelineLayout l : {layout_, momentLayout_, virtualLayout_}) if (l) vk.vkDestroyPipelineLayout(dev, l, nullptr);
    for (VkDescriptorSetLayout l : {setLayout_, momentSetLayout_, virtualSetLayout_})
        if (l) vk.vkDestroyDescriptorSetLayout(dev, l, nullptr);
    for (VkSampler s : {compareLinear_, compareNearest_, depthSampler_, momentSampler_}) if (s) vk.vkDestroySampler(dev, s, nullptr);
}

VkSampler ShadowPass::compareSampler(const ShadowSettings& s) const {
    // Hard and box filters compare at texel centres; the others want the 2x2 filtered compare.
    // Moments: a cube map or atlas tile reads them with the 2x2 compare.
    const bool nearest = s.filter == ShadowFilter::Hard || s.filter == ShadowFilter::Box ||
                         (s.filter == ShadowFilter::Bilinear && s.shaderBilinear);
    return nearest ? compareNearest_ : compareLinear_;
}

size_t ShadowPass::mapBytes() const {
    size_t bytes = 0;
    for (const auto& [id, m] : maps_)
        for (const Image* i : {&m.image, &m.moments}) bytes += size_t(i->desc.width) * i->desc.height * i->desc.layers * bytesPerTexel(i->desc.format);
    return bytes;
}

const ShadowLightOutputs* ShadowPass::find(uint64_t id) const {
    for (const ShadowLightOutputs& o : outputs_)
        if (o.id == id) return &o;
    return nullptr;
}

void ShadowPass::destroyMap(LightMap& m) {
    if (m.sampledView) ctx_.vk().vkDestroyImageView(ctx_.device(), m.sampledView, nullptr);
    if (m.momentsView) ctx_.vk().vkDestroyImageView(ctx_.device(), m.momentsView, nullptr);
    m.sampledView = m.momentsView = VK_NULL_HANDLE;
    destroyImage(ctx_, m.image);
    destroyImage(ctx_, m.moments);
}

void ShadowPass::beginFrame(uint64_t frameIndex) {
    PENUMBRA_CHECK(!frameBegun_ || frameIndex > frame_, "ShadowPass::beginFrame: the frame index must grow (" +
                                                            std::to_string(frameIndex) + " after " + std::to_string(frame_) + ")");
    frame_ = frameIndex;
    frameBegun_ = true;
    outputs_.clear();
    planned_.clear();
    plannedBytes_ = 0;
    atlasPlanned_.clear();
    virtualOutputs_.clear();
    virtualPlanned_.clear();
    atlasPlaced_ = false;
    atlasTilesDrawn_ = atlasStaticDrawn_ = atlasCopied_ = 0;
    instancesNeeded_ = instanceCursor_ = 0;
    lightPassDrawCalls_.store(0, std::memory_order_relaxed);
    std::erase_if(retiredBuffers_, [&](std::pair<uint64_t, Buffer>& r) {
        if (r.first + framesInFlight_ >= frame_) return false;
        destroyBuffer(ctx_, r.second);
        return true;
    });
    atlasDrawnBeforeFrame_ = atlasEverDrawn_;
    staticAtlasDrawnBeforeFrame_ = staticAtlasEverDrawn_;
    std::erase_if(atlasLights_, [&](const auto& e) { return e.second.lastFrame + framesInFlight_ < frame_; });
    std::erase_if(planMemo_, [&](const auto& e) { return e.second.lastFrame + framesInFlight_ < frame_; });
    // A map no light has planned for more than the frames in flight is retired; retired maps are
    // destroyed once no frame that used them can still be running.
    for (auto it = maps_.begin(); it != maps_.end();) {
        if (it->second.lastFrame + framesInFlight_ < frame_) {
            retired_.emplace_back(frame_, it->second);
            it = maps_.erase(it);
        } else {
            ++it;
        }
    }
    for (auto it = virtualLights_.begin(); it != virtualLights_.end();) {
        if (it->second.lastFrame + framesInFlight_ < frame_ + 1) {  // lastFrame is the frame planned + 1
            retireVirtual(it++);
        } else {
            ++it;
        }
    }
    std::erase_if(retiredVirtual_, [&](std::pair<uint64_t, VirtualLight>& r) {
        if (r.first + framesInFlight_ >= frame_) return false;
        destroyVirtual(r.second);
        return true;
    });
    for (auto it = retired_.begin(); it != retired_.end();) {
        if (it->first + framesInFlight_ < frame_) {
            destroyMap(it->second);
            it = retired_.erase(it);
        } else {
            ++it;
        }
    }
}

Result<ShadowPass::LightMap*> ShadowPass::mapFor(uint64_t id, const ShadowPlan& plan, VkFormat format, uint32_t momentDownsample) {
    const bool moments = momentDownsample > 0;
    const uint32_t momentSide = moments ? plan.resolution / momentDownsample : 0;
    const bool cube = plan.type == LightType::Point;
    if (auto it = maps_.find(id); it != maps_.end()) {
        const ImageDesc& d = it->second.image.desc;
        // Fewer cascades than the map holds reuse it (the spare layers are never read): a moving
        // camera whose depth range crosses a cascade-count boundary does not reallocate each time.
        if (d.format == format && d.width == plan.resolution && d.layers >= plan.layers && d.cube == cube &&
            it->second.moments.desc.width == momentSide) {
            it->second.lastFrame = frame_;
            return &it->second;
        }
        // Another size: the old map may still be read by frames in flight.
        retired_.emplace_back(frame_, it->second);
        maps_.erase(it);
    }
    ImageDesc desc{format, plan.resolution, plan.resolution, plan.layers, 1, cube,
                   VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT};
    auto image = createImage(ctx_, desc, "penumbra.shadow.map");
    if (!image) return penumbra::Unexpected(image.error());
    LightMap m;
    m.image = *image;
    m.lastFrame = frame_;
    auto view = createImageView(ctx_, m.image.image, format, cube ? VK_IMAGE_VIEW_TYPE_CUBE : VK_IMAGE_VIEW_TYPE_2D_ARRAY, 0,
                                plan.layers, 1, "penumbra.shadow.map.sampled");
    if (!view) {
        destroyImage(ctx_, m.image);
        return penumbra::Unexpected(view.error());
    }
    m.sampledView = *view;
    if (moments) {
        const ImageDesc md{kMomentFormat, momentSide, momentSide, plan.layers, 1, false,
                           VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT};
        auto mi = createImage(ctx_, md, "penumbra.shadow.moments");
        auto mv = mi ? createImageView(ctx_, mi->image, kMomentFormat, VK_IMAGE_VIEW_TYPE_2D_ARRAY, 0, plan.layers, 1,
                                       "penumbra.shadow.moments.sampled")
                     : Result<VkImageView>(penumbra::Unexpected(mi.error()));
        if (!mv) {
            if (mi) destroyImage(ctx_, *mi);
            destroyMap(m);
            return penumbra::Unexpected(mv.error());
        }
        m.moments = *mi;
        m.momentsView = *mv;
    }
    ++allocations_;
    return &maps_.emplace(id, m).first->second;
}

Result<const ShadowLightOutputs*> ShadowPass::plan(const ShadowView& view, const ShadowLightRequest& r) {
    PENUMBRA_CHECK(frameBegun_, "ShadowPass::plan: call beginFrame() first");
    PENUMBRA_CHECK(find(r.id) == nullptr, "ShadowPass::plan: light id " + std::to_string(r.id) + " planned twice this frame");
    const ShadowSettings& settings = r.settings;
    PENUMBRA_CHECK(!settings.enabled || pipes_.count(settings.format),
                   std::string("ShadowSettings::format ") + formatName(settings.format) + " is not a depth format this device can render");
    for (const std::span<const ShadowCaster> list : {r.casters, r.dynamicCasters})
        for (const ShadowCaster& c : list)
            PENUMBRA_CHECK(c.positions != VK_NULL_HANDLE && (!c.alphaTexture || (c.uvs && c.alphaSampler)),
                           "ShadowCaster: positions are required, and uvs and a sampler with an alpha texture");
    // Room for the light's caster transforms (an atlas light may draw its static casters twice:
    // into the static tile, and with the dynamic ones on a tile drawn whole).
    if (auto ok = reserveInstances(2 * (r.casters.size() + r.dynamicCasters.size())); !ok) return penumbra::Unexpected(ok.error());
    ShadowLightOutputs& out = outputs_.emplace_back();
    out.id = r.id;
    if (r.atlas && r.light.type != LightType::Directional) return planAtlas(view, r, out);
    out.plan = planCached(r.id, 0, r.light, r.scene, view, settings);
    const bool moments = wantsMoments(settings, r.light.type);
    PENUMBRA_CHECK(!moments || momentsSupported_, "ShadowFilter::Moments needs R32G32B32A32_SFLOAT colour attachments with linear "
                                                  "filtering, which this device lacks (ShadowPass::supportsMoments())");
    if (moments) {
        if (auto ok = ensureMomentPipelines(settings.momentBlurTexels, settings.momentDownsample); !ok) {
            outputs_.pop_back();
            return penumbra::Unexpected(ok.error());
        }
    }
    // The budget: halve the resolution until this light's map fits beside the ones planned first.
    // Bytes a map texel costs: its depth, and its share of a moment texel.
    const uint64_t momentDivisor = uint64_t(settings.momentDownsample) * settings.momentDownsample;
    const uint64_t texelBytes = bytesPerTexel(settings.format) + (moments ? bytesPerTexel(kMomentFormat) / momentDivisor : 0);
    auto bytesOf = [&](const ShadowPlan& p) { return uint64_t(p.resolution) * p.resolution * p.layers * texelBytes; };
    if (out.plan.rendered && plannedBytes_ + bytesOf(out.plan) > budget_) {
        ShadowSettings smaller = settings;
        const uint32_t wanted = out.plan.resolution;
        while (out.plan.rendered && plannedBytes_ + bytesOf(out.plan) > budget_ && smaller.resolution > 64) {
            smaller.resolution = std::max(64u, out.plan.resolution / 2);
            out.plan = planCached(r.id, 1, r.light, r.scene, view, smaller);
        }
        if (out.plan.rendered && plannedBytes_ + bytesOf(out.plan) > budget_) {
            out.plan = ShadowPlan{};
            out.plan.type = r.light.type;
            out.plan.reason = "over the shadow memory budget (" + std::to_string(budget_ >> 20) + " MiB)";
        } else if (out.plan.rendered) {
            out.plan.reason += "; " + std::to_string(out.plan.resolution) + "^2 instead of " + std::to_string(wanted) +
                               "^2 to fit the shadow memory budget (" + std::to_string(budget_ >> 20) + " MiB)";
        }
    }
    out.uniforms = makeShadowUniforms(out.plan, settings, r.light, view, /*hardwareBilinear=*/true);
    if (!out.plan.rendered) return &out;
    auto map = mapFor(r.id, out.plan, settings.format, moments ? settings.momentDownsample : 0);
    if (!map) {
        outputs_.pop_back();
        return penumbra::Unexpected(map.error());
    }
    const ImageDesc& held = (*map)->image.desc;  // spare cascades count too
    plannedBytes_ += uint64_t(held.width) * held.height * held.layers * texelBytes;
    const uint64_t contentKey = contentKeyOf(out.plan, settings, everyCasterVersion(r.castersVersion, r.dynamicCastersVersion, r.dynamicCasters.size()));
    LightMap& m = **map;
    out.cached = settings.cache && m.everRendered && m.contentKey == contentKey;
    // A changed map waits for its update interval (ShadowSettings::updateEveryFrames); meanwhile
    // the frame samples what was drawn, with the plan and light it was drawn with. Never a map
    // that was never drawn, nor one a newly seen cube face would read undrawn.
    if (!out.cached && settings.cache && m.everRendered && !r.refresh && m.drawnPlan.resolution == out.plan.resolution &&
        m.drawnPlan.layers == out.plan.layers && (out.plan.faceMask & ~m.drawnPlan.faceMask) == 0) {
        const uint32_t every = settings.updateEveryFrames;
        if (every == 0 || frame_ < m.drawnFrame + every) {
            out.cached = out.stale = true;
            out.plan = m.drawnPlan;
            out.uniforms = makeShadowUniforms(out.plan, settings, m.drawnLight, view, /*hardwareBilinear=*/true);
        }
    }
    if (!out.stale) m.contentKey = settings.cache ? contentKey : 0;
    if (!out.cached) {
        m.drawnPlan = out.plan;
        m.drawnLight = r.light;
        m.drawnFrame = frame_;
    }
    out.image = m.image.image;
    out.view = m.sampledView;
    out.momentsView = m.momentsView;
    Planned p;
    p.output = outputs_.size() - 1;
    p.settings = settings;
    p.render = !out.cached;
    p.wasRendered = m.everRendered;
    p.name = r.name;
    if (p.render) {
        p.casters.assign(r.casters.begin(), r.casters.end());
        p.casters.insert(p.casters.end(), r.dynamicCasters.begin(), r.dynamicCasters.end());
    }
    planned_.push_back(std::move(p));
    return &out;
}

bool ShadowPass::sameCopy(const ShadowCaster& a, const ShadowCaster& b) {
    return a.positions == b.positions && a.positionsOffset == b.positionsOffset && a.positionStride == b.positionStride &&
           a.indices == b.indices && a.indicesOffset == b.indicesOffset && a.indexType == b.indexType && a.count == b.count &&
           a.firstIndex == b.firstIndex && a.vertexOffset == b.vertexOffset && a.alphaTexture == b.alphaTexture &&
           a.alphaSampler == b.alphaSampler && a.uvs == b.uvs && a.uvsOffset == b.uvsOffset && a.uvStride == b.uvStride &&
           a.alphaCutoff == b.alphaCutoff && a.alpha == b.alpha;
}

Result<void> ShadowPass::reserveInstances(size_t count) {
    instancesNeeded_ += count;
    if (instanceRing_.buffer && instancesPerSlot_ >= instancesNeeded_) return {};
    // Grows by doubling; the outgrown buffer lives until no frame in flight can read it.
    const size_t perSlot = std::max<size_t>({instancesNeeded_, instancesPerSlot_ * 2, 64});
    auto buffer = createBuffer(ctx_, VkDeviceSize(perSlot) * framesInFlight_ * sizeof(glm::mat4), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                               MemoryUsage::Upload, "penumbra.shadow.instances");
    if (!buffer) return penumbra::Unexpected(buffer.error());
    if (instanceRing_.buffer) {
        // This frame's transforms written so far move along.
        const VkDeviceSize slot = VkDeviceSize(frame_ % framesInFlight_);
        std::memcpy(static_cast<char*>(buffer->mapped) + slot * perSlot * sizeof(glm::mat4),
                    static_cast<const char*>(instanceRing_.mapped) + slot * instancesPerSlot_ * sizeof(glm::mat4),
                    instanceCursor_ * sizeof(glm::mat4));
        retiredBuffers_.emplace_back(frame_, instanceRing_);
    }
    instanceRing_ = *buffer;
    instancesPerSlot_ = perSlot;
    return {};
}

ShadowPass::InstanceData ShadowPass::writeInstances(std::span<const ShadowCaster> casters) {
    PENUMBRA_CHECK(instanceCursor_ + casters.size() <= instancesPerSlot_, "ShadowPass: more caster instances than plan() reserved");
    const VkDeviceSize slotOffset = VkDeviceSize(frame_ % framesInFlight_) * instancesPerSlot_ * sizeof(glm::mat4);
    InstanceData d{instanceRing_.buffer, slotOffset, uint32_t(instanceCursor_)};
    auto* out = reinterpret_cast<glm::mat4*>(static_cast<char*>(instanceRing_.mapped) + slotOffset) + instanceCursor_;
    size_t head = 0;
    glm::dmat4 headInverse{1.0};
    for (size_t i = 0; i < casters.size(); ++i) {
        if (i == 0 || !sameCopy(casters[i - 1], casters[i])) {
            head = i;
            headInverse = glm::inverse(casters[i].worldFromObject);
        }
        // Relative to the run's first copy, in double: nearby copies keep their precision far
        // from the origin (the push constant carries lightClip * the first copy's transform).
        out[i] = i == head ? glm::mat4(1.0f) : glm::mat4(headInverse * casters[i].worldFromObject);
    }
    instanceCursor_ += casters.size();
    return d;
}

void ShadowPass::draw(VkCommandBuffer cmd, const glm::dmat4& lightClip, VkFormat format, bool depthClamp,
                      std::span<const ShadowCaster> casters, const InstanceData& instances) const {
    const VulkanFunctions& vk = ctx_.vk();
    const DepthPipelineSet& pipes = pipes_.at(format).set[depthClamp && ctx_.caps().depthClamp];
    vk.vkCmdSetCullMode(cmd, VK_CULL_MODE_NONE);  // both faces cast: open meshes and thin walls stay opaque
    vk.vkCmdSetFrontFace(cmd, VK_FRONT_FACE_COUNTER_CLOCKWISE);
    const VkDeviceSize instanceStride = sizeof(glm::mat4);
    bool instancesBound = false;
    for (int masked = 0; masked < 2; ++masked) {
        VkPipeline bound = VK_NULL_HANDLE;
        for (size_t i = 0; i < casters.size();) {
            const ShadowCaster& c = casters[i];
            size_t end = i + 1;
            // Without instance data (a virtual map's page draws its own subset), every caster alone.
            while (instances.buffer && end < casters.size() && sameCopy(casters[end - 1], casters[end])) ++end;
            const size_t first = i;
            i = end;
            if ((c.alphaTexture != VK_NULL_HANDLE) != bool(masked) || c.count == 0) continue;
            // A caster drawn alone reads no instance data (the light pass of merged or unique
            // casters costs what it did); a run reads each copy's transform.
            const bool run = end - first > 1;
            const VkPipeline pipe = run ? (masked ? pipes.maskedRun : pipes.opaqueRun) : (masked ? pipes.masked : pipes.opaque);
            if (pipe != bound) {
                vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
                bound = pipe;
            }
            if (run && !instancesBound) {
                vk.vkCmdBindVertexBuffers2(cmd, 2, 1, &instances.buffer, &instances.offset, nullptr, &instanceStride);
                instancesBound = true;
            }
            const VkBuffer buffers[2] = {c.positions, c.uvs};
            const VkDeviceSize offsets[2] = {c.positionsOffset, c.uvsOffset};
            const VkDeviceSize strides[2] = {c.positionStride, c.uvStride};
            vk.vkCmdBindVertexBuffers2(cmd, 0, masked ? 2 : 1, buffers, offsets, nullptr, strides);
            if (masked)
                pushImage(ctx_, cmd, layout_, PENUMBRA_BINDING_BASE_COLOR, {c.alphaSampler, c.alphaTexture, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
            const DepthPush push{glm::mat4(lightClip * c.worldFromObject), {c.alphaCutoff, c.alpha, 1.0f, 0.0f}};
            vk.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, &push);
            const uint32_t copies = uint32_t(end - first), firstInstance = instances.first + uint32_t(first);
            if (c.indices) {
                vk.vkCmdBindIndexBuffer(cmd, c.indices, c.indicesOffset, c.indexType);
                vk.vkCmdDrawIndexed(cmd, c.count, copies, c.firstIndex, c.vertexOffset, firstInstance);
            } else {
                vk.vkCmdDraw(cmd, c.count, copies, uint32_t(c.vertexOffset), firstInstance);
            }
            lightPassDrawCalls_.fetch_add(1, std::memory_order_relaxed);
        }
    }
}

// One depth-only pass per face or cascade, into the light's persistent map (imported).
void ShadowPass::addLightPasses(RenderGraph& graph, const Planned& p, ShadowLightOutputs& out, const ResourceState& initial) {
    const ShadowPlan& plan = out.plan;
    LightMap& m = maps_.at(out.id);
    ImportedImageDesc d;
    d.image = m.image.image;
    d.view = m.sampledView;
    d.format = p.settings.format;
    d.width = d.height = plan.resolution;
    d.layers = m.image.desc.layers;  // the map's, which may be more than the plan uses
    d.usage = m.image.desc.usage;
    d.initial = initial;
    d.final = kLeftState;
    ImageHandle map = graph.importImage(p.name + ".map", d);
    if (p.render) {
        auto casters = std::make_shared<std::vector<ShadowCaster>>(p.casters);
        const InstanceData instances = writeInstances(*casters);
        static const char* const faces[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
        for (uint32_t layer = 0; layer < plan.layers; ++layer) {
            if (!(plan.faceMask & (1u << layer))) continue;  // a culled cube face: never sampled
            std::string passName = p.name + "." + lightTypeName(plan.type);
            if (plan.type == LightType::Point) passName += std::string(".") + faces[layer];
            else if (plan.layers > 1) passName += ".c" + std::to_string(layer);
            struct ShadowData { ImageHandle map; };
            const auto& pass = graph.addPass<ShadowData>(
                passName,
                [&](PassBuilder& b, ShadowData& data) {
                    AttachmentOptions att;
                    att.clear.depthStencil = {1.0f, 0};
                    att.baseLayer = layer;
                    att.layerCount = 1;
                    data.map = b.writeDepth(map, att);
                },
                [this, settings = p.settings, casters, instances, lightClip = plan.clipFromWorld[layer],
                 clamp = plan.depthClamp](PassContext& ctx, const ShadowData&) {
                    const VulkanFunctions& vk = ctx.context().vk();
                    setFullViewport(vk, ctx.cmd(), ctx.renderArea());
                    vk.vkCmdSetDepthBias(ctx.cmd(), settings.biasConstant, 0.0f, settings.biasSlope);
                    draw(ctx.cmd(), lightClip, settings.format, clamp, *casters, instances);
                });
            map = pass.map;
        }
    }
    if (m.moments.image) {
        ImportedImageDesc md;
        md.image = m.moments.image;
        md.view = m.momentsView;
        md.format = kMomentFormat;
        md.width = md.height = m.moments.desc.width;
        md.layers = m.moments.desc.layers;
        md.usage = m.moments.desc.usage;
        // Written with the map, so in the map's state before its first drawing (UNDEFINED) and
        // kLeftState after; a host's statesIn speaks for the map only.
        md.initial = m.everRendered ? kLeftState : ResourceState{};
        md.final = kLeftState;
        out.moments = graph.importImage(p.name + ".moments", md);
        if (p.render) out.moments = addMomentPasses(graph, p, plan, map, out.moments);
    }
    if (p.render) m.everRendered = true;
    out.map = map;
}

ImageHandle ShadowPass::addMomentPasses(RenderGraph& graph, const Planned& p, const ShadowPlan& plan, ImageHandle map,
                                        ImageHandle moments) {
    const MomentPipelines& pipes = momentPipes_.at(momentKey(p.settings.momentBlurTexels, p.settings.momentDownsample));
    const uint32_t side = plan.resolution / p.settings.momentDownsample;
    // Perspective (spot) maps store a hyperbola of distance: the rows pass takes linear depth.
    const bool ortho = plan.type == LightType::Directional;
    const float nearPlane = ortho ? 0.0f : float(plan.nearPlane), farPlane = ortho ? 0.0f : float(plan.farPlane);
    for (uint32_t layer = 0; layer < plan.layers; ++layer) {
        const std::string suffix = ".c" + std::to_string(layer);
        struct RowData { ImageHandle map, rows; };
        const auto& rows = graph.addPass<RowData>(
            p.name + ".moments.rows" + suffix,
            [&](PassBuilder& b, RowData& d) {
                d.map = b.read(map, ImageRead::Sampled, kStageFragment);
                AttachmentOptions every;
                every.load = LoadOp::DontCare;  // every texel is written
                d.rows = b.writeColor(b.createImage(p.name + ".moments.rows" + suffix, {kMomentFormat, side, side}), every);
            },
            [this, pipe = pipes.rows, push = glm::vec4(0.0f, float(layer), nearPlane, farPlane)](PassContext& ctx, const RowData& d) {
                momentPass(ctx, pipe, {depthSampler_, ctx.view(d.map), VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL}, push);
            });
        struct ColumnData { ImageHandle rows, moments; };
        const auto& columns = graph.addPass<ColumnData>(
            p.name + ".moments.columns" + suffix,
            [&](PassBuilder& b, ColumnData& d) {
                d.rows = b.read(rows.rows, ImageRead::Sampled, kStageFragment);
                AttachmentOptions every;
                every.load = LoadOp::DontCare;
                every.baseLayer = layer;
                every.layerCount = 1;
                d.moments = b.writeColor(moments, every);
            },
            [this, pipe = pipes.columns](PassContext& ctx, const ColumnData& d) {
                momentPass(ctx, pipe, {depthSampler_, ctx.view(d.rows), VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL}, glm::vec4(0.0f));
            });
        moments = columns.moments;
    }
    return moments;
}

void ShadowPass::momentPass(PassContext& ctx, VkPipeline pipe, const VkDescriptorImageInfo& source, const glm::vec4& push) const {
    const VulkanFunctions& vk = ctx.context().vk();
    setFullViewport(vk, ctx.cmd(), ctx.renderArea());
    vk.vkCmdSetCullMode(ctx.cmd(), VK_CULL_MODE_NONE);
    vk.vkCmdSetFrontFace(ctx.cmd(), VK_FRONT_FACE_COUNTER_CLOCKWISE);
    vk.vkCmdBindPipeline(ctx.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
    pushImage(ctx_, ctx.cmd(), momentLayout_, 0, source);
    vk.vkCmdPushConstants(ctx.cmd(), momentLayout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, &push);
    vk.vkCmdDraw(ctx.cmd(), 3, 1, 0, 0);
}

void ShadowPass::discardFrame() {
    for (const Planned& p : planned_) {
        if (!p.render) continue;
        LightMap& m = maps_.at(outputs_[p.output].id);
        m.contentKey = 0;
        m.everRendered = p.wasRendered;
    }
    for (const AtlasPlanned& a : atlasPlanned_) {
        if (!a.render) continue;
        AtlasLight& e = atlasLights_[outputs_[a.output].id];
        e.contentKey = e.staticKey = 0;
    }
    atlasEverDrawn_ = atlasDrawnBeforeFrame_;
    staticAtlasEverDrawn_ = staticAtlasDrawnBeforeFrame_;
    for (VirtualPlanned& p : virtualPlanned_) {  // pages that were never drawn, marks never made
        VirtualLight& v = virtualLights_.at(p.id);
        std::vector<VirtualPage> pages;
        for (const VirtualPageDraw& d : p.draws) pages.push_back(d.page);
        v.map->drop(pages);
        p.draws.clear();
        if (p.marked) v.slotMarked[frame_ % framesInFlight_] = false;
        v.poolEverDrawn = p.poolWasDrawn;
    }
}

void ShadowPass::addPasses(RenderGraph& graph) {
    PENUMBRA_CHECK(frameBegun_, "ShadowPass::addPasses: call beginFrame() and plan() first");
    placeAtlasTiles();
    atlasHandle_ = {};
    // The atlas's tiles, then the pages of the virtual pools in it, then everything else.
    ImageHandle atlas;
    if (atlas_.image) atlas = addAtlasPass(graph, atlasEverDrawn_ ? kLeftState : ResourceState{});
    for (VirtualPlanned& p : virtualPlanned_)
        if (virtualLights_.at(p.id).block.size) atlas = addVirtualPagePass(graph, p, atlas);
    publishAtlas(atlas);
    for (const Planned& p : planned_) {
        ShadowLightOutputs& out = outputs_[p.output];
        const LightMap& m = maps_.at(out.id);
        const ResourceState undefined{VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE};
        addLightPasses(graph, p, out, m.everRendered ? kLeftState : undefined);
    }
    for (VirtualPlanned& p : virtualPlanned_)
        if (!virtualLights_.at(p.id).block.size) addVirtualPagePass(graph, p, {});
}

Result<void> ShadowPass::record(VkCommandBuffer cmd, std::span<const ShadowMapState> statesIn) {
    PENUMBRA_CHECK(frameBegun_, "ShadowPass::record: call beginFrame() and plan() first");
    PENUMBRA_CHECK(cmd != VK_NULL_HANDLE, "ShadowPass::record: no command buffer");
    if (!recordGraph_) {
        GraphOptions options;
        options.framesInFlight = framesInFlight_;
        recordGraph_ = std::make_unique<RenderGraph>(&ctx_, options);
    }
    RenderGraph& graph = *recordGraph_;
    graph.reset();
    placeAtlasTiles();
    ImageHandle atlas;
    if (atlas_.image) {
        ResourceState initial = atlasEverDrawn_ ? kLeftState : ResourceState{};
        for (const ShadowMapState& s : statesIn)
            if (s.id == kAtlasStateId) initial = s.state;
        atlas = addAtlasPass(graph, initial);
    }
    for (VirtualPlanned& p : virtualPlanned_)
        if (virtualLights_.at(p.id).block.size) atlas = addVirtualPagePass(graph, p, atlas);
    publishAtlas({});  // the handles belong to record()'s own graph
    for (const Planned& p : planned_) {
        ShadowLightOutputs& out = outputs_[p.output];
        const LightMap& m = maps_.at(out.id);
        ResourceState initial = m.everRendered ? kLeftState
                                               : ResourceState{VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE};
        for (const ShadowMapState& s : statesIn)
            if (s.id == out.id) initial = s.state;
        addLightPasses(graph, p, out, initial);
        out.map = out.moments = {};  // the handles belong to record()'s own graph
    }
    for (VirtualPlanned& p : virtualPlanned_) {
        if (!virtualLights_.at(p.id).block.size) addVirtualPagePass(graph, p, {});
        virtualOutputs_[p.output].poolMap = {};
    }
    if (auto ok = graph.compile(); !ok) return ok;
    return graph.execute(cmd);
}

}  // namespace penumbra
