// CPU-only tests of render graph compile: culling, ordering, barrier plans, layout transitions,
// aliasing and every error case. No device: the graph plans with a memory model.
#include <penumbra/graph.h>

#include <gtest/gtest.h>

using namespace penumbra;

namespace {

constexpr VkPipelineStageFlags2 kDepth =
    VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
constexpr VkAccessFlags2 kDepthRW =
    VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
constexpr VkPipelineStageFlags2 kFrag = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
constexpr VkPipelineStageFlags2 kColorOut = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;

ImportedImageDesc hostTarget(VkImageLayout finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR) {
    ImportedImageDesc d;
    d.image = reinterpret_cast<VkImage>(uintptr_t(0x1000));
    d.view = reinterpret_cast<VkImageView>(uintptr_t(0x2000));
    d.format = VK_FORMAT_R8G8B8A8_UNORM;
    d.width = 64;
    d.height = 32;
    d.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    d.initial = {VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE};
    d.final = {finalLayout, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE};
    return d;
}

struct ShadowFrame {
    PassId shadow, main;
    ImageHandle map;
};

// The shape every technique has: a depth pass whose map a main pass samples into a host target.
ShadowFrame addShadowFrame(RenderGraph& g, ImageHandle target) {
    ShadowFrame f;
    f.shadow = g.addPass("shadow", [&](PassBuilder& b) {
        f.map = b.createImage("shadow.map", {VK_FORMAT_D32_SFLOAT, 256, 256});
        f.map = b.writeDepth(f.map);
    }, nullptr);
    f.main = g.addPass("main", [&](PassBuilder& b) {
        b.read(f.map, ImageRead::CompareSampled);
        b.writeColor(target);
    }, nullptr);
    return f;
}

}  // namespace

TEST(GraphCompile, DepthPassFeedingMainPassHasExactBarriers) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    addShadowFrame(g, target);
    ASSERT_TRUE(g.compile());
    ASSERT_EQ(g.order(), (std::vector<uint32_t>{0, 1}));
    const auto& batches = g.barriers();
    ASSERT_EQ(batches.size(), 3u);
    // Before "shadow": the fresh map goes UNDEFINED -> ATTACHMENT_OPTIMAL.
    EXPECT_EQ(batches[0].beforePass, 0u);
    ASSERT_EQ(batches[0].images.size(), 1u);
    EXPECT_EQ(batches[0].images[0], (ImageBarrier{1, VK_PIPELINE_STAGE_2_NONE, kDepth, 0, kDepthRW,
                                                  VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL}));
    // Before "main", in one batch: RAW on the map (depth write -> fragment sample), and the host
    // target's transition to a colour attachment.
    EXPECT_EQ(batches[1].beforePass, 1u);
    ASSERT_EQ(batches[1].images.size(), 2u);
    EXPECT_EQ(batches[1].images[0],
              (ImageBarrier{1, kDepth, kFrag, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                            VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL,
                            VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL}));
    EXPECT_EQ(batches[1].images[1], (ImageBarrier{0, VK_PIPELINE_STAGE_2_NONE, kColorOut, 0,
                                                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                                                  VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL}));
    // After the last pass: the target is left in the layout the host asked for.
    EXPECT_EQ(batches[2].beforePass, kInvalidIndex);
    ASSERT_EQ(batches[2].images.size(), 1u);
    EXPECT_EQ(batches[2].images[0],
              (ImageBarrier{0, kColorOut, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, 0,
                            VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR}));
    EXPECT_EQ(g.stats().barrierBatches, 3u);
    EXPECT_EQ(g.stats().barriers, 4u);
}

