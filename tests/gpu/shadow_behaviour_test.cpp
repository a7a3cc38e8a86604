// How shadow maps behave over frames, read back from the GPU: a camera moving in sub-texel steps
// leaves the map's world-space content unchanged (texel snapping); an unchanged light keeps its
// cached map with no light pass, also when a host shadows several lights a frame; a light that
// cannot shadow the view gets no pass and no memory.
#include "gpu_fixture.h"

#include "offscreen.h"

#include <penumbra/builtin_scenes.h>
#include <penumbra/forward.h>
#include <penumbra/resources.h>
#include <penumbra/shadow_pass.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cstring>

using namespace penumbra;

namespace {

struct Frame {
    ForwardOutputs out;
    ShadowPlan shadow;    // the light's
    bool cached = false;
    std::vector<float> map;  // layer 0, when read back
    GraphStats stats{};
    size_t shadowBytes = 0;  // the renderer's persistent maps
    std::vector<std::string> passes;
};

// A unit box's positions and indices in device buffers, for the tests that hand ShadowPass their
// own casters; freed with it.
struct BoxBuffers {
    Mesh box = makeBox({0.5f, 0.5f, 0.5f});
    Buffer positions{}, indices{}, staging[2]{};
    bool ok = false;
    BoxBuffers() {
        const Context& ctx = test::device().context();
        Result<Buffer> p, i;
        const bool submitted = bool(test::device().submitAndWait([&](VkCommandBuffer cmd) {
            p = createBufferWithData(ctx, cmd, std::as_bytes(std::span(box.positions)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                     VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT,
                                     "test.positions", staging[0]);
            i = createBufferWithData(ctx, cmd, std::as_bytes(std::span(box.indices)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                     VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT, "test.indices", staging[1]);
        }));
        if (p) positions = *p;
        if (i) indices = *i;
        ok = submitted && p && i;
    }
    ~BoxBuffers() {
        for (Buffer* b : {&positions, &indices, &staging[0], &staging[1]}) destroyBuffer(test::device().context(), *b);
    }
    BoxBuffers(const BoxBuffers&) = delete;
    BoxBuffers& operator=(const BoxBuffers&) = delete;
};

class Harness {
public:
    explicit Harness(const Scene& scene) : scene_(scene) {
        const Context& ctx = test::device().context();
        renderer_ = std::move(*ForwardRenderer::create(ctx, {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_D32_SFLOAT, 2, false}));
        target_ = *createImage(ctx, {VK_FORMAT_R8G8B8A8_UNORM, 160, 90, 1, 1, false, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT},
                               "test.target");
        Result<void> up;
        EXPECT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) { up = renderer_->upload(cmd, scene); }));
        EXPECT_TRUE(up);
        renderer_->releaseUploads();
        graph_ = std::make_unique<RenderGraph>(&ctx);
    }
    ~Harness() {
        graph_.reset();
        renderer_.reset();
        destroyImage(test::device().context(), target_);
        destroyBuffer(test::device().context(), readback_);
    }

    Frame render(const Camera& camera, const ShadowSettings& settings, bool readMap) {
        const Context& ctx = test::device().context();
        Frame f;
        RenderGraph& g = *graph_;
        g.reset();
        ImportedImageDesc d;
        d.image = target_.image;
        d.view = target_.view;
        d.format = VK_FORMAT_R8G8B8A8_UNORM;
        d.width = 160;
        d.height = 90;
        d.usage = target_.desc.usage;
        d.final = {VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE};
        const ImageHandle color = g.importImage("target", d);
        FrameView view;
        view.camera = camera;
        view.width = 160;
        view.height = 90;
        ForwardPrepareInfo prepare;
        prepare.shadows = {settings};
        EXPECT_TRUE(renderer_->prepare(prepare));
        ForwardFrame frame;
        frame.color = color;
        frame.view = view;
        frame.lights = std::span(&scene_.lights[0], 1);
        frame.shadows = settings;
        auto added = renderer_->addPasses(g, frame);
        EXPECT_TRUE(added) << added.error().describe();
        f.out = *added;
        f.shadow = f.out.lights[0].plan;
        f.cached = f.out.lights[0].cached;
        const uint32_t res = f.shadow.resolution;
        if (readMap && f.out.lights[0].map.valid()) {
            if (!readback_.buffer) readback_ = *createBuffer(ctx, VkDeviceSize(res) * res * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                             MemoryUsage::Readback, "test.map.readback");
            struct Data { ImageHandle map; };
            g.addPass<Data>("readback",
                [&](PassBuilder& b, Data& data) { data.map = b.read(f.out.lights[0].map, ImageRead::TransferSrc); },
                [this, res](PassContext& pc, const Data& data) {
                    recordImageReadback(pc.context(), pc.cmd(), pc.image(data.map), VK_FORMAT_D32_SFLOAT, res, res, 0, readback_);
                });
        }
        EXPECT_TRUE(g.compile());
        Result<void> executed;
        EXPECT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) { executed = g.execute(cmd); }));
        EXPECT_TRUE(executed);
        f.stats = g.stats();
        f.shadowBytes = renderer_->cachedShadowBytes();
        for (uint32_t p : g.order()) f.passes.push_back(g.passName(p));
        if (readMap && f.out.lights[0].map.valid()) {
            EXPECT_TRUE(invalidateBuffer(ctx, readback_));
            f.map.resize(size_t(res) * res);
            std::memcpy(f.map.data(), readback_.mapped, f.map.size() * 4);
        }
        return f;
    }

