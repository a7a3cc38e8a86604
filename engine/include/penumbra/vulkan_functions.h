// penumbra/vulkan_functions.h: the Vulkan entry points Penumbra calls, loaded from the host's
// vkGetInstanceProcAddr. Penumbra never links against a loader symbol in library code, so a host
// that uses volk, its own loader or a layer-wrapped dispatch gets every call routed its way.
//
// Ownership: a plain table of function pointers; copy it freely.
// Threads: load once (any thread), then read from any thread.
// Failure: load() returns an Error naming the first required entry point that is null.
#pragma once

#include <penumbra/result.h>

namespace penumbra {

// X-macro lists: PENUMBRA_VK_INSTANCE_FUNCTIONS(X), PENUMBRA_VK_DEVICE_FUNCTIONS(X) and
// PENUMBRA_VK_PROMOTED_DEVICE_FUNCTIONS(X) (below).
#define PENUMBRA_VK_INSTANCE_FUNCTIONS(X)        \
    X(vkDestroyInstance)                         \
    X(vkEnumeratePhysicalDevices)                \
    X(vkGetPhysicalDeviceProperties)             \
    X(vkGetPhysicalDeviceProperties2)            \
    X(vkGetPhysicalDeviceFeatures2)              \
    X(vkGetPhysicalDeviceFormatProperties)       \
    X(vkGetPhysicalDeviceFormatProperties2)      \
    X(vkGetPhysicalDeviceMemoryProperties)       \
    X(vkGetPhysicalDeviceQueueFamilyProperties)  \
    X(vkEnumerateDeviceExtensionProperties)      \
    X(vkCreateDevice)                            \
    X(vkGetDeviceProcAddr)

#define PENUMBRA_VK_DEVICE_FUNCTIONS(X) \
    X(vkDestroyDevice)                  \
    X(vkGetDeviceQueue)                 \
    X(vkDeviceWaitIdle)                 \
    X(vkQueueWaitIdle)                  \
    X(vkCreateCommandPool)              \
    X(vkDestroyCommandPool)             \
    X(vkResetCommandPool)               \
    X(vkAllocateCommandBuffers)         \
    X(vkFreeCommandBuffers)             \
    X(vkBeginCommandBuffer)             \
    X(vkEndCommandBuffer)               \
    X(vkCreateFence)                    \
    X(vkDestroyFence)                   \
    X(vkWaitForFences)                  \
    X(vkResetFences)                    \
    X(vkCreateBuffer)                   \
    X(vkDestroyBuffer)                  \
    X(vkCreateImage)                    \
    X(vkDestroyImage)                   \
    X(vkCreateImageView)                \
    X(vkDestroyImageView)               \
    X(vkGetBufferMemoryRequirements)    \
    X(vkGetImageMemoryRequirements)     \
    X(vkAllocateMemory)                 \
    X(vkFreeMemory)                     \
    X(vkBindBufferMemory)               \
    X(vkBindImageMemory)                \
    X(vkMapMemory)                      \
    X(vkUnmapMemory)                    \
    X(vkFlushMappedMemoryRanges)        \
    X(vkInvalidateMappedMemoryRanges)   \
    X(vkCreateSampler)                  \
    X(vkDestroySampler)                 \
    X(vkCreateShaderModule)             \
    X(vkDestroyShaderModule)            \
    X(vkCreateDescriptorSetLayout)      \
    X(vkDestroyDescriptorSetLayout)     \
    X(vkCreatePipelineLayout)           \
    X(vkDestroyPipelineLayout)          \
    X(vkCreateGraphicsPipelines)        \
    X(vkCreateComputePipelines)         \
    X(vkDestroyPipeline)                \
    X(vkCreateQueryPool)                \
    X(vkDestroyQueryPool)               \
    X(vkGetQueryPoolResults)            \
    X(vkCmdResetQueryPool)              \
    X(vkCmdBindPipeline)                \
    X(vkCmdBindVertexBuffers)           \
    X(vkCmdBindIndexBuffer)             \
    X(vkCmdDraw)                        \
    X(vkCmdDrawIndexed)                 \
    X(vkCmdDispatch)                    \
    X(vkCmdSetViewport)                 \
    X(vkCmdSetScissor)                  \
    X(vkCmdClearAttachments)            \
    X(vkCmdSetDepthBias)                \
    X(vkCmdPushConstants)               \
    X(vkCmdCopyBuffer)                  \
    X(vkCmdCopyBufferToImage)           \
    X(vkCmdCopyImageToBuffer)           \
    X(vkCmdFillBuffer)                  \
    X(vkCmdClearColorImage)             \
    X(vkCmdCopyImage)

// Vulkan 1.3 core entry points Penumbra calls, each with the extension name it had before 1.3
// and that extension: PENUMBRA_VK_PROMOTED_DEVICE_FUNCTIONS(X) calls X(core, suffixed, extension).
// On Vulkan 1.3 the core name is loaded; on Vulkan 1.2 the suffixed one, into the same member
// (the signatures are identical: the KHR/EXT types are aliases of the core ones).
#define PENUMBRA_VK_PROMOTED_DEVICE_FUNCTIONS(X)                                                 \
    X(vkQueueSubmit2, vkQueueSubmit2KHR, VK_KHR_SYNCHRONIZATION_2_EXTENSION_NAME)                  \
    X(vkCmdPipelineBarrier2, vkCmdPipelineBarrier2KHR, VK_KHR_SYNCHRONIZATION_2_EXTENSION_NAME)    \
    X(vkCmdWriteTimestamp2, vkCmdWriteTimestamp2KHR, VK_KHR_SYNCHRONIZATION_2_EXTENSION_NAME)      \
    X(vkCmdBeginRendering, vkCmdBeginRenderingKHR, VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME)        \
    X(vkCmdEndRendering, vkCmdEndRenderingKHR, VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME)            \
    X(vkCmdBindVertexBuffers2, vkCmdBindVertexBuffers2EXT, VK_EXT_EXTENDED_DYNAMIC_STATE_EXTENSION_NAME) \
    X(vkCmdSetCullMode, vkCmdSetCullModeEXT, VK_EXT_EXTENDED_DYNAMIC_STATE_EXTENSION_NAME)         \
    X(vkCmdSetFrontFace, vkCmdSetFrontFaceEXT, VK_EXT_EXTENDED_DYNAMIC_STATE_EXTENSION_NAME)       \
    X(vkCmdSetDepthTestEnable, vkCmdSetDepthTestEnableEXT, VK_EXT_EXTENDED_DYNAMIC_STATE_EXTENSION_NAME) \
    X(vkCmdSetDepthWriteEnable, vkCmdSetDepthWriteEnableEXT, VK_EXT_EXTENDED_DYNAMIC_STATE_EXTENSION_NAME) \
    X(vkCmdSetDepthBiasEnable, vkCmdSetDepthBiasEnableEXT, VK_EXT_EXTENDED_DYNAMIC_STATE_2_EXTENSION_NAME)

// Optional entry points: null when the extension is not enabled.
#define PENUMBRA_VK_OPTIONAL_DEVICE_FUNCTIONS(X) \
    X(vkCmdPushDescriptorSetKHR)                 \
    X(vkSetDebugUtilsObjectNameEXT)              \
    X(vkCmdBeginDebugUtilsLabelEXT)              \
    X(vkCmdEndDebugUtilsLabelEXT)

struct VulkanFunctions {
    PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr = nullptr;
#define PENUMBRA_VK_MEMBER(name) PFN_##name name = nullptr;
    PENUMBRA_VK_INSTANCE_FUNCTIONS(PENUMBRA_VK_MEMBER)
    PENUMBRA_VK_DEVICE_FUNCTIONS(PENUMBRA_VK_MEMBER)
    PENUMBRA_VK_OPTIONAL_DEVICE_FUNCTIONS(PENUMBRA_VK_MEMBER)
#undef PENUMBRA_VK_MEMBER
#define PENUMBRA_VK_PROMOTED_MEMBER(core, suffixed, extension) PFN_##core core = nullptr;
    PENUMBRA_VK_PROMOTED_DEVICE_FUNCTIONS(PENUMBRA_VK_PROMOTED_MEMBER)
#undef PENUMBRA_VK_PROMOTED_MEMBER

    // Loads the instance-level table from `getInstanceProcAddr`. Errc::MissingFeature names
    // the first entry point the loader does not provide.
    Result<void> loadInstance(PFN_vkGetInstanceProcAddr getInstanceProcAddr, VkInstance instance);
    // Loads the device-level table (after loadInstance). Optional entry points may stay null.
    // `apiVersion` is the version Penumbra uses the device at (Capabilities::effectiveApiVersion):
    // from 1.3 the promoted entry points are loaded by their core names only, on 1.2 by their
    // KHR/EXT names only (the extensions must be enabled), never a mix. Errc::MissingFeature
    // names the first entry point the device does not give, and its extension on 1.2.
    Result<void> loadDevice(VkInstance instance, VkDevice device, uint32_t apiVersion = VK_API_VERSION_1_3);
};

// Converts a VkResult into an Error naming `what` ("vkCreateImage(shadow.depth)").
Unexpected<Error> vulkanError(VkResult result, const std::string& what);
const char* vkResultName(VkResult result);

}  // namespace penumbra
