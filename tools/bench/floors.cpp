#include "floors.h"

#include <penumbra/graph.h>
#include <penumbra/resources.h>

#include "spv/bare_compare_frag.h"
#include "spv/bare_compare_vert.h"
#include "spv/bare_depth_vert.h"

#include <algorithm>

namespace penumbra::tools {

namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// Minimal pipeline helpers for the floors.
VkShaderModule module(const Context& ctx, std::span<const uint32_t> code) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = code.size_bytes();
    info.pCode = code.data();
    VkShaderModule m = VK_NULL_HANDLE;
    ctx.vk().vkCreateShaderModule(ctx.device(), &info, nullptr, &m);
    return m;
}

VkPipeline pipeline(const Context& ctx, VkPipelineLayout layout, VkShaderModule vert, VkShaderModule frag, VkFormat color,
                    VkFormat depth) {
    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vert, "main", nullptr},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, frag, "main", nullptr}};
    const VkVertexInputBindingDescription binding{0, 12, VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attr{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0};
    VkPipelineVertexInputStateCreateInfo vin{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    if (!frag) {
        vin.vertexBindingDescriptionCount = 1;
        vin.pVertexBindingDescriptions = &binding;
        vin.vertexAttributeDescriptionCount = 1;
        vin.pVertexAttributeDescriptions = &attr;
    }
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.lineWidth = 1;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = ds.depthWriteEnable = depth != VK_FORMAT_UNDEFINED;
    ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    VkPipelineColorBlendAttachmentState cba{};
    cba.colorWriteMask = 0xf;
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = color ? 1 : 0;
    cb.pAttachments = &cba;
    const VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn;
    VkPipelineRenderingCreateInfo ri{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    ri.colorAttachmentCount = color ? 1 : 0;
    ri.pColorAttachmentFormats = &color;
    ri.depthAttachmentFormat = depth;
    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &ri};
    info.stageCount = frag ? 2 : 1;
    info.pStages = stages;
    info.pVertexInputState = &vin;
    info.pInputAssemblyState = &ia;
    info.pViewportState = &vp;
    info.pRasterizationState = &rs;
    info.pMultisampleState = &ms;
    info.pDepthStencilState = &ds;
    info.pColorBlendState = &cb;
    info.pDynamicState = &dy;
    info.layout = layout;
    VkPipeline p = VK_NULL_HANDLE;
    ctx.vk().vkCreateGraphicsPipelines(ctx.device(), VK_NULL_HANDLE, 1, &info, nullptr, &p);
    return p;
}

void viewport(const PassContext& pc) {
    const VkExtent2D a = pc.renderArea();
    const VkViewport v{0, 0, float(a.width), float(a.height), 0, 1};
    const VkRect2D s{{0, 0}, a};
    pc.context().vk().vkCmdSetViewport(pc.cmd(), 0, 1, &v);
    pc.context().vk().vkCmdSetScissor(pc.cmd(), 0, 1, &s);
}

}  // namespace

