#include <penumbra/resources.h>

#include <algorithm>
#include <cstring>

namespace penumbra {

bool isDepthFormat(VkFormat format) {
    switch (format) {
        case VK_FORMAT_D16_UNORM:
        case VK_FORMAT_D32_SFLOAT:
        case VK_FORMAT_D24_UNORM_S8_UINT:
        case VK_FORMAT_D32_SFLOAT_S8_UINT:
        case VK_FORMAT_X8_D24_UNORM_PACK32: return true;
        default: return false;
    }
}

bool hasStencil(VkFormat format) {
    return format == VK_FORMAT_D24_UNORM_S8_UINT || format == VK_FORMAT_D32_SFLOAT_S8_UINT;
}

VkImageAspectFlags aspectOf(VkFormat format) {
    if (!isDepthFormat(format)) return VK_IMAGE_ASPECT_COLOR_BIT;
    return hasStencil(format) ? VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT
                              : VK_IMAGE_ASPECT_DEPTH_BIT;
}

uint32_t bytesPerTexel(VkFormat format) {
    switch (format) {
        case VK_FORMAT_R8_UNORM: return 1;
        case VK_FORMAT_D16_UNORM:
        case VK_FORMAT_R16_SFLOAT: return 2;
        case VK_FORMAT_D32_SFLOAT:
        case VK_FORMAT_R32_SFLOAT:
        case VK_FORMAT_R32_UINT:
        case VK_FORMAT_D24_UNORM_S8_UINT:
        case VK_FORMAT_X8_D24_UNORM_PACK32:
        case VK_FORMAT_R8G8B8A8_UNORM:
        case VK_FORMAT_R8G8B8A8_SRGB:
        case VK_FORMAT_B8G8R8A8_UNORM:
        case VK_FORMAT_B8G8R8A8_SRGB: return 4;
        case VK_FORMAT_D32_SFLOAT_S8_UINT: return 8;  // as allocated by most drivers
        case VK_FORMAT_R16G16B16A16_SFLOAT:
        case VK_FORMAT_R32G32_SFLOAT: return 8;
        case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
        default: return 0;
    }
}

const char* formatName(VkFormat format) {
    switch (format) {
        case VK_FORMAT_D16_UNORM: return "D16_UNORM";
        case VK_FORMAT_D32_SFLOAT: return "D32_SFLOAT";
        case VK_FORMAT_D24_UNORM_S8_UINT: return "D24_UNORM_S8_UINT";
        case VK_FORMAT_D32_SFLOAT_S8_UINT: return "D32_SFLOAT_S8_UINT";
        case VK_FORMAT_R8G8B8A8_UNORM: return "R8G8B8A8_UNORM";
        case VK_FORMAT_R8G8B8A8_SRGB: return "R8G8B8A8_SRGB";
        case VK_FORMAT_B8G8R8A8_UNORM: return "B8G8R8A8_UNORM";
        case VK_FORMAT_R16G16B16A16_SFLOAT: return "R16G16B16A16_SFLOAT";
        case VK_FORMAT_R32G32B32A32_SFLOAT: return "R32G32B32A32_SFLOAT";
        case VK_FORMAT_R32_SFLOAT: return "R32_SFLOAT";
        case VK_FORMAT_R32_UINT: return "R32_UINT";
        case VK_FORMAT_R8_UNORM: return "R8_UNORM";
        default: return "VkFormat(other)";
    }
}

namespace {

Result<VkDeviceMemory> allocate(const Context& ctx, const VkMemoryRequirements& req,
                                MemoryUsage usage, const std::string& name, bool& coherent) {
    VkMemoryPropertyFlags required = 0, preferred = 0;
    switch (usage) {
        case MemoryUsage::GpuOnly: preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
        case MemoryUsage::Upload:
            required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
            break;
        case MemoryUsage::Readback:
            required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
            preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
            break;
    }
    auto type = ctx.findMemoryType(req.memoryTypeBits, required, preferred);
    if (!type) return makeError(Errc::MissingFeature, name + ": " + type.error().message);
    coherent = (ctx.memoryProperties().memoryTypes[*type].propertyFlags &
                VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = *type;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkAllocateMemory(ctx.device(), &info, nullptr, &memory); r != VK_SUCCESS)
        return vulkanError(r, "vkAllocateMemory(" + name + ")");
    ctx.setName(memory, VK_OBJECT_TYPE_DEVICE_MEMORY, name);
    return memory;
}

}  // namespace

Result<Buffer> createBuffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                            MemoryUsage memoryUsage, const std::string& name) {
    if (size == 0) return makeError(Errc::InvalidArgument, "buffer '" + name + "' has size 0");
    const VulkanFunctions& vk = ctx.vk();
    Buffer b;
    b.size = size;
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    if (VkResult r = vk.vkCreateBuffer(ctx.device(), &info, nullptr, &b.buffer); r != VK_SUCCESS)
        return vulkanError(r, "vkCreateBuffer(" + name + ")");
    ctx.setName(b.buffer, VK_OBJECT_TYPE_BUFFER, name);
    VkMemoryRequirements req{};
    vk.vkGetBufferMemoryRequirements(ctx.device(), b.buffer, &req);
    auto memory = allocate(ctx, req, memoryUsage, name, b.coherent);
    if (!memory) {
        destroyBuffer(ctx, b);
        return penumbra::Unexpected(memory.error());
    }
    b.memory = *memory;
    if (VkResult r = vk.vkBindBufferMemory(ctx.device(), b.buffer, b.memory, 0); r != VK_SUCCESS) {
        destroyBuffer(ctx, b);
        return vulkanError(r, "vkBindBufferMemory(" + name + ")");
    }
    if (memoryUsage != MemoryUsage::GpuOnly) {
        if (VkResult r = vk.vkMapMemory(ctx.device(), b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped);
            r != VK_SUCCESS) {
            destroyBuffer(ctx, b);
            return vulkanError(r, "vkMapMemory(" + name + ")");
        }
    }
    return b;
}

