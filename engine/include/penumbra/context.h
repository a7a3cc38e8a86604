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
#pragma once

#include <penumbra/result.h>
#include <penumbra/vulkan_functions.h>

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace penumbra {

// What the host hands in. Every handle is required; enabledFeatures is the VkPhysicalDevice-
// Features2 chain the host passed to vkCreateDevice (with its Vulkan11/12/13Features links).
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
    uint32_t apiVersion = 0;
    VkPhysicalDeviceLimits limits{};
    float timestampPeriodNs = 0;        // 0: the queue family has no timestamps
    bool depthClamp = false;            // pancaking for directional casters
    bool independentBlend = false;      // AOV targets beside a blended colour target
    bool shaderClipDistance = false;    // planar shadows clip anti-shadows exactly
    bool depthBiasClamp = false;
    bool samplerAnisotropy = false;
    bool pushDescriptors = false;       // VK_KHR_push_descriptor (required)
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
// Extensions: VK_KHR_push_descriptor. Features (Vulkan 1.3 core): dynamicRendering,
// synchronization2; (1.0) depthClamp where supported, depthBiasClamp where supported;
// independentBlend where supported (only ForwardRendererInfo::aov needs it).
std::span<const char* const> requiredDeviceExtensions();

}  // namespace penumbra