Floors::Floors(StandaloneDevice& d) : dev(d) {
    const Context& ctx = dev.context();
    const VulkanFunctions& vk = ctx.vk();
    VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, 64};
    VkPipelineLayoutCreateInfo li{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    li.pushConstantRangeCount = 1;
    li.pPushConstantRanges = &range;
    vk.vkCreatePipelineLayout(ctx.device(), &li, nullptr, &depthLayout);
    const VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo si{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    si.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
    si.bindingCount = 1;
    si.pBindings = &b;
    vk.vkCreateDescriptorSetLayout(ctx.device(), &si, nullptr, &compareSet);
    li.setLayoutCount = 1;
    li.pSetLayouts = &compareSet;
    vk.vkCreatePipelineLayout(ctx.device(), &li, nullptr, &compareLayout);
    VkShaderModule dv = module(ctx, bare_depth_vert_spv), cv = module(ctx, bare_compare_vert_spv),
                   cf = module(ctx, bare_compare_frag_spv);
    depth = pipeline(ctx, depthLayout, dv, VK_NULL_HANDLE, VK_FORMAT_UNDEFINED, VK_FORMAT_D32_SFLOAT);
    compare = pipeline(ctx, compareLayout, cv, cf, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_UNDEFINED);
    for (VkShaderModule m : {dv, cv, cf}) vk.vkDestroyShaderModule(ctx.device(), m, nullptr);
    VkSamplerCreateInfo sa{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sa.magFilter = sa.minFilter = VK_FILTER_LINEAR;
    sa.compareEnable = VK_TRUE;
    sa.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    sa.addressModeU = sa.addressModeV = sa.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    vk.vkCreateSampler(ctx.device(), &sa, nullptr, &sampler);
}

Floors::~Floors() {
    const Context& ctx = dev.context();
    const VulkanFunctions& vk = ctx.vk();
    for (VkPipeline p : {depth, compare}) vk.vkDestroyPipeline(ctx.device(), p, nullptr);
    for (VkPipelineLayout l : {depthLayout, compareLayout}) vk.vkDestroyPipelineLayout(ctx.device(), l, nullptr);
    vk.vkDestroyDescriptorSetLayout(ctx.device(), compareSet, nullptr);
    vk.vkDestroySampler(ctx.device(), sampler, nullptr);
}

double Floors::depthPass(const Scene& scene, const ShadowPlan& plan, uint32_t frames) {
    const Context& ctx = dev.context();
    std::vector<glm::vec3> world;
    for (const MeshInstance& inst : scene.instances)
        for (uint32_t i : scene.meshes[inst.mesh].indices)
            world.push_back(glm::vec3(inst.worldFromObject * glm::dvec4(glm::dvec3(scene.meshes[inst.mesh].positions[i]), 1.0)));
    Buffer stage{};
    Buffer vb{};
    (void)dev.submitAndWait([&](VkCommandBuffer cmd) {
        vb = *createBufferWithData(ctx, cmd, std::as_bytes(std::span(world)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                   VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT,
                                   "bench.bare.vertices", stage);
    });
    destroyBuffer(ctx, stage);
    GraphOptions go;
    go.timing = true;
    RenderGraph g(&ctx, go);
    std::vector<double> totals;
    for (uint32_t f = 0; f < frames; ++f) {
        g.reset();
        ImageHandle map;
        for (uint32_t layer = 0; layer < plan.layers; ++layer) {
            struct D { ImageHandle m; };
            const auto& p = g.addPass<D>("bare.depth",
                [&](PassBuilder& b, D& d) {
                    if (!map.valid()) map = b.createImage("bare.map", {VK_FORMAT_D32_SFLOAT, plan.resolution, plan.resolution, plan.layers});
                    AttachmentOptions a;
                    a.clear.depthStencil = {1.0f, 0};
                    a.baseLayer = layer;
                    d.m = b.writeDepth(map, a);
                },
                [this, &vb, count = uint32_t(world.size()), clip = glm::mat4(plan.clipFromWorld[layer])](PassContext& pc, const D&) {
                    const VulkanFunctions& vk = pc.context().vk();
                    viewport(pc);
                    vk.vkCmdBindPipeline(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, depth);
                    const VkDeviceSize zero = 0;
                    vk.vkCmdBindVertexBuffers(pc.cmd(), 0, 1, &vb.buffer, &zero);
                    vk.vkCmdPushConstants(pc.cmd(), depthLayout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, 64, &clip);
                    vk.vkCmdDraw(pc.cmd(), count, 1, 0, 0);
                });
            map = p.m;
        }
        g.addPass("bare.sink", [&](PassBuilder& b) { b.read(map, ImageRead::Sampled); b.sideEffect(); }, [](PassContext&) {});
        (void)g.compile();
        (void)dev.submitAndWait([&](VkCommandBuffer cmd) { (void)g.execute(cmd); });
        double t = 0;
        for (const PassTiming& pt : g.readTimings())
            if (pt.pass == "bare.depth") t += pt.ms;
        totals.push_back(t);
    }
    destroyBuffer(ctx, vb);
    return median(totals);
}

double Floors::comparePass(uint32_t taps, uint32_t w, uint32_t h, uint32_t frames) {
    const Context& ctx = dev.context();
    GraphOptions go;
    go.timing = true;
    RenderGraph g(&ctx, go);
    std::vector<double> t;
    for (uint32_t f = 0; f < frames; ++f) {
        g.reset();
        ImageHandle map;
        g.addPass("bare.clear", [&](PassBuilder& b) {
            AttachmentOptions a;
            a.clear.depthStencil = {0.5f, 0};
            map = b.writeDepth(b.createImage("bare.map", {VK_FORMAT_D32_SFLOAT, 2048, 2048}), a);
        }, [](PassContext&) {});
        struct D { ImageHandle m; };
        g.addPass<D>("bare.compare",
            [&](PassBuilder& b, D& d) {
                d.m = b.read(map, ImageRead::CompareSampled, kStageFragment);
                b.writeColor(b.createImage("bare.out", {VK_FORMAT_R8G8B8A8_UNORM, w, h}));
                b.sideEffect();
            },
            [this, taps](PassContext& pc, const D& d) {
                const VulkanFunctions& vk = pc.context().vk();
                viewport(pc);
                vk.vkCmdBindPipeline(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, compare);
                const VkDescriptorImageInfo ii{sampler, pc.view(d.m), VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
                VkWriteDescriptorSet wr{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
                wr.descriptorCount = 1;
                wr.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
                wr.pImageInfo = &ii;
                vk.vkCmdPushDescriptorSetKHR(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, compareLayout, 0, 1, &wr);
                const struct { int32_t taps; float texel; } push{int32_t(taps), 1.0f / 2048};
                vk.vkCmdPushConstants(pc.cmd(), compareLayout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                      sizeof push, &push);
                vk.vkCmdDraw(pc.cmd(), 3, 1, 0, 0);
            });
        (void)g.compile();
        (void)dev.submitAndWait([&](VkCommandBuffer cmd) { (void)g.execute(cmd); });
        for (const PassTiming& pt : g.readTimings())
            if (pt.pass == "bare.compare") t.push_back(pt.ms);
    }
    return median(t);
}



}  // namespace penumbra::tools
