#include <penumbra/context.h>

#include <algorithm>
#include <cstring>

namespace penumbra {

namespace {

// Vulkan 1.3: what is not core.
constexpr const char* kRequiredExtensions[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
// Vulkan 1.2: the same, plus the extensions whose 1.3 core versions Penumbra calls
// (vulkan_functions.h, PENUMBRA_VK_PROMOTED_DEVICE_FUNCTIONS) and VK_KHR_format_feature_flags2
// for VkFormatProperties3 (RenderGraph::compile's format checks).
constexpr const char* kRequiredExtensions12[] = {
    VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME,        VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME,
    VK_KHR_SYNCHRONIZATION_2_EXTENSION_NAME,      VK_EXT_EXTENDED_DYNAMIC_STATE_EXTENSION_NAME,
    VK_EXT_EXTENDED_DYNAMIC_STATE_2_EXTENSION_NAME, VK_KHR_FORMAT_FEATURE_FLAGS_2_EXTENSION_NAME};

bool atLeast(uint32_t version, uint32_t minor) {
    return VK_API_VERSION_MAJOR(version) > 1 || VK_API_VERSION_MINOR(version) >= minor;
}

std::string versionText(uint32_t v) {
    return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v));
}

// What the host says it enabled, read from its VkPhysicalDeviceFeatures2 chain.
struct EnabledFeatures {
    bool dynamicRendering = false;
    bool synchronization2 = false;
    bool extendedDynamicState = false;
    bool extendedDynamicState2 = false;
    bool depthClamp = false;
    bool depthBiasClamp = false;
    bool samplerAnisotropy = false;
    bool independentBlend = false;
    bool shaderClipDistance = false;
};

// `core13`: the device is used at Vulkan 1.3, where VkPhysicalDeviceVulkan13Features counts (a 1.2
// driver ignores that struct, so on 1.2 only the extensions' structs do).
EnabledFeatures readEnabledFeatures(const VkPhysicalDeviceFeatures2* chain, bool core13) {
    EnabledFeatures f;
    if (!chain) return f;
    f.depthClamp = chain->features.depthClamp;
    f.depthBiasClamp = chain->features.depthBiasClamp;
    f.samplerAnisotropy = chain->features.samplerAnisotropy;
    f.independentBlend = chain->features.independentBlend;
    f.shaderClipDistance = chain->features.shaderClipDistance;
    for (auto* next = static_cast<const VkBaseInStructure*>(chain->pNext); next; next = next->pNext) {
        if (next->sType == VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES && core13) {
            auto* v13 = reinterpret_cast<const VkPhysicalDeviceVulkan13Features*>(next);
            f.dynamicRendering |= v13->dynamicRendering == VK_TRUE;
            f.synchronization2 |= v13->synchronization2 == VK_TRUE;
        } else if (next->sType == VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES) {
            f.dynamicRendering |=
                reinterpret_cast<const VkPhysicalDeviceDynamicRenderingFeatures*>(next)->dynamicRendering;
        } else if (next->sType == VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES) {
            f.synchronization2 |=
                reinterpret_cast<const VkPhysicalDeviceSynchronization2Features*>(next)->synchronization2;
        } else if (next->sType == VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTENDED_DYNAMIC_STATE_FEATURES_EXT) {
            f.extendedDynamicState |= reinterpret_cast<const VkPhysicalDeviceExtendedDynamicStateFeaturesEXT*>(next)
                                          ->extendedDynamicState == VK_TRUE;
        } else if (next->sType == VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTENDED_DYNAMIC_STATE_2_FEATURES_EXT) {
            f.extendedDynamicState2 |= reinterpret_cast<const VkPhysicalDeviceExtendedDynamicState2FeaturesEXT*>(next)
                                           ->extendedDynamicState2 == VK_TRUE;
        }
    }
    return f;
}

// Adds to `need` what the host must have enabled for Penumbra at `version` (1.2 or 1.3): the
// features read from its chain and the extensions it passed. Below 1.2 only the version itself.
template <class Need>
void checkVersionRequirements(const ContextCreateInfo& info, uint32_t version, uint32_t deviceVersion,
                                    const EnabledFeatures& enabled, Need&& need) {
    if (!atLeast(version, 2)) {
        need(false, ("Vulkan 1.2 with VK_KHR_dynamic_rendering, VK_KHR_synchronization2, "
                     "VK_EXT_extended_dynamic_state, VK_EXT_extended_dynamic_state2 and "
                     "VK_KHR_format_feature_flags2, or Vulkan 1.3 (the device has " +
                     versionText(deviceVersion) + ", the instance asked for " + versionText(info.apiVersion) + ")"));
        return;
    }
    if (atLeast(version, 3)) {
        need(enabled.dynamicRendering, "feature dynamicRendering (enabled by the host)");
        need(enabled.synchronization2, "feature synchronization2 (enabled by the host)");
    } else {
        need(enabled.dynamicRendering,
             "feature dynamicRendering (VkPhysicalDeviceDynamicRenderingFeaturesKHR, enabled by the host)");
        need(enabled.synchronization2,
             "feature synchronization2 (VkPhysicalDeviceSynchronization2FeaturesKHR, enabled by the host)");
        need(enabled.extendedDynamicState,
             "feature extendedDynamicState (VkPhysicalDeviceExtendedDynamicStateFeaturesEXT, enabled by the host)");
        need(enabled.extendedDynamicState2,
             "feature extendedDynamicState2 (VkPhysicalDeviceExtendedDynamicState2FeaturesEXT, enabled by the host)");
    }
    for (const char* ext : requiredDeviceExtensions(version)) {
        bool found = false;
        for (const char* e : info.enabledDeviceExtensions) found |= std::strcmp(e, ext) == 0;
        need(found, ext);
    }
}

FormatCaps queryFormat(const VulkanFunctions& vk, VkPhysicalDevice gpu, VkFormat format) {
    VkFormatProperties props{};
    vk.vkGetPhysicalDeviceFormatProperties(gpu, format, &props);
    const VkFormatFeatureFlags f = props.optimalTilingFeatures;
    FormatCaps caps;
    caps.format = format;
    caps.attachment = (f & (VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT |
                            VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT)) != 0;
    caps.sampled = (f & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT) != 0;
    caps.linearFilter = (f & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) != 0;
    caps.transferSrc = (f & VK_FORMAT_FEATURE_TRANSFER_SRC_BIT) != 0;
    caps.storage = (f & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT) != 0;
    return caps;
}

}  // namespace

