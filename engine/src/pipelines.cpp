#include "pipelines.h"

#include <penumbra/shader_interface.h>

#include <cstddef>
#include <vector>

namespace penumbra::detail {

Result<VkPipeline> createPipeline(const Context& ctx, const PipelineDesc& d, const std::string& name) {
    VkPipelineShaderStageCreateInfo stages[2]{};
    stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, d.vert, "main", nullptr};
    // Both constants whenever either is set, an unset one at its shader default (filter -1: read at
    // run time; features 0: none).
    const VkSpecializationMapEntry entries[2] = {{PENUMBRA_SPEC_ID_FILTER, 0, sizeof(int32_t)},
                                                 {PENUMBRA_SPEC_ID_FEATURES, sizeof(int32_t), sizeof(int32_t)}};
    const int32_t values[2] = {d.filterSpec, d.featuresSpec < 0 ? 0 : d.featuresSpec};
    const VkSpecializationInfo spec{2, entries, sizeof values, values};
    stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, d.frag, "main",
                 d.filterSpec >= 0 || d.featuresSpec >= 0 ? &spec : nullptr};
    // Binding 0 positions; 1 the shading attributes (or the masked light pass's uvs); 2 a mat4
    // per instance.
    std::vector<VkVertexInputBindingDescription> bindings = {{0, 3 * sizeof(float), VK_VERTEX_INPUT_RATE_VERTEX}};
    if (d.attributes) bindings.push_back({1, sizeof(Attributes), VK_VERTEX_INPUT_RATE_VERTEX});
    if (d.instanced) bindings.push_back({2, 16 * sizeof(float), VK_VERTEX_INPUT_RATE_INSTANCE});
    std::vector<VkVertexInputAttributeDescription> attrs = {{PENUMBRA_LOCATION_POSITION, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}};
    if (d.attributes && !d.uvOnly)
        attrs.push_back({PENUMBRA_LOCATION_NORMAL, 1, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Attributes, normal)});
    if (d.attributes && d.uvOnly) attrs.push_back({PENUMBRA_LOCATION_UV0, 1, VK_FORMAT_R32G32_SFLOAT, 0});
    if (d.attributes && !d.uvOnly) {
        attrs.push_back({PENUMBRA_LOCATION_UV0, 1, VK_FORMAT_R32G32_SFLOAT, offsetof(Attributes, uv0)});
        attrs.push_back({PENUMBRA_LOCATION_UV1, 1, VK_FORMAT_R32G32_SFLOAT, offsetof(Attributes, uv1)});
    }
    if (d.instanced)
        for (uint32_t c = 0; c < 4; ++c)
            attrs.push_back({PENUMBRA_LOCATION_INSTANCE + c, 2, VK_FORMAT_R32G32B32A32_SFLOAT, uint32_t(4 * sizeof(float) * c)});
    VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertexInput.vertexBindingDescriptionCount = d.vertexInput ? uint32_t(bindings.size()) : 0;
    vertexInput.pVertexBindingDescriptions = bindings.data();
    vertexInput.vertexAttributeDescriptionCount = d.vertexInput ? uint32_t(attrs.size()) : 0;
    vertexInput.pVertexAttributeDescriptions = attrs.data();
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.depthClampEnable = d.depthClamp;
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = VK_CULL_MODE_NONE;  // dynamic in the main pass
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.depthBiasEnable = d.depthBias;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = d.depthTest;
    depth.depthWriteEnable = d.blend || d.additive || !d.depthWrite ? VK_FALSE : VK_TRUE;
    // Added lights shade exactly the opaque surfaces the first pass left in the depth buffer
    // (blended surfaces wrote no depth: they are tested as in the first pass).
    depth.depthCompareOp = d.additive && !d.blend ? VK_COMPARE_OP_EQUAL
                           : d.reversedDepth      ? VK_COMPARE_OP_GREATER_OR_EQUAL
                                                  : VK_COMPARE_OP_LESS_OR_EQUAL;
    VkPipelineColorBlendAttachmentState blendAttachments[3]{};
    for (VkPipelineColorBlendAttachmentState& a : blendAttachments) a.colorWriteMask = d.blend || d.additive ? 0u : 0xfu;
    blendAttachments[0].colorWriteMask = d.writeMask;
    // Alpha blending: src·a + dst·(1 − a); an added light: + src (opaque) or + src·a (blended),
    // the first draw's alpha kept.
    if (d.blend || d.additive) {
        VkPipelineColorBlendAttachmentState& a = blendAttachments[0];
        a.blendEnable = VK_TRUE;
        a.srcColorBlendFactor = d.blend ? VK_BLEND_FACTOR_SRC_ALPHA : VK_BLEND_FACTOR_ONE;
        a.dstColorBlendFactor = d.additive ? VK_BLEND_FACTOR_ONE : VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        a.colorBlendOp = VK_BLEND_OP_ADD;
        a.srcAlphaBlendFactor = d.additive ? VK_BLEND_FACTOR_ZERO : VK_BLEND_FACTOR_ONE;
        a.dstAlphaBlendFactor = d.additive ? VK_BLEND_FACTOR_ONE : VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        a.alphaBlendOp = VK_BLEND_OP_ADD;
    }
    if (d.addsAovVisibility && d.colorCount == 3) {  // the AOV's V: 0 from the first pass, + the listed AOV light's
        VkPipelineColorBlendAttachmentState& a = blendAttachments[2];
        a.blendEnable = VK_TRUE;
        a.colorWriteMask = VK_COLOR_COMPONENT_A_BIT;
        a.srcColorBlendFactor = a.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        a.dstColorBlendFactor = a.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        a.colorBlendOp = a.alphaBlendOp = VK_BLEND_OP_ADD;
    }
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = d.colorCount;
    blend.pAttachments = blendAttachments;
    std::vector<VkDynamicState> dynamics = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR,
                                            VK_DYNAMIC_STATE_CULL_MODE, VK_DYNAMIC_STATE_FRONT_FACE};
    if (d.depthBias) dynamics.push_back(VK_DYNAMIC_STATE_DEPTH_BIAS);
    if (d.dynamicStride) dynamics.push_back(VK_DYNAMIC_STATE_VERTEX_INPUT_BINDING_STRIDE);
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = uint32_t(dynamics.size());
    dynamic.pDynamicStates = dynamics.data();
    const VkFormat colors[3] = {d.color, VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT};
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = d.colorCount;
    rendering.pColorAttachmentFormats = colors;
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