private:
    Scene scene_;
    std::unique_ptr<ForwardRenderer> renderer_;
    std::unique_ptr<RenderGraph> graph_;
    Image target_{};
    Buffer readback_{};
};

bool hasPrefix(const std::vector<std::string>& passes, const std::string& prefix) {
    for (const std::string& p : passes)
        if (p.rfind(prefix, 0) == 0) return true;
    return false;
}

}  // namespace

class ShadowBehaviour : public penumbra::test::GpuTest {};

// Sub-texel camera steps: the map shifts by whole texels only, so after undoing the shift its
// texels are bit-identical where both maps see the scene.
TEST_F(ShadowBehaviour, SubTexelCameraMotionLeavesTheMapsWorldContentUnchanged) {
    Scene scene = *builtinScene("default");
    Harness h(scene);
    ShadowSettings settings;
    settings.cascades = 1;
    settings.maxDistance = 6.0f;  // a fit smaller than the scene: it follows the camera
    settings.cache = false;
    settings.resolution = 1024;
    const Camera base = scene.cameras[0];
    const Frame first = h.render(base, settings, true);
    ASSERT_TRUE(first.shadow.rendered);
    const double texel = first.shadow.texelWorld[0];
    const uint32_t res = first.shadow.resolution;
    size_t compared = 0, shifted = 0;
    for (int step = 1; step <= 6; ++step) {
        Camera moved = base;
        const glm::dvec3 delta = glm::dvec3(0.43, 0.0, -0.29) * texel * double(step) * 1.7;
        moved.position += delta;
        moved.target += delta;
        const Frame f = h.render(moved, settings, true);
        // The integer texel shift between the two maps, from their projections.
        const int sx = int(std::lround((f.shadow.clipFromWorld[0][3][0] - first.shadow.clipFromWorld[0][3][0]) * res / 2));
        const int sy = int(std::lround((f.shadow.clipFromWorld[0][3][1] - first.shadow.clipFromWorld[0][3][1]) * res / 2));
        shifted += (sx != 0 || sy != 0);
        size_t differ = 0;
        for (uint32_t y = 0; y < res; ++y)
            for (uint32_t x = 0; x < res; ++x) {
                // A world point at texel (x, y) of the first map is at (x - sx, y + sy) in the new one
                // (clip y grows down the rows in Vulkan, hence the sign).
                const int nx = int(x) - sx, ny = int(y) + sy;
                // Away from both maps' borders, where clipping at the frustum edge may round
                // differently once the grid has moved.
                auto inside = [&](int a) { return a >= 2 && a < int(res) - 2; };
                if (!inside(nx) || !inside(ny) || !inside(int(x)) || !inside(int(y))) continue;
                ++compared;
                differ += first.map[size_t(y) * res + x] != f.map[size_t(ny) * res + size_t(nx)];
            }
        EXPECT_EQ(differ, 0u) << "step " << step << " shift " << sx << "," << sy;
    }
    EXPECT_GT(shifted, 0u) << "the steps should have crossed at least one texel";
    EXPECT_GT(compared, size_t(res) * res);
}

TEST_F(ShadowBehaviour, AnUnchangedLightKeepsItsCachedMapWithoutALightPass) {
    Scene scene = *builtinScene("cube_on_plane");
    Harness h(scene);
    ShadowSettings settings;  // cache on by default
    const Frame a = h.render(scene.cameras[0], settings, false);
    EXPECT_FALSE(a.cached);
    EXPECT_TRUE(hasPrefix(a.passes, "shadow."));
    const Frame b = h.render(scene.cameras[0], settings, false);
    EXPECT_TRUE(b.cached);
    EXPECT_FALSE(hasPrefix(b.passes, "shadow.")) << "no light pass for a cached map";
    settings.biasSlope = 2.0f;  // a knob that changes the map's contents invalidates it
    const Frame c = h.render(scene.cameras[0], settings, false);
    EXPECT_FALSE(c.cached);
    EXPECT_TRUE(hasPrefix(c.passes, "shadow."));
}