TEST(GraphCompile, CullsPassesThatReachNoOutput) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    const ShadowFrame f = addShadowFrame(g, target);
    // A second light whose map nobody samples, and a debug pass reading it: both cost nothing.
    ImageHandle unused;
    const PassId lonely = g.addPass("shadow.unseen", [&](PassBuilder& b) {
        unused = b.writeDepth(b.createImage("unseen.map", {VK_FORMAT_D32_SFLOAT, 1024, 1024}));
    }, nullptr);
    const PassId debug = g.addPass("debug.view", [&](PassBuilder& b) {
        b.read(unused, ImageRead::Sampled);
        b.writeColor(b.createImage("debug.out", {VK_FORMAT_R8G8B8A8_UNORM, 64, 64}));
    }, nullptr);
    ASSERT_TRUE(g.compile());
    EXPECT_TRUE(g.culled(lonely));
    EXPECT_TRUE(g.culled(debug));
    EXPECT_FALSE(g.culled(f.shadow));
    EXPECT_FALSE(g.culled(f.main));
    EXPECT_EQ(g.stats().culledPasses, 2u);
    // The culled map gets no memory: only the live shadow map (256x256x4 bytes) does.
    ASSERT_EQ(g.placements().size(), 1u);
    EXPECT_EQ(g.stats().transientBytesUnaliased, 256u * 256u * 4u);
}

TEST(GraphCompile, SideEffectKeepsAPassAlive) {
    RenderGraph g(nullptr);
    const PassId readback = g.addPass("readback", [&](PassBuilder& b) {
        b.writeColor(b.createImage("scratch", {VK_FORMAT_R8G8B8A8_UNORM, 8, 8}));
        b.sideEffect();
    }, nullptr);
    ASSERT_TRUE(g.compile());
    EXPECT_FALSE(g.culled(readback));
}

TEST(GraphCompile, WriteAfterReadWaitsForTheReaderWithoutAccessMasks) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget(VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL));
    ImageHandle map;
    g.addPass("shadow", [&](PassBuilder& b) { map = b.writeDepth(b.createImage("map", {VK_FORMAT_D32_SFLOAT, 64, 64})); }, nullptr);
    ImageHandle t1;
    g.addPass("main", [&](PassBuilder& b) {
        b.read(map, ImageRead::Sampled);
        t1 = b.writeColor(target);
    }, nullptr);
    // The same map written again after it was sampled (e.g. a second cascade rendered in place).
    ImageHandle map2;
    g.addPass("shadow.again", [&](PassBuilder& b) { map2 = b.writeDepth(map, {LoadOp::Clear}); }, nullptr);
    g.addPass("overlay", [&](PassBuilder& b) {
        b.read(map2, ImageRead::Sampled);
        AttachmentOptions keep;
        keep.load = LoadOp::Load;
        b.writeColor(t1, keep);
    }, nullptr);
    ASSERT_TRUE(g.compile());
    ASSERT_EQ(g.order(), (std::vector<uint32_t>{0, 1, 2, 3}));
    const auto& b = g.barriers();
    // Batch before "shadow.again" (order position 2): WAR on the map. The sample must finish
    // (fragment stage) before the depth write; the clear discards contents, so the old layout
    // is READ_ONLY and there is nothing to make available (srcAccess 0).
    const BarrierBatch* war = nullptr;
    for (const BarrierBatch& batch : b)
        if (batch.beforePass == 2) war = &batch;
    ASSERT_NE(war, nullptr);
    ASSERT_EQ(war->images.size(), 1u);
    EXPECT_EQ(war->images[0], (ImageBarrier{1, kFrag, kDepth, 0, kDepthRW, VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL,
                                            VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL}));
    // Before "overlay": RAW on the map again, and a WAW on the colour target (load keeps it).
    const BarrierBatch* last = nullptr;
    for (const BarrierBatch& batch : b)
        if (batch.beforePass == 3) last = &batch;
    ASSERT_NE(last, nullptr);
    ASSERT_EQ(last->images.size(), 2u);
    EXPECT_EQ(last->images[1].resource, 0u);
    EXPECT_EQ(last->images[1].oldLayout, VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL);
    EXPECT_EQ(last->images[1].newLayout, VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL);
    EXPECT_EQ(last->images[1].srcAccess, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
    EXPECT_EQ(last->images[1].dstAccess,
              VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT);
    // The host asked for ATTACHMENT_OPTIMAL and no later access: no final barrier.
    for (const BarrierBatch& batch : b) EXPECT_NE(batch.beforePass, kInvalidIndex);
}

