#include "window.h"

#include "image_io.h"
#include "offscreen.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#include <GLFW/glfw3native.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>

#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace penumbra::tools {

namespace {

int fail(const std::string& message) {
    std::fprintf(stderr, "penumbra-view: %s\n", message.c_str());
    return 1;
}

struct Orbit {
    glm::dvec3 target{0};
    double distance = 5, yaw = 0, pitch = 0.3;
    static Orbit from(const Camera& c) {
        Orbit o;
        o.target = c.target;
        const glm::dvec3 d = c.position - c.target;
        o.distance = glm::length(d);
        o.yaw = std::atan2(d.x, d.z);
        o.pitch = std::asin(std::clamp(d.y / o.distance, -1.0, 1.0));
        return o;
    }
    void apply(Camera& c) const {
        const glm::dvec3 dir(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
        c.position = target + dir * distance;
        c.target = target;
        c.up = {0, 1, 0};
    }
};

struct State {
    Orbit orbit;
    bool dragging = false;
    double lastX = 0, lastY = 0;
    int technique = 2;  // 0 none, 1 hard, 2 pcf
    ShadowSettings shadows;
    uint32_t light = 0, camera = 0;
    bool cameraChanged = false;
    bool interacted = false;  // until the user moves the camera, the scene's camera is used as is
    bool paused = false;      // Space: an animated scene's time stands still
};

// Swapchain with images blitted into: one frame in flight, FIFO.
struct Swapchain {
    VkSwapchainKHR handle = VK_NULL_HANDLE;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent2D extent{};
    std::vector<VkImage> images;
};

Result<Swapchain> createSwapchain(const Context& ctx, VkSurfaceKHR surface, uint32_t w, uint32_t h) {
    VkSurfaceCapabilitiesKHR caps{};
    vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physicalDevice(), surface, &caps);
    uint32_t n = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice(), surface, &n, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(n);
    vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice(), surface, &n, formats.data());
    if (formats.empty()) return makeError(Errc::MissingFeature, "the window surface offers no formats");
    VkSurfaceFormatKHR chosen = formats[0];
    for (const VkSurfaceFormatKHR& f : formats)
        if (f.format == VK_FORMAT_B8G8R8A8_SRGB || f.format == VK_FORMAT_R8G8B8A8_SRGB) chosen = f;
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
        return makeError(Errc::MissingFeature, "swapchain images cannot be transfer destinations");
    Swapchain sc;
    sc.format = chosen.format;
    sc.extent = caps.currentExtent.width != UINT32_MAX ? caps.currentExtent : VkExtent2D{w, h};
    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = surface;
    info.minImageCount = std::max(caps.minImageCount, 2u);
    if (caps.maxImageCount) info.minImageCount = std::min(info.minImageCount, caps.maxImageCount);
    info.imageFormat = chosen.format;
    info.imageColorSpace = chosen.colorSpace;
    info.imageExtent = sc.extent;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    info.presentMode = VK_PRESENT_MODE_FIFO_KHR;
    info.clipped = VK_TRUE;
    if (VkResult r = vkCreateSwapchainKHR(ctx.device(), &info, nullptr, &sc.handle); r != VK_SUCCESS)
        return vulkanError(r, "vkCreateSwapchainKHR");
    vkGetSwapchainImagesKHR(ctx.device(), sc.handle, &n, nullptr);
    sc.images.resize(n);
    vkGetSwapchainImagesKHR(ctx.device(), sc.handle, &n, sc.images.data());
    return sc;
}

void imageBarrier(const Context& ctx, VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to, VkPipelineStageFlags2 srcStage,
                  VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = srcStage;
    b.srcAccessMask = srcAccess;
    b.dstStageMask = dstStage;
    b.dstAccessMask = dstAccess;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    ctx.vk().vkCmdPipelineBarrier2(cmd, &dep);
}

