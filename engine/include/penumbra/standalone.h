// penumbra/standalone.h: a headless Vulkan device for tools, samples and tests, made through
// one small helper. Library code never uses this; a host embeds Penumbra with its own device
// (context.h).
//
// Device choice: the first physical device whose name contains $PENUMBRA_DEVICE, or else the
// first one with the required features at the Vulkan version used: the lower of the instance's
// (StandaloneOptions::apiVersion, or $PENUMBRA_VULKAN_API=1.2|1.3, which overrides it) and the
// device's; 1.3, or 1.2 with the extensions of requiredDeviceExtensions(uint32_t). Lavapipe works
// at both (and reports 1.2 under RenderDoc's capture layer, which then gets the 1.2 path).
// Validation: with `validate`, PENUMBRA_VALIDATE=1, or in a Debug build (unless
// PENUMBRA_VALIDATE=0) it enables VK_LAYER_KHRONOS_validation
// through a debug messenger; every warning or error is printed and counted, and tests fail on any.
//
// Ownership: StandaloneDevice owns its instance, device, queue, command pool and messenger and
// destroys them in its destructor (after vkDeviceWaitIdle).
// Threads: one thread at a time.
// Failure: create() returns Errc::NoDevice, Errc::MissingFeature (naming the layer or feature)
// or Errc::VulkanCall; Errc::InvalidArgument, naming the variable, when the environment is at
// fault: PENUMBRA_DEVICE matches no device's name, PENUMBRA_VULKAN_API is not 1.2 or 1.3, or
// VK_ICD_FILENAMES / VK_DRIVER_FILES name an unreadable file or steer the loader into failing
// vkCreateInstance; Errc::InvalidArgument too for an apiVersion below 1.2.
#pragma once

#include <penumbra/context.h>

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace penumbra {

struct StandaloneOptions {
    bool validate = false;              // also turned on by PENUMBRA_VALIDATE=1
    bool synchronizationValidation = false;
    std::string deviceName;             // substring; empty: $PENUMBRA_DEVICE, else the first
    bool echoMessages = true;           // print validation messages to stderr as they arrive
    // Extra extensions, e.g. VK_KHR_surface and VK_KHR_swapchain for a window; the device must
    // have them (a missing instance extension is Errc::MissingFeature, a missing device one
    // fails vkCreateDevice with VK_ERROR_EXTENSION_NOT_PRESENT).
    std::vector<std::string> instanceExtensions, deviceExtensions;
    // VkApplicationInfo::apiVersion, VK_API_VERSION_1_2 or VK_API_VERSION_1_3; PENUMBRA_VULKAN_API
    // overrides it. On 1.2 (asked for, or reported by the device) the device is checked for and
    // created with the extensions and feature structs of requiredDeviceExtensions(uint32_t).
    uint32_t apiVersion = VK_API_VERSION_1_3;
};

class StandaloneDevice {
public:
    static Result<std::unique_ptr<StandaloneDevice>> create(const StandaloneOptions& options = {});
    ~StandaloneDevice();
    StandaloneDevice(const StandaloneDevice&) = delete;
    StandaloneDevice& operator=(const StandaloneDevice&) = delete;

    Context& context() { return *context_; }
    const Context& context() const { return *context_; }

    // Records `record` into a fresh primary command buffer, submits it and waits for it.
    Result<void> submitAndWait(const std::function<void(VkCommandBuffer)>& record);

    // Called by submitAndWait with SubmitEvent::Begin before it records and with SubmitEvent::End
    // once the submission finished (or failed), on the submitting thread. Tools bracket
    // submissions with it, e.g. for a RenderDoc capture (tools/common/renderdoc.h). Empty: none.
    enum class SubmitEvent { Begin, End };
    void setSubmitObserver(std::function<void(SubmitEvent)> observer) { observer_ = std::move(observer); }

    // Validation messages (warnings and errors) seen so far; thread-safe.
    std::vector<std::string> validationMessages() const;
    size_t validationMessageCount() const;
    void clearValidationMessages();
    bool validationEnabled() const { return validate_; }

private:
    StandaloneDevice() = default;
    static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                    VkDebugUtilsMessageTypeFlagsEXT types,
                                                    const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                    void* user);
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkCommandPool pool_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
    PFN_vkDestroyDebugUtilsMessengerEXT destroyMessenger_ = nullptr;
    std::unique_ptr<Context> context_;
    bool validate_ = false;
    bool echo_ = true;
    std::function<void(SubmitEvent)> observer_;
    mutable std::mutex mutex_;
    std::vector<std::string> messages_;
};

}  // namespace penumbra
