#include <penumbra/forward.h>
#include <penumbra/shader_interface.h>

#include "shaders.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cstring>

namespace penumbra {

namespace {

// std140 mirror of FrameUniforms in shaders/include/penumbra_common.glsl.
struct FrameUniforms {
    glm::mat4 clipFromWorld;
    glm::mat4 lightClipFromWorld;
    glm::vec4 wsLightDir;
    glm::vec4 lightColor;
    glm::vec4 ambient;
    glm::vec4 shadowParams;
    glm::vec4 shadowColor;
};

struct DrawPush {
    glm::mat4 worldFromObject;
    glm::vec4 baseColor;
};
static_assert(sizeof(DrawPush) == PENUMBRA_PUSH_CONSTANT_BYTES);

struct Vertex {
    glm::vec3 position;
    glm::vec3 normal;
};

struct PipelineDesc {
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE;
    VkFormat color = VK_FORMAT_UNDEFINED, depth = VK_FORMAT_UNDEFINED;
    bool depthBias = false, depthClamp = false, normals = true;
};

Result<VkPipeline> createPipeline(const Context& ctx, const PipelineDesc& d, const std::string& name) {
    VkPipelineShaderStageCreateInfo stages[2]{};
    stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, d.vert, "main", nullptr};
    stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, d.frag, "main", nullptr};
    const VkVertexInputBindingDescription binding{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attrs[2] = {
        {PENUMBRA_LOCATION_POSITION, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
        {PENUMBRA_LOCATION_NORMAL, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)}};
    VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertexInput.vertexBindingDescriptionCount = 1;
    vertexInput.pVertexBindingDescriptions = &binding;
    vertexInput.vertexAttributeDescriptionCount = d.normals ? 2 : 1;
    vertexInput.pVertexAttributeDescriptions = attrs;
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.depthClampEnable = d.depthClamp;
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = VK_CULL_MODE_NONE;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.depthBiasEnable = d.depthBias;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = VK_TRUE;
    depth.depthWriteEnable = VK_TRUE;
    depth.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    VkPipelineColorBlendAttachmentState blendAttachment{};
    blendAttachment.colorWriteMask = 0xf;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = d.color != VK_FORMAT_UNDEFINED ? 1 : 0;
    blend.pAttachments = &blendAttachment;
    const VkDynamicState dynamics[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR,
                                       VK_DYNAMIC_STATE_DEPTH_BIAS};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = d.depthBias ? 3 : 2;
    dynamic.pDynamicStates = dynamics;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = d.color != VK_FORMAT_UNDEFINED ? 1 : 0;
    rendering.pColorAttachmentFormats = &d.color;
    rendering.depthAttachmentFormat = d.depth;
    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
    info.stageCount = d.frag ? 2 : 1;
    info.pStages = stages;
    info.pVertexInputState = &vertexInput;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth;
    info.pColorBlendState = &blend;
    info.pDynamicState = &dynamic;
    info.layout = d.layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreateGraphicsPipelines(ctx.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline);
        r != VK_SUCCESS)
        return vulkanError(r, "vkCreateGraphicsPipelines(" + name + ")");
    ctx.setName(pipeline, VK_OBJECT_TYPE_PIPELINE, name);
    return pipeline;
}

Result<VkDescriptorSetLayout> createSetLayout(const Context& ctx, bool shadowMap, const char* name) {
    const VkDescriptorSetLayoutBinding bindings[2] = {
        {PENUMBRA_BINDING_FRAME_UBO, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
         VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
        {PENUMBRA_BINDING_SHADOW_MAP, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr}};
    VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    info.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
    info.bindingCount = shadowMap ? 2 : 1;
    info.pBindings = bindings;
    VkDescriptorSetLayout layout = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreateDescriptorSetLayout(ctx.device(), &info, nullptr, &layout); r != VK_SUCCESS)
        return vulkanError(r, std::string("vkCreateDescriptorSetLayout(") + name + ")");
    ctx.setName(layout, VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, name);
    return layout;
}