// Reads the window's pixels back from the X server (what is on screen), as linear-free sRGB
// bytes: the swapchain image is sRGB-encoded, so these compare with the headless PNG.
Result<Rgba8Image> captureWindow(GLFWwindow* window, uint32_t w, uint32_t h) {
    Display* display = glfwGetX11Display();
    const ::Window xw = glfwGetX11Window(window);
    if (!display || !xw) return makeError(Errc::MissingFeature, "--screenshot needs an X11 window");
    XSync(display, False);
    XImage* img = XGetImage(display, xw, 0, 0, w, h, AllPlanes, ZPixmap);
    if (!img) return makeError(Errc::Io, "XGetImage failed");
    Rgba8Image out;
    out.width = w;
    out.height = h;
    out.pixels.resize(size_t(w) * h * 4);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const unsigned long p = XGetPixel(img, int(x), int(y));
            uint8_t* d = &out.pixels[(size_t(y) * w + x) * 4];
            d[0] = uint8_t((p & img->red_mask) >> __builtin_ctzl(img->red_mask));
            d[1] = uint8_t((p & img->green_mask) >> __builtin_ctzl(img->green_mask));
            d[2] = uint8_t((p & img->blue_mask) >> __builtin_ctzl(img->blue_mask));
            d[3] = 255;
        }
    XDestroyImage(img);
    return out;
}

// `animation`: an animated scene's time and each light's map ("t 1.25 s RCR"), else empty.
std::string title(const State& s, const std::map<std::string, double>& ms, const std::string& animation) {
    static const char* names[3] = {"none", "hard", "pcf"};
    char buf[512];
    int n = std::snprintf(buf, sizeof buf, "penumbra-view  %s  %u^2  slope %.2f  offset %.2f  %s|", names[s.technique],
                          s.shadows.resolution, double(s.shadows.biasSlope), double(s.shadows.normalOffsetTexels),
                          animation.c_str());
    for (const auto& [pass, v] : ms)
        if (n > 0 && size_t(n) < sizeof buf) n += std::snprintf(buf + n, sizeof buf - size_t(n), "  %s %.2f ms", pass.c_str(), v);
    return buf;
}

}  // namespace