// Moment shadow maps: the moment passes run with the light pass and only then; a cached map keeps
// its moments (no pass of either kind), a new blur radius draws both again, and the shadow memory
// counts the moments' four floats a texel beside the map's depth.
TEST_F(ShadowBehaviour, AMomentMapKeepsItsMomentsWhileCachedAndBlursAgainForANewRadius) {
    Scene scene = *builtinScene("spotsoft");
    Harness h(scene);
    ShadowSettings settings;
    settings.filter = ShadowFilter::Moments;
    settings.momentBlurTexels = 2;
    auto momentPasses = [](const Frame& f) {
        size_t n = 0;
        for (const std::string& p : f.passes) n += p.find(".moments.") != std::string::npos ? 1 : 0;
        return n;
    };
    const Frame a = h.render(scene.cameras[0], settings, false);
    ASSERT_TRUE(a.shadow.rendered && a.shadow.type == LightType::Spot);
    EXPECT_FALSE(a.cached);
    EXPECT_EQ(momentPasses(a), 2u * a.shadow.layers) << "rows and columns per layer";
    EXPECT_TRUE(hasPrefix(a.passes, "shadow.spot"));
    EXPECT_EQ(a.shadowBytes, size_t(a.shadow.resolution) * a.shadow.resolution * a.shadow.layers * (4 + 16));
    const Frame b = h.render(scene.cameras[0], settings, false);
    EXPECT_TRUE(b.cached);
    EXPECT_EQ(momentPasses(b), 0u) << "a cached map keeps its moments";
    EXPECT_FALSE(hasPrefix(b.passes, "shadow.spot")) << "and gets no light pass";
    settings.momentBlurTexels = 3;
    const Frame c = h.render(scene.cameras[0], settings, false);
    EXPECT_FALSE(c.cached);
    EXPECT_EQ(momentPasses(c), 2u * c.shadow.layers);
    settings.momentDownsample = 2;  // half-resolution moments: a quarter of the moment bytes, drawn again
    const Frame half = h.render(scene.cameras[0], settings, false);
    EXPECT_FALSE(half.cached);
    EXPECT_EQ(momentPasses(half), 2u * half.shadow.layers);
    EXPECT_EQ(half.shadowBytes, size_t(half.shadow.resolution) * half.shadow.resolution * half.shadow.layers * (4 + 4));
    settings.filter = ShadowFilter::Bilinear;  // no moments: no moment memory either
    const Frame d = h.render(scene.cameras[0], settings, false);
    EXPECT_EQ(momentPasses(d), 0u);
    EXPECT_EQ(d.shadowBytes, size_t(d.shadow.resolution) * d.shadow.resolution * d.shadow.layers * 4);
}

TEST_F(ShadowBehaviour, ALightThatCannotShadowTheViewGetsNoPassAndNoMemory) {
    Scene scene = *builtinScene("cube_on_plane");
    Harness h(scene);
    ShadowSettings settings;
    const Frame lit = h.render(scene.cameras[0], settings, false);
    ASSERT_TRUE(lit.shadow.rendered);
    scene.lights[0].castsShadow = false;
    Harness h2(scene);
    const Frame none = h2.render(scene.cameras[0], settings, false);
    EXPECT_FALSE(none.shadow.rendered);
    EXPECT_FALSE(hasPrefix(none.passes, "shadow."));
    const size_t mapBytes = size_t(lit.shadow.resolution) * lit.shadow.resolution * 4 * lit.shadow.layers;
    EXPECT_EQ(lit.shadowBytes, mapBytes) << "the light's persistent map, exactly its texels";
    EXPECT_EQ(none.shadowBytes, 0u) << "no map for a light that casts no shadow";
    // Nothing else grows either: what the graph allocates is the main pass's own depth buffer.
    EXPECT_EQ(none.stats.transientBytesUnaliased, lit.stats.transientBytesUnaliased);
    EXPECT_LT(none.stats.transientBytesUnaliased, mapBytes / 100);
    std::printf("with map %zu shadow bytes, without %zu; transients %llu\n", lit.shadowBytes, none.shadowBytes,
                static_cast<unsigned long long>(lit.stats.transientBytesUnaliased));
}

// With the cache off the light pass still runs, every frame, into the same persistent map: a
// light's pass is never culled for want of a Penumbra reader (a host's own pass may read it).
TEST_F(ShadowBehaviour, WithTheCacheOffTheLightPassRunsEveryFrameIntoTheSameMap) {
    Scene scene = *builtinScene("cube_on_plane");
    Harness h(scene);
    ShadowSettings settings;
    settings.cache = false;
    size_t bytes = 0;
    for (int frame = 0; frame < 3; ++frame) {
        const Frame f = h.render(scene.cameras[0], settings, false);
        EXPECT_FALSE(f.cached);
        EXPECT_TRUE(hasPrefix(f.passes, "shadow.")) << "frame " << frame;
        if (frame == 0) bytes = f.shadowBytes;
        EXPECT_EQ(f.shadowBytes, bytes) << "frame " << frame;
    }
}

