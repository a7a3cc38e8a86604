// Render graph physical resources and recording: transient creation and aliased binding, barrier
// batches as vkCmdPipelineBarrier2 calls, dynamic rendering around attachment passes, timestamps.
#include "graph_internal.h"

#include <algorithm>

namespace penumbra {

namespace {

VkImageViewType defaultViewType(const TransientImageDesc& d) {
    if (d.cube) return d.layers > 6 ? VK_IMAGE_VIEW_TYPE_CUBE_ARRAY : VK_IMAGE_VIEW_TYPE_CUBE;
    return d.layers > 1 || d.array ? VK_IMAGE_VIEW_TYPE_2D_ARRAY : VK_IMAGE_VIEW_TYPE_2D;
}

VkAttachmentLoadOp loadOp(LoadOp op) {
    switch (op) {
        case LoadOp::Load: return VK_ATTACHMENT_LOAD_OP_LOAD;
        case LoadOp::Clear: return VK_ATTACHMENT_LOAD_OP_CLEAR;
        case LoadOp::DontCare: return VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    }
    return VK_ATTACHMENT_LOAD_OP_LOAD;
}

}  // namespace

// Creates the VkImage/VkBuffer of every surviving transient (memory comes later, once aliasing is
// planned) and returns the driver's memory requirements for each.
Result<std::vector<MemoryRequirements>> RenderGraph::Impl::createPhysical(CompiledGraph& planned) {
    const VulkanFunctions& vk = ctx->vk();
    physical.retiredAtFrame = frame;
    if (physical.hash != 0) retired.push_back(std::move(physical));
    physical = PhysicalSet{};
    physical.images.assign(resources.size(), VK_NULL_HANDLE);
    physical.views.assign(resources.size(), VK_NULL_HANDLE);
    physical.buffers.assign(resources.size(), VK_NULL_HANDLE);
    physical.hash = 1;  // owns objects from here on
    std::vector<MemoryRequirements> reqs(resources.size());
    for (uint32_t r = 0; r < resources.size(); ++r) {
        const ResourceNode& node = resources[r];
        if (node.imported || planned.firstUse[r] == kInvalidIndex) continue;
        VkMemoryRequirements req{};
        if (node.image) {
            const TransientImageDesc& d = node.image_;
            const VkImageCreateInfo info =
                imageCreateInfo({d.format, d.width, d.height, d.layers, d.mips, d.cube, planned.imageUsage[r]});
            if (VkResult res = vk.vkCreateImage(ctx->device(), &info, nullptr, &physical.images[r]); res != VK_SUCCESS)
                return vulkanError(res, "vkCreateImage(" + node.name + ")");
            ctx->setName(physical.images[r], VK_OBJECT_TYPE_IMAGE, node.name);
            vk.vkGetImageMemoryRequirements(ctx->device(), physical.images[r], &req);
        } else {
            VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
            info.size = node.buffer_.size;
            info.usage = planned.bufferUsage[r];
            if (VkResult res = vk.vkCreateBuffer(ctx->device(), &info, nullptr, &physical.buffers[r]); res != VK_SUCCESS)
                return vulkanError(res, "vkCreateBuffer(" + node.name + ")");
            ctx->setName(physical.buffers[r], VK_OBJECT_TYPE_BUFFER, node.name);
            vk.vkGetBufferMemoryRequirements(ctx->device(), physical.buffers[r], &req);
        }
        reqs[r] = {req.size, req.alignment, req.memoryTypeBits};
    }
    return reqs;
}

// Allocates one VkDeviceMemory per planned block, binds each transient at its offset and makes
// the views passes ask for.
Result<void> RenderGraph::Impl::bindPhysical(const CompiledGraph& planned) {
    const VulkanFunctions& vk = ctx->vk();
    for (size_t b = 0; b < planned.blockSizes.size(); ++b) {
        VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        info.allocationSize = std::max<VkDeviceSize>(planned.blockSizes[b], 1);
        info.memoryTypeIndex = planned.blockTypes[b];
        VkDeviceMemory memory = VK_NULL_HANDLE;
        if (VkResult r = vk.vkAllocateMemory(ctx->device(), &info, nullptr, &memory); r != VK_SUCCESS)
            return vulkanError(r, "vkAllocateMemory(render graph transients, " +
                                      std::to_string(info.allocationSize) + " bytes)");
        ctx->setName(memory, VK_OBJECT_TYPE_DEVICE_MEMORY, "penumbra.graph.block" + std::to_string(b));
        physical.blocks.push_back(memory);
    }
    for (const MemoryPlacement& p : planned.placements) {
        const ResourceNode& node = resources[p.resource];
        VkResult r = node.image
            ? vk.vkBindImageMemory(ctx->device(), physical.images[p.resource], physical.blocks[p.block], p.offset)
            : vk.vkBindBufferMemory(ctx->device(), physical.buffers[p.resource], physical.blocks[p.block], p.offset);
        if (r != VK_SUCCESS) return vulkanError(r, "binding memory of " + node.name);
        if (!node.image || !(planned.imageUsage[p.resource] & kViewUsage)) continue;
        const TransientImageDesc& d = node.image_;
        auto view = createImageView(*ctx, physical.images[p.resource], d.format, defaultViewType(d), 0,
                                    d.layers, d.mips, node.name);
        if (!view) return penumbra::Unexpected(view.error());
        physical.views[p.resource] = *view;
    }
    // Views of attachment layer ranges that differ from the default view.
    for (uint32_t pass : planned.order) {
        for (const UseRecord& u : passes[pass].uses) {
            if (!u.attachment) continue;
            const ResourceNode& node = resources[u.resource];
            if (u.att.baseLayer == 0 && u.att.layerCount == node.layers() &&
                !(node.imported ? false : node.image_.cube))
                continue;
            auto key = std::make_tuple(u.resource, u.att.baseLayer, u.att.layerCount);
            if (physical.layerViews.count(key)) continue;
            const VkImage image = node.imported ? node.importedImage.image : physical.images[u.resource];
            auto view = createImageView(*ctx, image, node.format(),
                                        u.att.layerCount > 1 ? VK_IMAGE_VIEW_TYPE_2D_ARRAY : VK_IMAGE_VIEW_TYPE_2D,
                                        u.att.baseLayer, u.att.layerCount, 1,
                                        node.name + ".layer" + std::to_string(u.att.baseLayer));
            if (!view) return penumbra::Unexpected(view.error());
            physical.layerViews[key] = *view;
        }
    }
    return {};
}

void RenderGraph::Impl::destroyPhysical(PhysicalSet& set) {
    const VulkanFunctions& vk = ctx->vk();
    for (auto& [key, view] : set.layerViews) vk.vkDestroyImageView(ctx->device(), view, nullptr);
    for (VkImageView v : set.views) if (v) vk.vkDestroyImageView(ctx->device(), v, nullptr);
    for (VkImage i : set.images) if (i) vk.vkDestroyImage(ctx->device(), i, nullptr);
    for (VkBuffer b : set.buffers) if (b) vk.vkDestroyBuffer(ctx->device(), b, nullptr);
    for (VkDeviceMemory m : set.blocks) vk.vkFreeMemory(ctx->device(), m, nullptr);
    set = PhysicalSet{};
}

void RenderGraph::Impl::collectRetired(bool all) {
    auto done = [&](PhysicalSet& s) { return all || frame > s.retiredAtFrame + options.framesInFlight; };
    for (PhysicalSet& s : retired)
        if (done(s)) destroyPhysical(s);
    std::erase_if(retired, [](const PhysicalSet& s) { return s.hash == 0; });
}

VkImage RenderGraph::Impl::imageOf(uint32_t r) const {
    return resources[r].imported ? resources[r].importedImage.image : physical.images[r];
}
VkImageView RenderGraph::Impl::viewOf(uint32_t r) const {
    return resources[r].imported ? resources[r].importedImage.view : physical.views[r];
}
VkBuffer RenderGraph::Impl::bufferOf(uint32_t r) const {
    return resources[r].imported ? resources[r].importedBuffer.buffer : physical.buffers[r];
}
VkImageView RenderGraph::Impl::attachmentView(uint32_t r, const AttachmentOptions& att) const {
    auto it = physical.layerViews.find(std::make_tuple(r, att.baseLayer, att.layerCount));
    return it != physical.layerViews.end() ? it->second : viewOf(r);
}

namespace {

void recordBatch(const RenderGraph::Impl& g, VkCommandBuffer cmd, const BarrierBatch& batch) {
    std::vector<VkMemoryBarrier2> memory;
    std::vector<VkImageMemoryBarrier2> images;
    std::vector<VkBufferMemoryBarrier2> buffers;
    for (const MemoryBarrier& m : batch.memory)
        memory.push_back({VK_STRUCTURE_TYPE_MEMORY_BARRIER_2, nullptr, m.srcStages, m.srcAccess, m.dstStages, m.dstAccess});
    for (const ImageBarrier& b : batch.images) {
        const ResourceNode& node = g.resources[b.resource];
        VkImageMemoryBarrier2 v{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
        v.srcStageMask = b.srcStages;
        v.srcAccessMask = b.srcAccess;
        v.dstStageMask = b.dstStages;
        v.dstAccessMask = b.dstAccess;
        v.oldLayout = b.oldLayout;
        v.newLayout = b.newLayout;
        v.srcQueueFamilyIndex = v.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        v.image = g.imageOf(b.resource);
        v.subresourceRange = {aspectOf(node.format()), 0, VK_REMAINING_MIP_LEVELS, 0, VK_REMAINING_ARRAY_LAYERS};
        images.push_back(v);
    }
    for (const BufferBarrier& b : batch.buffers) {
        VkBufferMemoryBarrier2 v{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
        v.srcStageMask = b.srcStages;
        v.srcAccessMask = b.srcAccess;
        v.dstStageMask = b.dstStages;
        v.dstAccessMask = b.dstAccess;
        v.srcQueueFamilyIndex = v.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        v.buffer = g.bufferOf(b.resource);
        v.size = VK_WHOLE_SIZE;
        buffers.push_back(v);
    }
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = static_cast<uint32_t>(memory.size());
    dep.pMemoryBarriers = memory.data();
    dep.imageMemoryBarrierCount = static_cast<uint32_t>(images.size());
    dep.pImageMemoryBarriers = images.data();
    dep.bufferMemoryBarrierCount = static_cast<uint32_t>(buffers.size());
    dep.pBufferMemoryBarriers = buffers.data();
    g.ctx->vk().vkCmdPipelineBarrier2(cmd, &dep);
}

}  // namespace

Result<void> RenderGraph::execute(VkCommandBuffer cmd) {
    Impl& g = *impl_;
    PENUMBRA_CHECK(g.ctx != nullptr, "RenderGraph::execute needs a graph made with a Context");
    PENUMBRA_CHECK(cmd != VK_NULL_HANDLE, "RenderGraph::execute: null command buffer");
    if (!g.compiled.valid || g.compiledEpoch != g.epoch)
        return makeError(Errc::InvalidArgument, "RenderGraph::execute: compile() this frame's graph first");
    ++g.frame;
    g.collectRetired(false);
    const VulkanFunctions& vk = g.ctx->vk();
    const CompiledGraph& c = g.compiled;

    GpuTimer* timer = nullptr;
    if (g.options.timing && g.ctx->caps().timestampPeriodNs > 0) {
        if (g.timers.empty()) {
            for (uint32_t i = 0; i < g.options.framesInFlight; ++i) {
                auto t = GpuTimer::create(*g.ctx, g.options.maxTimedPasses);
                if (!t) return penumbra::Unexpected(t.error());
                g.timers.push_back(std::move(*t));
            }
        }
        g.lastTimer = static_cast<uint32_t>(g.frame % g.timers.size());
        timer = g.timers[g.lastTimer].get();
        timer->reset(cmd);
    }

    for (uint32_t pos = 0; pos < c.order.size(); ++pos) {
        if (c.batchBefore[pos] >= 0) recordBatch(g, cmd, c.batches[c.batchBefore[pos]]);
        const uint32_t p = c.order[pos];
        const PassNode& pass = g.passes[p];
        uint32_t region = 0;
        g.ctx->beginLabel(cmd, pass.name.c_str());
        if (timer) region = timer->begin(cmd, pass.name);

        std::vector<VkRenderingAttachmentInfo> colors;
        VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
        bool hasDepth = false;
        VkExtent2D area{~0u, ~0u};
        uint32_t layers = 1;
        for (const UseRecord& u : pass.uses) {
            if (!u.attachment) continue;
            const ResourceNode& node = g.resources[u.resource];
            VkRenderingAttachmentInfo a{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
            a.imageView = g.attachmentView(u.resource, u.att);
            // A null view would silently render to no attachment at all.
            PENUMBRA_CHECK(a.imageView != VK_NULL_HANDLE, "RenderGraph: '" + node.name + "' is an attachment of pass '" + pass.name +
                                                              "' but has no image view (import it with one)");
            a.imageLayout = useState(u, node.format()).layout;
            a.loadOp = loadOp(u.att.load);
            a.storeOp = !u.write ? VK_ATTACHMENT_STORE_OP_NONE
                                 : u.att.store ? VK_ATTACHMENT_STORE_OP_STORE : VK_ATTACHMENT_STORE_OP_DONT_CARE;
            a.clearValue = u.att.clear;
            area.width = std::min(area.width, node.width());
            area.height = std::min(area.height, node.height());
            layers = u.att.layerCount;
            if (u.kind == uint8_t(ImageWrite::ColorAttachment) && u.write) colors.push_back(a);
            else {
                depth = a;
                hasDepth = true;
            }
        }
        const bool rendering = hasDepth || !colors.empty();
        if (rendering) {
            VkRenderingInfo info{VK_STRUCTURE_TYPE_RENDERING_INFO};
            info.renderArea = {{0, 0}, area};
            info.layerCount = layers;
            info.colorAttachmentCount = static_cast<uint32_t>(colors.size());
            info.pColorAttachments = colors.data();
            info.pDepthAttachment = hasDepth ? &depth : nullptr;
            vk.vkCmdBeginRendering(cmd, &info);
        }
        PassContext ctx(*this, p, cmd, rendering ? area : VkExtent2D{0, 0});
        if (pass.execute) pass.execute(ctx);
        if (rendering) vk.vkCmdEndRendering(cmd);
        if (timer) timer->end(cmd, region);
        g.ctx->endLabel(cmd);
    }
    if (c.finalBatch >= 0) recordBatch(g, cmd, c.batches[c.finalBatch]);
    return {};
}

std::vector<PassTiming> RenderGraph::readTimings() {
    std::vector<PassTiming> out;
    if (impl_->timers.empty()) return out;
    auto results = impl_->timers[impl_->lastTimer]->results();
    if (!results) return out;
    for (auto& r : *results) out.push_back({std::move(r.name), r.ms});
    return out;
}

// ---- PassContext ---------------------------------------------------------------------------------

namespace {
void checkDeclared(const RenderGraph::Impl& g, uint32_t pass, uint32_t resource, uint32_t epoch) {
    PENUMBRA_CHECK(epoch == g.epoch && resource < g.resources.size(),
                   "pass '" + g.passes[pass].name + "' used a handle from another frame");
    const auto& uses = g.passes[pass].uses;
    const bool declared = std::any_of(uses.begin(), uses.end(), [&](const UseRecord& u) { return u.resource == resource; });
    PENUMBRA_CHECK(declared, "pass '" + g.passes[pass].name + "' used '" + g.resources[resource].name +
                                 "', which its setup did not declare");
}
}  // namespace

const Context& PassContext::context() const { return *graph_.impl_->ctx; }
VkImage PassContext::image(ImageHandle h) const {
    checkDeclared(*graph_.impl_, pass_, h.index, h.epoch);
    return graph_.impl_->imageOf(h.index);
}
VkImageView PassContext::view(ImageHandle h) const {
    checkDeclared(*graph_.impl_, pass_, h.index, h.epoch);
    return graph_.impl_->viewOf(h.index);
}
VkBuffer PassContext::buffer(BufferHandle h) const {
    checkDeclared(*graph_.impl_, pass_, h.index, h.epoch);
    return graph_.impl_->bufferOf(h.index);
}
VkExtent2D PassContext::extent(ImageHandle h) const {
    checkDeclared(*graph_.impl_, pass_, h.index, h.epoch);
    const ResourceNode& n = graph_.impl_->resources[h.index];
    return {n.width(), n.height()};
}
VkFormat PassContext::format(ImageHandle h) const {
    checkDeclared(*graph_.impl_, pass_, h.index, h.epoch);
    return graph_.impl_->resources[h.index].format();
}

}  // namespace penumbra