Result<VkPipelineLayout> createLayout(const Context& ctx, VkDescriptorSetLayout set, uint32_t pushBytes,
                                      VkShaderStageFlags pushStages, const char* name) {
    VkPushConstantRange range{pushStages, 0, pushBytes};
    VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    info.setLayoutCount = set ? 1 : 0;
    info.pSetLayouts = &set;
    info.pushConstantRangeCount = 1;
    info.pPushConstantRanges = &range;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreatePipelineLayout(ctx.device(), &info, nullptr, &layout); r != VK_SUCCESS)
        return vulkanError(r, std::string("vkCreatePipelineLayout(") + name + ")");
    ctx.setName(layout, VK_OBJECT_TYPE_PIPELINE_LAYOUT, name);
    return layout;
}

Result<VkSampler> createShadowSampler(const Context& ctx, bool linear, const char* name) {
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = info.minFilter = linear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    info.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    info.addressModeU = info.addressModeV = info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    info.compareEnable = VK_TRUE;
    info.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;  // lit when the receiver is not behind the map
    info.maxLod = 0.0f;
    VkSampler sampler = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreateSampler(ctx.device(), &info, nullptr, &sampler); r != VK_SUCCESS)
        return vulkanError(r, std::string("vkCreateSampler(") + name + ")");
    ctx.setName(sampler, VK_OBJECT_TYPE_SAMPLER, name);
    return sampler;
}

template <class T>
T take(Result<T>&& r, Error& err) {
    if (!r) {
        if (err.message.empty()) err = r.error();
        return T{};
    }
    return *r;
}

}  // namespace

glm::dmat4 fitDirectionalLight(const glm::dvec3& direction, const Bounds& bounds) {
    const glm::dvec3 d = glm::normalize(direction);
    const glm::dvec3 up = std::abs(d.y) > 0.99 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 center = bounds.center();
    const glm::dmat4 view = glm::lookAtRH(center - d, center, up);
    glm::dvec3 lo(1e300), hi(-1e300);
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 corner((i & 1) ? bounds.max.x : bounds.min.x, (i & 2) ? bounds.max.y : bounds.min.y,
                                (i & 4) ? bounds.max.z : bounds.min.z);
        const glm::dvec3 ls = glm::dvec3(view * glm::dvec4(corner, 1.0));
        lo = glm::min(lo, ls);
        hi = glm::max(hi, ls);
    }
    // Right-handed light view looks down -z: near = -hi.z, far = -lo.z.
    const glm::dmat4 proj = glm::orthoRH_ZO(lo.x, hi.x, lo.y, hi.y, -hi.z, -lo.z);
    return proj * view;
}

Result<std::unique_ptr<ForwardRenderer>> ForwardRenderer::create(const Context& ctx, const ForwardRendererInfo& info) {
    std::unique_ptr<ForwardRenderer> r(new ForwardRenderer(ctx));
    if (auto ok = r->init(info); !ok) return std::unexpected(ok.error());
    return r;
}

