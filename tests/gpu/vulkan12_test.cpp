// Vulkan 1.2 devices (docs/embedding.md, "Vulkan 1.2 devices"). One file, two programs:
//  * in penumbra_gpu_tests: a standalone device asked for Vulkan 1.2 on lavapipe (a 1.3 driver, so
//    a 1.2 application on a 1.3 device), validation and synchronization validation on, renders
//    built-in scenes with shadows; the frames must equal the fixture's 1.3 device's within 1/255
//    and raise no validation message (a 1.2 instance calling a core 1.3 entry point is reported).
//  * in penumbra_vulkan12_cpu_tests (PENUMBRA_FAKE_DRIVER_TESTS): Context::create against a fake
//    driver, no GPU: every missing extension and feature named on 1.2, 1.1 refused, the promoted
//    entry points loaded by one naming only (core from 1.3, KHR/EXT on 1.2).
#include <penumbra/context.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace penumbra;

#ifndef PENUMBRA_FAKE_DRIVER_TESTS

#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"

#include "image_io.h"
#include "offscreen.h"

namespace {

class Vulkan12 : public penumbra::test::GpuTest {};

TEST_F(Vulkan12, RendersTheSameFramesAsVulkan13WithoutValidationMessages) {
    if (const char* env = std::getenv("PENUMBRA_VULKAN_API"); env && *env)
        GTEST_SKIP() << "PENUMBRA_VULKAN_API=" << env << " chooses the version of every standalone device";
    StandaloneOptions options;
    options.validate = true;
    options.synchronizationValidation = true;
    options.apiVersion = VK_API_VERSION_1_2;
    auto device12 = StandaloneDevice::create(options);
    ASSERT_TRUE(device12) << device12.error().describe();
    StandaloneDevice& dev12 = **device12;
    const Capabilities& caps12 = dev12.context().caps();
    EXPECT_EQ(caps12.effectiveApiVersion, uint32_t(VK_API_VERSION_1_2));
    const Capabilities& caps13 = test::device().context().caps();
    EXPECT_EQ(caps13.effectiveApiVersion, effectiveApiVersion(VK_API_VERSION_1_3, caps13.apiVersion));
    std::printf("1.2 path on %s (reports %u.%u.%u); reference at %u.%u\n", caps12.deviceName.c_str(),
                VK_API_VERSION_MAJOR(caps12.apiVersion), VK_API_VERSION_MINOR(caps12.apiVersion),
                VK_API_VERSION_PATCH(caps12.apiVersion), VK_API_VERSION_MAJOR(caps13.effectiveApiVersion),
                VK_API_VERSION_MINOR(caps13.effectiveApiVersion));

    for (const char* name : {"cube_on_plane", "default"}) {
        SCOPED_TRACE(name);
        auto scene = builtinScene(name);
        ASSERT_TRUE(scene);
        tools::RenderRequest req;
        req.width = 320;
        req.height = 180;
        ASSERT_TRUE(req.shadows.enabled);
        auto frame12 = tools::renderOffscreen(dev12, *scene, req);
        ASSERT_TRUE(frame12) << frame12.error().describe();
        auto frame13 = tools::renderOffscreen(test::device(), *scene, req);
        ASSERT_TRUE(frame13) << frame13.error().describe();
        EXPECT_TRUE(frame12->shadow.rendered) << "the frame should have rendered its shadow map";
        const std::string stem = test::outDir() + "/vulkan12_" + name;
        ASSERT_TRUE(tools::writePng(stem + "_12.png", tools::encodeSrgb(frame12->linear)));
        ASSERT_TRUE(tools::writePng(stem + "_13.png", tools::encodeSrgb(frame13->linear)));

        // Tolerance 1/255 per channel: the same SPIR-V on the same driver; only the entry points'
        // names differ, so any difference beyond rounding is a bug in the 1.2 path.
        ASSERT_EQ(frame12->linear.pixels.size(), frame13->linear.pixels.size());
        int maxDiff = 0;
        size_t differing = 0;
        for (size_t i = 0; i < frame12->linear.pixels.size(); ++i) {
            const int d = std::abs(int(frame12->linear.pixels[i]) - int(frame13->linear.pixels[i]));
            maxDiff = std::max(maxDiff, d);
            differing += d > 0;
        }
        std::printf("%s: max difference %d/255, %zu channel values differ\n", name, maxDiff, differing);
        EXPECT_LE(maxDiff, 1) << "see " << stem << "_12.png and _13.png";
    }
    for (const std::string& m : dev12.validationMessages()) ADD_FAILURE() << "validation (1.2 device): " << m;
    EXPECT_EQ(dev12.validationMessageCount(), 0u);
}

}  // namespace

