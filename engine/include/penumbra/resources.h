// penumbra/resources.h: thin helpers for buffers and images (after niagara's resources.h).
// Plain structs of handles and short free functions that take the Context explicitly.
// One VkDeviceMemory per resource: simple and enough for module-owned objects; the render graph
// pools and aliases its transients itself.
//
// Ownership: the caller owns what create*() returns and frees it with the matching destroy*(),
// after the GPU has finished with it. destroy*() on an empty struct is a no-op.
// Threads: any thread, as long as the Context's device may be used from it.
// Failure: Errc::VulkanCall with the VkResult and the object's debug name, Errc::MissingFeature
// when no memory type fits, Errc::InvalidArgument for a zero size or unknown format.
#pragma once

#include <penumbra/context.h>

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace penumbra {

enum class MemoryUsage {
    GpuOnly,   // DEVICE_LOCAL
    Upload,    // HOST_VISIBLE | HOST_COHERENT, persistently mapped
    Readback,  // HOST_VISIBLE (| HOST_CACHED when available), persistently mapped
};

struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    void* mapped = nullptr;  // non-null for Upload and Readback
    bool coherent = true;
};

struct ImageDesc {
    VkFormat format = VK_FORMAT_UNDEFINED;
    uint32_t width = 0, height = 0;
    uint32_t layers = 1, mips = 1;
    bool cube = false;
    VkImageUsageFlags usage = 0;
};

// Usage bits that allow an image view; images with none of them (transfer only) get no view.
inline constexpr VkImageUsageFlags kViewUsage =
    VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
    VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT |
    VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT;

struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;  // 2D, 2D array or cube, all mips and layers; null if the
                                        // usage allows no view
    VkDeviceMemory memory = VK_NULL_HANDLE;
    ImageDesc desc{};
};

Result<Buffer> createBuffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                            MemoryUsage memory, const std::string& name);
void destroyBuffer(const Context& ctx, Buffer& buffer);

// Makes a host-visible writes visible to the device (no-op for coherent memory).
Result<void> flushBuffer(const Context& ctx, const Buffer& buffer);
// Makes device writes visible to the host before reading `mapped` (no-op for coherent memory).
Result<void> invalidateBuffer(const Context& ctx, const Buffer& buffer);

Result<Image> createImage(const Context& ctx, const ImageDesc& desc, const std::string& name);
// The VkImageCreateInfo createImage() uses (2D, optimal tiling, one sample, cube-compatible when
// desc.cube): for callers that bind memory themselves, like the render graph's aliasing.
VkImageCreateInfo imageCreateInfo(const ImageDesc& desc);
void destroyImage(const Context& ctx, Image& image);

// A view of `layerCount` layers from `baseLayer` (2D when one layer, else 2D array, or cube when
// asked). Caller destroys it with vkDestroyImageView.
Result<VkImageView> createImageView(const Context& ctx, VkImage image, VkFormat format,
                                    VkImageViewType type, uint32_t baseLayer,
                                    uint32_t layerCount, uint32_t mips, const std::string& name);

// A device-local buffer filled with `data`: records the copy from a staging buffer into `cmd`.
// `staging` receives the staging buffer; the caller destroys it once `cmd` has completed.
// The copy is followed by a barrier making it visible to `dstStages`/`dstAccess`.
Result<Buffer> createBufferWithData(const Context& ctx, VkCommandBuffer cmd,
                                    std::span<const std::byte> data, VkBufferUsageFlags usage,
                                    VkPipelineStageFlags2 dstStages, VkAccessFlags2 dstAccess,
                                    const std::string& name, Buffer& staging);

// A sampled image (layer 0, `desc.mips` levels) filled with `texels`: every mip level of
// desc.format, tightly packed from level 0 down. Records the copies into `cmd` and leaves the
// image in SHADER_READ_ONLY_OPTIMAL, visible to fragment shaders. `staging` as above.
Result<Image> createImageWithData(const Context& ctx, VkCommandBuffer cmd, const ImageDesc& desc,
                                  std::span<const std::byte> texels, const std::string& name,
                                  Buffer& staging);

// Records a copy of one layer of mip 0 into `dst` (a Readback buffer of at least
// width*height*bytesPerTexel bytes). The image must be in TRANSFER_SRC_OPTIMAL (the caller
// arranges that, e.g. through a graph pass that reads it as ImageRead::TransferSrc).
void recordImageReadback(const Context& ctx, VkCommandBuffer cmd, VkImage image, VkFormat format,
                         uint32_t width, uint32_t height, uint32_t layer, const Buffer& dst);

// Format facts.
bool isDepthFormat(VkFormat format);
bool hasStencil(VkFormat format);
VkImageAspectFlags aspectOf(VkFormat format);
uint32_t bytesPerTexel(VkFormat format);  // 0 for formats Penumbra does not know
const char* formatName(VkFormat format);

}  // namespace penumbra