std::span<const char* const> requiredDeviceExtensions() { return kRequiredExtensions; }

std::span<const char* const> requiredDeviceExtensions(uint32_t apiVersion) {
    if (atLeast(apiVersion, 3)) return kRequiredExtensions;
    return kRequiredExtensions12;
}

uint32_t effectiveApiVersion(uint32_t instanceApiVersion, uint32_t deviceApiVersion) {
    auto majorMinor = [](uint32_t v) {
        return VK_MAKE_API_VERSION(0, VK_API_VERSION_MAJOR(v), VK_API_VERSION_MINOR(v), 0);
    };
    return std::min(majorMinor(instanceApiVersion), majorMinor(deviceApiVersion));
}

const FormatCaps* Capabilities::find(VkFormat format) const {
    for (const FormatCaps* caps : {&d32, &d16, &rgba8, &rgba16f})
        if (caps->format == format) return caps;
    return nullptr;
}

Result<std::unique_ptr<Context>> Context::create(const ContextCreateInfo& info) {
    if (!info.instance || !info.physicalDevice || !info.device || !info.getInstanceProcAddr)
        return makeError(Errc::InvalidArgument,
                         "ContextCreateInfo needs instance, physicalDevice, device and "
                         "getInstanceProcAddr");
    std::unique_ptr<Context> ctx(new Context());
    ctx->info_ = info;
    if (auto r = ctx->vk_.loadInstance(info.getInstanceProcAddr, info.instance); !r)
        return penumbra::Unexpected(r.error());
    const VulkanFunctions& vk = ctx->vk_;

    VkPhysicalDeviceProperties props{};
    vk.vkGetPhysicalDeviceProperties(info.physicalDevice, &props);
    vk.vkGetPhysicalDeviceMemoryProperties(info.physicalDevice, &ctx->memory_);
    Capabilities& caps = ctx->caps_;
    caps.deviceName = props.deviceName;
    caps.apiVersion = props.apiVersion;
    caps.effectiveApiVersion = effectiveApiVersion(info.apiVersion, props.apiVersion);
    caps.limits = props.limits;
    VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    props2.pNext = &subgroup;
    if (vk.vkGetPhysicalDeviceProperties2) vk.vkGetPhysicalDeviceProperties2(info.physicalDevice, &props2);  // absent: no subgroups
    caps.subgroupFragmentArithmetic = (subgroup.supportedStages & VK_SHADER_STAGE_FRAGMENT_BIT) &&
                                      (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT);

    uint32_t familyCount = 0;
    vk.vkGetPhysicalDeviceQueueFamilyProperties(info.physicalDevice, &familyCount, nullptr);
    std::vector<VkQueueFamilyProperties> families(familyCount);
    vk.vkGetPhysicalDeviceQueueFamilyProperties(info.physicalDevice, &familyCount, families.data());

    std::string missing;
    auto need = [&](bool ok, const std::string& what) {
        if (ok) return;
        if (!missing.empty()) missing += ", ";
        missing += what;
    };
    need(info.queueFamily < familyCount, "a valid queue family index");
    if (info.queueFamily < familyCount) {
        need((families[info.queueFamily].queueFlags & VK_QUEUE_GRAPHICS_BIT) != 0,
             "a graphics queue family");
        if (families[info.queueFamily].timestampValidBits > 0)
            caps.timestampPeriodNs = props.limits.timestampPeriod;
    }

    const EnabledFeatures enabled =
        readEnabledFeatures(info.enabledFeatures, atLeast(caps.effectiveApiVersion, 3));
    checkVersionRequirements(info, caps.effectiveApiVersion, props.apiVersion, enabled, need);
    caps.depthClamp = enabled.depthClamp;
    caps.depthBiasClamp = enabled.depthBiasClamp;
    caps.samplerAnisotropy = enabled.samplerAnisotropy;
    caps.independentBlend = enabled.independentBlend;
    caps.shaderClipDistance = enabled.shaderClipDistance;

    caps.d32 = queryFormat(vk, info.physicalDevice, VK_FORMAT_D32_SFLOAT);
    caps.d16 = queryFormat(vk, info.physicalDevice, VK_FORMAT_D16_UNORM);
    caps.rgba8 = queryFormat(vk, info.physicalDevice, VK_FORMAT_R8G8B8A8_UNORM);
    caps.rgba16f = queryFormat(vk, info.physicalDevice, VK_FORMAT_R16G16B16A16_SFLOAT);
    need(caps.d32.attachment || caps.d16.attachment, "a depth attachment format (D32_SFLOAT or D16_UNORM)");
    need(caps.d32.sampled || caps.d16.sampled, "a sampled depth format");
    need(caps.rgba8.attachment, "R8G8B8A8_UNORM colour attachments");

    // Everything is checked before the device table is loaded: a missing extension is named here
    // rather than as the first entry point it would have provided.
    if (!missing.empty())
        return makeError(Errc::MissingFeature, "device '" + caps.deviceName + "' (used at Vulkan " +
                                                   versionText(caps.effectiveApiVersion) +
                                                   ") lacks what Penumbra needs: " + missing);
    if (auto r = ctx->vk_.loadDevice(info.instance, info.device, caps.effectiveApiVersion); !r)
        return penumbra::Unexpected(r.error());
    caps.pushDescriptors = vk.vkCmdPushDescriptorSetKHR != nullptr;
    return ctx;
}