Result<void> ForwardRenderer::init(const ForwardRendererInfo& info) {
    info_ = info;
    PENUMBRA_CHECK(info.framesInFlight >= 1, "ForwardRendererInfo::framesInFlight must be at least 1");
    Error err;
    setLayoutLit_ = take(createSetLayout(ctx_, false, "penumbra.forward.set"), err);
    setLayoutShadowed_ = take(createSetLayout(ctx_, true, "penumbra.forward.set.shadowed"), err);
    const VkShaderStageFlags both = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    layoutLit_ = take(createLayout(ctx_, setLayoutLit_, sizeof(DrawPush), both, "penumbra.forward.layout"), err);
    layoutShadowed_ = take(createLayout(ctx_, setLayoutShadowed_, sizeof(DrawPush), both, "penumbra.forward.layout.shadowed"), err);
    layoutDepth_ = take(createLayout(ctx_, VK_NULL_HANDLE, sizeof(glm::mat4), VK_SHADER_STAGE_VERTEX_BIT, "penumbra.depth.layout"), err);
    shadowSamplerLinear_ = take(createShadowSampler(ctx_, true, "penumbra.shadow.sampler.linear"), err);
    shadowSamplerNearest_ = take(createShadowSampler(ctx_, false, "penumbra.shadow.sampler.nearest"), err);
    if (!err.message.empty()) return std::unexpected(err);

    VkShaderModule vert = take(shaders::createModule(ctx_, shaders::Id::LitVert, "lit.vert"), err);
    VkShaderModule frag = take(shaders::createModule(ctx_, shaders::Id::LitFrag, "lit.frag"), err);
    VkShaderModule fragShadowed = take(shaders::createModule(ctx_, shaders::Id::LitShadowedFrag, "lit_shadowed.frag"), err);
    if (err.message.empty()) {
        PipelineDesc d{layoutLit_, vert, frag, info.colorFormat, info.depthFormat};
        pipeLit_ = take(createPipeline(ctx_, d, "penumbra.forward.lit"), err);
        d.layout = layoutShadowed_;
        d.frag = fragShadowed;
        pipeShadowed_ = take(createPipeline(ctx_, d, "penumbra.forward.shadowed"), err);
    }
    for (VkShaderModule m : {vert, frag, fragShadowed})
        if (m) ctx_.vk().vkDestroyShaderModule(ctx_.device(), m, nullptr);
    if (!err.message.empty()) return std::unexpected(err);

    const auto align = static_cast<uint32_t>(ctx_.caps().limits.minUniformBufferOffsetAlignment);
    uniformStride_ = (static_cast<uint32_t>(sizeof(FrameUniforms)) + align - 1) / align * align;
    auto ubo = createBuffer(ctx_, VkDeviceSize(uniformStride_) * info.framesInFlight, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                            MemoryUsage::Upload, "penumbra.forward.uniforms");
    if (!ubo) return std::unexpected(ubo.error());
    uniforms_ = *ubo;
    // Light-pass pipelines for every depth format the device can render, made up front so that
    // addPasses() never creates Vulkan objects.
    for (const FormatCaps* caps : {&ctx_.caps().d32, &ctx_.caps().d16}) {
        if (!caps->attachment) continue;
        if (auto pipe = depthPipeline(caps->format); !pipe) return std::unexpected(pipe.error());
    }
    return {};
}

Result<VkPipeline> ForwardRenderer::depthPipeline(VkFormat format) {
    if (auto it = depthPipes_.find(format); it != depthPipes_.end()) return it->second;
    auto vert = shaders::createModule(ctx_, shaders::Id::DepthVert, "depth.vert");
    if (!vert) return std::unexpected(vert.error());
    PipelineDesc d{layoutDepth_, *vert, VK_NULL_HANDLE, VK_FORMAT_UNDEFINED, format};
    d.depthBias = true;
    d.depthClamp = ctx_.caps().depthClamp;  // pancaking: casters in front of the near plane still cast
    d.normals = false;
    auto pipe = createPipeline(ctx_, d, std::string("penumbra.depth.") + formatName(format));
    ctx_.vk().vkDestroyShaderModule(ctx_.device(), *vert, nullptr);
    if (!pipe) return std::unexpected(pipe.error());
    depthPipes_[format] = *pipe;
    return *pipe;
}

ForwardRenderer::~ForwardRenderer() {
    const VulkanFunctions& vk = ctx_.vk();
    const VkDevice dev = ctx_.device();
    releaseUploads();
    destroyBuffer(ctx_, vertices_);
    destroyBuffer(ctx_, indices_);
    destroyBuffer(ctx_, uniforms_);
    for (auto& [f, p] : depthPipes_) vk.vkDestroyPipeline(dev, p, nullptr);
    for (VkPipeline p : {pipeLit_, pipeShadowed_}) if (p) vk.vkDestroyPipeline(dev, p, nullptr);
    for (VkPipelineLayout l : {layoutLit_, layoutShadowed_, layoutDepth_}) if (l) vk.vkDestroyPipelineLayout(dev, l, nullptr);
    for (VkDescriptorSetLayout l : {setLayoutLit_, setLayoutShadowed_}) if (l) vk.vkDestroyDescriptorSetLayout(dev, l, nullptr);
    for (VkSampler s : {shadowSamplerLinear_, shadowSamplerNearest_}) if (s) vk.vkDestroySampler(dev, s, nullptr);
}

