// Shadow-map cost, measured on the GPU with timestamp queries (median of N frames), each figure
// beside a floor measured in the same run:
//   1. the light pass per light type, resolution and triangle count, against a bare depth-only
//      pass of the same geometry and projections written as simply as possible here (one merged
//      world-space vertex buffer, one draw per face, no bias, no clamp);
//   2. each filter's cost in the main pass at 1280x720 (main with the filter minus main without
//      shadows), against a bare fullscreen pass doing the same number of compare lookups;
//   3. Sascha Willems' shadowmapping defaults (2048^2 D16, 3x3 PCF, bias 1.25 constant and 1.75
//      slope) beside Penumbra's defaults: cost and error against the ray-cast reference.
// Run: build/bin/penumbra_bench_shadow [--quick] [--frames N] [--csv FILE]
#include "offscreen.h"
#include "reference.h"
#include "test_scenes.h"

#include <penumbra/resources.h>

#include "spv/bare_compare_frag.h"
#include "spv/bare_compare_vert.h"
#include "spv/bare_depth_vert.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

using namespace penumbra;

namespace {

struct Options {
    bool quick = false;
    uint32_t frames = 7;
    std::string csv;
};

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// A ground plane and a grid of spheres of about `triangles` triangles in all.
Scene casterField(size_t triangles, LightType type) {
    Scene s;
    s.name = "field";
    test::addBox(s, {0, -0.05, 0}, {24, 0.1, 24}, {0.8f, 0.8f, 0.8f}, true);
    s.meshes.push_back(makeSphere(0.3f, 32, 16));  // 1024 triangles
    const uint32_t sphere = uint32_t(s.meshes.size() - 1);
    const size_t count = std::max<size_t>(1, triangles / 1024);
    const int side = int(std::ceil(std::sqrt(double(count))));
    size_t made = 0;
    for (int i = 0; i < side && made < count; ++i)
        for (int j = 0; j < side && made < count; ++j, ++made) {
            MeshInstance inst;
            inst.mesh = sphere;
            inst.material = 0;
            const double step = 20.0 / side;
            inst.worldFromObject = glm::translate(glm::dmat4(1.0), {-10 + step * (i + 0.5), 0.4, -10 + step * (j + 0.5)}) *
                                   glm::scale(glm::dmat4(1.0), glm::dvec3(std::min(1.0, step * 1.2)));
            s.instances.push_back(inst);
        }
    Light l;
    l.type = type;
    if (type == LightType::Directional) l = defaultSun();
    l.position = {0.5, 6.0, 0.3};
    l.direction = {0, -1, 0};
    l.outerConeAngle = 1.1f;
    l.intensity = 30.0f;
    s.lights.push_back(l);
    s.cameras.push_back(test::lookAt({14, 11, 14}, {0, 0, 0}, 0.5, 80.0));
    return s;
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

struct Floors {
    StandaloneDevice& dev;
    VkPipelineLayout depthLayout = VK_NULL_HANDLE, compareLayout = VK_NULL_HANDLE;
    VkDescriptorSetLayout compareSet = VK_NULL_HANDLE;
    VkPipeline depth = VK_NULL_HANDLE, compare = VK_NULL_HANDLE;
    VkSampler sampler = VK_NULL_HANDLE;

    explicit Floors(StandaloneDevice& d) : dev(d) {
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
    ~Floors() {
        const Context& ctx = dev.context();
        const VulkanFunctions& vk = ctx.vk();
        for (VkPipeline p : {depth, compare}) vk.vkDestroyPipeline(ctx.device(), p, nullptr);
        for (VkPipelineLayout l : {depthLayout, compareLayout}) vk.vkDestroyPipelineLayout(ctx.device(), l, nullptr);
        vk.vkDestroyDescriptorSetLayout(ctx.device(), compareSet, nullptr);
        vk.vkDestroySampler(ctx.device(), sampler, nullptr);
    }

    // The bare depth pass: every triangle of the scene in one draw, once per layer of `plan`.
    double depthPass(const Scene& scene, const ShadowPlan& plan, uint32_t frames) {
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

    // The bare compare pass: `taps` comparison lookups per pixel of a w x h target.
    double comparePass(uint32_t taps, uint32_t w, uint32_t h, uint32_t frames) {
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
};

double lightPassMs(const tools::RenderResult& r) {
    double t = 0;
    for (const auto& [pass, ms] : r.medianMs)
        if (pass.rfind("shadow.", 0) == 0) t += ms;
    return t;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") o.quick = true;
        else if (a == "--frames" && i + 1 < argc) o.frames = uint32_t(std::max(3, std::atoi(argv[++i])));
        else if (a == "--csv" && i + 1 < argc) o.csv = argv[++i];
        else {
            std::fprintf(stderr, "usage: penumbra_bench_shadow [--quick] [--frames N] [--csv FILE]\n");
            return 2;
        }
    }
    if (o.quick) o.frames = 3;
    auto dev = StandaloneDevice::create({});
    if (!dev) {
        std::fprintf(stderr, "penumbra_bench_shadow: %s\n", dev.error().describe().c_str());
        return 1;
    }
    Floors floors(**dev);
    std::string csv = "section,case,penumbra_ms,floor_ms,ratio,extra\n";
    std::printf("device: %s, median of %u frames\n\n", (*dev)->context().caps().deviceName.c_str(), o.frames);

    // 1. Light pass vs the bare depth pass.
    std::printf("light pass             penumbra ms   bare ms   ratio\n");
    struct LightCase { LightType type; uint32_t res; size_t tris; };
    std::vector<LightCase> lightCases;
    for (LightType t : {LightType::Directional, LightType::Spot, LightType::Point}) {
        if (o.quick) {
            lightCases.push_back({t, 512, 1000});
            continue;
        }
        for (uint32_t res : {512u, 1024u, 2048u, 4096u}) lightCases.push_back({t, res, 10000});
        for (size_t tris : {1000ul, 100000ul, 1000000ul}) lightCases.push_back({t, 2048, tris});
    }
    for (const LightCase& c : lightCases) {
        const Scene scene = casterField(c.tris, c.type);
        tools::RenderRequest req;
        req.width = 320;
        req.height = 180;
        req.frames = o.frames;
        req.timing = true;
        req.shadows.resolution = c.res;
        req.shadows.cache = false;
        req.shadows.cascades = 1;
        auto r = tools::renderOffscreen(**dev, scene, req);
        if (!r) {
            std::fprintf(stderr, "%s\n", r.error().describe().c_str());
            return 1;
        }
        const double ours = lightPassMs(*r), bare = floors.depthPass(scene, r->shadow, o.frames);
        char name[96];
        std::snprintf(name, sizeof name, "%s %u^2 %zu tris", lightTypeName(c.type), c.res, scene.triangleCount());
        std::printf("%-28s %8.2f  %8.2f   %5.2fx\n", name, ours, bare, ours / bare);
        csv += std::string("light,") + name + "," + std::to_string(ours) + "," + std::to_string(bare) + "," + std::to_string(ours / bare) + ",\n";
    }

    // 2. Filters at 1280x720: main-pass cost over no shadows, against the bare compare pass.
    std::printf("\nfilter (1280x720)      main ms  filter ms  taps  bare ms   ratio\n");
    const Scene def = *builtinScene("default");
    auto mainMs = [&](const ShadowSettings& s) {
        tools::RenderRequest req;
        req.width = o.quick ? 320 : 1280;
        req.height = o.quick ? 180 : 720;
        req.frames = o.frames;
        req.timing = true;
        req.shadows = s;
        auto r = tools::renderOffscreen(**dev, def, req);
        return r ? r->medianMs["main"] : -1.0;
    };
    ShadowSettings none;
    none.enabled = false;
    (void)mainMs(none);  // warm-up: the first frames of a process pay for lazy driver work
    const double base = mainMs(none);
    struct FilterCase { const char* name; ShadowFilter f; uint32_t size; bool shader; uint32_t taps; };
    const FilterCase filters[] = {{"hard", ShadowFilter::Hard, 3, false, 1},      {"pcf 2x2 (sampler)", ShadowFilter::Bilinear, 3, false, 1},
                                  {"pcf 2x2 (shader)", ShadowFilter::Bilinear, 3, true, 4}, {"box 3x3", ShadowFilter::Box, 3, false, 9},
                                  {"box 5x5", ShadowFilter::Box, 5, false, 25},   {"box 7x7", ShadowFilter::Box, 7, false, 49},
                                  {"poisson 16", ShadowFilter::Poisson, 3, false, 16}, {"pcss 16+32", ShadowFilter::Pcss, 3, false, 48}};
    for (const FilterCase& f : filters) {
        ShadowSettings s;
        s.filter = f.f;
        s.pcfSize = f.size;
        s.shaderBilinear = f.shader;
        const double m = mainMs(s), cost = std::max(m - base, 0.0);
        const double bare = floors.comparePass(f.taps, o.quick ? 320 : 1280, o.quick ? 180 : 720, o.frames);
        std::printf("%-20s %8.2f  %8.2f  %4u  %7.2f  %5.2fx\n", f.name, m, cost, f.taps, bare, cost / bare);
        csv += std::string("filter,") + f.name + "," + std::to_string(cost) + "," + std::to_string(bare) + "," +
               std::to_string(cost / bare) + ",main " + std::to_string(m) + "\n";
    }

    // 3. Sascha Willems' shadowmapping defaults beside Penumbra's.
    std::printf("\nscene            settings        light ms  main ms  mismatch   acne     leaks    mae\n");
    ShadowSettings willems;
    willems.resolution = 2048;
    willems.format = VK_FORMAT_D16_UNORM;
    willems.filter = ShadowFilter::Box;
    willems.pcfSize = 3;
    willems.biasConstant = 1.25f;
    willems.biasSlope = 1.75f;
    willems.normalOffsetTexels = 0.0f;
    willems.cache = false;
    ShadowSettings ours;
    ours.cache = false;
    std::vector<std::pair<std::string, Scene>> scenes = {{"default", def}, {"hovering_slab", test::hoveringSlab()}};
    if (!o.quick) scenes.push_back({"grazing_poles", test::grazingPoles()});
    for (const auto& [name, scene] : scenes) {
        auto caster = reference::RayCaster::create(scene);
        for (const auto& [label, s] : {std::pair<const char*, ShadowSettings>{"willems", willems}, {"penumbra", ours}}) {
            tools::RenderRequest req;
            req.width = 640;
            req.height = 360;
            req.frames = o.frames;
            req.timing = true;
            req.aov = true;
            req.shadows = s;
            auto r = tools::renderOffscreen(**dev, scene, req);
            if (!r || !caster) return 1;
            const auto m = reference::compareVisibility(r->aov, **caster, scene.lights[0]);
            std::printf("%-16s %-14s %8.2f %8.2f  %7.3f%%  %6.3f%%  %6.3f%%  %.4f\n", name.c_str(), label, lightPassMs(*r),
                        r->medianMs["main"], m.mismatch * 100, m.acneFraction * 100, m.leakFraction * 100, m.meanAbsError);
            csv += "peer," + name + " " + label + "," + std::to_string(lightPassMs(*r) + r->medianMs["main"]) + ",,," +
                   "mismatch " + std::to_string(m.mismatch) + " acne " + std::to_string(m.acneFraction) + " leak " +
                   std::to_string(m.leakFraction) + " mae " + std::to_string(m.meanAbsError) + "\n";
        }
    }
    // 4. Planar projected shadows beside a shadow map on the same scene with one receiver, and the
    //    two offset paths beside each other (whole frame: light pass + main pass).
    std::printf("\nplanar (%s, 640x360)     frame ms  main ms  mismatch on the receiver\n", "planar scene");
    const Scene planarScene = *builtinScene("planar");
    auto everything = reference::RayCaster::create(planarScene, false);
    auto occluders = reference::RayCaster::create(planarScene, true);
    struct PlanarCase { const char* name; bool planar; PlanarOffset offset; };
    for (const PlanarCase& c : {PlanarCase{"shadow map (cube, pcf)", false, PlanarOffset::DepthBias},
                                PlanarCase{"planar, depth bias", true, PlanarOffset::DepthBias},
                                PlanarCase{"planar, ordering", true, PlanarOffset::Ordering}}) {
        tools::RenderRequest req;
        req.width = 640;
        req.height = 360;
        req.frames = o.frames;
        req.timing = true;
        req.aov = true;
        req.shadows.cache = false;
        req.shadows.enabled = !c.planar;
        req.planar.enabled = c.planar;
        req.planar.offset = c.offset;
        auto r = tools::renderOffscreen(**dev, planarScene, req);
        if (!r || !everything || !occluders) return 1;
        const auto picked = reference::pickInstances(**everything, r->view, r->proj, req.width, req.height);
        std::vector<uint8_t> mask(picked.size());
        for (size_t i = 0; i < picked.size(); ++i) mask[i] = picked[i] != UINT32_MAX && planarScene.instances[picked[i]].receiver;
        const auto m = reference::compareVisibility(r->aov, **occluders, planarScene.lights[0], 1, 2, nullptr, &mask);
        std::printf("%-26s %8.2f %8.2f  %7.3f%%\n", c.name, r->frameMs, r->medianMs["main"], m.mismatch * 100);
        csv += std::string("planar,") + c.name + "," + std::to_string(r->frameMs) + ",,," + "mismatch " + std::to_string(m.mismatch) + "\n";
    }
    if (!o.csv.empty()) std::ofstream(o.csv) << csv;
    return 0;
}