void Context::setName(VkObjectType type, uint64_t handle, const char* name) const {
    if (!info_.debugUtils || !vk_.vkSetDebugUtilsObjectNameEXT || handle == 0) return;
    VkDebugUtilsObjectNameInfoEXT nameInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    nameInfo.objectType = type;
    nameInfo.objectHandle = handle;
    nameInfo.pObjectName = name;
    vk_.vkSetDebugUtilsObjectNameEXT(info_.device, &nameInfo);
}

void Context::beginLabel(VkCommandBuffer cmd, const char* name) const {
    if (!info_.debugUtils || !vk_.vkCmdBeginDebugUtilsLabelEXT || !vk_.vkCmdEndDebugUtilsLabelEXT) return;
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = name;
    vk_.vkCmdBeginDebugUtilsLabelEXT(cmd, &label);
}

void Context::endLabel(VkCommandBuffer cmd) const {
    if (!info_.debugUtils || !vk_.vkCmdBeginDebugUtilsLabelEXT || !vk_.vkCmdEndDebugUtilsLabelEXT) return;
    vk_.vkCmdEndDebugUtilsLabelEXT(cmd);
}

Result<uint32_t> Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                                         VkMemoryPropertyFlags preferred) const {
    uint32_t fallback = ~0u;
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
        if (!(typeBits & (1u << i))) continue;
        const VkMemoryPropertyFlags flags = memory_.memoryTypes[i].propertyFlags;
        if ((flags & required) != required) continue;
        if ((flags & preferred) == preferred) return i;
        if (fallback == ~0u) fallback = i;
    }
    if (fallback != ~0u) return fallback;
    return makeError(Errc::MissingFeature, "no memory type with the required properties");
}

}  // namespace penumbra
