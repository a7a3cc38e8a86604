// A minimal host: it creates its own Vulkan instance and device, owns its geometry (interleaved
// position + normal), its colour and depth targets and its main-pass shader, and borrows Penumbra
// only for the light pass (penumbra::ShadowPass) and the GLSL lookups (penumbra_shadow.glsl).
// Three integration styles (docs/embedding.md):
//   --style graph     a) the host's main pass is one more pass of Penumbra's RenderGraph
//   --style barriers  b) no RenderGraph: ShadowPass::record() into the host's command buffer,
//                        state in and state out; the host writes its own barriers
//   --style camera    c) as b, with the host's own camera matrices: reversed-Z, an infinite far
//                        plane and sub-pixel jitter, given to Penumbra as a ShadowView
//   penumbra-embed-sample [--validate] [--frames N] [--out FILE.png] [--style S]
// With --validate, synchronization validation is on too. The descriptor set is written once: the
// map's view is stable. Exit status: 0 ok, 1 failure (including any validation message), 2 bad
// arguments.
#include <penumbra/context.h>
#include <penumbra/graph.h>
#include <penumbra/shadow_pass.h>

#include "spv/host_frag.h"
#include "spv/host_vert.h"

#include <glm/gtc/matrix_transform.hpp>
#include <stb_image_write.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

std::atomic<int> g_messages{0};
VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                         const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
    std::fprintf(stderr, "[validation] %s\n", data->pMessage);
    ++g_messages;
    return VK_FALSE;
}

#define CHECK(expr)                                                                       \
    do {                                                                                  \
        if (VkResult r_ = (expr); r_ != VK_SUCCESS) {                                     \
            std::fprintf(stderr, "penumbra-embed-sample: %s failed (%d)\n", #expr, int(r_)); \
            return 1;                                                                     \
        }                                                                                 \
    } while (0)

struct HostBuffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;
};

uint32_t memoryType(VkPhysicalDevice gpu, uint32_t bits, VkMemoryPropertyFlags want) {
    VkPhysicalDeviceMemoryProperties props;
    vkGetPhysicalDeviceMemoryProperties(gpu, &props);
    for (uint32_t i = 0; i < props.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (props.memoryTypes[i].propertyFlags & want) == want) return i;
    return UINT32_MAX;
}