void destroyBuffer(const Context& ctx, Buffer& buffer) {
    const VulkanFunctions& vk = ctx.vk();
    if (buffer.buffer) vk.vkDestroyBuffer(ctx.device(), buffer.buffer, nullptr);
    if (buffer.memory) vk.vkFreeMemory(ctx.device(), buffer.memory, nullptr);
    buffer = Buffer{};
}

Result<void> flushBuffer(const Context& ctx, const Buffer& buffer) {
    if (buffer.coherent || !buffer.memory) return {};
    VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
    range.memory = buffer.memory;
    range.size = VK_WHOLE_SIZE;
    if (VkResult r = ctx.vk().vkFlushMappedMemoryRanges(ctx.device(), 1, &range); r != VK_SUCCESS)
        return vulkanError(r, "vkFlushMappedMemoryRanges");
    return {};
}

Result<void> invalidateBuffer(const Context& ctx, const Buffer& buffer) {
    if (buffer.coherent || !buffer.memory) return {};
    VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
    range.memory = buffer.memory;
    range.size = VK_WHOLE_SIZE;
    if (VkResult r = ctx.vk().vkInvalidateMappedMemoryRanges(ctx.device(), 1, &range); r != VK_SUCCESS)
        return vulkanError(r, "vkInvalidateMappedMemoryRanges");
    return {};
}

Result<VkImageView> createImageView(const Context& ctx, VkImage image, VkFormat format,
                                    VkImageViewType type, uint32_t baseLayer,
                                    uint32_t layerCount, uint32_t mips, const std::string& name) {
    VkImageViewCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    info.image = image;
    info.viewType = type;
    info.format = format;
    // Views of combined depth-stencil images see the depth aspect: that is what Penumbra samples.
    info.subresourceRange = {isDepthFormat(format) ? VkImageAspectFlags(VK_IMAGE_ASPECT_DEPTH_BIT)
                                                   : VkImageAspectFlags(VK_IMAGE_ASPECT_COLOR_BIT),
                             0, mips, baseLayer, layerCount};
    VkImageView view = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreateImageView(ctx.device(), &info, nullptr, &view); r != VK_SUCCESS)
        return vulkanError(r, "vkCreateImageView(" + name + ")");
    ctx.setName(view, VK_OBJECT_TYPE_IMAGE_VIEW, name);
    return view;
}