TEST(GraphCompile, ReadAfterReadInTheSameLayoutNeedsNoBarrier) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget(VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL));
    ImageHandle map;
    g.addPass("shadow", [&](PassBuilder& b) { map = b.writeDepth(b.createImage("map", {VK_FORMAT_D32_SFLOAT, 64, 64})); }, nullptr);
    ImageHandle a, c;
    g.addPass("sampleA", [&](PassBuilder& b) {
        b.read(map, ImageRead::CompareSampled);
        a = b.writeColor(b.createImage("a", {VK_FORMAT_R8G8B8A8_UNORM, 64, 64}));
    }, nullptr);
    g.addPass("sampleB", [&](PassBuilder& b) {
        b.read(map, ImageRead::CompareSampled);
        b.read(a, ImageRead::Sampled);
        b.writeColor(target);
    }, nullptr);
    ASSERT_TRUE(g.compile());
    for (const BarrierBatch& batch : g.barriers()) {
        if (batch.beforePass != 2) continue;
        for (const ImageBarrier& ib : batch.images) EXPECT_NE(ib.resource, 1u) << "redundant barrier on the map";
    }
}

TEST(GraphCompile, ReadByANewStageGetsItsOwnBarrier) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget(VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL));
    ImageHandle map;
    g.addPass("shadow", [&](PassBuilder& b) { map = b.writeDepth(b.createImage("map", {VK_FORMAT_D32_SFLOAT, 64, 64})); }, nullptr);
    ImageHandle t1;
    g.addPass("fragRead", [&](PassBuilder& b) {
        b.read(map, ImageRead::Sampled, kStageFragment);
        t1 = b.writeColor(target);
    }, nullptr);
    g.addPass("vertRead", [&](PassBuilder& b) {
        b.read(map, ImageRead::Sampled, kStageVertex);
        b.writeColor(t1, {LoadOp::Load});
    }, nullptr);
    ASSERT_TRUE(g.compile());
    const BarrierBatch* batch = nullptr;
    for (const BarrierBatch& bb : g.barriers())
        if (bb.beforePass == 2) batch = &bb;
    ASSERT_NE(batch, nullptr);
    // The transition to READ_ONLY happened before the fragment stage; the vertex stage must wait
    // on that (execution chain through FRAGMENT_SHADER), with no layout change.
    ASSERT_GE(batch->images.size(), 1u);
    EXPECT_EQ(batch->images[0], (ImageBarrier{1, kFrag, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, 0,
                                              VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL,
                                              VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL}));
}

TEST(GraphCompile, BufferWriteThenVertexReadGetsABufferBarrier) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget(VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL));
    BufferHandle verts;
    g.addPass("skin", [&](PassBuilder& b) {
        verts = b.write(b.createBuffer("skinned", {4096}), BufferWrite::Storage, kStageCompute);
    }, nullptr);
    g.addPass("draw", [&](PassBuilder& b) {
        b.read(verts, BufferRead::Vertex);
        b.writeColor(target);
    }, nullptr);
    ASSERT_TRUE(g.compile());
    const BarrierBatch& before = g.barriers()[0];
    EXPECT_EQ(before.beforePass, 1u);
    ASSERT_EQ(before.buffers.size(), 1u);
    EXPECT_EQ(before.buffers[0], (BufferBarrier{1, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                                VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT,
                                                VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                                VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT}));
}

