#include <penumbra/vulkan_functions.h>

namespace penumbra {

const char* vkResultName(VkResult result) {
    switch (result) {
#define PENUMBRA_CASE(r) \
    case r: return #r;
        PENUMBRA_CASE(VK_SUCCESS)
        PENUMBRA_CASE(VK_NOT_READY)
        PENUMBRA_CASE(VK_TIMEOUT)
        PENUMBRA_CASE(VK_INCOMPLETE)
        PENUMBRA_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        PENUMBRA_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        PENUMBRA_CASE(VK_ERROR_INITIALIZATION_FAILED)
        PENUMBRA_CASE(VK_ERROR_DEVICE_LOST)
        PENUMBRA_CASE(VK_ERROR_MEMORY_MAP_FAILED)
        PENUMBRA_CASE(VK_ERROR_LAYER_NOT_PRESENT)
        PENUMBRA_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        PENUMBRA_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        PENUMBRA_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        PENUMBRA_CASE(VK_ERROR_TOO_MANY_OBJECTS)
        PENUMBRA_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        PENUMBRA_CASE(VK_ERROR_FRAGMENTED_POOL)
        PENUMBRA_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
        PENUMBRA_CASE(VK_ERROR_UNKNOWN)
#undef PENUMBRA_CASE
        default: return "VkResult(other)";
    }
}

Unexpected<Error> vulkanError(VkResult result, const std::string& what) {
    return makeError(Errc::VulkanCall, what + " failed", result);
}

Result<void> VulkanFunctions::loadInstance(PFN_vkGetInstanceProcAddr getInstanceProcAddr,
                                           VkInstance instance) {
    if (!getInstanceProcAddr) return makeError(Errc::InvalidArgument, "vkGetInstanceProcAddr is null");
    vkGetInstanceProcAddr = getInstanceProcAddr;
#define PENUMBRA_LOAD(name)                                                              \
    name = reinterpret_cast<PFN_##name>(getInstanceProcAddr(instance, #name));           \
    if (!name) return makeError(Errc::MissingFeature, "the Vulkan loader has no " #name);
    PENUMBRA_VK_INSTANCE_FUNCTIONS(PENUMBRA_LOAD)
#undef PENUMBRA_LOAD
    return {};
}

Result<void> VulkanFunctions::loadDevice(VkInstance instance, VkDevice device, uint32_t apiVersion) {
    if (!vkGetDeviceProcAddr) return makeError(Errc::InvalidArgument, "loadInstance() first");
#define PENUMBRA_LOAD(name)                                                              \
    name = reinterpret_cast<PFN_##name>(vkGetDeviceProcAddr(device, #name));             \
    if (!name) return makeError(Errc::MissingFeature, "the device has no " #name);
    PENUMBRA_VK_DEVICE_FUNCTIONS(PENUMBRA_LOAD)
#undef PENUMBRA_LOAD
    // The promoted entry points: core names from 1.3, the extensions' names before. A 1.2 instance
    // must not call a core 1.3 name (the validation layer reports it; Mesa does not even hand one
    // out), so the version decides alone: one naming per table, no fallback.
    const bool core13 = VK_API_VERSION_MAJOR(apiVersion) > 1 || VK_API_VERSION_MINOR(apiVersion) >= 3;
#define PENUMBRA_LOAD_PROMOTED(core, suffixed, extension)                                                    \
    core = reinterpret_cast<PFN_##core>(vkGetDeviceProcAddr(device, core13 ? #core : #suffixed));            \
    if (!core)                                                                                               \
        return makeError(Errc::MissingFeature, core13 ? "the device has no " #core                          \
                                                      : "the device has no " #suffixed " (is " extension " enabled?)");
    PENUMBRA_VK_PROMOTED_DEVICE_FUNCTIONS(PENUMBRA_LOAD_PROMOTED)
#undef PENUMBRA_LOAD_PROMOTED
#define PENUMBRA_LOAD_OPTIONAL(name) \
    name = reinterpret_cast<PFN_##name>(vkGetDeviceProcAddr(device, #name));
    PENUMBRA_VK_OPTIONAL_DEVICE_FUNCTIONS(PENUMBRA_LOAD_OPTIONAL)
#undef PENUMBRA_LOAD_OPTIONAL
    // Debug utils entry points belong to an instance extension; some loaders only hand them out
    // through vkGetInstanceProcAddr.
    if (!vkSetDebugUtilsObjectNameEXT)
        vkSetDebugUtilsObjectNameEXT = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
            vkGetInstanceProcAddr(instance, "vkSetDebugUtilsObjectNameEXT"));
    if (!vkCmdBeginDebugUtilsLabelEXT)
        vkCmdBeginDebugUtilsLabelEXT = reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(
            vkGetInstanceProcAddr(instance, "vkCmdBeginDebugUtilsLabelEXT"));
    if (!vkCmdEndDebugUtilsLabelEXT)
        vkCmdEndDebugUtilsLabelEXT = reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(
            vkGetInstanceProcAddr(instance, "vkCmdEndDebugUtilsLabelEXT"));
    return {};
}

}  // namespace penumbra