#else  // PENUMBRA_FAKE_DRIVER_TESTS: Context::create against a fake driver.

namespace {

// The fake physical device: its version, the names asked of its vkGetDeviceProcAddr, and
// whether it hands out the core names of the promoted entry points.
struct FakeDriver {
    uint32_t deviceVersion = VK_API_VERSION_1_2;
    bool coreNames = true;
    std::vector<std::string> deviceQueries;
};
FakeDriver g_fake;

constexpr const char* kCoreNames[] = {
#define PENUMBRA_CORE_NAME(core, suffixed, extension) #core,
    PENUMBRA_VK_PROMOTED_DEVICE_FUNCTIONS(PENUMBRA_CORE_NAME)
#undef PENUMBRA_CORE_NAME
};
constexpr const char* kSuffixedNames[] = {
#define PENUMBRA_SUFFIXED_NAME(core, suffixed, extension) #suffixed,
    PENUMBRA_VK_PROMOTED_DEVICE_FUNCTIONS(PENUMBRA_SUFFIXED_NAME)
#undef PENUMBRA_SUFFIXED_NAME
};

bool among(const std::string& name, std::span<const char* const> names) {
    return std::any_of(names.begin(), names.end(), [&](const char* n) { return name == n; });
}

bool asked(const char* name) {
    return std::find(g_fake.deviceQueries.begin(), g_fake.deviceQueries.end(), name) != g_fake.deviceQueries.end();
}

VKAPI_ATTR void VKAPI_CALL fakeProperties(VkPhysicalDevice, VkPhysicalDeviceProperties* p) {
    *p = {};
    p->apiVersion = g_fake.deviceVersion;
    std::snprintf(p->deviceName, sizeof p->deviceName, "fake device");
}
// Properties2: only the subgroup properties are asked for; the fake device has no subgroups in
// fragment shaders.
VKAPI_ATTR void VKAPI_CALL fakeProperties2(VkPhysicalDevice d, VkPhysicalDeviceProperties2* p) {
    fakeProperties(d, &p->properties);
    for (auto* next = static_cast<VkBaseOutStructure*>(p->pNext); next; next = next->pNext)
        if (next->sType == VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES) {
            auto* sg = reinterpret_cast<VkPhysicalDeviceSubgroupProperties*>(next);
            sg->subgroupSize = 1;
            sg->supportedStages = VK_SHADER_STAGE_COMPUTE_BIT;
            sg->supportedOperations = VK_SUBGROUP_FEATURE_BASIC_BIT;
        }
}
VKAPI_ATTR void VKAPI_CALL fakeMemory(VkPhysicalDevice, VkPhysicalDeviceMemoryProperties* m) { *m = {}; }
VKAPI_ATTR void VKAPI_CALL fakeFamilies(VkPhysicalDevice, uint32_t* count, VkQueueFamilyProperties* families) {
    if (families && *count > 0) {
        families[0] = {};
        families[0].queueFlags = VK_QUEUE_GRAPHICS_BIT;
        families[0].queueCount = 1;
    }
    *count = 1;
}
VKAPI_ATTR void VKAPI_CALL fakeFormat(VkPhysicalDevice, VkFormat, VkFormatProperties* p) {
    *p = {};
    p->optimalTilingFeatures = ~VkFormatFeatureFlags(0);  // every format can do everything
}
// What every other entry point resolves to; Context::create must call none of them.
VKAPI_ATTR void VKAPI_CALL fakeNeverCalled() { std::abort(); }

template <class F>
PFN_vkVoidFunction voidFunction(F f) {
    return reinterpret_cast<PFN_vkVoidFunction>(f);
}

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL fakeDeviceProcAddr(VkDevice, const char* name) {
    g_fake.deviceQueries.push_back(name);
    if (!g_fake.coreNames && among(name, kCoreNames)) return nullptr;
    return voidFunction(&fakeNeverCalled);
}

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL fakeInstanceProcAddr(VkInstance, const char* name) {
    const std::string n = name;
    if (n == "vkGetPhysicalDeviceProperties") return voidFunction(&fakeProperties);
    if (n == "vkGetPhysicalDeviceProperties2") return voidFunction(&fakeProperties2);
    if (n == "vkGetPhysicalDeviceMemoryProperties") return voidFunction(&fakeMemory);
    if (n == "vkGetPhysicalDeviceQueueFamilyProperties") return voidFunction(&fakeFamilies);
    if (n == "vkGetPhysicalDeviceFormatProperties") return voidFunction(&fakeFormat);
    if (n == "vkGetDeviceProcAddr") return voidFunction(&fakeDeviceProcAddr);
    return voidFunction(&fakeNeverCalled);
}

// The host's feature chain: each struct linked only when asked for.
struct HostFeatures {
    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceDynamicRenderingFeaturesKHR dynamicRendering{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES_KHR};
    VkPhysicalDeviceSynchronization2FeaturesKHR sync2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES_KHR};
    VkPhysicalDeviceExtendedDynamicStateFeaturesEXT eds{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTENDED_DYNAMIC_STATE_FEATURES_EXT};
    VkPhysicalDeviceExtendedDynamicState2FeaturesEXT eds2{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTENDED_DYNAMIC_STATE_2_FEATURES_EXT};
    VkPhysicalDeviceFeatures2 features2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};

    HostFeatures(const HostFeatures&) = delete;
    HostFeatures() = default;
    void link(void* next) {
        auto* s = static_cast<VkBaseOutStructure*>(next);
        s->pNext = static_cast<VkBaseOutStructure*>(features2.pNext);
        features2.pNext = s;
    }
    // Everything the 1.2 path asks for, through the extensions' structs.
    void allExtensionFeatures() {
        dynamicRendering.dynamicRendering = sync2.synchronization2 = VK_TRUE;
        eds.extendedDynamicState = eds2.extendedDynamicState2 = VK_TRUE;
        for (void* s : std::initializer_list<void*>{&dynamicRendering, &sync2, &eds, &eds2}) link(s);
    }
};

