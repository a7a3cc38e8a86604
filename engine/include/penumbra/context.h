// penumbra/context.h: the Vulkan device Penumbra works on, borrowed from the host.
//
// The host owns Vulkan. It creates the instance, picks the physical device, creates the device
// and queue, and hands them in here with its vkGetInstanceProcAddr and the features it enabled.
// Penumbra never creates, picks or destroys them, never submits work on its own, and records only
// into command buffers the host passes (the render graph's execute()).
//
// Ownership: Context holds borrowed handles. The host keeps instance, device and queue alive
// until every Penumbra object made from this Context has been destroyed.
// Threads: create() on any thread. After that a Context is read-only: any thread may read it.
// Objects made from it (graphs, renderers) are externally synchronized: one thread at a time.
// Failure: create() returns Errc::MissingFeature naming every missing feature, extension or
// format capability at once, or Errc::InvalidArgument for a null handle.
//
// Vulkan versions: Penumbra uses the device at the lower of the version the host's instance asked
// for (ContextCreateInfo::apiVersion) and the version the device reports: 1.3, or 1.2 with the
// extensions that 1.3 made core (requiredDeviceExtensions(uint32_t), below). A device or instance
// below 1.2 is refused. Capabilities::effectiveApiVersion says which version was used.
#pragma once

#include <penumbra/result.h>
#include <penumbra/vulkan_functions.h>

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace penumbra {

// What the host hands in. Every handle is required; enabledFeatures is the VkPhysicalDevice-
// Features2 chain the host passed to vkCreateDevice (with its Vulkan11/12/13Features links; on
// Vulkan 1.2 the KHR/EXT feature structs of the extensions instead: a Vulkan13Features link is
// then ignored, as a 1.2 driver ignores it). enabledDeviceExtensions: what the host passed to
// vkCreateDevice.
struct ContextCreateInfo {
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    uint32_t queueFamily = 0;
    VkQueue queue = VK_NULL_HANDLE;  // used only by tools and tests, never by library code
    PFN_vkGetInstanceProcAddr getInstanceProcAddr = nullptr;
    const VkPhysicalDeviceFeatures2* enabledFeatures = nullptr;
    std::span<const char* const> enabledDeviceExtensions;
    bool debugUtils = false;  // the instance has VK_EXT_debug_utils enabled: name every object
    // The apiVersion of the host's VkApplicationInfo. Penumbra uses the device at the lower of this
    // and the device's version, so a 1.2 instance on a 1.3 device gets the 1.2 path (extension
    // entry points, no core 1.3 calls).
    uint32_t apiVersion = VK_API_VERSION_1_3;
};

// What one depth or colour format can do on this device (optimal tiling).
struct FormatCaps {
    VkFormat format = VK_FORMAT_UNDEFINED;
    bool attachment = false;       // colour or depth-stencil attachment
    bool sampled = false;          // SAMPLED_IMAGE
    bool linearFilter = false;     // SAMPLED_IMAGE_FILTER_LINEAR (for depth: no-compare filtering)
    bool transferSrc = false;
    bool storage = false;
};

// The features Penumbra relies on and the paths it chose from them.
struct Capabilities {
    std::string deviceName;
    uint32_t apiVersion = 0;            // what the device reports (VkPhysicalDeviceProperties)
    // The version Penumbra uses it at: min(ContextCreateInfo::apiVersion, apiVersion), patch 0.
    // VK_API_VERSION_1_2: the promoted entry points come from their extensions.
    uint32_t effectiveApiVersion = 0;
    VkPhysicalDeviceLimits limits{};
    float timestampPeriodNs = 0;        // 0: the queue family has no timestamps
    bool depthClamp = false;            // pancaking for directional casters
    bool independentBlend = false;      // AOV targets beside a blended colour target
    bool shaderClipDistance = false;    // planar shadows clip anti-shadows exactly
    bool depthBiasClamp = false;
    bool samplerAnisotropy = false;
    bool pushDescriptors = false;       // VK_KHR_push_descriptor (required)
    // Fragment shaders may use subgroup arithmetic (subgroupOr): the forward renderer's light
    // list pass needs it, and without it gives every light a draw of its own.
    bool subgroupFragmentArithmetic = false;
    FormatCaps d32{};                   // VK_FORMAT_D32_SFLOAT
    FormatCaps d16{};                   // VK_FORMAT_D16_UNORM
    FormatCaps rgba8{};                 // VK_FORMAT_R8G8B8A8_UNORM
    FormatCaps rgba16f{};               // VK_FORMAT_R16G16B16A16_SFLOAT

    const FormatCaps* find(VkFormat format) const;
};

class Context {
public:
    // Checks the device against Penumbra's needs and loads its function table.
    static Result<std::unique_ptr<Context>> create(const ContextCreateInfo& info);

    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;
    ~Context() = default;

    const VulkanFunctions& vk() const { return vk_; }
    VkInstance instance() const { return info_.instance; }
    VkPhysicalDevice physicalDevice() const { return info_.physicalDevice; }
    VkDevice device() const { return info_.device; }
    VkQueue queue() const { return info_.queue; }
    uint32_t queueFamily() const { return info_.queueFamily; }
    const Capabilities& caps() const { return caps_; }
    const VkPhysicalDeviceMemoryProperties& memoryProperties() const { return memory_; }

    // Names a Vulkan object for validation messages and debuggers. No-op without debug utils.
    void setName(VkObjectType type, uint64_t handle, const char* name) const;
    // Opens and closes a named region of `cmd` (vkCmdBegin/EndDebugUtilsLabelEXT) that debuggers
    // such as RenderDoc show as a marker around the commands between. No-ops without debug utils;
    // the caller pairs them within one command buffer.
    void beginLabel(VkCommandBuffer cmd, const char* name) const;
    void endLabel(VkCommandBuffer cmd) const;
    template <class Handle>
    void setName(Handle handle, VkObjectType type, const std::string& name) const {
        setName(type, reinterpret_cast<uint64_t>(handle), name.c_str());
    }

    // Index of a memory type allowed by `typeBits` that has `required` (and, if possible,
    // `preferred`) properties; Errc::MissingFeature if none.
    Result<uint32_t> findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                                    VkMemoryPropertyFlags preferred = 0) const;

private:
    Context() = default;
    ContextCreateInfo info_{};
    VulkanFunctions vk_{};
    Capabilities caps_{};
    VkPhysicalDeviceMemoryProperties memory_{};
    std::vector<const char*> noExtensions_;
};

