// Standalone headless device for tools, samples and tests. The only file that calls the Vulkan
// loader directly; library code goes through the host's vkGetInstanceProcAddr.
#include <penumbra/standalone.h>

#include <vulkan/vulkan.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace penumbra {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool envFlag(const char* name) {
    const char* v = std::getenv(name);
    return v && *v && std::strcmp(v, "0") != 0;
}

bool hasLayer(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    for (const auto& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

bool hasInstanceExtension(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceExtensionProperties(nullptr, &count, nullptr);
    std::vector<VkExtensionProperties> exts(count);
    vkEnumerateInstanceExtensionProperties(nullptr, &count, exts.data());
    for (const auto& e : exts)
        if (std::strcmp(e.extensionName, name) == 0) return true;
    return false;
}

bool hasDeviceExtension(VkPhysicalDevice gpu, const char* name) {
    uint32_t count = 0;
    vkEnumerateDeviceExtensionProperties(gpu, nullptr, &count, nullptr);
    std::vector<VkExtensionProperties> exts(count);
    vkEnumerateDeviceExtensionProperties(gpu, nullptr, &count, exts.data());
    for (const auto& e : exts)
        if (std::strcmp(e.extensionName, name) == 0) return true;
    return false;
}

bool atLeast(uint32_t version, uint32_t minor) {
    return VK_API_VERSION_MAJOR(version) > 1 || VK_API_VERSION_MINOR(version) >= minor;
}

std::string versionText(uint32_t v) {
    return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v));
}

// The version the instance asks for: $PENUMBRA_VULKAN_API when set, else the options'.
Result<uint32_t> requestedApiVersion(uint32_t fromOptions) {
    if (const char* env = std::getenv("PENUMBRA_VULKAN_API"); env && *env) {
        if (std::strcmp(env, "1.2") == 0) return uint32_t(VK_API_VERSION_1_2);
        if (std::strcmp(env, "1.3") == 0) return uint32_t(VK_API_VERSION_1_3);
        return makeError(Errc::InvalidArgument, "PENUMBRA_VULKAN_API='" + std::string(env) +
                                                    "' is not a Vulkan version Penumbra runs at (1.2 or 1.3)");
    }
    if (!atLeast(fromOptions, 2))
        return makeError(Errc::InvalidArgument,
                         "StandaloneOptions::apiVersion " + versionText(fromOptions) + " is below Vulkan 1.2");
    return fromOptions;
}

// The feature structs Penumbra needs at `version`, chained to features2: Vulkan13Features from
// 1.3; on 1.2 the structs of the extensions in requiredDeviceExtensions(version), which the device
// must have (vkGetPhysicalDeviceFeatures2 may only be asked about those). The chain points into
// the object, so it stays where it was made.
struct FeatureChain {
    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceDynamicRenderingFeaturesKHR dynamicRendering{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES_KHR};
    VkPhysicalDeviceSynchronization2FeaturesKHR sync2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES_KHR};
    VkPhysicalDeviceExtendedDynamicStateFeaturesEXT eds{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTENDED_DYNAMIC_STATE_FEATURES_EXT};
    VkPhysicalDeviceExtendedDynamicState2FeaturesEXT eds2{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTENDED_DYNAMIC_STATE_2_FEATURES_EXT};
    VkPhysicalDeviceFeatures2 features2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    bool core13 = true;

    explicit FeatureChain(uint32_t version) : core13(atLeast(version, 3)) {
        if (core13) {
            features2.pNext = &v13;
        } else {
            features2.pNext = &dynamicRendering;
            dynamicRendering.pNext = &sync2;
            sync2.pNext = &eds;
            eds.pNext = &eds2;
        }
    }
    FeatureChain(const FeatureChain&) = delete;
    FeatureChain& operator=(const FeatureChain&) = delete;

    // After vkGetPhysicalDeviceFeatures2: the first needed feature the device lacks, or empty.
    std::string missing() const {
        if (core13) {
            if (!v13.dynamicRendering) return "no dynamicRendering";
            if (!v13.synchronization2) return "no synchronization2";
            return {};
        }
        if (!dynamicRendering.dynamicRendering) return "no dynamicRendering (VK_KHR_dynamic_rendering)";
        if (!sync2.synchronization2) return "no synchronization2 (VK_KHR_synchronization2)";
        if (!eds.extendedDynamicState) return "no extendedDynamicState (VK_EXT_extended_dynamic_state)";
        if (!eds2.extendedDynamicState2) return "no extendedDynamicState2 (VK_EXT_extended_dynamic_state2)";
        return {};
    }
    // Turns on exactly the features Penumbra needs, for vkCreateDevice.
    void enableRequired() {
        v13.dynamicRendering = v13.synchronization2 = VK_TRUE;
        dynamicRendering.dynamicRendering = sync2.synchronization2 = VK_TRUE;
        eds.extendedDynamicState = eds2.extendedDynamicState2 = VK_TRUE;
    }
};