ContextCreateInfo fakeInfo(const HostFeatures& features, std::span<const char* const> extensions,
                           uint32_t apiVersion) {
    ContextCreateInfo info;
    info.instance = reinterpret_cast<VkInstance>(uintptr_t{0x1000});
    info.physicalDevice = reinterpret_cast<VkPhysicalDevice>(uintptr_t{0x2000});
    info.device = reinterpret_cast<VkDevice>(uintptr_t{0x3000});
    info.getInstanceProcAddr = &fakeInstanceProcAddr;
    info.enabledFeatures = &features.features2;
    info.enabledDeviceExtensions = extensions;
    info.apiVersion = apiVersion;
    return info;
}

class Vulkan12Context : public ::testing::Test {
protected:
    void SetUp() override { g_fake = {}; }
};

TEST_F(Vulkan12Context, ExtensionListsPerVersion) {
    const auto v13 = requiredDeviceExtensions(VK_API_VERSION_1_3);
    ASSERT_EQ(v13.size(), requiredDeviceExtensions().size());
    EXPECT_TRUE(std::equal(v13.begin(), v13.end(), requiredDeviceExtensions().begin()));
    const std::vector<std::string> v12(requiredDeviceExtensions(VK_API_VERSION_1_2).begin(),
                                       requiredDeviceExtensions(VK_API_VERSION_1_2).end());
    EXPECT_EQ(v12, (std::vector<std::string>{"VK_KHR_push_descriptor", "VK_KHR_dynamic_rendering",
                                             "VK_KHR_synchronization2", "VK_EXT_extended_dynamic_state",
                                             "VK_EXT_extended_dynamic_state2", "VK_KHR_format_feature_flags2"}));
    EXPECT_EQ(effectiveApiVersion(VK_API_VERSION_1_3, VK_MAKE_API_VERSION(0, 1, 2, 199)), uint32_t(VK_API_VERSION_1_2));
    EXPECT_EQ(effectiveApiVersion(VK_API_VERSION_1_2, VK_MAKE_API_VERSION(0, 1, 3, 230)), uint32_t(VK_API_VERSION_1_2));
    EXPECT_EQ(effectiveApiVersion(VK_API_VERSION_1_3, VK_MAKE_API_VERSION(0, 1, 3, 230)), uint32_t(VK_API_VERSION_1_3));
}