VkImageCreateInfo imageCreateInfo(const ImageDesc& desc) {
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.flags = desc.cube ? VK_IMAGE_CREATE_CUBE_COMPATIBLE_BIT : 0;
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = desc.format;
    info.extent = {desc.width, desc.height, 1};
    info.mipLevels = desc.mips;
    info.arrayLayers = desc.layers;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = desc.usage;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    return info;
}

Result<Image> createImage(const Context& ctx, const ImageDesc& desc, const std::string& name) {
    if (desc.width == 0 || desc.height == 0 || desc.layers == 0 || desc.mips == 0)
        return makeError(Errc::InvalidArgument, "image '" + name + "' has a zero dimension");
    const uint32_t maxDim = ctx.caps().limits.maxImageDimension2D;
    if (desc.width > maxDim || desc.height > maxDim)
        return makeError(Errc::InvalidArgument, "image '" + name + "' is " + std::to_string(desc.width) +
                                                    "x" + std::to_string(desc.height) +
                                                    ", over the device limit " + std::to_string(maxDim));
    if (desc.cube && desc.layers % 6 != 0)
        return makeError(Errc::InvalidArgument, "cube image '" + name + "' needs a multiple of 6 layers");
    const VulkanFunctions& vk = ctx.vk();
    Image img;
    img.desc = desc;
    const VkImageCreateInfo info = imageCreateInfo(desc);
    if (VkResult r = vk.vkCreateImage(ctx.device(), &info, nullptr, &img.image); r != VK_SUCCESS)
        return vulkanError(r, "vkCreateImage(" + name + ")");
    ctx.setName(img.image, VK_OBJECT_TYPE_IMAGE, name);
    VkMemoryRequirements req{};
    vk.vkGetImageMemoryRequirements(ctx.device(), img.image, &req);
    bool coherent = false;
    auto memory = allocate(ctx, req, MemoryUsage::GpuOnly, name, coherent);
    if (!memory) {
        destroyImage(ctx, img);
        return penumbra::Unexpected(memory.error());
    }
    img.memory = *memory;
    if (VkResult r = vk.vkBindImageMemory(ctx.device(), img.image, img.memory, 0); r != VK_SUCCESS) {
        destroyImage(ctx, img);
        return vulkanError(r, "vkBindImageMemory(" + name + ")");
    }
    // Images used only for transfers cannot have views (VUID-VkImageViewCreateInfo-image-04441).
    if (!(desc.usage & kViewUsage)) return img;
    const VkImageViewType type = desc.cube ? (desc.layers > 6 ? VK_IMAGE_VIEW_TYPE_CUBE_ARRAY
                                                              : VK_IMAGE_VIEW_TYPE_CUBE)
                                 : desc.layers > 1 ? VK_IMAGE_VIEW_TYPE_2D_ARRAY
                                                   : VK_IMAGE_VIEW_TYPE_2D;
    auto view = createImageView(ctx, img.image, desc.format, type, 0, desc.layers, desc.mips, name);
    if (!view) {
        destroyImage(ctx, img);
        return penumbra::Unexpected(view.error());
    }
    img.view = *view;
    return img;
}

void destroyImage(const Context& ctx, Image& image) {
    const VulkanFunctions& vk = ctx.vk();
    if (image.view) vk.vkDestroyImageView(ctx.device(), image.view, nullptr);
    if (image.image) vk.vkDestroyImage(ctx.device(), image.image, nullptr);
    if (image.memory) vk.vkFreeMemory(ctx.device(), image.memory, nullptr);
    image = Image{};
}

