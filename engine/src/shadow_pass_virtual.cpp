// ShadowPass's virtual shadow maps (penumbra/shadow_pass.h, "Virtual shadow maps"): the pool of
// physical pages, the marking pass over the host's depth buffer and its readback, the page
// draws, and the G-buffer shadow mask. The clipmap, the page table and the pool's bookkeeping are
// VirtualShadowMap's (virtual_shadow.cpp); this file gives them a GPU.
#include <penumbra/shadow_pass.h>

#include "pipelines.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

namespace penumbra {

using namespace detail;

namespace {

constexpr VkDeviceSize kAlign = 256;  // every offset the descriptors take (minUniform/StorageBufferOffsetAlignment <= 256)
VkDeviceSize aligned(VkDeviceSize v) { return (v + kAlign - 1) / kAlign * kAlign; }

struct MarkPush {
    glm::mat4 relFromClip;
    glm::vec4 params;  // width, height, clear depth, margin (texels)
    glm::vec4 reach;   // x a pixel's angle (radians)
};

// The compute passes' descriptors, pushed (VK_KHR_push_descriptor).
enum VirtualBinding : uint32_t { kSource = 0, kBlock = 1, kBuffer = 2, kPositions = 3, kNormals = 4, kMask = 5 };

VkWriteDescriptorSet write(uint32_t binding, VkDescriptorType type) {
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstBinding = binding;
    w.descriptorCount = 1;
    w.descriptorType = type;
    return w;
}

}  // namespace

Result<void> ShadowPass::ensureVirtualPipelines() {
    if (virtualMark_) return {};
    const VkShaderStageFlags cs = VK_SHADER_STAGE_COMPUTE_BIT;
    const VkDescriptorSetLayoutBinding bindings[] = {
        {kSource, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, cs, nullptr}, {kBlock, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, cs, nullptr},
        {kBuffer, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},         {kPositions, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, cs, nullptr},
        {kNormals, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, cs, nullptr}, {kMask, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, cs, nullptr}};
    Error err;
    if (!virtualSetLayout_) virtualSetLayout_ = take(createPushSetLayout(ctx_, bindings, "penumbra.virtual.set"), err);
    if (err.message.empty() && !virtualLayout_)
        virtualLayout_ = take(createLayout(ctx_, virtualSetLayout_, sizeof(MarkPush), cs, "penumbra.virtual.layout"), err);
    VkShaderModule mark = take(createModule(ctx_, CoreShader::VirtualMarkComp, "virtual_mark.comp"), err);
    VkShaderModule mask = take(createModule(ctx_, CoreShader::VirtualMaskComp, "virtual_mask.comp"), err);
    if (err.message.empty() && !virtualMask_) virtualMask_ = take(createComputePipeline(ctx_, virtualLayout_, mask, "penumbra.virtual.mask"), err);
    if (err.message.empty()) virtualMark_ = take(createComputePipeline(ctx_, virtualLayout_, mark, "penumbra.virtual.mark"), err);
    for (VkShaderModule m : {mark, mask})
        if (m) ctx_.vk().vkDestroyShaderModule(ctx_.device(), m, nullptr);
    if (!err.message.empty()) return penumbra::Unexpected(err);
    return {};
}

void ShadowPass::destroyVirtual(VirtualLight& v) {
    destroyImage(ctx_, v.pool);
    for (Buffer& b : v.marks) destroyBuffer(ctx_, b);
    destroyBuffer(ctx_, v.ring);
}

void ShadowPass::retireVirtual(std::map<uint64_t, VirtualLight>::iterator it) {
    // The block may take tiles from the next frame on: the graph orders their writes after this
    // frame's reads of the pool, as for any tile that moves.
    if (it->second.block.size && atlasLayout_) atlasLayout_->unreserve(it->first);
    retiredVirtual_.emplace_back(frame_, std::move(it->second));
    virtualLights_.erase(it);
}

Result<ShadowPass::VirtualLight*> ShadowPass::virtualLightFor(const VirtualShadowRequest& r, const VirtualShadowInfo& info) {
    const VkFormat format = r.poolInAtlas ? atlasInfo_.format : r.settings.format;
    if (auto it = virtualLights_.find(r.id); it != virtualLights_.end()) {
        if (it->second.info == info && it->second.format == format && (it->second.block.size != 0) == r.poolInAtlas) return &it->second;
        retireVirtual(it);
    }
    VirtualLight v;
    v.map = std::make_unique<VirtualShadowMap>(info);  // checks the info
    v.info = info;
    v.format = format;
    const uint32_t side = v.map->poolSide() * info.pageTexels;
    if (r.poolInAtlas) {
        const uint32_t block = nextPowerOfTwo(side);
        PENUMBRA_CHECK(block <= atlasInfo_.size / 2, "ShadowPass::planVirtual: a pool in the atlas needs a block of " + std::to_string(block) +
                                                         "^2, more than half the atlas's side (" + std::to_string(atlasInfo_.size) +
                                                         "); take fewer pages or a larger ShadowAtlasInfo::size");
        if (auto ok = ensureAtlas(); !ok) return penumbra::Unexpected(ok.error());
        v.block = atlasLayout_->reserve(r.id, block);
        PENUMBRA_CHECK(v.block.size != 0, "ShadowPass::planVirtual: the atlas has no free " + std::to_string(block) +
                                              "^2 block beside the other virtual pools in it");
        atlasPlaced_ = false;  // the tiles are placed around it
    } else {
        PENUMBRA_CHECK(side <= ctx_.caps().limits.maxImageDimension2D, "ShadowPass::planVirtual: the pool (" + std::to_string(side) +
                                                                     " texels a side) is larger than the device's largest image");
        ImageDesc d;
        d.format = format;
        d.width = d.height = side;
        d.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
        auto pool = createImage(ctx_, d, r.name + ".pool");
        if (!pool) return penumbra::Unexpected(pool.error());
        v.pool = *pool;
    }
    const size_t pages = size_t(info.levels) * info.pagesPerSide * info.pagesPerSide;
    v.marksBytes = aligned(VkDeviceSize((pages + 31) / 32 * 4));
    v.tableOffset = aligned(sizeof(VirtualShadowUniforms));
    v.ringSlot = aligned(v.tableOffset + VkDeviceSize(pages) * 4);
    auto fail = [&](const Error& e) {
        if (v.block.size) atlasLayout_->unreserve(r.id);  // the block goes back with the light
        destroyVirtual(v);
        return penumbra::Unexpected(e);
    };
    for (uint32_t s = 0; s < framesInFlight_; ++s) {
        auto marks = createBuffer(ctx_, v.marksBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUsage::Readback, r.name + ".marks");
        if (!marks) return fail(marks.error());
        std::memset(marks->mapped, 0, size_t(v.marksBytes));
        v.marks.push_back(*marks);
        if (auto ok = flushBuffer(ctx_, *marks); !ok) return fail(ok.error());
    }
    auto ring = createBuffer(ctx_, v.ringSlot * framesInFlight_, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                             MemoryUsage::Upload, r.name + ".table");
    if (!ring) return fail(ring.error());
    v.ring = *ring;
    v.slotOrigins.assign(framesInFlight_, {});
    v.slotMarked.assign(framesInFlight_, false);
    v.slotBias.assign(framesInFlight_, 0);
    return &virtualLights_.emplace(r.id, std::move(v)).first->second;
}

const VirtualShadowOutputs* ShadowPass::findVirtual(uint64_t id) const {
    for (const VirtualShadowOutputs& o : virtualOutputs_)
        if (o.id == id) return &o;
    return nullptr;
}

size_t ShadowPass::virtualBytes() const {
    size_t bytes = 0;
    for (const auto& [id, v] : virtualLights_)
        if (v.pool.image) bytes += size_t(v.pool.desc.width) * v.pool.desc.height * bytesPerTexel(v.format);
    return bytes;
}

Result<const VirtualShadowOutputs*> ShadowPass::planVirtual(const ShadowView& view, const VirtualShadowRequest& r) {
    PENUMBRA_CHECK(frameBegun_, "ShadowPass::planVirtual: call beginFrame() first");
    PENUMBRA_CHECK(r.light.type == LightType::Directional, "ShadowPass::planVirtual: virtual shadow maps are for directional lights");
    PENUMBRA_CHECK(r.poolInAtlas || pipes_.count(r.settings.format) != 0,
                   "ShadowPass::planVirtual: the pool's format is not a depth format this device renders");
    PENUMBRA_CHECK(findVirtual(r.id) == nullptr, "ShadowPass::planVirtual: the same id twice in a frame");
    PENUMBRA_CHECK(r.casterBounds.empty() || r.casterBounds.size() == r.casters.size(),
                   "ShadowPass::planVirtual: casterBounds must be empty or one per caster");
    PENUMBRA_CHECK(view.width > 0 && view.height > 0, "ShadowPass::planVirtual: empty view");
    if (auto ok = ensureVirtualPipelines(); !ok) return penumbra::Unexpected(ok.error());
    const double pixelAngle = 2.0 / (std::abs(view.clipFromView[1][1]) * double(view.height));
    const ViewFrustum frustum = viewFrustum(view);
    VirtualShadowInfo info = r.info;
    if (info.level0Extent == 0) {
        // Level 0's texel is a pixel's footprint at the near plane, rounded down to a power of two
        // so that a near plane that moves a little keeps the pool.
        const double nearDistance = std::max(frustum.nearDistance, 1e-6);
        const double extent = nearDistance * pixelAngle / info.texelsPerPixel * double(info.pagesPerSide) * double(info.pageTexels);
        info.level0Extent = std::exp2(std::floor(std::log2(extent)));
    }
    auto found = virtualLightFor(r, info);
    if (!found) return penumbra::Unexpected(found.error());
    VirtualLight& v = **found;
    VirtualShadowMap& map = *v.map;
    const uint32_t slot = uint32_t(frame_ % framesInFlight_);
    const uint32_t n = info.pagesPerSide;
    const size_t n2 = size_t(n) * n;
    VirtualShadowOutputs& out = virtualOutputs_.emplace_back();
    out.id = r.id;
    // The pages the frame that last used this slot marked: it has completed (beginFrame()).
    std::vector<VirtualPage> requested;
    if (v.slotMarked[slot]) {
        const Buffer& marks = v.marks[slot];
        if (auto ok = invalidateBuffer(ctx_, marks); !ok) return penumbra::Unexpected(ok.error());
        auto* bits = static_cast<uint32_t*>(marks.mapped);
        const std::vector<glm::ivec2>& origins = v.slotOrigins[slot];
        for (size_t w = 0; w < (size_t(info.levels) * n2 + 31) / 32; ++w) {
            for (uint32_t word = bits[w]; word != 0; word &= word - 1) {
                const size_t index = w * 32 + size_t(std::countr_zero(word));
                const uint32_t level = uint32_t(index / n2);
                if (level >= info.levels) continue;
                const size_t inLevel = index % n2;
                requested.push_back({level, origins[level].x + int32_t(inLevel % n), origins[level].y + int32_t(inLevel / n)});
            }
            bits[w] = 0;
        }
        if (auto ok = flushBuffer(ctx_, marks); !ok) return penumbra::Unexpected(ok.error());
        // Coarsest first: when more pages are asked for than the pool holds, the finest levels'
        // go unserved and their pixels read the coarser page over them.
        std::stable_sort(requested.begin(), requested.end(), [](const VirtualPage& a, const VirtualPage& b) { return a.level > b.level; });
        v.slotMarked[slot] = false;
        out.marksRead = 1;
    }
    map.setLight(r.light.direction, r.scene);
    std::vector<Bounds> moved(r.moved.begin(), r.moved.end());
    // A castersVersion change without bounds, or the cache off: every page is drawn again.
    if (v.lastFrame != 0 && ((r.castersVersion != v.castersVersion && moved.empty()) || !r.settings.cache)) moved.push_back(r.scene);
    v.castersVersion = r.castersVersion;
    v.lastFrame = frame_ + 1;

    VirtualPlanned& p = virtualPlanned_.emplace_back();
    p.output = virtualOutputs_.size() - 1;
    p.id = r.id;
    p.settings = r.settings;
    p.draws = map.update(requested, moved);
    out.stats = map.stats();
    // Page pressure: a frame that asked for more pages than the pool holds reads one level
    // coarser from the next frame on (up to four); one that would fit four times over reads one
    // finer again.
    // Only marks made at the present bias count (a change shows framesInFlight frames later).
    if (out.marksRead && v.slotBias[slot] == v.resolutionBias) {
        if (out.stats.unserved > 0) v.resolutionBias = std::min(v.resolutionBias + 1, 4u);
        else if (v.resolutionBias > 0 && uint64_t(out.stats.requested) * 8 <= info.physicalPages) --v.resolutionBias;
    }
    out.resolutionBias = v.resolutionBias;
    p.casters.assign(r.casters.begin(), r.casters.end());
    for (const Bounds& b : r.casterBounds) p.casterRects.push_back(map.lightRect(b));
    p.name = r.name;
    p.pixelAngle = pixelAngle;
    p.poolWasDrawn = v.poolEverDrawn;
    p.width = view.width;
    p.height = view.height;

    // This view's block and page table, in this frame's slot of the ring.
    const glm::dvec3 eye = frustum.position;  // the origin of camera-relative space, as for the maps
    const VkDeviceSize base = VkDeviceSize(slot) * v.ringSlot;
    char* ring = static_cast<char*>(v.ring.mapped) + base;
    VirtualShadowUniforms u =
        map.uniforms(eye, std::ldexp(pixelAngle, int(v.resolutionBias)), r.settings.normalOffsetTexels, r.settings.strength);
    u.pool = glm::uvec4(v.block.x, v.block.y, 0u, 0u);
    std::memcpy(ring, &u, sizeof u);
    map.pageTables(eye, std::span(reinterpret_cast<uint32_t*>(ring + v.tableOffset), size_t(info.levels) * n2));
    out.uniforms = {v.ring.buffer, base, sizeof(VirtualShadowUniforms)};
    out.table = {v.ring.buffer, base + v.tableOffset, VkDeviceSize(info.levels) * n2 * 4};
    p.relFromClip = glm::mat4(glm::inverse(view.clipFromView * view.viewFromWorld * glm::translate(glm::dmat4(1.0), eye)));
    for (uint32_t l = 0; l < info.levels; ++l) p.origins.push_back(map.windowOrigin(l, eye));
    out.pool = v.block.size ? atlas_.image : v.pool.image;
    out.poolView = v.block.size ? atlasPoolView_ : v.pool.view;
    out.poolBlock = v.block;
    return &out;
}

ImageHandle ShadowPass::addVirtualPagePass(RenderGraph& graph, VirtualPlanned& p, ImageHandle atlas) {
    VirtualLight& v = virtualLights_.at(p.id);
    VirtualShadowOutputs& out = virtualOutputs_[p.output];
    const bool inAtlas = v.block.size != 0;
    if (inAtlas) {
        // The atlas pass came first (addPasses()) and cleared a new atlas; only pages the page
        // table names are read, each cleared before it is drawn.
        out.poolMap = atlas;
    } else {
        ImportedImageDesc d;
        d.image = v.pool.image;
        d.view = v.pool.view;
        d.format = v.format;
        d.width = d.height = v.pool.desc.width;
        d.usage = v.pool.desc.usage;
        d.initial = v.poolEverDrawn ? kLeftState : ResourceState{};
        d.final = kLeftState;
        out.poolMap = graph.importImage(p.name + ".pool", d);
    }
    if (p.draws.empty() && (v.poolEverDrawn || inAtlas)) return atlas;  // a new pool of its own is cleared even with no page to draw
    struct PageData { ImageHandle pool; };
    auto planned = std::make_shared<VirtualPlanned>(p);
    const uint32_t side = v.map->poolSide(), texels = v.info.pageTexels;
    const glm::ivec2 corner(v.block.x, v.block.y);
    const auto& pass = graph.addPass<PageData>(
        p.name + ".pages",
        [&](PassBuilder& b, PageData& data) {
            AttachmentOptions o;
            o.load = v.poolEverDrawn || inAtlas ? LoadOp::Load : LoadOp::Clear;  // the pages kept (and the atlas's tiles) stay
            o.clear.depthStencil = {1.0f, 0};
            data.pool = b.writeDepth(out.poolMap, o);
        },
        [this, planned, side, texels, corner, format = v.format, map = v.map.get()](PassContext& ctx, const PageData&) {
            const VulkanFunctions& vk = ctx.context().vk();
            const VkCommandBuffer cmd = ctx.cmd();
            const ShadowSettings& s = planned->settings;
            vk.vkCmdSetDepthBias(cmd, s.biasConstant, 0.0f, s.biasSlope);
            std::vector<ShadowCaster> subset;
            for (const VirtualPageDraw& page : planned->draws) {
                const VkRect2D rect{{corner.x + int32_t((page.physical % side) * texels), corner.y + int32_t((page.physical / side) * texels)},
                                    {texels, texels}};
                const VkViewport viewport{float(rect.offset.x), float(rect.offset.y), float(texels), float(texels), 0.0f, 1.0f};
                vk.vkCmdSetViewport(cmd, 0, 1, &viewport);
                vk.vkCmdSetScissor(cmd, 0, 1, &rect);
                VkClearAttachment clear{VK_IMAGE_ASPECT_DEPTH_BIT, 0, {}};
                clear.clearValue.depthStencil = {1.0f, 0};
                const VkClearRect clearRect{rect, 0, 1};
                vk.vkCmdClearAttachments(cmd, 1, &clear, 1, &clearRect);
                std::span<const ShadowCaster> casters = planned->casters;
                if (!planned->casterRects.empty()) {  // only the casters whose shadow may fall here
                    const glm::dvec4 r = map->pageRect(page.page);
                    subset.clear();
                    for (size_t i = 0; i < planned->casters.size(); ++i) {
                        const glm::dvec4& c = planned->casterRects[i];
                        if (c.z >= r.x && c.x <= r.z && c.w >= r.y && c.y <= r.w) subset.push_back(planned->casters[i]);
                    }
                    casters = subset;
                }
                // Clamped: the depth range is the scene's bounds', grown only when they leave it.
                draw(cmd, page.clipFromWorld, format, true, casters, InstanceData{});
            }
        });
    out.poolMap = pass.pool;
    v.poolEverDrawn = true;
    return inAtlas ? pass.pool : atlas;
}

void ShadowPass::addVirtualMarking(RenderGraph& graph, uint64_t id, ImageHandle depth, bool reversedDepth) {
    auto it = std::find_if(virtualPlanned_.begin(), virtualPlanned_.end(), [&](const VirtualPlanned& p) { return p.id == id; });
    PENUMBRA_CHECK(it != virtualPlanned_.end(), "ShadowPass::addVirtualMarking: no virtual shadow map planned this frame for this id");
    PENUMBRA_CHECK(!it->marked, "ShadowPass::addVirtualMarking: once a frame");
    VirtualPlanned& p = *it;
    p.marked = true;
    VirtualLight& v = virtualLights_.at(id);
    const uint32_t slot = uint32_t(frame_ % framesInFlight_);
    v.slotOrigins[slot] = p.origins;
    v.slotBias[slot] = v.resolutionBias;
    v.slotMarked[slot] = true;
    ImportedBufferDesc b;
    b.buffer = v.marks[slot].buffer;
    b.size = v.marksBytes;
    b.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    b.final = {{}, VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT};  // read by planVirtual() once the frame completes
    const BufferHandle marks = graph.importBuffer(p.name + ".marks", b);
    const VirtualShadowOutputs& out = virtualOutputs_[p.output];
    const RenderGraph::ImageInfo info = graph.imageInfo(depth);
    PENUMBRA_CHECK(info.format == VK_FORMAT_D32_SFLOAT || info.format == VK_FORMAT_D16_UNORM,
                   "ShadowPass::addVirtualMarking: the depth buffer must be D32_SFLOAT or D16_UNORM (sampled as depth alone)");
    MarkPush push{p.relFromClip,
                  {float(info.width), float(info.height), reversedDepth ? 0.0f : 1.0f, 1.0f + p.settings.normalOffsetTexels},
                  {float(p.pixelAngle), 0.0f, 0.0f, 0.0f}};
    struct MarkData { ImageHandle depth; BufferHandle marks; };
    graph.addPass<MarkData>(
        p.name + ".mark",
        [&](PassBuilder& pb, MarkData& data) {
            data.depth = pb.read(depth, ImageRead::Sampled, kStageCompute);
            data.marks = pb.write(marks, BufferWrite::Storage, kStageCompute);
            pb.sideEffect();
        },
        [this, push, block = out.uniforms, marksBytes = v.marksBytes](PassContext& ctx, const MarkData& data) {
            const VulkanFunctions& vk = ctx.context().vk();
            const VkDescriptorImageInfo depthInfo{depthSampler_, ctx.view(data.depth), VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
            const VkDescriptorBufferInfo marksInfo{ctx.buffer(data.marks), 0, marksBytes};
            VkWriteDescriptorSet w[3] = {write(kSource, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER), write(kBlock, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER),
                                         write(kBuffer, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER)};
            w[0].pImageInfo = &depthInfo;
            w[1].pBufferInfo = &block;
            w[2].pBufferInfo = &marksInfo;
            vk.vkCmdBindPipeline(ctx.cmd(), VK_PIPELINE_BIND_POINT_COMPUTE, virtualMark_);
            vk.vkCmdPushDescriptorSetKHR(ctx.cmd(), VK_PIPELINE_BIND_POINT_COMPUTE, virtualLayout_, 0, 3, w);
            vk.vkCmdPushConstants(ctx.cmd(), virtualLayout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
            // 8 x 8 invocations a group, 4 x 4 pixels each (virtual_mark.comp).
            vk.vkCmdDispatch(ctx.cmd(), (uint32_t(push.params.x) + 31) / 32, (uint32_t(push.params.y) + 31) / 32, 1);
        });
}

ImageHandle ShadowPass::addVirtualMask(RenderGraph& graph, uint64_t id, ImageHandle positions, ImageHandle normals) {
    const VirtualShadowOutputs* out = findVirtual(id);
    PENUMBRA_CHECK(out != nullptr && out->poolMap.valid(), "ShadowPass::addVirtualMask: plan the id with planVirtual() and call addPasses() first");
    const RenderGraph::ImageInfo info = graph.imageInfo(positions);
    const RenderGraph::ImageInfo normalInfo = graph.imageInfo(normals);
    PENUMBRA_CHECK(info.width == normalInfo.width && info.height == normalInfo.height,
                   "ShadowPass::addVirtualMask: positions and normals must be one size");
    std::string name = "shadow.virtual";
    for (const VirtualPlanned& p : virtualPlanned_)
        if (p.id == id) name = p.name;
    struct MaskData { ImageHandle pool, positions, normals, mask; };
    const auto& pass = graph.addPass<MaskData>(
        name + ".mask",
        [&](PassBuilder& b, MaskData& data) {
            data.pool = b.read(out->poolMap, ImageRead::Sampled, kStageCompute);
            data.positions = b.read(positions, ImageRead::Sampled, kStageCompute);
            data.normals = b.read(normals, ImageRead::Sampled, kStageCompute);
            TransientImageDesc t;
            t.format = VK_FORMAT_R32_SFLOAT;
            t.width = info.width;
            t.height = info.height;
            t.extraUsage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT;  // a host may read it back
            data.mask = b.write(b.createImage(name + ".mask", t), ImageWrite::Storage, kStageCompute);
        },
        [this, block = out->uniforms, table = out->table, poolView = out->poolView, w = info.width, h = info.height](PassContext& ctx,
                                                                                                                  const MaskData& data) {
            const VulkanFunctions& vk = ctx.context().vk();
            const VkDescriptorImageInfo pool{depthSampler_, poolView, VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};  // 2D, also in the atlas
            const VkDescriptorImageInfo pos{depthSampler_, ctx.view(data.positions), VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
            const VkDescriptorImageInfo nrm{depthSampler_, ctx.view(data.normals), VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
            const VkDescriptorImageInfo mask{VK_NULL_HANDLE, ctx.view(data.mask), VK_IMAGE_LAYOUT_GENERAL};
            VkWriteDescriptorSet wr[6] = {write(kSource, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER),
                                          write(kBlock, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER),
                                          write(kBuffer, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER),
                                          write(kPositions, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER),
                                          write(kNormals, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER),
                                          write(kMask, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE)};
            wr[0].pImageInfo = &pool;
            wr[1].pBufferInfo = &block;
            wr[2].pBufferInfo = &table;
            wr[3].pImageInfo = &pos;
            wr[4].pImageInfo = &nrm;
            wr[5].pImageInfo = &mask;
            vk.vkCmdBindPipeline(ctx.cmd(), VK_PIPELINE_BIND_POINT_COMPUTE, virtualMask_);
            vk.vkCmdPushDescriptorSetKHR(ctx.cmd(), VK_PIPELINE_BIND_POINT_COMPUTE, virtualLayout_, 0, 6, wr);
            vk.vkCmdDispatch(ctx.cmd(), (w + 7) / 8, (h + 7) / 8, 1);
        });
    return pass.mask;
}

}  // namespace penumbra