// Why `gpu` cannot run Penumbra when the instance asks for `requested`, or empty when it can.
std::string unsuitable(VkPhysicalDevice gpu, uint32_t requested, uint32_t& family) {
    VkPhysicalDeviceProperties props{};
    vkGetPhysicalDeviceProperties(gpu, &props);
    const uint32_t version = effectiveApiVersion(requested, props.apiVersion);
    if (!atLeast(version, 2)) return "no Vulkan 1.2 (it has " + versionText(props.apiVersion) + ")";
    for (const char* ext : requiredDeviceExtensions(version))
        if (!hasDeviceExtension(gpu, ext))
            return std::string("no ") + ext + " (at Vulkan " + versionText(version) + ")";
    FeatureChain chain(version);
    vkGetPhysicalDeviceFeatures2(gpu, &chain.features2);
    if (std::string why = chain.missing(); !why.empty()) return why;
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(gpu, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(gpu, &count, families.data());
    for (uint32_t i = 0; i < count; ++i) {
        if (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) {
            family = i;
            return {};
        }
    }
    return "no graphics queue";
}

// The Vulkan loader's driver-selection variables, when set: each file they name must exist.
// Returns the problem (empty when none); a broken variable otherwise surfaces as an unrelated
// VkResult (VK_ERROR_OUT_OF_HOST_MEMORY for a malformed ICD file on lavapipe).
std::string driverVariableProblem() {
    for (const char* var : {"VK_ICD_FILENAMES", "VK_DRIVER_FILES", "VK_ADD_DRIVER_FILES"}) {
        const char* value = std::getenv(var);
        if (!value || !*value) continue;
        std::string list = value;
        for (size_t start = 0; start <= list.size();) {
            const size_t end = std::min(list.find(':', start), list.size());
            const std::string file = list.substr(start, end - start);
            if (!file.empty() && ::access(file.c_str(), R_OK) != 0)
                return std::string(var) + " names '" + file + "', which cannot be read";
            start = end + 1;
        }
    }
    return {};
}

// The environment variables that steer driver selection and are set, for messages.
std::string driverVariablesSet() {
    std::string set;
    for (const char* var : {"VK_ICD_FILENAMES", "VK_DRIVER_FILES", "VK_ADD_DRIVER_FILES", "VK_LOADER_DRIVERS_SELECT"})
        if (const char* v = std::getenv(var); v && *v) set += std::string(set.empty() ? "" : ", ") + var + "='" + v + "'";
    return set;
}

}  // namespace

VKAPI_ATTR VkBool32 VKAPI_CALL StandaloneDevice::onMessage(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* self = static_cast<StandaloneDevice*>(user);
    // Every message of warning severity or above counts, whatever its type: drivers report shader
    // problems as GENERAL messages (lavapipe: `invariant` on gl_Position), not as validation ones.
    (void)types;
    const bool counted = (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                      VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) != 0;
    if (!counted) return VK_FALSE;
    std::string text = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error: " : "warning: ";
    text += data->pMessage ? data->pMessage : "(no message)";
    if (self->echo_) std::fprintf(stderr, "[validation] %s\n", text.c_str());
    std::lock_guard lock(self->mutex_);
    self->messages_.push_back(std::move(text));
    return VK_FALSE;
}