TEST(GraphCompile, AliasesTransientsWhoseLifetimesDoNotOverlap) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    // Ping-pong: A -> B -> C -> target. A and C never live at once, so they may share bytes.
    ImageHandle a, b2, c;
    g.addPass("p0", [&](PassBuilder& b) { a = b.writeColor(b.createImage("A", {VK_FORMAT_R8G8B8A8_UNORM, 128, 128})); }, nullptr);
    g.addPass("p1", [&](PassBuilder& b) {
        b.read(a, ImageRead::Sampled);
        b2 = b.writeColor(b.createImage("B", {VK_FORMAT_R8G8B8A8_UNORM, 128, 128}));
    }, nullptr);
    g.addPass("p2", [&](PassBuilder& b) {
        b.read(b2, ImageRead::Sampled);
        c = b.writeColor(b.createImage("C", {VK_FORMAT_R8G8B8A8_UNORM, 128, 128}));
    }, nullptr);
    g.addPass("p3", [&](PassBuilder& b) {
        b.read(c, ImageRead::Sampled);
        b.writeColor(target);
    }, nullptr);
    ASSERT_TRUE(g.compile());
    const auto& pl = g.placements();
    ASSERT_EQ(pl.size(), 3u);
    const VkDeviceSize size = 128 * 128 * 4;
    EXPECT_EQ(pl[0].offset, 0u);       // A
    EXPECT_EQ(pl[1].offset, size);     // B overlaps A (p1 reads A, writes B)
    EXPECT_EQ(pl[2].offset, 0u);       // C reuses A's bytes
    EXPECT_EQ(g.stats().transientBytesAliased, 2 * size);
    EXPECT_EQ(g.stats().transientBytesUnaliased, 3 * size);
    // C's first use waits for A's last use (a sample in p1) through a memory barrier.
    const BarrierBatch* beforeP2 = nullptr;
    for (const BarrierBatch& bb : g.barriers())
        if (bb.beforePass == 2) beforeP2 = &bb;
    ASSERT_NE(beforeP2, nullptr);
    ASSERT_EQ(beforeP2->memory.size(), 1u);
    EXPECT_EQ(beforeP2->memory[0].srcStages, kFrag);
    EXPECT_EQ(beforeP2->memory[0].dstStages, kColorOut);
}

TEST(GraphCompile, AliasingCanBeTurnedOff) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    ImageHandle a, c;
    g.addPass("p0", [&](PassBuilder& b) { a = b.writeColor(b.createImage("A", {VK_FORMAT_R8G8B8A8_UNORM, 16, 16})); }, nullptr);
    g.addPass("p1", [&](PassBuilder& b) {
        b.read(a, ImageRead::Sampled);
        c = b.writeColor(b.createImage("C", {VK_FORMAT_R8G8B8A8_UNORM, 16, 16}));
    }, nullptr);
    g.addPass("p2", [&](PassBuilder& b) {
        b.read(c, ImageRead::Sampled);
        b.writeColor(b.createImage("D", {VK_FORMAT_R8G8B8A8_UNORM, 16, 16}));
        b.writeColor(target);
    }, nullptr);
    CompileOptions options;
    options.aliasTransients = false;
    ASSERT_TRUE(g.compile(options));
    EXPECT_EQ(g.stats().transientBytesAliased, g.stats().transientBytesUnaliased);
}

TEST(GraphCompile, OrdersByDependenciesNotDeclarationAlone) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    PassId host = g.addPass("host.ui", [&](PassBuilder& b) { b.sideEffect(); }, nullptr);
    const ShadowFrame f = addShadowFrame(g, target);
    g.addDependency(f.main, host);  // the host's UI pass must follow the main pass
    ASSERT_TRUE(g.compile());
    EXPECT_EQ(g.order(), (std::vector<uint32_t>{f.shadow.index, f.main.index, host.index}));
}

// ---- Errors ----------------------------------------------------------------------------------------

namespace {
std::string compileError(RenderGraph& g) {
    auto r = g.compile();
    EXPECT_FALSE(r);
    if (r) return {};
    EXPECT_EQ(r.error().code, Errc::InvalidGraph);
    return r.error().message;
}
}  // namespace

