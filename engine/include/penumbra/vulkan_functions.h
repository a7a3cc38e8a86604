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

// X-macro lists: PENUMBRA_VK_INSTANCE_FUNCTIONS(X) and PENUMBRA_VK_DEVICE_FUNCTIONS(X).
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
    X(vkQueueSubmit2)                   \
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
    X(vkCmdWriteTimestamp2)             \
    X(vkCmdPipelineBarrier2)            \
    X(vkCmdBeginRendering)              \
    X(vkCmdEndRendering)                \
    X(vkCmdBindPipeline)                \
    X(vkCmdBindVertexBuffers)           \
    X(vkCmdBindVertexBuffers2)          \
    X(vkCmdBindIndexBuffer)             \
    X(vkCmdDraw)                        \
    X(vkCmdDrawIndexed)                 \
    X(vkCmdDispatch)                    \
    X(vkCmdSetViewport)                 \
    X(vkCmdSetScissor)                  \
    X(vkCmdSetDepthBias)                \
    X(vkCmdSetCullMode)                 \
    X(vkCmdSetFrontFace)                \
    X(vkCmdSetDepthTestEnable)          \
    X(vkCmdSetDepthWriteEnable)         \
    X(vkCmdSetDepthBiasEnable)          \
    X(vkCmdPushConstants)               \
    X(vkCmdCopyBuffer)                  \
    X(vkCmdCopyBufferToImage)           \
    X(vkCmdCopyImageToBuffer)           \
    X(vkCmdFillBuffer)                  \
    X(vkCmdClearColorImage)             \
    X(vkCmdCopyImage)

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

    // Loads the instance-level table from `getInstanceProcAddr`. Errc::MissingFeature names
    // the first entry point the loader does not provide.
    Result<void> loadInstance(PFN_vkGetInstanceProcAddr getInstanceProcAddr, VkInstance instance);
    // Loads the device-level table (after loadInstance). Optional entry points may stay null.
    Result<void> loadDevice(VkInstance instance, VkDevice device);
};

// Converts a VkResult into an Error naming `what` ("vkCreateImage(shadow.depth)").
Unexpected<Error> vulkanError(VkResult result, const std::string& what);
const char* vkResultName(VkResult result);

}  // namespace penumbra