Result<Buffer> createBufferWithData(const Context& ctx, VkCommandBuffer cmd,
                                    std::span<const std::byte> data, VkBufferUsageFlags usage,
                                    VkPipelineStageFlags2 dstStages, VkAccessFlags2 dstAccess,
                                    const std::string& name, Buffer& staging) {
    auto stage = createBuffer(ctx, data.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::Upload,
                              name + ".staging");
    if (!stage) return penumbra::Unexpected(stage.error());
    std::memcpy(stage->mapped, data.data(), data.size());
    auto buffer = createBuffer(ctx, data.size(), usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                               MemoryUsage::GpuOnly, name);
    if (!buffer) {
        destroyBuffer(ctx, *stage);
        return penumbra::Unexpected(buffer.error());
    }
    const VulkanFunctions& vk = ctx.vk();
    VkBufferCopy region{0, 0, data.size()};
    vk.vkCmdCopyBuffer(cmd, stage->buffer, buffer->buffer, 1, &region);
    VkBufferMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
    barrier.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    barrier.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    barrier.dstStageMask = dstStages;
    barrier.dstAccessMask = dstAccess;
    barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.buffer = buffer->buffer;
    barrier.size = VK_WHOLE_SIZE;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.bufferMemoryBarrierCount = 1;
    dep.pBufferMemoryBarriers = &barrier;
    vk.vkCmdPipelineBarrier2(cmd, &dep);
    staging = *stage;
    return *buffer;
}

Result<Image> createImageWithData(const Context& ctx, VkCommandBuffer cmd, const ImageDesc& desc,
                                  std::span<const std::byte> texels, const std::string& name, Buffer& staging) {
    const uint32_t bpt = bytesPerTexel(desc.format);
    if (bpt == 0 || desc.width == 0 || desc.height == 0 || desc.mips == 0)
        return makeError(Errc::InvalidArgument, "createImageWithData(" + name + "): empty size or unknown format");
    std::vector<VkBufferImageCopy> regions;
    VkDeviceSize offset = 0;
    for (uint32_t level = 0; level < desc.mips; ++level) {
        const uint32_t w = std::max(desc.width >> level, 1u), h = std::max(desc.height >> level, 1u);
        VkBufferImageCopy region{};
        region.bufferOffset = offset;
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, 0, 1};
        region.imageExtent = {w, h, 1};
        regions.push_back(region);
        offset += VkDeviceSize(w) * h * bpt;
    }
    if (offset != texels.size())
        return makeError(Errc::InvalidArgument, "createImageWithData(" + name + "): " + std::to_string(texels.size()) +
                                                    " bytes given, the mip chain needs " + std::to_string(offset));
    auto stage = createBuffer(ctx, texels.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::Upload, name + ".staging");
    if (!stage) return penumbra::Unexpected(stage.error());
    std::memcpy(stage->mapped, texels.data(), texels.size());
    ImageDesc d = desc;
    d.usage |= VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    auto image = createImage(ctx, d, name);
    if (!image) {
        destroyBuffer(ctx, *stage);
        return penumbra::Unexpected(image.error());
    }
    const VulkanFunctions& vk = ctx.vk();
    VkImageMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    barrier.srcStageMask = VK_PIPELINE_STAGE_2_NONE;
    barrier.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    barrier.dstAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    barrier.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    barrier.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image->image;
    barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, desc.mips, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &barrier;
    vk.vkCmdPipelineBarrier2(cmd, &dep);
    vk.vkCmdCopyBufferToImage(cmd, stage->buffer, image->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                              uint32_t(regions.size()), regions.data());
    barrier.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    barrier.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    barrier.dstStageMask = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    barrier.dstAccessMask = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
    barrier.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    barrier.newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    vk.vkCmdPipelineBarrier2(cmd, &dep);
    staging = *stage;
    return *image;
}

void recordImageReadback(const Context& ctx, VkCommandBuffer cmd, VkImage image, VkFormat format,
                         uint32_t width, uint32_t height, uint32_t layer, const Buffer& dst) {
    VkBufferImageCopy region{};
    region.imageSubresource = {isDepthFormat(format) ? VkImageAspectFlags(VK_IMAGE_ASPECT_DEPTH_BIT)
                                                     : VkImageAspectFlags(VK_IMAGE_ASPECT_COLOR_BIT),
                               0, layer, 1};
    region.imageExtent = {width, height, 1};
    ctx.vk().vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, dst.buffer, 1,
                                    &region);
    // Make the copy visible to the host once the caller's fence signals.
    VkBufferMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
    barrier.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    barrier.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    barrier.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
    barrier.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
    barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.buffer = dst.buffer;
    barrier.size = VK_WHOLE_SIZE;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.bufferMemoryBarrierCount = 1;
    dep.pBufferMemoryBarriers = &barrier;
    ctx.vk().vkCmdPipelineBarrier2(cmd, &dep);
}

}  // namespace penumbra