Result<void> ForwardRenderer::upload(VkCommandBuffer cmd, const Scene& scene) {
    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;
    std::vector<std::pair<uint32_t, int32_t>> meshStart;  // first index, vertex offset
    for (const Mesh& m : scene.meshes) {
        meshStart.emplace_back(static_cast<uint32_t>(indices.size()), static_cast<int32_t>(vertices.size()));
        for (size_t i = 0; i < m.positions.size(); ++i) vertices.push_back({m.positions[i], m.normals[i]});
        indices.insert(indices.end(), m.indices.begin(), m.indices.end());
    }
    if (vertices.empty() || indices.empty())
        return makeError(Errc::InvalidArgument, "scene '" + scene.name + "' has no triangles");
    draws_.clear();
    for (const MeshInstance& inst : scene.instances) {
        const Mesh& m = scene.meshes[inst.mesh];
        draws_.push_back({meshStart[inst.mesh].first, static_cast<uint32_t>(m.indices.size()),
                          meshStart[inst.mesh].second, inst.worldFromObject, inst.baseColor, inst.castsShadow});
    }
    bounds_ = scene.worldBounds();
    destroyBuffer(ctx_, vertices_);
    destroyBuffer(ctx_, indices_);
    Buffer stageV, stageI;
    auto vb = createBufferWithData(ctx_, cmd, std::as_bytes(std::span(vertices)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                   VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT,
                                   "penumbra.forward.vertices", stageV);
    if (!vb) return std::unexpected(vb.error());
    vertices_ = *vb;
    staging_.push_back(stageV);
    auto ib = createBufferWithData(ctx_, cmd, std::as_bytes(std::span(indices)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                   VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT,
                                   "penumbra.forward.indices", stageI);
    if (!ib) return std::unexpected(ib.error());
    indices_ = *ib;
    staging_.push_back(stageI);
    return {};
}

void ForwardRenderer::releaseUploads() {
    for (Buffer& b : staging_) destroyBuffer(ctx_, b);
    staging_.clear();
}

void ForwardRenderer::drawScene(VkCommandBuffer cmd, VkPipelineLayout layout, const glm::mat4& clipFromWorld,
                                bool depthOnly) const {
    const VulkanFunctions& vk = ctx_.vk();
    const VkDeviceSize zero = 0;
    vk.vkCmdBindVertexBuffers(cmd, 0, 1, &vertices_.buffer, &zero);
    vk.vkCmdBindIndexBuffer(cmd, indices_.buffer, 0, VK_INDEX_TYPE_UINT32);
    for (const DrawItem& d : draws_) {
        if (depthOnly && !d.castsShadow) continue;
        if (depthOnly) {
            const glm::mat4 m = clipFromWorld * d.worldFromObject;
            vk.vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof m, &m);
        } else {
            const DrawPush push{d.worldFromObject, d.baseColor};
            vk.vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                  sizeof push, &push);
        }
        vk.vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, d.vertexOffset, 0);
    }
}

namespace {
void setViewport(const VulkanFunctions& vk, VkCommandBuffer cmd, VkExtent2D area) {
    const VkViewport viewport{0, 0, float(area.width), float(area.height), 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, area};
    vk.vkCmdSetViewport(cmd, 0, 1, &viewport);
    vk.vkCmdSetScissor(cmd, 0, 1, &scissor);
}
}  // namespace