namespace {

// Frames with a moving sun, a moving caster and a moving camera, recorded with
// ShadowPass::record() into plain command buffers (no RenderGraph; synchronization validation
// on): the map (and, for ShadowFilter::Moments, its moments) is re-rendered in place. After
// `settle` frames nothing is allocated, the shadow bytes stay the same and the views the host
// bound stay the same.
void expectMovingFramesAllocateNothingAfterSettling(const ShadowSettings& settings, uint32_t frames, uint32_t settle) {
    const Context& ctx = test::device().context();
    auto pass = ShadowPass::create(ctx, 2);
    ASSERT_TRUE(pass) << pass.error().describe();
    const BoxBuffers buffers;
    ASSERT_TRUE(buffers.ok);
    const Mesh& box = buffers.box;
    const Buffer &positions = buffers.positions, &indices = buffers.indices;
    const bool moments = settings.filter == ShadowFilter::Moments;
    uint64_t allocationsAtSettle = 0;
    size_t bytesAtSettle = 0;
    VkImageView viewAtSettle = VK_NULL_HANDLE, momentsAtSettle = VK_NULL_HANDLE;
    size_t rendered = 0;
    for (uint32_t frame = 0; frame < frames; ++frame) {
        const double t = frame / double(frames);
        ShadowCaster caster;
        caster.positions = positions.buffer;
        caster.indices = indices.buffer;
        caster.count = uint32_t(box.indices.size());
        const glm::dvec3 at(2.0 * std::cos(6.283 * t), 0.5, 2.0 * std::sin(6.283 * t));  // the caster circles
        caster.worldFromObject = glm::translate(glm::dmat4(1.0), at);
        ShadowLightRequest r;
        r.id = 7;
        r.light.direction = glm::normalize(glm::dvec3(0.3 + 0.4 * t, -1.0, 0.2 - 0.3 * t));  // the sun moves
        r.settings = settings;
        r.scene.casters.add(at - 0.5);
        r.scene.casters.add(at + 0.5);
        r.scene.receivers.add({-4.0, 0.0, -4.0});
        r.scene.receivers.add({4.0, 1.0, 4.0});
        r.casters = std::span(&caster, 1);
        r.castersVersion = frame;
        Camera camera;  // the camera dollies in and swings round: the view depth range changes
        camera.position = {6.0 * std::cos(1.0 + 2.0 * t) * (1.2 - 0.5 * t), 2.0 + t, 6.0 * std::sin(1.0 + 2.0 * t) * (1.2 - 0.5 * t)};
        camera.target = {0.0, 0.3, 0.0};
        camera.znear = 0.1;
        camera.zfar = 40.0;
        (*pass)->beginFrame(frame);
        auto planned = (*pass)->plan(shadowView(camera, 320, 180), r);
        ASSERT_TRUE(planned) << planned.error().describe();
        ASSERT_TRUE((*planned)->plan.rendered) << (*planned)->plan.reason;
        EXPECT_EQ((*planned)->momentsView != VK_NULL_HANDLE, moments);
        rendered += (*planned)->cached ? 0 : 1;
        Result<void> recorded;
        ASSERT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) { recorded = (*pass)->record(cmd); }));
        ASSERT_TRUE(recorded) << recorded.error().describe();
        if (frame == settle) {
            allocationsAtSettle = (*pass)->mapAllocations();
            bytesAtSettle = (*pass)->mapBytes();
            viewAtSettle = (*planned)->view;
            momentsAtSettle = (*planned)->momentsView;
        } else if (frame > settle) {
            EXPECT_EQ((*pass)->mapAllocations(), allocationsAtSettle) << "frame " << frame;
            EXPECT_EQ((*pass)->mapBytes(), bytesAtSettle) << "frame " << frame;
            EXPECT_EQ((*planned)->view, viewAtSettle) << "frame " << frame;
            EXPECT_EQ((*planned)->momentsView, momentsAtSettle) << "frame " << frame;
        }
    }
    EXPECT_EQ(rendered, size_t(frames)) << "everything moves: every frame renders";
    EXPECT_EQ(test::device().validationMessageCount(), 0u);
    std::printf("%u moving frames (%s): %llu map allocation(s), %zu shadow bytes, constant after frame %u\n", frames,
                shadowFilterName(settings.filter), static_cast<unsigned long long>((*pass)->mapAllocations()), (*pass)->mapBytes(),
                settle);
    pass->reset();
}

}  // namespace