VkResult makeBuffer(VkDevice dev, VkPhysicalDevice gpu, VkDeviceSize size, VkBufferUsageFlags usage, HostBuffer& out) {
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    if (VkResult r = vkCreateBuffer(dev, &info, nullptr, &out.buffer); r != VK_SUCCESS) return r;
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(dev, out.buffer, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = memoryType(gpu, req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    if (VkResult r = vkAllocateMemory(dev, &alloc, nullptr, &out.memory); r != VK_SUCCESS) return r;
    vkBindBufferMemory(dev, out.buffer, out.memory, 0);
    return vkMapMemory(dev, out.memory, 0, VK_WHOLE_SIZE, 0, &out.mapped);
}

struct HostImage {
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
};

VkResult makeImage(VkDevice dev, VkPhysicalDevice gpu, VkFormat format, uint32_t w, uint32_t h, VkImageUsageFlags usage,
                   VkImageAspectFlags aspect, HostImage& out) {
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {w, h, 1};
    info.mipLevels = info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.usage = usage;
    if (VkResult r = vkCreateImage(dev, &info, nullptr, &out.image); r != VK_SUCCESS) return r;
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(dev, out.image, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = memoryType(gpu, req.memoryTypeBits, 0);
    if (VkResult r = vkAllocateMemory(dev, &alloc, nullptr, &out.memory); r != VK_SUCCESS) return r;
    vkBindImageMemory(dev, out.image, out.memory, 0);
    VkImageViewCreateInfo v{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    v.image = out.image;
    v.viewType = VK_IMAGE_VIEW_TYPE_2D;
    v.format = format;
    v.subresourceRange = {aspect, 0, 1, 0, 1};
    return vkCreateImageView(dev, &v, nullptr, &out.view);
}

// Host geometry: a ground quad and a unit cube, interleaved position + normal.
struct Vertex { float p[3], n[3]; };
void appendBox(std::vector<Vertex>& v, std::vector<uint16_t>& idx, glm::vec3 c, glm::vec3 h) {
    const glm::vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const glm::vec3& n : normals) {
        const glm::vec3 u = std::abs(n.y) > 0.5f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        const glm::vec3 w = glm::cross(n, u);
        const auto base = uint16_t(v.size());
        const float s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (const auto& k : s) {
            const glm::vec3 p = c + (n + u * k[0] + w * k[1]) * h;
            v.push_back({{p.x, p.y, p.z}, {n.x, n.y, n.z}});
        }
        const glm::vec3 a(v[base].p[0], v[base].p[1], v[base].p[2]), b(v[base + 1].p[0], v[base + 1].p[1], v[base + 1].p[2]),
            d(v[base + 2].p[0], v[base + 2].p[1], v[base + 2].p[2]);
        if (glm::dot(glm::cross(b - a, d - a), n) > 0) idx.insert(idx.end(), {base, uint16_t(base + 1), uint16_t(base + 2), base, uint16_t(base + 2), uint16_t(base + 3)});
        else idx.insert(idx.end(), {base, uint16_t(base + 2), uint16_t(base + 1), base, uint16_t(base + 3), uint16_t(base + 2)});
    }
}

struct HostUniforms {
    glm::mat4 clipFromWorld;
    glm::vec4 cameraPosition;
    glm::vec4 toLight;
    penumbra::ShadowUniforms shadow;
};

enum class Style { Graph, Barriers, Camera };

// The host's camera: a penumbra::Camera for style a and b, its own matrices for style c
// (reversed-Z, infinite far plane, a different sub-pixel jitter each frame).
glm::dmat4 hostProjection(Style style, const penumbra::Camera& c, uint32_t w, uint32_t h, uint32_t frame) {
    if (style != Style::Camera) return penumbra::projectionMatrix(c, double(w) / h);
    const double f = 1.0 / std::tan(c.yfov * 0.5), aspect = double(w) / h;
    glm::dmat4 p(0.0);
    p[0][0] = f / aspect;
    p[1][1] = -f;                        // Vulkan: y down
    p[2][3] = -1.0;
    p[3][2] = c.znear;                   // depth = znear / z: 1 at the near plane, 0 at infinity
    const double jx = (double(frame % 4) - 1.5) * 0.25, jy = (double(frame / 4 % 4) - 1.5) * 0.25;  // in pixels
    p[2][0] = 2.0 * jx / w;
    p[2][1] = 2.0 * jy / h;
    return p;
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = srcStage;
    b.srcAccessMask = srcAccess;
    b.dstStageMask = dstStage;
    b.dstAccessMask = dstAccess;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, 0, 1, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
}

}  // namespace

int main(int argc, char** argv) {
    bool validate = false;
    uint32_t frames = 3;
    std::string out = "embed.png";
    Style style = Style::Graph;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const std::string next = i + 1 < argc ? argv[i + 1] : "";
        if (a == "--validate") validate = true;
        else if (a == "--frames" && i + 1 < argc) frames = uint32_t(std::max(1, std::atoi(argv[++i])));
        else if (a == "--out" && i + 1 < argc) out = argv[++i];
        else if (a == "--style" && (next == "graph" || next == "barriers" || next == "camera")) {
            style = next == "graph" ? Style::Graph : next == "barriers" ? Style::Barriers : Style::Camera;
            ++i;
        } else {
            std::fprintf(stderr, "penumbra-embed-sample: bad argument '%s'; usage: penumbra-embed-sample [--validate] "
                                 "[--frames N] [--out FILE.png] [--style graph|barriers|camera]\n", a.c_str());
            return 2;
        }
    }
    const uint32_t W = 640, H = 360;

    // ---- The host's own instance and device ----
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.apiVersion = VK_API_VERSION_1_3;
    const char* layers[] = {"VK_LAYER_KHRONOS_validation"};
    const char* instanceExts[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
    VkInstanceCreateInfo ii{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ii.pApplicationInfo = &app;
    ii.enabledLayerCount = validate ? 1 : 0;
    ii.ppEnabledLayerNames = layers;
    ii.enabledExtensionCount = validate ? 1 : 0;
    ii.ppEnabledExtensionNames = instanceExts;
    const VkValidationFeatureEnableEXT syncValidation = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
    VkValidationFeaturesEXT validationFeatures{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    validationFeatures.enabledValidationFeatureCount = 1;
    validationFeatures.pEnabledValidationFeatures = &syncValidation;
    if (validate) ii.pNext = &validationFeatures;
    VkInstance instance;
    CHECK(vkCreateInstance(&ii, nullptr, &instance));
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    if (validate) {
        VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
        mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
        mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;  // every type: drivers report as GENERAL
        mi.pfnUserCallback = onMessage;
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
        CHECK(create(instance, &mi, nullptr, &messenger));
    }
    uint32_t count = 1;
    VkPhysicalDevice gpu = VK_NULL_HANDLE;
    vkEnumeratePhysicalDevices(instance, &count, &gpu);
    if (!gpu) {
        std::fprintf(stderr, "penumbra-embed-sample: no Vulkan device\n");
        return 1;
    }
    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    v13.dynamicRendering = VK_TRUE;
    v13.synchronization2 = VK_TRUE;
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v13};
    features.features.depthClamp = VK_TRUE;
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qi.queueCount = 1;
    qi.pQueuePriorities = &priority;  // family 0: graphics on lavapipe and most drivers
    const std::span<const char* const> penumbraExts = penumbra::requiredDeviceExtensions();
    VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &qi;
    di.enabledExtensionCount = uint32_t(penumbraExts.size());
    di.ppEnabledExtensionNames = penumbraExts.data();
    VkDevice dev;
    CHECK(vkCreateDevice(gpu, &di, nullptr, &dev));
    VkQueue queue;
    vkGetDeviceQueue(dev, 0, 0, &queue);

    // ---- Penumbra borrows the host's handles ----
    penumbra::ContextCreateInfo ci;
    ci.instance = instance;
    ci.physicalDevice = gpu;
    ci.device = dev;
    ci.queueFamily = 0;
    ci.queue = queue;
    ci.getInstanceProcAddr = vkGetInstanceProcAddr;
    ci.enabledFeatures = &features;
    ci.enabledDeviceExtensions = penumbraExts;
    auto ctx = penumbra::Context::create(ci);
    if (!ctx) {
        std::fprintf(stderr, "penumbra-embed-sample: %s\n", ctx.error().describe().c_str());
        return 1;
    }
    auto shadowPass = penumbra::ShadowPass::create(**ctx);
    if (!shadowPass) {
        std::fprintf(stderr, "penumbra-embed-sample: %s\n", shadowPass.error().describe().c_str());
        return 1;
    }

    // ---- Host resources ----
    std::vector<Vertex> vertices;
    std::vector<uint16_t> indices;
    appendBox(vertices, indices, {0, -0.05f, 0}, {4, 0.05f, 4});   // ground slab
    const uint32_t groundIndices = uint32_t(indices.size());
    appendBox(vertices, indices, {0, 0.5f, 0}, {0.5f, 0.5f, 0.5f}); // cube
    HostBuffer vb, ib, ub, readback;
    CHECK(makeBuffer(dev, gpu, vertices.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, vb));
    CHECK(makeBuffer(dev, gpu, indices.size() * 2, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, ib));
    CHECK(makeBuffer(dev, gpu, sizeof(HostUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, ub));
    CHECK(makeBuffer(dev, gpu, VkDeviceSize(W) * H * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, readback));
    std::memcpy(vb.mapped, vertices.data(), vertices.size() * sizeof(Vertex));
    std::memcpy(ib.mapped, indices.data(), indices.size() * 2);
    HostImage color, depth;
    CHECK(makeImage(dev, gpu, VK_FORMAT_R8G8B8A8_SRGB, W, H, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                    VK_IMAGE_ASPECT_COLOR_BIT, color));
    CHECK(makeImage(dev, gpu, VK_FORMAT_D32_SFLOAT, W, H, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT,
                    depth));  // styles b and c: the host's own depth buffer

    // The host's pipeline: one classic descriptor set (uniforms, map twice), push constants.
    const VkDescriptorSetLayoutBinding bindings[3] = {
        {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
        {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
        {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr}};
    VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    sli.bindingCount = 3;
    sli.pBindings = bindings;
    VkDescriptorSetLayout setLayout;
    CHECK(vkCreateDescriptorSetLayout(dev, &sli, nullptr, &setLayout));
    const VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, 80};
    VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pli.setLayoutCount = 1;
    pli.pSetLayouts = &setLayout;
    pli.pushConstantRangeCount = 1;
    pli.pPushConstantRanges = &push;
    VkPipelineLayout layout;
    CHECK(vkCreatePipelineLayout(dev, &pli, nullptr, &layout));
    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1}, {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 2}};
    VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dpi.maxSets = 1;
    dpi.poolSizeCount = 2;
    dpi.pPoolSizes = sizes;
    VkDescriptorPool pool;
    CHECK(vkCreateDescriptorPool(dev, &dpi, nullptr, &pool));
    VkDescriptorSetAllocateInfo dsa{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    dsa.descriptorPool = pool;
    dsa.descriptorSetCount = 1;
    dsa.pSetLayouts = &setLayout;
    VkDescriptorSet set;
    CHECK(vkAllocateDescriptorSets(dev, &dsa, &set));

    VkShaderModule modules[2];
    const std::span<const uint32_t> code[2] = {host_vert_spv, host_frag_spv};
    for (int i = 0; i < 2; ++i) {
        VkShaderModuleCreateInfo smi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
        smi.codeSize = code[i].size_bytes();
        smi.pCode = code[i].data();
        CHECK(vkCreateShaderModule(dev, &smi, nullptr, &modules[i]));
    }
    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, modules[0], "main", nullptr},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, modules[1], "main", nullptr}};
    const VkVertexInputBindingDescription vbind{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription vattr[2] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}};
    VkPipelineVertexInputStateCreateInfo vin{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vin.vertexBindingDescriptionCount = 1;
    vin.pVertexBindingDescriptions = &vbind;
    vin.vertexAttributeDescriptionCount = 2;
    vin.pVertexAttributeDescriptions = vattr;
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    const VkViewport viewport{0, 0, float(W), float(H), 0, 1};
    const VkRect2D scissor{{0, 0}, {W, H}};
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = vp.scissorCount = 1;
    vp.pViewports = &viewport;
    vp.pScissors = &scissor;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.cullMode = VK_CULL_MODE_BACK_BIT;
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = style == Style::Camera ? VK_COMPARE_OP_GREATER : VK_COMPARE_OP_LESS;  // reversed-Z: near is 1
    VkPipelineColorBlendAttachmentState cba{};
    cba.colorWriteMask = 0xf;
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = 1;
    cb.pAttachments = &cba;
    const VkFormat colorFormat = VK_FORMAT_R8G8B8A8_SRGB, depthFormat = VK_FORMAT_D32_SFLOAT;
    VkPipelineRenderingCreateInfo ri{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    ri.colorAttachmentCount = 1;
    ri.pColorAttachmentFormats = &colorFormat;
    ri.depthAttachmentFormat = depthFormat;
    VkGraphicsPipelineCreateInfo gpi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &ri};
    gpi.stageCount = 2;
    gpi.pStages = stages;
    gpi.pVertexInputState = &vin;
    gpi.pInputAssemblyState = &ia;
    gpi.pViewportState = &vp;
    gpi.pRasterizationState = &rs;
    gpi.pMultisampleState = &ms;
    gpi.pDepthStencilState = &ds;
    gpi.pColorBlendState = &cb;
    gpi.layout = layout;
    VkPipeline pipeline;
    CHECK(vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &gpi, nullptr, &pipeline));
    for (VkShaderModule m : modules) vkDestroyShaderModule(dev, m, nullptr);

    VkCommandPoolCreateInfo cpi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    cpi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    VkCommandPool cmdPool;
    CHECK(vkCreateCommandPool(dev, &cpi, nullptr, &cmdPool));
    VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    cai.commandPool = cmdPool;
    cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cai.commandBufferCount = 1;
    VkCommandBuffer cmd;
    CHECK(vkAllocateCommandBuffers(dev, &cai, &cmd));

    // ---- What Penumbra needs to know: the light, the casters in the host's buffers, bounds ----
    penumbra::Light sun;
    sun.direction = glm::normalize(glm::dvec3(0.4, -1.0, 0.3));
    penumbra::ShadowCaster caster;
    caster.positions = vb.buffer;
    caster.positionStride = sizeof(Vertex);  // interleaved: Penumbra reads only the positions
    caster.indices = ib.buffer;
    caster.indexType = VK_INDEX_TYPE_UINT16;
    caster.count = uint32_t(indices.size());
    penumbra::ShadowScene bounds;
    bounds.casters.add({-4, -0.1, -4});
    bounds.casters.add({4, 1, 4});
    bounds.receivers = bounds.casters;
    penumbra::Camera camera;
    camera.position = {2.6, 2.2, 3.2};
    camera.target = {0, 0.3, 0};
    camera.znear = 0.1;
    camera.zfar = 30;
    penumbra::ShadowSettings settings;  // Penumbra's defaults

    // The host draws its scene the same way in every style.
    auto drawScene = [&](VkCommandBuffer c) {
        vkCmdBindPipeline(c, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
        vkCmdBindDescriptorSets(c, VK_PIPELINE_BIND_POINT_GRAPHICS, layout, 0, 1, &set, 0, nullptr);
        const VkDeviceSize zero = 0;
        vkCmdBindVertexBuffers(c, 0, 1, &vb.buffer, &zero);
        vkCmdBindIndexBuffer(c, ib.buffer, 0, VK_INDEX_TYPE_UINT16);
        struct { glm::mat4 model; glm::vec4 color; } draw{glm::mat4(1.0f), {0.8f, 0.8f, 0.78f, 1}};
        vkCmdPushConstants(c, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof draw, &draw);
        vkCmdDrawIndexed(c, groundIndices, 1, 0, 0, 0);
        draw.color = {0.85f, 0.45f, 0.3f, 1};
        vkCmdPushConstants(c, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof draw, &draw);
        vkCmdDrawIndexed(c, uint32_t(indices.size()) - groundIndices, 1, groundIndices, 0, 0);
    };
    // The descriptor set is written when the map's view changes: once, since the view is stable.
    VkImageView boundView = VK_NULL_HANDLE;
    uint32_t descriptorWrites = 0;
    auto bindMap = [&](VkImageView mapView) {
        if (mapView == boundView) return;
        const VkDescriptorBufferInfo ubo{ub.buffer, 0, sizeof(HostUniforms)};
        const VkDescriptorImageInfo cmpInfo{(*shadowPass)->compareSampler(settings), mapView, VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
        const VkDescriptorImageInfo depthInfo{(*shadowPass)->depthSampler(), mapView, VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
        VkWriteDescriptorSet w[3]{};
        for (int i = 0; i < 3; ++i) {
            w[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            w[i].dstSet = set;
            w[i].dstBinding = uint32_t(i);
            w[i].descriptorCount = 1;
            w[i].descriptorType = i == 0 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        }
        w[0].pBufferInfo = &ubo;
        w[1].pImageInfo = &cmpInfo;
        w[2].pImageInfo = &depthInfo;
        vkUpdateDescriptorSets(dev, 3, w, 0, nullptr);  // no frame that uses the set is in flight
        boundView = mapView;
        ++descriptorWrites;
    };

    auto graphOwner = std::make_unique<penumbra::RenderGraph>(&**ctx);
    penumbra::RenderGraph& graph = *graphOwner;
    penumbra::ShadowLightRequest sunRequest;
    sunRequest.id = 1;  // the host's stable id for its sun
    sunRequest.light = sun;
    sunRequest.settings = settings;
    sunRequest.scene = bounds;
    sunRequest.casters = std::span(&caster, 1);
    sunRequest.castersVersion = 1;
    for (uint32_t frame = 0; frame < frames; ++frame) {
        // Plan: the view exactly as the host renders it.
        const glm::dmat4 proj = hostProjection(style, camera, W, H, frame);
        penumbra::ShadowView view;
        view.viewFromWorld = penumbra::viewMatrix(camera);
        view.clipFromView = proj;
        view.width = W;
        view.height = H;
        view.maxShadowDistance = camera.zfar;  // where an infinite projection's shadows end
        (*shadowPass)->beginFrame(frame);
        auto planned = (*shadowPass)->plan(view, sunRequest);
        if (!planned) {
            std::fprintf(stderr, "penumbra-embed-sample: %s\n", planned.error().describe().c_str());
            return 1;
        }
        const penumbra::ShadowLightOutputs& shadow = **planned;
        if (!shadow.plan.rendered) {
            std::fprintf(stderr, "penumbra-embed-sample: the sun got no map: %s\n", shadow.plan.reason.c_str());
            return 1;
        }
        HostUniforms u{};
        u.clipFromWorld = glm::mat4(proj * glm::lookAtRH(glm::dvec3(0.0), camera.target - camera.position, camera.up));
        u.cameraPosition = glm::vec4(glm::vec3(camera.position), 1);
        u.toLight = glm::vec4(glm::vec3(-sun.direction), 0);
        u.shadow = shadow.uniforms;
        std::memcpy(ub.mapped, &u, sizeof u);
        bindMap(shadow.view);

        vkResetCommandBuffer(cmd, 0);
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        vkBeginCommandBuffer(cmd, &begin);
        if (style == Style::Graph) {
            // a) The host's main pass as one more pass of Penumbra's graph, which plans the barriers.
            graph.reset();
            penumbra::ImportedImageDesc target;
            target.image = color.image;
            target.view = color.view;
            target.format = colorFormat;
            target.width = W;
            target.height = H;
            target.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
            target.final = {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
            const penumbra::ImageHandle colorHandle = graph.importImage("host.color", target);
            (*shadowPass)->addPasses(graph);
            graph.addPass(
                "host.main",
                [&](penumbra::PassBuilder& b) {
                    penumbra::AttachmentOptions clear;
                    clear.clear.color = {{0.6f, 0.7f, 0.85f, 1.0f}};
                    b.writeColor(colorHandle, clear);
                    penumbra::AttachmentOptions depthClear;
                    depthClear.clear.depthStencil = {1.0f, 0};
                    depthClear.store = false;
                    b.writeDepth(b.createImage("host.depth", {depthFormat, W, H}), depthClear);
                    b.read(shadow.map, penumbra::ImageRead::CompareSampled, penumbra::kStageFragment);
                },
                [&](penumbra::PassContext& pc) { drawScene(pc.cmd()); });
            if (auto c = graph.compile(); !c) {
                std::fprintf(stderr, "penumbra-embed-sample: %s\n", c.error().describe().c_str());
                return 1;
            }
            if (auto e = graph.execute(cmd); !e) {
                std::fprintf(stderr, "penumbra-embed-sample: %s\n", e.error().describe().c_str());
                return 1;
            }
        } else {
            // b, c) No graph: Penumbra records its light pass, leaving the map in kLeftState (sampled
            // by fragment shaders); the host's own barriers do the rest.
            if (auto r = (*shadowPass)->record(cmd); !r) {
                std::fprintf(stderr, "penumbra-embed-sample: %s\n", r.error().describe().c_str());
                return 1;
            }
            imageBarrier(cmd, color.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                         VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
            imageBarrier(cmd, depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                         VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT, VK_ACCESS_2_NONE,
                         VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                         VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
            VkRenderingAttachmentInfo colorAtt{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
            colorAtt.imageView = color.view;
            colorAtt.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
            colorAtt.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
            colorAtt.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
            colorAtt.clearValue.color = {{0.6f, 0.7f, 0.85f, 1.0f}};
            VkRenderingAttachmentInfo depthAtt{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
            depthAtt.imageView = depth.view;
            depthAtt.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
            depthAtt.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
            depthAtt.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
            depthAtt.clearValue.depthStencil = {style == Style::Camera ? 0.0f : 1.0f, 0};  // reversed-Z clears to 0
            VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
            rendering.renderArea = {{0, 0}, {W, H}};
            rendering.layerCount = 1;
            rendering.colorAttachmentCount = 1;
            rendering.pColorAttachments = &colorAtt;
            rendering.pDepthAttachment = &depthAtt;
            vkCmdBeginRendering(cmd, &rendering);
            drawScene(cmd);
            vkCmdEndRendering(cmd);
            imageBarrier(cmd, color.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                         VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
        }
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {W, H, 1};
        vkCmdCopyImageToBuffer(cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer, 1, &region);
        vkEndCommandBuffer(cmd);
        VkCommandBufferSubmitInfo cbi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
        cbi.commandBuffer = cmd;
        VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
        submit.commandBufferInfoCount = 1;
        submit.pCommandBufferInfos = &cbi;
        CHECK(vkQueueSubmit2(queue, 1, &submit, VK_NULL_HANDLE));
        CHECK(vkQueueWaitIdle(queue));
        std::printf("frame %u: %s%s\n", frame, shadow.plan.reason.c_str(), shadow.cached ? " (cached, no light pass)" : "");
    }
    std::printf("descriptor set writes: %u over %u frames; shadow map allocations: %llu\n", descriptorWrites, frames,
                static_cast<unsigned long long>((*shadowPass)->mapAllocations()));

    // The cube's shadow falls on the grey ground away from the sun: count dark grey pixels
    // (lit ground encodes near 220 in sRGB, shadowed ground near 100; the cube is orange).
    const auto* px = static_cast<const uint8_t*>(readback.mapped);
    size_t dark = 0;
    for (size_t i = 0; i < size_t(W) * H; ++i)
        dark += px[i * 4] < 150 && std::abs(int(px[i * 4]) - int(px[i * 4 + 2])) < 12;
    std::printf("dark pixels: %zu\n", dark);
    const bool written = stbi_write_png(out.c_str(), int(W), int(H), 4, px, int(W * 4)) != 0;

    vkDeviceWaitIdle(dev);
    graphOwner.reset();  // the graph's transients go before the device
    shadowPass->reset();
    vkDestroyPipeline(dev, pipeline, nullptr);
    vkDestroyPipelineLayout(dev, layout, nullptr);
    vkDestroyDescriptorPool(dev, pool, nullptr);
    vkDestroyDescriptorSetLayout(dev, setLayout, nullptr);
    vkDestroyCommandPool(dev, cmdPool, nullptr);
    for (HostImage* image : {&color, &depth}) {
        vkDestroyImageView(dev, image->view, nullptr);
        vkDestroyImage(dev, image->image, nullptr);
        vkFreeMemory(dev, image->memory, nullptr);
    }
    for (HostBuffer* b : {&vb, &ib, &ub, &readback}) {
        vkDestroyBuffer(dev, b->buffer, nullptr);
        vkFreeMemory(dev, b->memory, nullptr);
    }
    return [&] {
        ctx->reset();
        vkDestroyDevice(dev, nullptr);
        if (messenger) {
            auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
            destroy(instance, messenger, nullptr);
        }
        vkDestroyInstance(instance, nullptr);
        if (!written) {
            std::fprintf(stderr, "penumbra-embed-sample: cannot write %s\n", out.c_str());
            return 1;
        }
        if (g_messages > 0) {
            std::fprintf(stderr, "penumbra-embed-sample: %d validation message(s)\n", g_messages.load());
            return 1;
        }
        if (descriptorWrites != 1) {
            std::fprintf(stderr, "penumbra-embed-sample: the descriptor set was written %u times (the map view must be stable)\n",
                         descriptorWrites);
            return 1;
        }
        if (dark < 500) {
            std::fprintf(stderr, "penumbra-embed-sample: the cube's shadow is missing (%zu dark pixels)\n", dark);
            return 1;
        }
        return 0;
    }();
}