TEST(GraphErrors, ReadingANeverWrittenResource) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    g.addPass("main", [&](PassBuilder& b) {
        b.read(b.createImage("ghost", {VK_FORMAT_D32_SFLOAT, 8, 8}), ImageRead::Sampled);
        b.writeColor(target);
    }, nullptr);
    const std::string e = compileError(g);
    EXPECT_NE(e.find("pass 'main' uses 'ghost' as sampled, but nothing wrote it before"), std::string::npos) << e;
}

TEST(GraphErrors, TwoUnorderedWriters) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    g.addPass("a", [&](PassBuilder& b) { b.writeColor(target); }, nullptr);
    g.addPass("b", [&](PassBuilder& b) { b.writeColor(target); }, nullptr);  // same version again
    const std::string e = compileError(g);
    EXPECT_NE(e.find("pass 'b' writes 'target' version 0, but pass 'a' already wrote that version: two unordered writers"),
              std::string::npos) << e;
}

TEST(GraphErrors, StaleReadHandle) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    ImageHandle v1, stale;
    g.addPass("shadow", [&](PassBuilder& b) {
        stale = b.writeDepth(b.createImage("map", {VK_FORMAT_D32_SFLOAT, 8, 8}));
    }, nullptr);
    g.addPass("shadow2", [&](PassBuilder& b) { v1 = b.writeDepth(stale, {LoadOp::Load}); }, nullptr);
    g.addPass("main", [&](PassBuilder& b) {
        b.read(stale, ImageRead::Sampled);
        b.writeColor(target);
    }, nullptr);
    const std::string e = compileError(g);
    EXPECT_NE(e.find("pass 'main' reads 'map' version 1, but pass 'shadow2' already wrote that version: stale handle"),
              std::string::npos) << e;
}

TEST(GraphErrors, HandleFromAnEarlierFrame) {
    RenderGraph g(nullptr);
    const ImageHandle old = g.importImage("target", hostTarget());
    g.reset();
    g.addPass("main", [&](PassBuilder& b) { b.writeColor(old); }, nullptr);
    const std::string e = compileError(g);
    EXPECT_NE(e.find("pass 'main' writes a handle from an earlier frame"), std::string::npos) << e;
}

TEST(GraphErrors, Cycle) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    const ShadowFrame f = addShadowFrame(g, target);
    g.addDependency(f.main, f.shadow);  // contradicts the map's producer -> consumer edge
    const std::string e = compileError(g);
    EXPECT_NE(e.find("a cycle runs through passes 'shadow', 'main'"), std::string::npos) << e;
}

TEST(GraphErrors, FormatDoesNotAllowTheUse) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    g.addPass("bad", [&](PassBuilder& b) {
        b.writeDepth(b.createImage("not.depth", {VK_FORMAT_R8G8B8A8_UNORM, 8, 8}));
        b.writeColor(b.createImage("not.colour", {VK_FORMAT_D32_SFLOAT, 8, 8}));
        b.writeColor(target);
    }, nullptr);
    const std::string e = compileError(g);
    EXPECT_NE(e.find("'not.depth' as depth attachment, but R8G8B8A8_UNORM is not a depth format"), std::string::npos) << e;
    EXPECT_NE(e.find("'not.colour' as colour attachment, but D32_SFLOAT is a depth format"), std::string::npos) << e;
}

TEST(GraphErrors, ImportedUsageFlagsDoNotAllowTheUse) {
    RenderGraph g(nullptr);
    ImportedImageDesc d = hostTarget();
    d.usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT;  // no COLOR_ATTACHMENT
    const ImageHandle target = g.importImage("swapchain", d);
    g.addPass("main", [&](PassBuilder& b) { b.writeColor(target); }, nullptr);
    const std::string e = compileError(g);
    EXPECT_NE(e.find("pass 'main' uses 'swapchain' as colour attachment, but its usage flags lack that"),
              std::string::npos) << e;
}