TEST_F(ShadowBehaviour, TwoHundredMovingFramesAllocateNothingAfterTheFirst) {
    ShadowSettings settings;
    settings.resolution = 1024;
    expectMovingFramesAllocateNothingAfterSettling(settings, 200, 10);
}

// The same through record() with moment shadow maps: the moment passes' barriers (the map read as
// a texture after its depth writes, the transient, the moment image's layers) under
// synchronization validation, and the moment image kept in place.
TEST_F(ShadowBehaviour, MovingFramesWithMomentShadowMapsThroughRecordAllocateNothingAfterSettling) {
    ShadowSettings settings;
    settings.resolution = 512;
    settings.filter = ShadowFilter::Moments;
    settings.momentBlurTexels = 2;
    expectMovingFramesAllocateNothingAfterSettling(settings, 40, 10);
}

// The atlas's static cache through record() (a host's own command buffer and barriers, with the
// GPU tests' synchronization validation on): a spot over a static box and a dynamic one. Frame 0
// draws the tile whole and the static tile; a frame where only the dynamic box moved copies the
// static tile and draws the box on it; a still frame draws nothing; moving the light draws the
// static tile again. No validation message on the way.
TEST_F(ShadowBehaviour, TheAtlasStaticCacheThroughRecordCopiesTheStaticTileUnderTheMover) {
    const Context& ctx = test::device().context();
    ShadowAtlasInfo info;
    info.size = 1024;
    auto pass = ShadowPass::create(ctx, 2, ShadowPass::kDefaultBudgetBytes, info);
    ASSERT_TRUE(pass) << pass.error().describe();
    const BoxBuffers buffers;
    ASSERT_TRUE(buffers.ok);
    auto caster = [&](const glm::dvec3& at) {
        ShadowCaster c;
        c.positions = buffers.positions.buffer;
        c.indices = buffers.indices.buffer;
        c.count = uint32_t(buffers.box.indices.size());
        c.worldFromObject = glm::translate(glm::dmat4(1.0), at);
        return c;
    };
    Camera camera;
    camera.position = {3.0, 4.0, 5.0};
    camera.target = {0.0, 0.0, 0.0};
    camera.znear = 0.1;
    camera.zfar = 40.0;
    struct Expect { uint32_t drawn, statics, copied; };
    // Per frame: where the dynamic box is, and what the atlas must do.
    const double moverX[5] = {1.0, 1.2, 1.2, 1.6, 1.6};
    const Expect expected[5] = {{1, 1, 0}, {1, 0, 1}, {0, 0, 0}, {1, 0, 1}, {1, 1, 1}};
    for (uint64_t frame = 0; frame < 5; ++frame) {
        const ShadowCaster still = caster({0.0, 0.5, 0.0});
        const glm::dvec3 moverAt{moverX[frame], 0.5, 0.0};
        const ShadowCaster mover = caster(moverAt);
        ShadowLightRequest r;
        r.id = 3;
        r.atlas = true;
        r.light.type = LightType::Spot;
        r.light.position = {0.5, 4.0 + (frame == 4 ? 0.5 : 0.0), 0.0};  // frame 4: the light moves
        r.light.direction = {0.0, -1.0, 0.0};
        r.light.outerConeAngle = 0.9f;
        r.settings.resolution = 512;
        r.scene.casters.add({-0.5, 0.0, -0.5});
        r.scene.casters.add({2.5, 1.0, 0.5});
        r.scene.receivers.add({-4.0, 0.0, -4.0});
        r.scene.receivers.add({4.0, 1.0, 4.0});
        r.casters = std::span(&still, 1);
        r.castersVersion = 1;
        r.dynamicCasters = std::span(&mover, 1);
        r.dynamicCastersVersion = std::hash<double>{}(moverAt.x);
        (*pass)->beginFrame(frame + 1);
        auto planned = (*pass)->plan(shadowView(camera, 320, 180), r);
        ASSERT_TRUE(planned) << planned.error().describe();
        ASSERT_TRUE((*planned)->plan.rendered) << (*planned)->plan.reason;
        Result<void> recorded;
        ASSERT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) { recorded = (*pass)->record(cmd); }));
        ASSERT_TRUE(recorded) << recorded.error().describe();
        EXPECT_EQ((*pass)->atlasTilesDrawn(), expected[frame].drawn) << "frame " << frame;
        EXPECT_EQ((*pass)->atlasStaticTilesDrawn(), expected[frame].statics) << "frame " << frame;
        EXPECT_EQ((*pass)->atlasTilesCopied(), expected[frame].copied) << "frame " << frame;
    }
    EXPECT_EQ((*pass)->staticAtlasBytes(), size_t(1024) * 1024 * 4);
    EXPECT_EQ(test::device().validationMessageCount(), 0u);
    pass->reset();
}

