#include "floors.h"

#include <penumbra/graph.h>
#include <penumbra/resources.h>

#include "spv/bare_compare_frag.h"
#include "spv/bare_compare_vert.h"
#include "spv/bare_depth_vert.h"
#include "spv/bare_instanced_vert.h"
#include "spv/bare_skinned_vert.h"
#include "spv/bare_main_frag.h"
#include "spv/bare_main_vert.h"
#include "spv/bare_cascades_frag.h"
#include "spv/bare_cascades_vert.h"
#include "spv/bare_cube_frag.h"
#include "spv/bare_cube_vert.h"

#include <cstring>

#include <algorithm>
#include <cstddef>
#include <functional>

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

// `stride` 0: no vertex input (a fullscreen triangle); 12: positions; 24: positions and normals;
// or `input`, the vertex input state as given.
VkPipeline pipeline(const Context& ctx, VkPipelineLayout layout, VkShaderModule vert, VkShaderModule frag, VkFormat color,
                    VkFormat depth, uint32_t stride, const VkPipelineVertexInputStateCreateInfo* input = nullptr) {
    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vert, "main", nullptr},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, frag, "main", nullptr}};
    const VkVertexInputBindingDescription binding{0, stride, VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attrs[2] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}};
    VkPipelineVertexInputStateCreateInfo vin{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    if (stride) {
        vin.vertexBindingDescriptionCount = 1;
        vin.pVertexBindingDescriptions = &binding;
        vin.vertexAttributeDescriptionCount = stride == 24 && frag ? 2 : 1;
        vin.pVertexAttributeDescriptions = attrs;
    }
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.lineWidth = 1;
    // The frame floor's main pass culls back faces, as Penumbra's does for single-sided surfaces
    // (counter-clockwise in front); every other floor pass draws both faces.
    if (stride == 24 && frag) rs.cullMode = VK_CULL_MODE_BACK_BIT;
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
    info.pVertexInputState = input ? input : &vin;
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

// The floors' depth pass body: `count` vertices of `vb` through `clip`, nothing else.
void drawDepth(const PassContext& pc, VkPipeline pipe, VkPipelineLayout layout, VkBuffer vb, uint32_t count, const glm::mat4& clip);

// `vertices` in a device-local vertex buffer, uploaded and waited for.
Buffer uploadVertices(StandaloneDevice& dev, std::span<const glm::vec3> vertices, const char* name) {
    Buffer stage{}, vb{};
    (void)dev.submitAndWait([&](VkCommandBuffer cmd) {
        vb = *createBufferWithData(dev.context(), cmd, std::as_bytes(vertices), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                   VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT, name, stage);
    });
    destroyBuffer(dev.context(), stage);
    return vb;
}

void viewport(const PassContext& pc) {
    const VkExtent2D a = pc.renderArea();
    const VkViewport v{0, 0, float(a.width), float(a.height), 0, 1};
    const VkRect2D s{{0, 0}, a};
    pc.context().vk().vkCmdSetViewport(pc.cmd(), 0, 1, &v);
    pc.context().vk().vkCmdSetScissor(pc.cmd(), 0, 1, &s);
}

void drawDepth(const PassContext& pc, VkPipeline pipe, VkPipelineLayout layout, VkBuffer vb, uint32_t count, const glm::mat4& clip) {
    const VulkanFunctions& vk = pc.context().vk();
    viewport(pc);
    vk.vkCmdBindPipeline(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
    const VkDeviceSize zero = 0;
    vk.vkCmdBindVertexBuffers(pc.cmd(), 0, 1, &vb, &zero);
    vk.vkCmdPushConstants(pc.cmd(), layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, 64, &clip);
    vk.vkCmdDraw(pc.cmd(), count, 1, 0, 0);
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
    depth = pipeline(ctx, depthLayout, dv, VK_NULL_HANDLE, VK_FORMAT_UNDEFINED, VK_FORMAT_D32_SFLOAT, 12);
    compare = pipeline(ctx, compareLayout, cv, cf, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_UNDEFINED, 0);
    // The frame floor: its map's depth pass over interleaved vertices, and its main pass (set 0:
    // the map at 0, the block at 1).
    const VkDescriptorSetLayoutBinding mb[2] = {
        {0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
        {1, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr}};
    si.bindingCount = 2;
    si.pBindings = mb;
    vk.vkCreateDescriptorSetLayout(ctx.device(), &si, nullptr, &mainSet);
    VkPipelineLayoutCreateInfo ml{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    ml.setLayoutCount = 1;
    ml.pSetLayouts = &mainSet;
    vk.vkCreatePipelineLayout(ctx.device(), &ml, nullptr, &mainLayout);
    VkShaderModule mv = module(ctx, bare_main_vert_spv), mf = module(ctx, bare_main_frag_spv);
    for (VkFormat f : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D16_UNORM})
        framePipes[f] = {pipeline(ctx, depthLayout, dv, VK_NULL_HANDLE, VK_FORMAT_UNDEFINED, f, 24),
                         pipeline(ctx, mainLayout, mv, mf, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_D32_SFLOAT, 24)};
    VkShaderModule kv = module(ctx, bare_cascades_vert_spv), kf = module(ctx, bare_cascades_frag_spv),
                   uv = module(ctx, bare_cube_vert_spv), uf = module(ctx, bare_cube_frag_spv);
    cascadesPipe = pipeline(ctx, mainLayout, kv, kf, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_D32_SFLOAT, 24);
    cubePipe = pipeline(ctx, mainLayout, uv, uf, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_D32_SFLOAT, 24);
    for (VkShaderModule m : {kv, kf, uv, uf}) vk.vkDestroyShaderModule(ctx.device(), m, nullptr);
    // The draw floor's instanced pipeline: positions per vertex, a clip-from-object matrix per instance.
    VkShaderModule iv = module(ctx, bare_instanced_vert_spv), sv = module(ctx, bare_skinned_vert_spv);
    {
        const VkVertexInputBindingDescription bindings[2] = {{0, 12, VK_VERTEX_INPUT_RATE_VERTEX}, {1, 64, VK_VERTEX_INPUT_RATE_INSTANCE}};
        VkVertexInputAttributeDescription attrs[5] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}};
        for (uint32_t c = 0; c < 4; ++c) attrs[1 + c] = {1 + c, 1, VK_FORMAT_R32G32B32A32_SFLOAT, 16 * c};
        VkPipelineVertexInputStateCreateInfo in{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
        in.vertexBindingDescriptionCount = 2;
        in.pVertexBindingDescriptions = bindings;
        in.vertexAttributeDescriptionCount = 5;
        in.pVertexAttributeDescriptions = attrs;
        instancedPipe = pipeline(ctx, depthLayout, iv, VK_NULL_HANDLE, VK_FORMAT_UNDEFINED, VK_FORMAT_D32_SFLOAT, 0, &in);
    }
    // The skinning floor: position, weights, joints (SkinnedVertex); two matrices pushed.
    {
        VkPushConstantRange two{VK_SHADER_STAGE_VERTEX_BIT, 0, 128};
        VkPipelineLayoutCreateInfo sl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        sl.pushConstantRangeCount = 1;
        sl.pPushConstantRanges = &two;
        vk.vkCreatePipelineLayout(ctx.device(), &sl, nullptr, &skinLayout);
        const VkVertexInputBindingDescription binding{0, sizeof(SkinnedVertex), VK_VERTEX_INPUT_RATE_VERTEX};
        const VkVertexInputAttributeDescription attrs[3] = {
            {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SkinnedVertex, position)},
            {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(SkinnedVertex, weights)},
            {2, 0, VK_FORMAT_R8G8B8A8_UINT, offsetof(SkinnedVertex, joints)}};
        VkPipelineVertexInputStateCreateInfo in{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
        in.vertexBindingDescriptionCount = 1;
        in.pVertexBindingDescriptions = &binding;
        in.vertexAttributeDescriptionCount = 3;
        in.pVertexAttributeDescriptions = attrs;
        skinnedPipe = pipeline(ctx, skinLayout, sv, VK_NULL_HANDLE, VK_FORMAT_UNDEFINED, VK_FORMAT_D32_SFLOAT, 0, &in);
        in.vertexAttributeDescriptionCount = 1;  // the same vertices, positions only, one matrix
        skinPlainPipe = pipeline(ctx, depthLayout, dv, VK_NULL_HANDLE, VK_FORMAT_UNDEFINED, VK_FORMAT_D32_SFLOAT, 0, &in);
    }
    for (VkShaderModule m : {dv, cv, cf, mv, mf, iv, sv}) vk.vkDestroyShaderModule(ctx.device(), m, nullptr);
    VkSamplerCreateInfo sa{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sa.magFilter = sa.minFilter = VK_FILTER_LINEAR;
    sa.compareEnable = VK_TRUE;
    sa.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    sa.addressModeU = sa.addressModeV = sa.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    vk.vkCreateSampler(ctx.device(), &sa, nullptr, &sampler);
    sa.magFilter = sa.minFilter = VK_FILTER_NEAREST;
    vk.vkCreateSampler(ctx.device(), &sa, nullptr, &nearestSampler);
}

Floors::~Floors() {
    const Context& ctx = dev.context();
    const VulkanFunctions& vk = ctx.vk();
    for (VkPipeline p : {depth, compare, instancedPipe, skinnedPipe, skinPlainPipe, cascadesPipe, cubePipe})
        vk.vkDestroyPipeline(ctx.device(), p, nullptr);
    for (auto& [f, p] : framePipes)
        for (VkPipeline q : {p.first, p.second}) vk.vkDestroyPipeline(ctx.device(), q, nullptr);
    for (VkPipelineLayout l : {depthLayout, compareLayout, mainLayout, skinLayout}) vk.vkDestroyPipelineLayout(ctx.device(), l, nullptr);
    for (VkDescriptorSetLayout l : {compareSet, mainSet}) vk.vkDestroyDescriptorSetLayout(ctx.device(), l, nullptr);
    for (VkSampler s : {sampler, nearestSampler}) vk.vkDestroySampler(ctx.device(), s, nullptr);
}

double Floors::depthPass(const Scene& scene, const ShadowPlan& plan, uint32_t frames) {
    const Context& ctx = dev.context();
    std::vector<glm::vec3> world;
    for (const MeshInstance& inst : scene.instances)
        for (uint32_t i : scene.meshes[inst.mesh].indices)
            world.push_back(glm::vec3(inst.worldFromObject * glm::dvec4(glm::dvec3(scene.meshes[inst.mesh].positions[i]), 1.0)));
    Buffer vb = uploadVertices(dev, world, "bench.bare.vertices");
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
                    drawDepth(pc, depth, depthLayout, vb.buffer, count, clip);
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



namespace {
// The triangles in world space, each vertex its position and normal.
std::vector<glm::vec3> worldTriangles(const Scene& scene) {
    std::vector<glm::vec3> world;
    for (const MeshInstance& inst : scene.instances) {
        const Mesh& m = scene.meshes[inst.mesh];
        const glm::dmat3 normalFrom = glm::transpose(glm::inverse(glm::dmat3(inst.worldFromObject)));
        for (uint32_t i : m.indices) {
            world.push_back(glm::vec3(inst.worldFromObject * glm::dvec4(glm::dvec3(m.positions[i]), 1.0)));
            world.push_back(glm::vec3(glm::normalize(normalFrom * glm::dvec3(m.normals[i]))));
        }
    }
    return world;
}

// The frame floors' main pass: `count` interleaved vertices of `vb` drawn with `pipe`, the map
// (compare-sampled through `sampler`) at binding 0 and `ubo` at 1, into a colour and a depth
// target of w x h. Returns nothing: its time is read by the pass's name.
void addMainPass(RenderGraph& g, const char* name, ImageHandle map, uint32_t w, uint32_t h, VkPipeline pipe, VkPipelineLayout layout,
                 VkSampler sampler, VkBuffer ubo, VkDeviceSize uboSize, VkBuffer vb, uint32_t count) {
    struct M { ImageHandle m; };
    g.addPass<M>(name,
        [&](PassBuilder& b, M& m) {
            m.m = b.read(map, ImageRead::CompareSampled, kStageFragment);
            b.writeColor(b.createImage(std::string(name) + ".out", {VK_FORMAT_R8G8B8A8_UNORM, w, h}));
            AttachmentOptions a;
            a.clear.depthStencil = {1.0f, 0};
            a.store = false;
            b.writeDepth(b.createImage(std::string(name) + ".depth", {VK_FORMAT_D32_SFLOAT, w, h}), a);
            b.sideEffect();
        },
        [=](PassContext& pc, const M& m) {
            const VulkanFunctions& vk = pc.context().vk();
            viewport(pc);
            vk.vkCmdBindPipeline(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
            const VkDescriptorImageInfo ii{sampler, pc.view(m.m), VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
            const VkDescriptorBufferInfo bi{ubo, 0, uboSize};
            VkWriteDescriptorSet wr[2]{{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}, {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}};
            wr[0].descriptorCount = wr[1].descriptorCount = 1;
            wr[0].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
            wr[0].pImageInfo = &ii;
            wr[1].dstBinding = 1;
            wr[1].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
            wr[1].pBufferInfo = &bi;
            vk.vkCmdPushDescriptorSetKHR(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, layout, 0, 2, wr);
            const VkDeviceSize zero = 0;
            vk.vkCmdBindVertexBuffers(pc.cmd(), 0, 1, &vb, &zero);
            vk.vkCmdDraw(pc.cmd(), count, 1, 0, 0);
        });
}
// Runs the graph once and returns the GPU ms of the passes named `a` or `b`.
double executeTimed(StandaloneDevice& dev, RenderGraph& g, const char* a, const char* b) {
    (void)g.compile();
    (void)dev.submitAndWait([&](VkCommandBuffer cmd) { (void)g.execute(cmd); });
    double t = 0;
    for (const PassTiming& pt : g.readTimings())
        if (pt.pass == a || pt.pass == b) t += pt.ms;
    return t;
}
}  // namespace

double Floors::framePass(const Scene& scene, const ShadowPlan& plan, VkFormat format, const glm::dmat4& clipFromWorld,
                         const glm::dvec3& lightPosition, uint32_t taps, bool linear, uint32_t w, uint32_t h, uint32_t frames) {
    const Context& ctx = dev.context();
    if (!framePipes.count(format) || plan.layers != 1) return -1;
    const std::vector<glm::vec3> world = worldTriangles(scene);
    struct Block {
        glm::mat4 clip, light;
        glm::vec4 lightPosition, params;
    } block{glm::mat4(clipFromWorld), glm::mat4(plan.clipFromWorld[0]), glm::vec4(glm::vec3(lightPosition), 1.0f),
            glm::vec4(float(taps), 1.0f / float(plan.resolution), 0.0f, 0.0f)};
    Buffer vb = uploadVertices(dev, world, "bench.bare.frame.vertices");
    auto ubo = createBuffer(ctx, sizeof block, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUsage::Upload, "bench.bare.frame.block");
    if (!ubo) return -1;
    std::memcpy(ubo->mapped, &block, sizeof block);
    const uint32_t count = uint32_t(world.size() / 2);
    const auto [depthPipe, mainPipe] = framePipes.at(format);
    GraphOptions go;
    go.timing = true;
    RenderGraph g(&ctx, go);
    std::vector<double> totals;
    for (uint32_t f = 0; f < frames; ++f) {
        g.reset();
        struct M { ImageHandle m; };
        const auto& d = g.addPass<M>("bare.frame.depth",
            [&](PassBuilder& b, M& m) {
                AttachmentOptions a;
                a.clear.depthStencil = {1.0f, 0};
                m.m = b.writeDepth(b.createImage("bare.frame.map", {format, plan.resolution, plan.resolution}), a);
            },
            [&, lightClip = block.light](PassContext& pc, const M&) { drawDepth(pc, depthPipe, depthLayout, vb.buffer, count, lightClip); });
        addMainPass(g, "bare.frame.main", d.m, w, h, mainPipe, mainLayout, linear ? sampler : nearestSampler, ubo->buffer, sizeof block,
                    vb.buffer, count);
        totals.push_back(executeTimed(dev, g, "bare.frame.depth", "bare.frame.main"));
    }
    destroyBuffer(ctx, vb);
    destroyBuffer(ctx, *ubo);
    return median(totals);
}

double Floors::layersPass(const Scene& scene, const ShadowPlan& plan, VkFormat format, const glm::dmat4& clipFromWorld,
                          const glm::dmat4& viewFromWorld, const Light& light, uint32_t taps, bool linear, uint32_t w, uint32_t h,
                          uint32_t frames) {
    const Context& ctx = dev.context();
    const bool cube = light.type == LightType::Point;
    if (!framePipes.count(format) || (cube ? plan.layers != 6 : plan.layers < 1 || plan.layers > 4)) return -1;
    const std::vector<glm::vec3> world = worldTriangles(scene);
    struct Block {
        glm::mat4 clip, light[6];
        glm::vec4 light4, params, splits, depthRow;
    } block{};
    block.clip = glm::mat4(clipFromWorld);
    for (uint32_t l = 0; l < plan.layers; ++l) block.light[l] = glm::mat4(plan.clipFromWorld[l]);
    block.light4 = cube ? glm::vec4(glm::vec3(light.position), 1.0f) : glm::vec4(glm::vec3(-glm::normalize(light.direction)), 0.0f);
    block.params = glm::vec4(float(taps), 1.0f / float(plan.resolution), float(plan.layers), 0.0f);
    for (uint32_t l = 0; l < 4; ++l) block.splits[int(l)] = float(plan.splits[l]);
    // View depth: -z in view space, the third row of viewFromWorld negated.
    block.depthRow = glm::vec4(glm::dvec4(-viewFromWorld[0][2], -viewFromWorld[1][2], -viewFromWorld[2][2], -viewFromWorld[3][2]));
    Buffer vb = uploadVertices(dev, world, "bench.bare.layers.vertices");
    auto ubo = createBuffer(ctx, sizeof block, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUsage::Upload, "bench.bare.layers.block");
    if (!ubo) return -1;
    std::memcpy(ubo->mapped, &block, sizeof block);
    const uint32_t count = uint32_t(world.size() / 2);
    const VkPipeline depthPipe = framePipes.at(format).first, mainPipe = cube ? cubePipe : cascadesPipe;
    GraphOptions go;
    go.timing = true;
    RenderGraph g(&ctx, go);
    std::vector<double> totals;
    for (uint32_t f = 0; f < frames; ++f) {
        g.reset();
        struct M { ImageHandle m; };
        ImageHandle map;
        for (uint32_t layer = 0; layer < plan.layers; ++layer) {
            // Every layer cleared; the faces the plan culls are not drawn (no pixel reads them).
            const bool drawn = !cube || (plan.faceMask >> layer) & 1u;
            const auto& d = g.addPass<M>("bare.layers.depth",
                [&](PassBuilder& b, M& m) {
                    if (!map.valid()) map = b.createImage("bare.layers.map", {format, plan.resolution, plan.resolution, plan.layers});
                    AttachmentOptions a;
                    a.clear.depthStencil = {1.0f, 0};
                    a.baseLayer = layer;
                    m.m = b.writeDepth(map, a);
                },
                [&, drawn, lightClip = block.light[layer]](PassContext& pc, const M&) {
                    if (drawn) drawDepth(pc, depthPipe, depthLayout, vb.buffer, count, lightClip);
                });
            map = d.m;
        }
        addMainPass(g, "bare.layers.main", map, w, h, mainPipe, mainLayout, linear ? sampler : nearestSampler, ubo->buffer,
                    sizeof block, vb.buffer, count);
        totals.push_back(executeTimed(dev, g, "bare.layers.depth", "bare.layers.main"));
    }
    destroyBuffer(ctx, vb);
    destroyBuffer(ctx, *ubo);
    return median(totals);
}

namespace {
// Median of the GPU ms of `pass` over `frames` frames of one depth pass into a w x h D32 target,
// `draw` recording its commands.
double timedDepthPass(StandaloneDevice& dev, const char* pass, uint32_t w, uint32_t h, uint32_t frames,
                      const std::function<void(PassContext&)>& draw) {
    GraphOptions go;
    go.timing = true;
    RenderGraph g(&dev.context(), go);
    std::vector<double> t;
    for (uint32_t f = 0; f < frames; ++f) {
        g.reset();
        g.addPass(pass,
                  [&](PassBuilder& b) {
                      AttachmentOptions a;
                      a.clear.depthStencil = {1.0f, 0};
                      b.writeDepth(b.createImage("bare.target", {VK_FORMAT_D32_SFLOAT, w, h}), a);
                      b.sideEffect();
                  },
                  [&](PassContext& pc) {
                      viewport(pc);
                      draw(pc);
                  });
        (void)g.compile();
        (void)dev.submitAndWait([&](VkCommandBuffer cmd) { (void)g.execute(cmd); });
        for (const PassTiming& pt : g.readTimings())
            if (pt.pass == pass) t.push_back(pt.ms);
    }
    return median(t);
}
}  // namespace

double Floors::drawsPass(const Mesh& mesh, std::span<const glm::dmat4> worldFromObject, const glm::dmat4& clipFromWorld, bool instanced,
                         uint32_t w, uint32_t h, uint32_t frames) {
    const Context& ctx = dev.context();
    Buffer vb = uploadVertices(dev, mesh.positions, "bench.bare.draws.vertices");
    Buffer ib{}, stage{}, instances{};
    std::vector<glm::mat4> clips;
    for (const glm::dmat4& m : worldFromObject) clips.push_back(glm::mat4(clipFromWorld * m));
    (void)dev.submitAndWait([&](VkCommandBuffer cmd) {
        ib = *createBufferWithData(ctx, cmd, std::as_bytes(std::span(mesh.indices)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                   VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT, "bench.bare.draws.indices", stage);
    });
    destroyBuffer(ctx, stage);
    (void)dev.submitAndWait([&](VkCommandBuffer cmd) {
        instances = *createBufferWithData(ctx, cmd, std::as_bytes(std::span(clips)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                          VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT,
                                          "bench.bare.draws.instances", stage);
    });
    destroyBuffer(ctx, stage);
    const uint32_t count = uint32_t(mesh.indices.size());
    const double ms = timedDepthPass(dev, instanced ? "bare.instanced" : "bare.draws", w, h, frames, [&](PassContext& pc) {
        const VulkanFunctions& vk = pc.context().vk();
        const VkDeviceSize zero = 0;
        vk.vkCmdBindIndexBuffer(pc.cmd(), ib.buffer, 0, VK_INDEX_TYPE_UINT32);
        if (instanced) {
            vk.vkCmdBindPipeline(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, instancedPipe);
            const VkBuffer both[2] = {vb.buffer, instances.buffer};
            const VkDeviceSize offsets[2] = {0, 0};
            vk.vkCmdBindVertexBuffers(pc.cmd(), 0, 2, both, offsets);
            vk.vkCmdDrawIndexed(pc.cmd(), count, uint32_t(clips.size()), 0, 0, 0);
            return;
        }
        vk.vkCmdBindPipeline(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, depth);
        vk.vkCmdBindVertexBuffers(pc.cmd(), 0, 1, &vb.buffer, &zero);
        for (const glm::mat4& c : clips) {
            vk.vkCmdPushConstants(pc.cmd(), depthLayout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, 64, &c);
            vk.vkCmdDrawIndexed(pc.cmd(), count, 1, 0, 0, 0);
        }
    });
    for (Buffer* b : {&vb, &ib, &instances}) destroyBuffer(ctx, *b);
    return ms;
}

double Floors::skinnedPass(std::span<const SkinnedVertex> vertices, const glm::dmat4 (&clipFromBind)[2], bool skinned, uint32_t size,
                           uint32_t frames) {
    const Context& ctx = dev.context();
    Buffer vb{}, stage{};
    (void)dev.submitAndWait([&](VkCommandBuffer cmd) {
        vb = *createBufferWithData(ctx, cmd, std::as_bytes(vertices), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                   VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT,
                                   "bench.bare.skinned.vertices", stage);
    });
    destroyBuffer(ctx, stage);
    const glm::mat4 joints[2] = {glm::mat4(clipFromBind[0]), glm::mat4(clipFromBind[1])};
    const double ms = timedDepthPass(dev, skinned ? "bare.skinned" : "bare.posed", size, size, frames, [&](PassContext& pc) {
        const VulkanFunctions& vk = pc.context().vk();
        const VkDeviceSize zero = 0;
        vk.vkCmdBindVertexBuffers(pc.cmd(), 0, 1, &vb.buffer, &zero);
        if (skinned) {
            vk.vkCmdBindPipeline(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, skinnedPipe);
            vk.vkCmdPushConstants(pc.cmd(), skinLayout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof joints, joints);
        } else {
            vk.vkCmdBindPipeline(pc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, skinPlainPipe);
            vk.vkCmdPushConstants(pc.cmd(), depthLayout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, 64, &joints[0]);
        }
        vk.vkCmdDraw(pc.cmd(), uint32_t(vertices.size()), 1, 0, 0);
    });
    destroyBuffer(ctx, vb);
    return ms;
}

}  // namespace penumbra::tools