ForwardOutputs ForwardRenderer::addPasses(RenderGraph& graph, ImageHandle color, const FrameView& view,
                                          const Light& light, const ShadowSettings& settings) {
    PENUMBRA_CHECK(view.width > 0 && view.height > 0, "ForwardRenderer::addPasses: empty view");
    PENUMBRA_CHECK(vertices_.buffer != VK_NULL_HANDLE, "ForwardRenderer::addPasses: upload() a scene first");
    ForwardOutputs out;
    const double aspect = double(view.width) / double(view.height);
    out.clipFromWorld = glm::mat4(projectionMatrix(view.camera, aspect) * viewMatrix(view.camera));
    const bool shadows = settings.enabled && light.castsShadow && light.type == LightType::Directional;
    const glm::dmat4 lightClip = fitDirectionalLight(glm::dvec3(light.direction), bounds_);
    out.lightClipFromWorld = glm::mat4(lightClip);

    // World size of one shadow texel: the ortho box width over the resolution.
    const double boxWidth = 2.0 / glm::length(glm::dvec3(lightClip[0][0], lightClip[1][0], lightClip[2][0]));
    const float texelWorld = float(boxWidth / settings.resolution);

    const uint32_t slot = static_cast<uint32_t>(frame_++ % info_.framesInFlight);
    FrameUniforms u{};
    u.clipFromWorld = out.clipFromWorld;
    u.lightClipFromWorld = out.lightClipFromWorld;
    u.wsLightDir = glm::vec4(glm::normalize(light.direction), 0.0f);
    u.lightColor = glm::vec4(light.color * light.intensity, 1.0f);
    u.ambient = glm::vec4(view.ambient, 1.0f);
    u.shadowParams = glm::vec4(settings.strength, settings.normalOffsetTexels * texelWorld, texelWorld, 0.0f);
    u.shadowColor = glm::vec4(0.0f);
    std::memcpy(static_cast<char*>(uniforms_.mapped) + size_t(slot) * uniformStride_, &u, sizeof u);
    const VkDescriptorBufferInfo uboInfo{uniforms_.buffer, VkDeviceSize(slot) * uniformStride_, sizeof(FrameUniforms)};

    if (shadows) {
        const auto pipe = depthPipes_.find(settings.format);
        PENUMBRA_CHECK(pipe != depthPipes_.end(), std::string("ShadowSettings::format ") + formatName(settings.format) +
                                                      " is not a depth format this device can render");
        const VkPipeline depthPipe = pipe->second;
        struct ShadowData { ImageHandle map; };
        const auto& shadow = graph.addPass<ShadowData>(
            "shadow.directional",
            [&](PassBuilder& b, ShadowData& d) {
                d.map = b.createImage("shadow.map", {settings.format, settings.resolution, settings.resolution});
                AttachmentOptions att;
                att.clear.depthStencil = {1.0f, 0};
                d.map = b.writeDepth(d.map, att);
            },
            [this, depthPipe, settings, lightClip = out.lightClipFromWorld](PassContext& ctx, const ShadowData&) {
                const VulkanFunctions& vk = ctx.context().vk();
                vk.vkCmdBindPipeline(ctx.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, depthPipe);
                setViewport(vk, ctx.cmd(), ctx.renderArea());
                vk.vkCmdSetDepthBias(ctx.cmd(), settings.biasConstant, 0.0f, settings.biasSlope);
                drawScene(ctx.cmd(), layoutDepth_, lightClip, true);
            });
        out.shadowMap = shadow.map;
    }

    struct MainData { ImageHandle color, depth, shadow; };
    const auto& main = graph.addPass<MainData>(
        "main",
        [&](PassBuilder& b, MainData& d) {
            AttachmentOptions colorAtt;
            colorAtt.clear.color = {{view.clearColor.r, view.clearColor.g, view.clearColor.b, view.clearColor.a}};
            d.color = b.writeColor(color, colorAtt);
            d.depth = b.createImage("main.depth", {info_.depthFormat, view.width, view.height});
            AttachmentOptions depthAtt;
            depthAtt.clear.depthStencil = {1.0f, 0};
            depthAtt.store = false;
            d.depth = b.writeDepth(d.depth, depthAtt);
            if (shadows) d.shadow = b.read(out.shadowMap, ImageRead::CompareSampled, kStageFragment);
        },
        [this, shadows, uboInfo, linear = settings.filterLinear](PassContext& ctx, const MainData& d) {
            const VulkanFunctions& vk = ctx.context().vk();
            const VkPipelineLayout layout = shadows ? layoutShadowed_ : layoutLit_;
            vk.vkCmdBindPipeline(ctx.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, shadows ? pipeShadowed_ : pipeLit_);
            setViewport(vk, ctx.cmd(), ctx.renderArea());
            VkWriteDescriptorSet writes[2]{};
            writes[0] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            writes[0].dstBinding = PENUMBRA_BINDING_FRAME_UBO;
            writes[0].descriptorCount = 1;
            writes[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
            writes[0].pBufferInfo = &uboInfo;
            VkDescriptorImageInfo shadowInfo{};
            if (shadows) {
                shadowInfo = {linear ? shadowSamplerLinear_ : shadowSamplerNearest_, ctx.view(d.shadow),
                              VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
                writes[1] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
                writes[1].dstBinding = PENUMBRA_BINDING_SHADOW_MAP;
                writes[1].descriptorCount = 1;
                writes[1].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
                writes[1].pImageInfo = &shadowInfo;
            }
            vk.vkCmdPushDescriptorSetKHR(ctx.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, layout, PENUMBRA_SET_FRAME,
                                         shadows ? 2 : 1, writes);
            drawScene(ctx.cmd(), layout, glm::mat4(1.0f), false);
        });
    out.color = main.color;
    out.depth = main.depth;
    return out;
}

}  // namespace penumbra