// A frame whose passes never run (the host dropped its graph after addPasses): discardFrame()
// makes the next frame draw the map and the atlas tile again; without it both would be kept as
// "cached" though nothing was ever drawn into them.
TEST_F(ShadowBehaviour, ADiscardedFrameDrawsItsMapAndTileAgainNextFrame) {
    const Context& ctx = test::device().context();
    auto pass = ShadowPass::create(ctx, 2);
    ASSERT_TRUE(pass) << pass.error().describe();
    const BoxBuffers buffers;
    ASSERT_TRUE(buffers.ok);
    ShadowCaster caster;
    caster.positions = buffers.positions.buffer;
    caster.indices = buffers.indices.buffer;
    caster.count = uint32_t(buffers.box.indices.size());
    Camera camera;
    camera.position = {3.0, 4.0, 5.0};
    camera.znear = 0.1;
    camera.zfar = 40.0;
    auto request = [&](uint64_t id, bool atlas) {
        ShadowLightRequest r;
        r.id = id;
        r.atlas = atlas;
        r.light.type = LightType::Spot;
        r.light.position = {0.3, 4.0, 0.0};
        r.light.direction = {0.0, -1.0, 0.0};
        r.light.outerConeAngle = 0.9f;
        r.settings.resolution = 256;
        r.scene.casters.add({-0.5, -0.5, -0.5});
        r.scene.casters.add({0.5, 0.5, 0.5});
        r.scene.receivers.add({-4.0, -0.5, -4.0});
        r.scene.receivers.add({4.0, 1.0, 4.0});
        r.casters = std::span(&caster, 1);
        r.castersVersion = 1;
        return r;
    };
    const ShadowView view = shadowView(camera, 320, 180);
    for (uint64_t frame = 1; frame <= 3; ++frame) {
        (*pass)->beginFrame(frame);
        auto map = (*pass)->plan(view, request(1, false));
        auto tile = (*pass)->plan(view, request(2, true));
        ASSERT_TRUE(map && tile);
        // Frame 1 is declared and dropped; frames 2 and 3 run. Frame 2 must draw both again.
        EXPECT_EQ((*map)->cached, frame == 3) << "frame " << frame;
        RenderGraph graph(&ctx);
        (*pass)->addPasses(graph);
        EXPECT_EQ((*tile)->cached, frame == 3) << "frame " << frame;
        EXPECT_EQ((*pass)->atlasTilesDrawn(), frame == 3 ? 0u : 1u) << "frame " << frame;
        if (frame == 1) {
            (*pass)->discardFrame();
            continue;
        }
        ASSERT_TRUE(graph.compile());
        ASSERT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) { EXPECT_TRUE(graph.execute(cmd)); }));
    }
    EXPECT_EQ(test::device().validationMessageCount(), 0u);
    pass->reset();
}