Result<std::unique_ptr<StandaloneDevice>> StandaloneDevice::create(const StandaloneOptions& options) {
    std::unique_ptr<StandaloneDevice> self(new StandaloneDevice());
    self->validate_ = options.validate || envFlag("PENUMBRA_VALIDATE");
#ifndef NDEBUG
    // Debug builds validate whenever the layer is installed (PENUMBRA_VALIDATE=0 turns it off).
    const char* env = std::getenv("PENUMBRA_VALIDATE");
    if (!(env && std::strcmp(env, "0") == 0) && hasLayer(kValidationLayer)) self->validate_ = true;
#endif
    self->echo_ = options.echoMessages;

    if (const std::string problem = driverVariableProblem(); !problem.empty())
        return makeError(Errc::InvalidArgument, problem);
    // Instance-level failures while the loader is steered by the environment are most likely the
    // environment's fault: say so, and make it an input error.
    auto instanceError = [](Unexpected<Error> e) {
        if (const std::string vars = driverVariablesSet(); !vars.empty())
            return makeError(Errc::InvalidArgument, e.error().describe() + " with " + vars + " set: check the driver files they name");
        return e;
    };
    auto requested = requestedApiVersion(options.apiVersion);
    if (!requested) return penumbra::Unexpected(requested.error());
    uint32_t loaderVersion = 0;
    vkEnumerateInstanceVersion(&loaderVersion);
    if (!atLeast(loaderVersion, 2))
        return instanceError(makeError(Errc::MissingFeature, "the Vulkan loader is older than 1.2"));
    const uint32_t apiVersion = effectiveApiVersion(*requested, loaderVersion);

    std::vector<const char*> layers, extensions;
    const bool debugUtils = hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (debugUtils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    for (const std::string& e : options.instanceExtensions) {
        if (!hasInstanceExtension(e.c_str()))
            return instanceError(makeError(Errc::MissingFeature, "instance extension " + e + " is not available"));
        extensions.push_back(e.c_str());
    }
    if (self->validate_) {
        if (!hasLayer(kValidationLayer))
            return makeError(Errc::MissingFeature,
                             std::string(kValidationLayer) +
                                 " is not installed (Debian: vulkan-validationlayers)");
        if (!debugUtils)
            return instanceError(makeError(Errc::MissingFeature, "validation needs VK_EXT_debug_utils"));
        layers.push_back(kValidationLayer);
    }

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "penumbra";
    app.pEngineName = "penumbra";
    app.apiVersion = apiVersion;

    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{
        VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                    VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = &StandaloneDevice::onMessage;
    messengerInfo.pUserData = self.get();

    const VkValidationFeatureEnableEXT syncEnable =
        VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
    VkValidationFeaturesEXT validationFeatures{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    validationFeatures.enabledValidationFeatureCount = 1;
    validationFeatures.pEnabledValidationFeatures = &syncEnable;
    if (self->validate_ && options.synchronizationValidation) messengerInfo.pNext = &validationFeatures;

    VkInstanceCreateInfo instanceInfo{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    instanceInfo.pApplicationInfo = &app;
    instanceInfo.enabledLayerCount = static_cast<uint32_t>(layers.size());
    instanceInfo.ppEnabledLayerNames = layers.data();
    instanceInfo.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    instanceInfo.ppEnabledExtensionNames = extensions.data();
    if (self->validate_) instanceInfo.pNext = &messengerInfo;
    if (VkResult r = vkCreateInstance(&instanceInfo, nullptr, &self->instance_); r != VK_SUCCESS)
        return instanceError(vulkanError(r, "vkCreateInstance"));

    if (self->validate_) {
        auto createMessenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(self->instance_, "vkCreateDebugUtilsMessengerEXT"));
        self->destroyMessenger_ = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(self->instance_, "vkDestroyDebugUtilsMessengerEXT"));
        messengerInfo.pNext = nullptr;
        if (VkResult r = createMessenger(self->instance_, &messengerInfo, nullptr, &self->messenger_);
            r != VK_SUCCESS)
            return vulkanError(r, "vkCreateDebugUtilsMessengerEXT");
    }

    // Pick the device: $PENUMBRA_DEVICE or options.deviceName as a name substring, else the first
    // suitable one.
    std::string wanted = options.deviceName;
    const bool fromEnvironment = wanted.empty() && std::getenv("PENUMBRA_DEVICE") && *std::getenv("PENUMBRA_DEVICE");
    if (fromEnvironment) wanted = std::getenv("PENUMBRA_DEVICE");
    uint32_t count = 0;
    vkEnumeratePhysicalDevices(self->instance_, &count, nullptr);
    std::vector<VkPhysicalDevice> gpus(count);
    vkEnumeratePhysicalDevices(self->instance_, &count, gpus.data());
    VkPhysicalDevice gpu = VK_NULL_HANDLE;
    uint32_t family = 0;
    std::string rejected;
    bool matchedName = false;
    for (VkPhysicalDevice candidate : gpus) {
        VkPhysicalDeviceProperties props{};
        vkGetPhysicalDeviceProperties(candidate, &props);
        if (!wanted.empty() && !std::strstr(props.deviceName, wanted.c_str())) {
            rejected += std::string(" '") + props.deviceName + "' (name does not match)";
            continue;
        }
        matchedName = true;
        if (std::string why = unsuitable(candidate, apiVersion, family); !why.empty()) {
            rejected += std::string(" '") + props.deviceName + "' (" + why + ")";
            continue;
        }
        gpu = candidate;
        break;
    }
    if (!gpu && fromEnvironment && !matchedName)
        return makeError(Errc::InvalidArgument, "PENUMBRA_DEVICE='" + wanted + "' matches no Vulkan device (devices:" +
                                                    (rejected.empty() ? std::string(" none") : rejected) + ")");
    if (!gpu)
        return makeError(Errc::NoDevice,
                         "no suitable Vulkan device" +
                             (wanted.empty() ? std::string() : " named like '" + wanted + "'") +
                             (rejected.empty() ? std::string(": none found") : ":" + rejected));

    VkPhysicalDeviceFeatures supported{};
    vkGetPhysicalDeviceFeatures(gpu, &supported);
    VkPhysicalDeviceProperties gpuProps{};
    vkGetPhysicalDeviceProperties(gpu, &gpuProps);
    const uint32_t deviceVersion = effectiveApiVersion(apiVersion, gpuProps.apiVersion);
    FeatureChain chain(deviceVersion);
    chain.enableRequired();
    VkPhysicalDeviceFeatures2& features = chain.features2;
    features.features.depthClamp = supported.depthClamp;
    features.features.depthBiasClamp = supported.depthBiasClamp;
    features.features.samplerAnisotropy = supported.samplerAnisotropy;
    features.features.independentBlend = supported.independentBlend;
    features.features.shaderClipDistance = supported.shaderClipDistance;

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queueInfo.queueFamilyIndex = family;
    queueInfo.queueCount = 1;
    queueInfo.pQueuePriorities = &priority;
    const std::span<const char* const> required = requiredDeviceExtensions(deviceVersion);
    std::vector<const char*> deviceExtensions(required.begin(), required.end());
    for (const std::string& e : options.deviceExtensions) deviceExtensions.push_back(e.c_str());
    VkDeviceCreateInfo deviceInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
    deviceInfo.queueCreateInfoCount = 1;
    deviceInfo.pQueueCreateInfos = &queueInfo;
    deviceInfo.enabledExtensionCount = static_cast<uint32_t>(deviceExtensions.size());
    deviceInfo.ppEnabledExtensionNames = deviceExtensions.data();
    if (VkResult r = vkCreateDevice(gpu, &deviceInfo, nullptr, &self->device_); r != VK_SUCCESS)
        return vulkanError(r, "vkCreateDevice");
    VkQueue queue = VK_NULL_HANDLE;
    vkGetDeviceQueue(self->device_, family, 0, &queue);

    ContextCreateInfo ctxInfo;
    ctxInfo.instance = self->instance_;
    ctxInfo.physicalDevice = gpu;
    ctxInfo.device = self->device_;
    ctxInfo.queueFamily = family;
    ctxInfo.queue = queue;
    ctxInfo.getInstanceProcAddr = vkGetInstanceProcAddr;
    ctxInfo.enabledFeatures = &features;
    ctxInfo.enabledDeviceExtensions = deviceExtensions;
    ctxInfo.debugUtils = debugUtils;
    ctxInfo.apiVersion = apiVersion;
    auto ctx = Context::create(ctxInfo);
    if (!ctx) return penumbra::Unexpected(ctx.error());
    self->context_ = std::move(*ctx);

    const VulkanFunctions& vk = self->context_->vk();
    VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    poolInfo.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    poolInfo.queueFamilyIndex = family;
    if (VkResult r = vk.vkCreateCommandPool(self->device_, &poolInfo, nullptr, &self->pool_); r != VK_SUCCESS)
        return vulkanError(r, "vkCreateCommandPool");
    VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if (VkResult r = vk.vkCreateFence(self->device_, &fenceInfo, nullptr, &self->fence_); r != VK_SUCCESS)
        return vulkanError(r, "vkCreateFence");
    return self;
}

StandaloneDevice::~StandaloneDevice() {
    if (device_) {
        // Without a context (Context::create refused the device) there is nothing but the device.
        if (context_) {
            const VulkanFunctions& vk = context_->vk();
            vk.vkDeviceWaitIdle(device_);
            if (fence_) vk.vkDestroyFence(device_, fence_, nullptr);
            if (pool_) vk.vkDestroyCommandPool(device_, pool_, nullptr);
            context_.reset();
        }
        vkDestroyDevice(device_, nullptr);
    }
    if (messenger_ && destroyMessenger_) destroyMessenger_(instance_, messenger_, nullptr);
    if (instance_) vkDestroyInstance(instance_, nullptr);
}

Result<void> StandaloneDevice::submitAndWait(const std::function<void(VkCommandBuffer)>& record) {
    const VulkanFunctions& vk = context_->vk();
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = pool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    if (observer_) observer_(SubmitEvent::Begin);
    if (VkResult r = vk.vkAllocateCommandBuffers(device_, &alloc, &cmd); r != VK_SUCCESS) {
        if (observer_) observer_(SubmitEvent::End);
        return vulkanError(r, "vkAllocateCommandBuffers");
    }
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vk.vkBeginCommandBuffer(cmd, &begin);
    record(cmd);
    VkResult r = vk.vkEndCommandBuffer(cmd);
    if (r == VK_SUCCESS) {
        VkCommandBufferSubmitInfo cmdInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
        cmdInfo.commandBuffer = cmd;
        VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
        submit.commandBufferInfoCount = 1;
        submit.pCommandBufferInfos = &cmdInfo;
        r = vk.vkQueueSubmit2(context_->queue(), 1, &submit, fence_);
        if (r == VK_SUCCESS) r = vk.vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX);
        vk.vkResetFences(device_, 1, &fence_);
    }
    vk.vkFreeCommandBuffers(device_, pool_, 1, &cmd);
    if (observer_) observer_(SubmitEvent::End);
    if (r != VK_SUCCESS) return vulkanError(r, "submitting a command buffer");
    return {};
}

std::vector<std::string> StandaloneDevice::validationMessages() const {
    std::lock_guard lock(mutex_);
    return messages_;
}
size_t StandaloneDevice::validationMessageCount() const {
    std::lock_guard lock(mutex_);
    return messages_.size();
}
void StandaloneDevice::clearValidationMessages() {
    std::lock_guard lock(mutex_);
    messages_.clear();
}

}  // namespace penumbra