TEST(GraphErrors, DeviceFormatFeaturesAreChecked) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    ImageHandle map;
    g.addPass("shadow", [&](PassBuilder& b) { map = b.writeDepth(b.createImage("map", {VK_FORMAT_D16_UNORM, 8, 8})); }, nullptr);
    g.addPass("main", [&](PassBuilder& b) {
        b.read(map, ImageRead::CompareSampled);
        b.writeColor(target);
    }, nullptr);
    CompileOptions options;
    options.formatFeatures = [](VkFormat f) -> VkFormatFeatureFlags2 {
        if (f == VK_FORMAT_D16_UNORM)  // attachment only, not sampled
            return VK_FORMAT_FEATURE_2_DEPTH_STENCIL_ATTACHMENT_BIT;
        return ~VkFormatFeatureFlags2(0);
    };
    auto r = g.compile(options);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("pass 'main' uses 'map' as compare-sampled, but the device does not support that for D16_UNORM"),
              std::string::npos) << r.error().message;
}

TEST(GraphErrors, FeedbackLoop) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    g.addPass("loop", [&](PassBuilder& b) {
        b.read(target, ImageRead::Sampled);
        b.writeColor(target);
    }, nullptr);
    const std::string e = compileError(g);
    EXPECT_NE(e.find("pass 'loop' both reads and writes 'target'"), std::string::npos) << e;
}

// ---- Cache -----------------------------------------------------------------------------------------

TEST(GraphCache, UnchangedFrameIsNotCompiledAgainAndAResizeIs) {
    RenderGraph g(nullptr);
    auto frame = [&](uint32_t width) {
        g.reset();
        ImportedImageDesc d = hostTarget();
        d.width = width;
        addShadowFrame(g, g.importImage("target", d));
        return g.compile();
    };
    ASSERT_TRUE(frame(64));
    ASSERT_TRUE(frame(64));
    ASSERT_TRUE(frame(64));
    EXPECT_EQ(g.stats().compiles, 1u);
    EXPECT_EQ(g.stats().cacheHits, 2u);
    ASSERT_TRUE(frame(128));  // the host resized its target
    EXPECT_EQ(g.stats().compiles, 2u);
}

// Every input of compile() is in the cache key: changing any one of them plans anew, and the same
// inputs again reuse the plan.
TEST(GraphCache, EveryCompileOptionIsPartOfTheKey) {
    RenderGraph g(nullptr);
    auto frame = [&](const CompileOptions& o) {
        g.reset();
        addShadowFrame(g, g.importImage("target", hostTarget()));
        return g.compile(o);
    };
    auto compilesFor = [&](const CompileOptions& o) {
        const uint64_t before = g.stats().compiles;
        EXPECT_TRUE(frame(o));
        return g.stats().compiles - before;
    };
    CompileOptions base;
    EXPECT_EQ(compilesFor(base), 1u);
    EXPECT_EQ(compilesFor(base), 0u) << "the same options reuse the plan";
    CompileOptions noAlias = base;
    noAlias.aliasTransients = false;
    EXPECT_EQ(compilesFor(noAlias), 1u) << "aliasTransients";
    EXPECT_EQ(compilesFor(noAlias), 0u);
    // A memory model: planned with it (its sizes show in the stats), then keyed.
    CompileOptions model = base;
    model.memoryModel = [](uint32_t) { return MemoryRequirements{1 << 20, 4096, ~0u}; };
    EXPECT_EQ(compilesFor(model), 1u) << "memoryModel, unkeyed";
    EXPECT_EQ(compilesFor(model), 1u) << "an unkeyed callback always plans anew";
    model.callbacksKey = 1;
    EXPECT_EQ(compilesFor(model), 1u) << "callbacksKey";
    EXPECT_EQ(compilesFor(model), 0u) << "a keyed callback is reused";
    const VkDeviceSize bytesWithModel = g.stats().transientBytesUnaliased;
    model.memoryModel = [](uint32_t) { return MemoryRequirements{2 << 20, 4096, ~0u}; };
    model.callbacksKey = 2;
    EXPECT_EQ(compilesFor(model), 1u) << "another callback under another key";
    EXPECT_EQ(g.stats().transientBytesUnaliased, 2 * bytesWithModel) << "the new model was used, not the cached plan";
    CompileOptions formats = base;
    formats.formatFeatures = [](VkFormat) { return VkFormatFeatureFlags2(~0ull); };
    formats.callbacksKey = 3;
    EXPECT_EQ(compilesFor(formats), 1u) << "formatFeatures";
    EXPECT_EQ(compilesFor(formats), 0u);
    EXPECT_EQ(compilesFor(base), 1u) << "back to the defaults";
}