// A budget of 6 MiB for three lights that want 1024^2 maps each (a sun: 1 cascade, 4 MiB; a spot:
// 4 MiB; a point light: six faces, 24 MiB): served in plan order, the sun gets its full map,
// the spot half its resolution (1 MiB), the point light the largest halving that fits in what is
// left (6 x 256^2 x 4 = 1.5 MiB does not fit beside 5 MiB; 6 x 128^2 x 4 = 384 KiB does), and the
// reasons say so. The bytes held never exceed the budget.
TEST_F(ShadowBehaviour, ABudgetShrinksThenDropsTheLaterLightsMaps) {
    const Context& ctx = test::device().context();
    const uint64_t budget = uint64_t(6) << 20;
    auto pass = ShadowPass::create(ctx, 2, budget);
    ASSERT_TRUE(pass) << pass.error().describe();
    const Mesh box = makeBox({0.5f, 0.5f, 0.5f});
    Buffer positions{}, staging{};
    Result<Buffer> p;
    ASSERT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) {
        p = createBufferWithData(ctx, cmd, std::as_bytes(std::span(box.positions)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                 VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT,
                                 "test.positions", staging);
    }));
    ASSERT_TRUE(p);
    positions = *p;
    ShadowCaster caster;
    caster.positions = positions.buffer;
    caster.count = uint32_t(box.positions.size() / 3 * 3);
    ShadowScene bounds;
    bounds.casters.add({-0.5, 0.0, -0.5});
    bounds.casters.add({0.5, 1.0, 0.5});
    bounds.receivers.add({-3.0, 0.0, -3.0});
    bounds.receivers.add({3.0, 0.0, 3.0});
    std::vector<Light> lights(3);
    lights[0].direction = glm::normalize(glm::dvec3(0.3, -1.0, 0.2));
    lights[1].type = LightType::Spot;
    lights[1].position = {1.5, 3.0, 0.5};
    lights[1].direction = glm::normalize(glm::dvec3(-0.5, -1.0, -0.2));
    lights[2].type = LightType::Point;
    lights[2].position = {-1.0, 2.5, 1.0};
    Camera camera;
    camera.position = {3.0, 3.0, 4.0};
    camera.target = {0.0, 0.3, 0.0};
    camera.znear = 0.1;
    camera.zfar = 10.0;  // one cascade for the sun
    ShadowSettings settings;
    settings.resolution = 1024;
    (*pass)->beginFrame(0);
    std::vector<const ShadowLightOutputs*> outs;
    for (size_t l = 0; l < lights.size(); ++l) {
        ShadowLightRequest r;
        r.id = l;
        r.light = lights[l];
        r.settings = settings;
        r.scene = bounds;
        r.casters = std::span(&caster, 1);
        auto planned = (*pass)->plan(shadowView(camera, 320, 180), r);
        ASSERT_TRUE(planned) << planned.error().describe();
        outs.push_back(*planned);
    }
    ASSERT_EQ(outs[0]->plan.layers, 1u) << outs[0]->plan.reason;
    EXPECT_EQ(outs[0]->plan.resolution, 1024u) << "the first light is served in full: " << outs[0]->plan.reason;
    EXPECT_EQ(outs[1]->plan.resolution, 512u) << outs[1]->plan.reason;
    EXPECT_NE(outs[1]->plan.reason.find("to fit the shadow memory budget"), std::string::npos) << outs[1]->plan.reason;
    EXPECT_EQ(outs[2]->plan.resolution, 128u) << outs[2]->plan.reason;
    EXPECT_LE((*pass)->mapBytes(), budget);
    EXPECT_EQ((*pass)->mapBytes(), size_t(1024) * 1024 * 4 + size_t(512) * 512 * 4 + size_t(6) * 128 * 128 * 4);
    // A fourth light asking for 4096^2 gets the largest halving that fits in the 640 KiB left.
    ShadowLightRequest extra;
    extra.id = 9;
    extra.light = lights[1];
    extra.settings = settings;
    extra.settings.resolution = 4096;
    extra.scene = bounds;
    extra.casters = std::span(&caster, 1);
    auto planned = (*pass)->plan(shadowView(camera, 320, 180), extra);
    ASSERT_TRUE(planned);
    EXPECT_TRUE((*planned)->plan.rendered) << "a smaller map still fits: " << (*planned)->plan.reason;
    std::printf("budget %llu: maps %zu bytes; %s | %s | %s\n", static_cast<unsigned long long>(budget), (*pass)->mapBytes(),
                outs[0]->plan.reason.c_str(), outs[1]->plan.reason.c_str(), outs[2]->plan.reason.c_str());
    pass->reset();
    for (Buffer* b : {&positions, &staging}) destroyBuffer(ctx, *b);
}

// A host shadowing several lights plans each of them every frame, then adds the passes once:
// every light keeps its own cached map from the second frame on, and no light's plan ages (evicts)
// another's map.
TEST_F(ShadowBehaviour, SeveralLightsInOneFrameEachKeepTheirCachedMap) {
    const Context& ctx = test::device().context();
    auto pass = ShadowPass::create(ctx, 2);
    ASSERT_TRUE(pass) << pass.error().describe();
    const BoxBuffers buffers;
    ASSERT_TRUE(buffers.ok);
    const Mesh& box = buffers.box;
    const Buffer &positions = buffers.positions, &indices = buffers.indices;
    ShadowCaster caster;
    caster.positions = positions.buffer;
    caster.indices = indices.buffer;
    caster.count = uint32_t(box.indices.size());
    caster.worldFromObject = glm::translate(glm::dmat4(1.0), {0.0, 0.5, 0.0});
    ShadowScene bounds;
    bounds.casters.add({-0.5, 0.0, -0.5});
    bounds.casters.add({0.5, 1.0, 0.5});
    bounds.receivers.add({-3.0, 0.0, -3.0});
    bounds.receivers.add({3.0, 0.0, 3.0});
    std::vector<Light> lights(3);
    lights[0].direction = glm::normalize(glm::dvec3(0.3, -1.0, 0.2));
    lights[1].type = LightType::Spot;
    lights[1].position = {1.5, 3.0, 0.5};
    lights[1].direction = glm::normalize(glm::dvec3(-0.5, -1.0, -0.2));
    lights[2].type = LightType::Point;
    lights[2].position = {-1.0, 2.5, 1.0};
    Camera camera;
    camera.position = {3.0, 3.0, 4.0};
    camera.target = {0.0, 0.3, 0.0};
    camera.znear = 0.1;
    camera.zfar = 30.0;
    ShadowSettings settings;
    settings.resolution = 512;
    RenderGraph graph(&ctx);
    size_t firstBytes = 0;
    for (int frame = 0; frame < 4; ++frame) {
        graph.reset();
        (*pass)->beginFrame(uint64_t(frame));
        std::vector<const ShadowLightOutputs*> outs;
        for (size_t l = 0; l < lights.size(); ++l) {
            ShadowLightRequest r;
            r.id = l;
            r.light = lights[l];
            r.settings = settings;
            r.scene = bounds;
            r.casters = std::span(&caster, 1);
            r.castersVersion = 1;
            r.name = "shadow" + std::to_string(l);
            auto planned = (*pass)->plan(shadowView(camera, 320, 180), r);
            ASSERT_TRUE(planned) << planned.error().describe();
            outs.push_back(*planned);
        }
        (*pass)->addPasses(graph);
        graph.addPass("consumer", [&](PassBuilder& b) {
            for (const ShadowLightOutputs* o : outs)
                if (o->map.valid()) b.read(o->map, ImageRead::CompareSampled, kStageFragment);
        }, [](PassContext&) {});
        ASSERT_TRUE(graph.compile());
        Result<void> executed;
        ASSERT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) { executed = graph.execute(cmd); }));
        ASSERT_TRUE(executed) << executed.error().describe();
        for (size_t l = 0; l < outs.size(); ++l) {
            ASSERT_TRUE(outs[l]->plan.rendered) << "light " << l << ": " << outs[l]->plan.reason;
            EXPECT_EQ(outs[l]->cached, frame > 0) << "frame " << frame << ", light " << l;
        }
        if (frame == 0) firstBytes = (*pass)->mapBytes();
        EXPECT_EQ((*pass)->mapBytes(), firstBytes) << "frame " << frame << ": a map was evicted or made again";
    }
    // The three maps: a 512^2 directional map (cascades from the depth range), a 512^2 spot map
    // and a 6-face cube, D32F: at least 8 layers of 1 MiB.
    EXPECT_GE(firstBytes, size_t(8) * 512 * 512 * 4);
    std::printf("three lights, one frame each: %zu cached bytes, kept over 4 frames\n", firstBytes);
    pass->reset();
}