TEST_F(Vulkan12Context, NamesEveryMissingExtensionAndFeatureOn12) {
    g_fake.deviceVersion = VK_MAKE_API_VERSION(0, 1, 2, 199);
    HostFeatures none;
    auto r = Context::create(fakeInfo(none, {}, VK_API_VERSION_1_3));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::MissingFeature);
    const std::string& m = r.error().message;
    EXPECT_NE(m.find("used at Vulkan 1.2"), std::string::npos) << m;
    for (const char* ext : requiredDeviceExtensions(VK_API_VERSION_1_2))
        EXPECT_NE(m.find(ext), std::string::npos) << ext << " unnamed in: " << m;
    for (const char* feature :
         {"feature dynamicRendering (VkPhysicalDeviceDynamicRenderingFeaturesKHR",
          "feature synchronization2 (VkPhysicalDeviceSynchronization2FeaturesKHR",
          "feature extendedDynamicState (VkPhysicalDeviceExtendedDynamicStateFeaturesEXT",
          "feature extendedDynamicState2 (VkPhysicalDeviceExtendedDynamicState2FeaturesEXT"})
        EXPECT_NE(m.find(feature), std::string::npos) << feature << " unnamed in: " << m;
    EXPECT_TRUE(g_fake.deviceQueries.empty()) << "the device table is loaded only once everything is there";
}

TEST_F(Vulkan12Context, NamesEachMissingItemAlone) {
    g_fake.deviceVersion = VK_API_VERSION_1_2;
    const auto all = requiredDeviceExtensions(VK_API_VERSION_1_2);
    for (size_t skip = 0; skip < all.size(); ++skip) {
        std::vector<const char*> extensions;
        for (size_t i = 0; i < all.size(); ++i)
            if (i != skip) extensions.push_back(all[i]);
        HostFeatures features;
        features.allExtensionFeatures();
        auto r = Context::create(fakeInfo(features, extensions, VK_API_VERSION_1_2));
        ASSERT_FALSE(r) << "without " << all[skip];
        EXPECT_EQ(r.error().message, "device 'fake device' (used at Vulkan 1.2) lacks what Penumbra needs: " +
                                         std::string(all[skip]));
    }
    // Each extension feature struct missing in turn (the others linked and on).
    const char* names[] = {"dynamicRendering", "synchronization2", "extendedDynamicState", "extendedDynamicState2"};
    for (int skip = 0; skip < 4; ++skip) {
        HostFeatures features;
        features.allExtensionFeatures();
        VkBool32* bits[] = {&features.dynamicRendering.dynamicRendering, &features.sync2.synchronization2,
                            &features.eds.extendedDynamicState, &features.eds2.extendedDynamicState2};
        *bits[skip] = VK_FALSE;
        auto r = Context::create(fakeInfo(features, all, VK_API_VERSION_1_2));
        ASSERT_FALSE(r) << "without " << names[skip];
        const std::string& m = r.error().message;
        EXPECT_NE(m.find(std::string("feature ") + names[skip] + " ("), std::string::npos) << m;
        EXPECT_EQ(m.find("feature "), m.rfind("feature ")) << "only one item missing: " << m;
        EXPECT_EQ(m.find("VK_"), std::string::npos) << m;
    }
}

TEST_F(Vulkan12Context, Vulkan13FeaturesDoNotCountOn12) {
    // A 1.2 driver ignores VkPhysicalDeviceVulkan13Features, so Penumbra does too.
    g_fake.deviceVersion = VK_API_VERSION_1_2;
    HostFeatures features;
    features.v13.dynamicRendering = features.v13.synchronization2 = VK_TRUE;
    features.link(&features.v13);
    features.eds.extendedDynamicState = features.eds2.extendedDynamicState2 = VK_TRUE;
    features.link(&features.eds);
    features.link(&features.eds2);
    auto r = Context::create(fakeInfo(features, requiredDeviceExtensions(VK_API_VERSION_1_2), VK_API_VERSION_1_3));
    ASSERT_FALSE(r);
    const std::string& m = r.error().message;
    EXPECT_NE(m.find("feature dynamicRendering"), std::string::npos) << m;
    EXPECT_NE(m.find("feature synchronization2"), std::string::npos) << m;
    EXPECT_EQ(m.find("extendedDynamicState"), std::string::npos) << m;
    EXPECT_EQ(m.find("VK_"), std::string::npos) << m;
}

