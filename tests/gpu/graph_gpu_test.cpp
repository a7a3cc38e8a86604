// Real graphs on lavapipe with validation and synchronization validation on: ping-pong passes over
// aliased transients, an imported target left in the host's layout, per-pass timings. Pixels read
// back prove the data arrived.
#include "gpu_fixture.h"

#include <penumbra/graph.h>
#include <penumbra/resources.h>

#include <cstring>

using namespace penumbra;
using penumbra::test::device;

namespace {

constexpr uint32_t kSize = 32;

struct Target {
    Image image;
    Buffer readback;
};

Target makeTarget(const Context& ctx) {
    Target t;
    t.image = *createImage(ctx, {VK_FORMAT_R8G8B8A8_UNORM, kSize, kSize, 1, 1, false,
                                 VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                     VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT},
                           "host.target");
    t.readback = *createBuffer(ctx, kSize * kSize * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback, "host.readback");
    return t;
}

ImportedImageDesc importDesc(const Target& t, ResourceState initial, ResourceState final) {
    ImportedImageDesc d;
    d.image = t.image.image;
    d.view = t.image.view;
    d.format = VK_FORMAT_R8G8B8A8_UNORM;
    d.width = d.height = kSize;
    d.usage = t.image.desc.usage;
    d.initial = initial;
    d.final = final;
    return d;
}

// Copies one whole kSize^2 colour image into another inside a pass.
void copyImage(PassContext& ctx, ImageHandle src, ImageHandle dst) {
    VkImageCopy region{};
    region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.dstSubresource = region.srcSubresource;
    region.extent = {kSize, kSize, 1};
    ctx.context().vk().vkCmdCopyImage(ctx.cmd(), ctx.image(src), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, ctx.image(dst),
                                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
}

uint32_t pixel(const Context& ctx, const Buffer& b, uint32_t x, uint32_t y) {
    (void)invalidateBuffer(ctx, b);
    uint32_t v;
    std::memcpy(&v, static_cast<const uint8_t*>(b.mapped) + (size_t(y) * kSize + x) * 4, 4);
    return v;
}

constexpr uint32_t rgba(uint8_t r, uint8_t g, uint8_t b, uint8_t a) {
    return uint32_t(r) | uint32_t(g) << 8 | uint32_t(b) << 16 | uint32_t(a) << 24;
}

}  // namespace

class GraphGpu : public penumbra::test::GpuTest {};

TEST_F(GraphGpu, PingPongOverAliasedTransientsDeliversTheLastWrite) {
    Target t = makeTarget(ctx());
    RenderGraph g(&ctx());
    const ImageHandle target = g.importImage(
        "target", importDesc(t, {}, {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                                     VK_ACCESS_2_TRANSFER_READ_BIT}));
    // A (cleared green) -> copied into B -> B cleared region untouched -> C (cleared blue, aliasing
    // A) gets B's green copied over its left half... The final target must hold B's green.
    struct D { ImageHandle a, b, c, t; };
    auto clearTo = [](VkClearColorValue c) { AttachmentOptions o; o.clear.color = c; return o; };
    const auto& p0 = g.addPass<D>("p0.clearA", [&](PassBuilder& b, D& d) {
        d.a = b.writeColor(b.createImage("A", {VK_FORMAT_R8G8B8A8_UNORM, kSize, kSize}), clearTo({{0, 1, 0, 1}}));
    }, [](PassContext&, const D&) {});
    const auto& p1 = g.addPass<D>("p1.copyAtoB", [&](PassBuilder& b, D& d) {
        d.a = b.read(p0.a, ImageRead::TransferSrc);
        d.b = b.write(b.createImage("B", {VK_FORMAT_R8G8B8A8_UNORM, kSize, kSize}), ImageWrite::TransferDst);
    }, [](PassContext& ctx, const D& d) { copyImage(ctx, d.a, d.b); });
    const auto& p2 = g.addPass<D>("p2.clearC", [&](PassBuilder& b, D& d) {
        d.c = b.writeColor(b.createImage("C", {VK_FORMAT_R8G8B8A8_UNORM, kSize, kSize}), clearTo({{0, 0, 1, 1}}));
    }, [](PassContext&, const D&) {});
    const auto& p3 = g.addPass<D>("p3.copyBtoC", [&](PassBuilder& b, D& d) {
        d.b = b.read(p1.b, ImageRead::TransferSrc);
        d.c = b.write(p2.c, ImageWrite::TransferDst);
    }, [](PassContext& ctx, const D& d) { copyImage(ctx, d.b, d.c); });
    g.addPass<D>("p4.copyCtoTarget", [&](PassBuilder& b, D& d) {
        d.c = b.read(p3.c, ImageRead::TransferSrc);
        d.t = b.write(target, ImageWrite::TransferDst);
    }, [](PassContext& ctx, const D& d) { copyImage(ctx, d.c, d.t); });
    auto compiled = g.compile();
    ASSERT_TRUE(compiled) << compiled.error().describe();
    std::printf("%s", g.dumpText().c_str());
    // A's last use (p1) ends before C's first (p2): C takes A's bytes.
    EXPECT_LT(g.stats().transientBytesAliased, g.stats().transientBytesUnaliased);
    ASSERT_TRUE(device().submitAndWait([&](VkCommandBuffer cmd) {
        ASSERT_TRUE(g.execute(cmd));
        recordImageReadback(ctx(), cmd, t.image.image, VK_FORMAT_R8G8B8A8_UNORM, kSize, kSize, 0, t.readback);
    }));
    EXPECT_EQ(pixel(ctx(), t.readback, 0, 0), rgba(0, 255, 0, 255));
    EXPECT_EQ(pixel(ctx(), t.readback, kSize - 1, kSize - 1), rgba(0, 255, 0, 255));
    destroyImage(ctx(), t.image);
    destroyBuffer(ctx(), t.readback);
}

TEST_F(GraphGpu, ImportedTargetIsLeftInTheLayoutTheHostAskedFor) {
    Target t = makeTarget(ctx());
    RenderGraph g(&ctx());
    // The host wants to sample the target in its own fragment shader afterwards.
    const ResourceState hostWants{VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                                  VK_ACCESS_2_SHADER_SAMPLED_READ_BIT};
    const ImageHandle target = g.importImage("target", importDesc(t, {}, hostWants));
    g.addPass("clear", [&](PassBuilder& b) {
        AttachmentOptions o;
        o.clear.color = {{1, 0, 0, 1}};
        b.writeColor(target, o);
    }, [](PassContext&) {});
    ASSERT_TRUE(g.compile());
    ASSERT_TRUE(device().submitAndWait([&](VkCommandBuffer cmd) {
        ASSERT_TRUE(g.execute(cmd));
        // The host's own barrier assumes SHADER_READ_ONLY_OPTIMAL: validation reports a layout
        // mismatch at submit if the graph left anything else.
        VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
        b.srcStageMask = hostWants.stages;
        b.srcAccessMask = 0;
        b.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        b.dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
        b.oldLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        b.image = t.image.image;
        b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dep.imageMemoryBarrierCount = 1;
        dep.pImageMemoryBarriers = &b;
        ctx().vk().vkCmdPipelineBarrier2(cmd, &dep);
        recordImageReadback(ctx(), cmd, t.image.image, VK_FORMAT_R8G8B8A8_UNORM, kSize, kSize, 0, t.readback);
    }));
    EXPECT_EQ(pixel(ctx(), t.readback, 5, 7), rgba(255, 0, 0, 255));
    destroyImage(ctx(), t.image);
    destroyBuffer(ctx(), t.readback);
}

TEST_F(GraphGpu, CachedFramesReuseTransientsAndReportPassTimings) {
    Target t = makeTarget(ctx());
    GraphOptions options;
    options.timing = true;
    RenderGraph g(&ctx(), options);
    for (int frame = 0; frame < 3; ++frame) {
        g.reset();
        const ImageHandle target = g.importImage(
            "target", importDesc(t, {}, {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                                         VK_ACCESS_2_TRANSFER_READ_BIT}));
        ImageHandle scratch;
        g.addPass("fill", [&](PassBuilder& b) {
            AttachmentOptions o;
            o.clear.color = {{0, 0, 1, 1}};
            scratch = b.writeColor(b.createImage("scratch", {VK_FORMAT_R8G8B8A8_UNORM, kSize, kSize}), o);
        }, [](PassContext&) {});
        g.addPass("blit", [&](PassBuilder& b) {
            b.read(scratch, ImageRead::TransferSrc);
            b.write(target, ImageWrite::TransferDst);
        }, [&, scratch, target](PassContext& ctx) { copyImage(ctx, scratch, target); });
        ASSERT_TRUE(g.compile());
        ASSERT_TRUE(device().submitAndWait([&](VkCommandBuffer cmd) { ASSERT_TRUE(g.execute(cmd)); }));
        const auto timings = g.readTimings();
        ASSERT_EQ(timings.size(), 2u);
        EXPECT_EQ(timings[0].pass, "fill");
        EXPECT_EQ(timings[1].pass, "blit");
        for (const auto& pt : timings) EXPECT_GE(pt.ms, 0.0);
    }
    EXPECT_EQ(g.stats().compiles, 1u);
    EXPECT_EQ(g.stats().cacheHits, 2u);
    destroyImage(ctx(), t.image);
    destroyBuffer(ctx(), t.readback);
}