// The dithered cascade band is its own main pipeline: a frame asking for it before prepare() made
// it fails addPasses() with InvalidArgument naming the band (not a frame drawn with the smooth
// band's pipeline), and the same frame records once prepare() has had the settings.
TEST_F(ShadowBehaviour, ADitheredCascadeBandNeedsItsPipelinePrepared) {
    const Context& ctx = test::device().context();
    const Scene scene = *builtinScene("default");
    auto renderer = ForwardRenderer::create(ctx, {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_D32_SFLOAT, 2, false});
    ASSERT_TRUE(renderer) << renderer.error().describe();
    Result<void> up;
    ASSERT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) { up = (*renderer)->upload(cmd, scene); }));
    ASSERT_TRUE(up) << up.error().describe();
    (*renderer)->releaseUploads();
    ShadowSettings settings;
    settings.cascades = 2;
    settings.cascadeDither = true;
    auto target = createImage(ctx, {VK_FORMAT_R8G8B8A8_UNORM, 160, 90, 1, 1, false, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT}, "test.target");
    ASSERT_TRUE(target);
    for (const bool prepared : {false, true}) {
        if (prepared) {
            ForwardPrepareInfo prepare;
            prepare.shadows = {settings};
            ASSERT_TRUE((*renderer)->prepare(prepare));
        }
        RenderGraph g(&ctx);
        ImportedImageDesc d;
        d.image = target->image;
        d.view = target->view;
        d.format = VK_FORMAT_R8G8B8A8_UNORM;
        d.width = 160;
        d.height = 90;
        d.usage = target->desc.usage;
        ForwardFrame frame;
        frame.color = g.importImage("target", d);
        frame.view.camera = scene.cameras[0];
        frame.view.width = 160;
        frame.view.height = 90;
        frame.lights = std::span(&scene.lights[0], 1);
        frame.shadows = settings;
        auto added = (*renderer)->addPasses(g, frame);
        if (!prepared) {
            ASSERT_FALSE(added) << "a dithered band drawn without its pipeline";
            EXPECT_EQ(added.error().code, Errc::InvalidArgument);
            EXPECT_NE(added.error().message.find("dithered cascade band"), std::string::npos) << added.error().message;
            continue;  // addPasses() discarded the frame itself
        }
        ASSERT_TRUE(added) << added.error().describe();
        ASSERT_EQ(added->lights[0].plan.layers, 2u) << added->lights[0].plan.reason;
        ASSERT_TRUE(g.compile());
        Result<void> executed;
        ASSERT_TRUE(test::device().submitAndWait([&](VkCommandBuffer cmd) { executed = g.execute(cmd); }));
        EXPECT_TRUE(executed) << executed.error().describe();
    }
    renderer->reset();
    destroyImage(ctx, *target);
}