TEST_F(Vulkan12Context, RefusesVulkan11) {
    g_fake.deviceVersion = VK_MAKE_API_VERSION(0, 1, 1, 128);
    HostFeatures features;
    features.allExtensionFeatures();
    auto r = Context::create(fakeInfo(features, requiredDeviceExtensions(VK_API_VERSION_1_2), VK_API_VERSION_1_3));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::MissingFeature);
    const std::string& m = r.error().message;
    EXPECT_NE(m.find("Vulkan 1.2 with VK_KHR_dynamic_rendering, VK_KHR_synchronization2, "
                     "VK_EXT_extended_dynamic_state, VK_EXT_extended_dynamic_state2 and "
                     "VK_KHR_format_feature_flags2, or Vulkan 1.3 (the device has 1.1"),
              std::string::npos)
        << m;
}

TEST_F(Vulkan12Context, A12InstanceOnA13DeviceLoadsTheExtensionNamesOnly) {
    g_fake.deviceVersion = VK_MAKE_API_VERSION(0, 1, 3, 230);
    g_fake.coreNames = false;  // a driver that hides core 1.3 names from a 1.2 instance
    HostFeatures features;
    features.allExtensionFeatures();
    auto r = Context::create(fakeInfo(features, requiredDeviceExtensions(VK_API_VERSION_1_2), VK_API_VERSION_1_2));
    ASSERT_TRUE(r) << r.error().describe();
    const Context& ctx = **r;
    EXPECT_EQ(ctx.caps().effectiveApiVersion, uint32_t(VK_API_VERSION_1_2));
    EXPECT_EQ(ctx.caps().apiVersion, g_fake.deviceVersion);
    EXPECT_NE(ctx.vk().vkCmdBeginRendering, nullptr);
    EXPECT_NE(ctx.vk().vkQueueSubmit2, nullptr);
    EXPECT_NE(ctx.vk().vkCmdSetDepthBiasEnable, nullptr);
    for (const std::string& q : g_fake.deviceQueries) EXPECT_FALSE(among(q, kCoreNames)) << q << " asked for on 1.2";
    for (const char* s : kSuffixedNames)
        EXPECT_TRUE(asked(s)) << s << " not asked for on 1.2";
}

TEST_F(Vulkan12Context, The13PathLoadsTheCoreNamesOnly) {
    g_fake.deviceVersion = VK_MAKE_API_VERSION(0, 1, 3, 230);
    HostFeatures features;
    features.v13.dynamicRendering = features.v13.synchronization2 = VK_TRUE;
    features.link(&features.v13);
    // A driver without the core names: the 1.3 path fails naming the first, never falling back.
    g_fake.coreNames = false;
    auto failed = Context::create(fakeInfo(features, requiredDeviceExtensions(), VK_API_VERSION_1_3));
    ASSERT_FALSE(failed);
    EXPECT_EQ(failed.error().message, std::string("the device has no ") + kCoreNames[0]);
    for (const std::string& q : g_fake.deviceQueries)
        EXPECT_FALSE(among(q, kSuffixedNames)) << q << " asked for on 1.3";

    g_fake = {};
    g_fake.deviceVersion = VK_MAKE_API_VERSION(0, 1, 3, 230);
    auto r = Context::create(fakeInfo(features, requiredDeviceExtensions(), VK_API_VERSION_1_3));
    ASSERT_TRUE(r) << r.error().describe();
    EXPECT_EQ((*r)->caps().effectiveApiVersion, uint32_t(VK_API_VERSION_1_3));
    for (const std::string& q : g_fake.deviceQueries)
        EXPECT_FALSE(among(q, kSuffixedNames)) << q << " asked for on 1.3";
}

}  // namespace

#endif  // PENUMBRA_FAKE_DRIVER_TESTS