Result<VkPipeline> createComputePipeline(const Context& ctx, VkPipelineLayout layout, VkShaderModule module, const std::string& name) {
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT, module, "main", nullptr};
    info.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreateComputePipelines(ctx.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline); r != VK_SUCCESS)
        return vulkanError(r, "vkCreateComputePipelines(" + name + ")");
    ctx.setName(pipeline, VK_OBJECT_TYPE_PIPELINE, name);
    return pipeline;
}

Result<VkDescriptorSetLayout> createSetLayout(const Context& ctx, bool ubo, bool shadowMap, const char* name,
                                              std::span<const VkDescriptorSetLayoutBinding> extra) {
    std::vector<VkDescriptorSetLayoutBinding> bindings;
    if (ubo)
        bindings.push_back({PENUMBRA_BINDING_FRAME_UBO, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                            VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
    if (shadowMap) {
        bindings.push_back({PENUMBRA_BINDING_SHADOW_MAP, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                            VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
        bindings.push_back({PENUMBRA_BINDING_SHADOW_DEPTH, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                            VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
        bindings.push_back({PENUMBRA_BINDING_SHADOW_MOMENTS, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                            VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
    }
    bindings.push_back({PENUMBRA_BINDING_BASE_COLOR, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                        VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
    if (ubo) {
        bindings.push_back({PENUMBRA_BINDING_LIGHT_MAP, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                            VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
        bindings.push_back({PENUMBRA_BINDING_PLANAR_MASK, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                            VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
        bindings.push_back({PENUMBRA_BINDING_EMISSIVE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                            VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
    }
    bindings.insert(bindings.end(), extra.begin(), extra.end());
    return createPushSetLayout(ctx, bindings, name);
}

Result<VkDescriptorSetLayout> createPushSetLayout(const Context& ctx, std::span<const VkDescriptorSetLayoutBinding> bindings,
                                                  const char* name) {
    VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    info.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
    info.bindingCount = uint32_t(bindings.size());
    info.pBindings = bindings.data();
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

namespace {
// A sampler without compare or mips, clamped to the edge.
Result<VkSampler> createClampedSampler(const Context& ctx, VkFilter filter, const char* name) {
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = info.minFilter = filter;
    info.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    info.addressModeU = info.addressModeV = info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    VkSampler sampler = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreateSampler(ctx.device(), &info, nullptr, &sampler); r != VK_SUCCESS)
        return vulkanError(r, std::string("vkCreateSampler(") + name + ")");
    ctx.setName(sampler, VK_OBJECT_TYPE_SAMPLER, name);
    return sampler;
}
}  // namespace

Result<VkSampler> createDepthSampler(const Context& ctx, const char* name) {
    return createClampedSampler(ctx, VK_FILTER_NEAREST, name);  // depth formats may not filter linearly
}

Result<VkSampler> createMomentSampler(const Context& ctx, const char* name) {
    return createClampedSampler(ctx, VK_FILTER_LINEAR, name);  // moments average linearly: one tap filters
}

Result<VkSampler> createTextureSampler(const Context& ctx, const char* name) {
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = info.minFilter = VK_FILTER_LINEAR;
    info.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
    info.addressModeU = info.addressModeV = info.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    info.maxLod = VK_LOD_CLAMP_NONE;
    VkSampler sampler = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreateSampler(ctx.device(), &info, nullptr, &sampler); r != VK_SUCCESS)
        return vulkanError(r, std::string("vkCreateSampler(") + name + ")");
    ctx.setName(sampler, VK_OBJECT_TYPE_SAMPLER, name);
    return sampler;
}

namespace {
void pushOne(const Context& ctx, VkCommandBuffer cmd, VkPipelineLayout layout, VkWriteDescriptorSet write) {
    write.descriptorCount = 1;
    ctx.vk().vkCmdPushDescriptorSetKHR(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout, PENUMBRA_SET_FRAME, 1, &write);
}
}  // namespace

void setFullViewport(const VulkanFunctions& vk, VkCommandBuffer cmd, VkExtent2D area) {
    const VkViewport viewport{0, 0, float(area.width), float(area.height), 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, area};
    vk.vkCmdSetViewport(cmd, 0, 1, &viewport);
    vk.vkCmdSetScissor(cmd, 0, 1, &scissor);
}

void pushImage(const Context& ctx, VkCommandBuffer cmd, VkPipelineLayout layout, uint32_t binding, const VkDescriptorImageInfo& image) {
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstBinding = binding;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &image;
    pushOne(ctx, cmd, layout, w);
}

void pushUniform(const Context& ctx, VkCommandBuffer cmd, VkPipelineLayout layout, uint32_t binding, const VkDescriptorBufferInfo& buffer) {
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstBinding = binding;
    w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    w.pBufferInfo = &buffer;
    pushOne(ctx, cmd, layout, w);
}

}  // namespace penumbra::detail