int runWindow(const Scene& startScene, const WindowOptions& o) {
    if (!glfwInit()) return fail("cannot initialise GLFW (is there a display? try xvfb-run)");
    struct GlfwGuard { ~GlfwGuard() { glfwTerminate(); } } glfwGuard;
    if (!glfwVulkanSupported()) return fail("GLFW finds no Vulkan loader");
    uint32_t extCount = 0;
    const char** exts = glfwGetRequiredInstanceExtensions(&extCount);
    StandaloneOptions options;
    options.validate = o.validate;
    for (uint32_t i = 0; i < extCount; ++i) options.instanceExtensions.push_back(exts[i]);
    options.deviceExtensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    auto device = StandaloneDevice::create(options);
    if (!device) return fail(device.error().describe());
    const Context& ctx = (*device)->context();

    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    GLFWwindow* window = glfwCreateWindow(int(o.width), int(o.height), "penumbra-view", nullptr, nullptr);
    if (!window) return fail("cannot open a window");
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    if (VkResult r = glfwCreateWindowSurface(ctx.instance(), window, nullptr, &surface); r != VK_SUCCESS)
        return fail("glfwCreateWindowSurface failed (" + std::to_string(r) + ")");
    VkBool32 present = VK_FALSE;
    vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physicalDevice(), ctx.queueFamily(), surface, &present);
    if (!present) return fail("the device's queue cannot present to this window");
    auto swapchain = createSwapchain(ctx, surface, o.width, o.height);
    if (!swapchain) return fail(swapchain.error().describe());
    RenderRequest rendering;
    rendering.toneMapper = o.toneMapper;
    Scene scene = startScene;  // an animated scene's current pose
    auto frames = FrameRenderer::create(**device, scene, swapchain->extent.width, swapchain->extent.height, false, true,
                                        VK_FORMAT_D32_SFLOAT, &rendering);
    if (!frames) return fail(frames.error().describe());

    State state;
    state.shadows = o.shadows;
    state.light = o.light;
    state.camera = o.camera;
    state.technique = !o.shadows.enabled ? 0 : o.shadows.filter == ShadowFilter::Hard ? 1 : 2;
    state.orbit = Orbit::from(scene.cameras[o.camera]);
    glfwSetWindowUserPointer(window, &state);
    glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int) {
        if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
        auto& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
        switch (key) {
        case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(w, GLFW_TRUE); break;
        case GLFW_KEY_1: s.technique = 0; break;
        case GLFW_KEY_2: s.technique = 1; break;
        case GLFW_KEY_3: s.technique = 2; break;
        case GLFW_KEY_LEFT_BRACKET: s.shadows.resolution = std::max(s.shadows.resolution / 2, 64u); break;
        case GLFW_KEY_RIGHT_BRACKET: s.shadows.resolution = std::min(s.shadows.resolution * 2, 8192u); break;
        case GLFW_KEY_MINUS: s.shadows.biasSlope -= 0.25f; break;
        case GLFW_KEY_EQUAL: s.shadows.biasSlope += 0.25f; break;
        case GLFW_KEY_COMMA: s.shadows.normalOffsetTexels = std::max(s.shadows.normalOffsetTexels - 0.25f, 0.0f); break;
        case GLFW_KEY_PERIOD: s.shadows.normalOffsetTexels += 0.25f; break;
        case GLFW_KEY_L: ++s.light; break;
        case GLFW_KEY_C: ++s.camera; s.cameraChanged = true; break;
        case GLFW_KEY_SPACE: s.paused = !s.paused; break;
        default: break;
        }
    });
    glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int button, int action, int) {
        auto& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
        if (button == GLFW_MOUSE_BUTTON_LEFT) s.dragging = action == GLFW_PRESS;
        glfwGetCursorPos(w, &s.lastX, &s.lastY);
    });
    glfwSetCursorPosCallback(window, [](GLFWwindow* w, double x, double y) {
        auto& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
        if (s.dragging) {
            s.orbit.yaw -= (x - s.lastX) * 0.01;
            s.orbit.pitch = std::clamp(s.orbit.pitch + (y - s.lastY) * 0.01, -1.5, 1.5);
            s.interacted = true;
        }
        s.lastX = x;
        s.lastY = y;
    });
    glfwSetScrollCallback(window, [](GLFWwindow* w, double, double dy) {
        auto& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
        s.orbit.distance *= std::pow(0.9, dy);
        s.interacted = true;
    });

    VkSemaphoreCreateInfo semInfo{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore acquired = VK_NULL_HANDLE, rendered = VK_NULL_HANDLE;
    vkCreateSemaphore(ctx.device(), &semInfo, nullptr, &acquired);
    vkCreateSemaphore(ctx.device(), &semInfo, nullptr, &rendered);
    VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    poolInfo.queueFamilyIndex = ctx.queueFamily();
    VkCommandPool pool = VK_NULL_HANDLE;
    vkCreateCommandPool(ctx.device(), &poolInfo, nullptr, &pool);
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = pool;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    vkAllocateCommandBuffers(ctx.device(), &alloc, &cmd);
    VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence = VK_NULL_HANDLE;
    vkCreateFence(ctx.device(), &fenceInfo, nullptr, &fence);

    std::map<std::string, std::vector<double>> history;
    int status = 0;
    const VkExtent2D extent = swapchain->extent;
    double playedSeconds = 0.0, lastClock = glfwGetTime();
    for (uint32_t frame = 0; !glfwWindowShouldClose(window) && (o.frames == 0 || frame < o.frames); ++frame) {
        glfwPollEvents();
        // The animation: the previous frame has completed (its fence), so the scene may be replaced.
        const double now = glfwGetTime();
        if (!state.paused) playedSeconds += now - lastClock;
        lastClock = now;
        const double sceneTime = o.startTime + (o.frames ? double(frame) * o.frameSeconds : playedSeconds);
        if (o.poseAt && frame > 0) {
            auto posed = o.poseAt(sceneTime);
            if (!posed) {
                status = fail(posed.error().describe());
                break;
            }
            if (poseChanged(scene, *posed)) {
                if (auto up = (*frames)->uploadScene(*posed); !up) {
                    status = fail(up.error().describe());
                    break;
                }
            }
            scene = std::move(*posed);
        }
        state.light %= uint32_t(scene.lights.size());
        if (state.cameraChanged) {
            state.camera %= uint32_t(scene.cameras.size());
            state.orbit = Orbit::from(scene.cameras[state.camera]);
            state.cameraChanged = false;
            state.interacted = false;
        }
        FrameView view;
        view.camera = scene.cameras[state.camera];
        if (state.interacted) state.orbit.apply(view.camera);
        view.width = extent.width;
        view.height = extent.height;
        const std::vector<Light> moreLights = o.singleLight ? std::vector<Light>{} : lightsBeside(scene, state.light);
        view.exposure = o.exposure > 0 ? o.exposure : autoExposure(scene, scene.lights[state.light], moreLights);
        ShadowSettings shadows = state.shadows;
        shadows.enabled = state.technique != 0;
        if (state.technique == 1) shadows.filter = ShadowFilter::Hard;
        else if (state.technique == 2 && shadows.filter == ShadowFilter::Hard) shadows.filter = ShadowFilter::Bilinear;

        uint32_t index = 0;
        if (VkResult r = vkAcquireNextImageKHR(ctx.device(), swapchain->handle, UINT64_MAX, acquired, VK_NULL_HANDLE, &index);
            r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) {
            status = fail("vkAcquireNextImageKHR failed (" + std::to_string(r) + ")");
            break;
        }
        vkResetCommandBuffer(cmd, 0);
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        vkBeginCommandBuffer(cmd, &begin);
        auto out = (*frames)->record(cmd, view, scene.lights[state.light], shadows, false, {}, o.planar, {}, moreLights);
        if (!out) {
            vkEndCommandBuffer(cmd);
            status = fail(out.error().describe());
            break;
        }
        const VkImage dst = swapchain->images[index];
        imageBarrier(ctx, cmd, dst, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_BLIT_BIT,
                     VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
        VkImageBlit region{};
        region.srcSubresource = region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.srcOffsets[1] = region.dstOffsets[1] = {int32_t(extent.width), int32_t(extent.height), 1};
        vkCmdBlitImage(cmd, (*frames)->target().image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, dst,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region, VK_FILTER_NEAREST);
        imageBarrier(ctx, cmd, dst, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_BLIT_BIT,
                     VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE);
        vkEndCommandBuffer(cmd);
        VkSemaphoreSubmitInfo waitInfo{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        waitInfo.semaphore = acquired;
        waitInfo.stageMask = VK_PIPELINE_STAGE_2_BLIT_BIT;
        VkSemaphoreSubmitInfo signalInfo{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        signalInfo.semaphore = rendered;
        signalInfo.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        VkCommandBufferSubmitInfo cmdInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
        cmdInfo.commandBuffer = cmd;
        VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
        submit.waitSemaphoreInfoCount = 1;
        submit.pWaitSemaphoreInfos = &waitInfo;
        submit.commandBufferInfoCount = 1;
        submit.pCommandBufferInfos = &cmdInfo;
        submit.signalSemaphoreInfoCount = 1;
        submit.pSignalSemaphoreInfos = &signalInfo;
        ctx.vk().vkQueueSubmit2(ctx.queue(), 1, &submit, fence);
        VkPresentInfoKHR presentInfo{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
        presentInfo.waitSemaphoreCount = 1;
        presentInfo.pWaitSemaphores = &rendered;
        presentInfo.swapchainCount = 1;
        presentInfo.pSwapchains = &swapchain->handle;
        presentInfo.pImageIndices = &index;
        vkQueuePresentKHR(ctx.queue(), &presentInfo);
        vkWaitForFences(ctx.device(), 1, &fence, VK_TRUE, UINT64_MAX);
        vkResetFences(ctx.device(), 1, &fence);
        std::map<std::string, double> medians;
        for (const PassTiming& t : (*frames)->timings()) {
            auto& h = history[t.pass];
            h.push_back(t.ms);
            if (h.size() > 30) h.erase(h.begin());
            std::vector<double> sorted = h;
            std::sort(sorted.begin(), sorted.end());
            medians[t.pass] = sorted[sorted.size() / 2];
        }
        std::string animation;
        if (o.poseAt) {
            char clock[32];
            std::snprintf(clock, sizeof clock, "t %.2f s ", sceneTime);
            animation = clock;
            for (const LightOutputs& l : out->lights) animation += !l.plan.rendered ? '-' : l.cached ? 'C' : 'R';
            animation += "  ";
        }
        glfwSetWindowTitle(window, title(state, medians, animation).c_str());
    }
    vkQueueWaitIdle(ctx.queue());
    if (status == 0 && !o.screenshot.empty()) {
        auto shot = captureWindow(window, extent.width, extent.height);
        if (!shot) status = fail(shot.error().describe());
        else if (auto w = writePng(o.screenshot, *shot); !w) status = fail(w.error().message);
    }
    vkDestroyFence(ctx.device(), fence, nullptr);
    vkDestroyCommandPool(ctx.device(), pool, nullptr);
    vkDestroySemaphore(ctx.device(), acquired, nullptr);
    vkDestroySemaphore(ctx.device(), rendered, nullptr);
    frames->reset();
    vkDestroySwapchainKHR(ctx.device(), swapchain->handle, nullptr);
    vkDestroySurfaceKHR(ctx.instance(), surface, nullptr);
    glfwDestroyWindow(window);
    if (status == 0 && (*device)->validationMessageCount() > 0)
        status = fail(std::to_string((*device)->validationMessageCount()) + " validation message(s)");
    return status;
}

}  // namespace penumbra::tools