TEST(GraphDebug, DotShowsCulledPassesGreyAndBarriersOnEdges) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    addShadowFrame(g, target);
    g.addPass("orphan", [&](PassBuilder& b) { b.writeDepth(b.createImage("x", {VK_FORMAT_D32_SFLOAT, 8, 8})); }, nullptr);
    ASSERT_TRUE(g.compile());
    const std::string dot = g.dumpDot();
    EXPECT_NE(dot.find("digraph penumbra"), std::string::npos);
    EXPECT_NE(dot.find("orphan\\n(culled)"), std::string::npos) << dot;
    EXPECT_NE(dot.find("label=\"ATTACHMENT_OPTIMAL->READ_ONLY_OPTIMAL\""), std::string::npos) << dot;
    const std::string text = g.dumpText();
    EXPECT_NE(text.find("culled 'orphan'"), std::string::npos) << text;
}

// A cube map rendered face by face: each pass renders one layer, so the earlier faces must
// survive (no pass is culled) and run in declaration order before the pass that samples them.
TEST(GraphCompile, LayerWritesKeepTheOtherLayersAndTheirPasses) {
    RenderGraph g(nullptr);
    const ImageHandle target = g.importImage("target", hostTarget());
    ImageHandle cube;
    std::vector<PassId> faces;
    for (uint32_t face = 0; face < 6; ++face) {
        faces.push_back(g.addPass("face" + std::to_string(face), [&, face](PassBuilder& b) {
            if (face == 0) cube = b.createImage("cube", {VK_FORMAT_D32_SFLOAT, 64, 64, 6, 1, true});
            AttachmentOptions att;
            att.baseLayer = face;
            cube = b.writeDepth(cube, att);
        }, nullptr));
    }
    g.addPass("main", [&](PassBuilder& b) {
        b.read(cube, ImageRead::CompareSampled);
        b.writeColor(target);
    }, nullptr);
    ASSERT_TRUE(g.compile());
    EXPECT_EQ(g.order(), (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6}));
    for (PassId f : faces) EXPECT_FALSE(g.culled(f));
}

// An import whose final layout is UNDEFINED (ResourceState's default: the host does not care
// what it holds afterwards) gets no final transition, since a barrier may not target UNDEFINED;
// with final stages it still gets the execution dependency, in the layout the last pass used.
TEST(GraphCompile, AnUndefinedFinalLayoutLeavesTheImageWhereTheLastPassUsedIt) {
    for (const bool ordered : {false, true}) {
        RenderGraph g(nullptr);
        ImportedImageDesc d = hostTarget(VK_IMAGE_LAYOUT_UNDEFINED);
        if (ordered) d.final = {VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
        const ImageHandle target = g.importImage("target", d);
        addShadowFrame(g, target);
        ASSERT_TRUE(g.compile());
        for (const BarrierBatch& b : g.barriers())
            for (const ImageBarrier& ib : b.images) EXPECT_NE(ib.newLayout, VK_IMAGE_LAYOUT_UNDEFINED) << "a barrier to UNDEFINED";
        const auto& last = g.barriers().back();
        if (!ordered) {
            EXPECT_NE(last.beforePass, kInvalidIndex) << "a final batch for an import that asked for nothing";
            continue;
        }
        ASSERT_EQ(last.beforePass, kInvalidIndex);
        ASSERT_EQ(last.images.size(), 1u);
        EXPECT_EQ(last.images[0], (ImageBarrier{0, kColorOut, VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                                                VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL,
                                                VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL}));
    }
}