// The device extensions and features a host must enable for Penumbra, to pass to vkCreateDevice.
// Vulkan 1.3: extensions VK_KHR_push_descriptor; features (1.3 core) dynamicRendering,
// synchronization2. Both versions: (1.0) depthClamp where supported, depthBiasClamp where
// supported; independentBlend where supported (only ForwardRendererInfo::aov needs it).
std::span<const char* const> requiredDeviceExtensions();

// The same for the version Penumbra will use the device at (effectiveApiVersion(), below).
// From 1.3: requiredDeviceExtensions(). On 1.2: VK_KHR_push_descriptor, VK_KHR_dynamic_rendering,
// VK_KHR_synchronization2, VK_EXT_extended_dynamic_state, VK_EXT_extended_dynamic_state2 and
// VK_KHR_format_feature_flags2, with the features dynamicRendering
// (VkPhysicalDeviceDynamicRenderingFeaturesKHR), synchronization2
// (VkPhysicalDeviceSynchronization2FeaturesKHR), extendedDynamicState
// (VkPhysicalDeviceExtendedDynamicStateFeaturesEXT) and extendedDynamicState2
// (VkPhysicalDeviceExtendedDynamicState2FeaturesEXT) chained to the host's VkPhysicalDeviceFeatures2.
// Below 1.2 (refused by Context::create) it gives the 1.2 list. The spans point to static storage.
std::span<const char* const> requiredDeviceExtensions(uint32_t apiVersion);

// min(instanceApiVersion, deviceApiVersion) as major.minor (patch and variant dropped): the version
// Context::create will use, for choosing requiredDeviceExtensions(uint32_t) before vkCreateDevice.
uint32_t effectiveApiVersion(uint32_t instanceApiVersion, uint32_t deviceApiVersion);

}  // namespace penumbra
