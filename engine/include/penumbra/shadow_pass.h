// penumbra/shadow_pass.h: the light pass, for Penumbra's forward renderer and for a host that
// draws its own main pass (docs/embedding.md). Every frame has one shape:
//
//     shadows.beginFrame(frameIndex);                      // the frame boundary, explicit
//     for each shadowed light: shadows.plan(view, request)  // plan (CPU) and keep its map
//     then either
//       a) shadows.addPasses(graph)                        // inside Penumbra's RenderGraph
//       b) shadows.record(cmd, statesIn)                   // into the host's command buffer with
//                                                          // the host's own barriers: state in,
//                                                          // state out (kLeftState)
//     and the host binds each light's map view (stable while its size stays) with the two
//     samplers and fills its uniform block from ShadowLightOutputs::uniforms.
//
// Each light is named by a stable id chosen by the host. Its map is allocated once and re-rendered
// in place when its contents change; it is reallocated only when its resolution or format changes
// or it needs more layers than it has (a directional light keeps a map with spare cascades), and
// freed once the light has gone unplanned for framesInFlight frames. No light is special: the
// outputs come per id.
//
// The map's contract (both ways in): a VkImage of the light's ShadowSettings::format with at least
// ShadowPlan::layers layers (cascades or faces; a cube-compatible image for a point light); the
// view is VK_IMAGE_VIEW_TYPE_2D_ARRAY (directional, spot) or VK_IMAGE_VIEW_TYPE_CUBE (point).
// After addPasses()'s frame or record() it is in kLeftState: VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL,
// ready for fragment-shader sampled reads. Bind it twice: compareSampler() at
// PENUMBRA_BINDING_SHADOW_MAP and depthSampler() at PENUMBRA_BINDING_SHADOW_DEPTH (defaults;
// penumbra_shadow.glsl lets a host choose others).
//
// The shadow atlas (ShadowLightRequest::atlas): spot and point lights may share one depth image
// instead of a map each: a spot takes one tile, a point light one tile per cube face that sees a
// receiver (ShadowSettings::cullCubeFaces). Tiles are power-of-two squares placed each frame by
// ShadowAtlasLayout (hysteresis, the lights planned first served first), a light's size is its
// plan's resolution (bound it with ShadowSettings::texelsPerPixel), halved while it does not
// fit, and a light that still does not fit gets no shadow ("no room in the shadow atlas"); a
// light whose settings leave texelsPerPixel 0 is sized by ShadowAtlasInfo::texelsPerPixel. Tiles
// whose light, casters and place are unchanged are kept; the others are drawn again in one
// depth pass over the atlas ("shadow.atlas"), each cleared and drawn through its own viewport.
// The atlas is made at the first atlas request (ShadowAtlasInfo: 4096^2 D32, 64 MiB, by default)
// and counts apart from the map budget. Its contract: a VK_IMAGE_VIEW_TYPE_2D_ARRAY view of one
// layer, left in kLeftState like a map; a light's tiles are ShadowLightOutputs::tiles, and
// atlasTileUniforms() gives the per-tile block penumbra_atlas.glsl reads.
//
// Moment shadow maps (ShadowFilter::Moments, directional and spot maps of their own): beside the
// map, ShadowPass keeps an R32G32B32A32_SFLOAT image of as many layers (at the map's resolution,
// or half of it with ShadowSettings::momentDownsample 2), and after each light pass that draws
// the map it adds two full-screen passes per layer ("<name>.moments.rows.cN", then
// ".columns.cN"): the four moments of each texel's linear depth, box-blurred by
// ShadowSettings::momentBlurTexels along rows into a transient, then along columns into the
// layer. A cached map keeps its moments. The passes' pipelines are made for each blur radius and
// downsample at the first plan() that asks for them (no moment pipeline a host never uses).
// ShadowLightOutputs::momentsView is the image's 2D-array view, left in kLeftState like the map;
// bind it with momentSampler() at PENUMBRA_BINDING_SHADOW_MOMENTS. The image is Penumbra's:
// record() takes it from where Penumbra left it (statesIn names maps only), and the host only
// reads it.
//
// Virtual shadow maps (planVirtual(), a directional light; penumbra/virtual_shadow.h): a clipmap
// of large virtual maps of which only the pages visible pixels read are drawn, into a pool of
// physical pages (one depth image of VirtualShadowInfo::physicalPages pages, the light's own, or
// a block of the shadow atlas: VirtualShadowRequest::poolInAtlas),
// and kept while nothing in them moves. A frame's shape: planVirtual() reads the pages the
// frame framesInFlight back marked (its marking has completed once beginFrame() of this frame is
// called, as the host's frame pacing guarantees), updates the pool and writes the page table and
// the PenumbraVirtual block for this view; addPasses() adds "<name>.pages", which clears and draws
// each page to draw through its own viewport; once the host's depth buffer of the view is
// written, addVirtualMarking() adds "<name>.mark", a compute pass marking the pages each pixel's
// lookup needs. A page asked for frames before it is drawn is read meanwhile from the coarser
// page over it (the page table's fallback), or is lit where none is resident. A host shades with
// penumbra_virtual.glsl (VirtualShadowOutputs: the pool's view, the block and the table), or takes
// the light's visibility at a G-buffer's positions and normals from addVirtualMask().
//
// Ownership: ShadowPass owns its pipelines, samplers, maps, atlas and virtual pools (with their
// mark and page-table buffers). The host owns the caster buffers,
// which must stay alive until the recorded work has executed. Destroy the ShadowPass only once
// the GPU is done with its frames.
// Threads: one thread at a time.
// Failure: create() returns Errc::VulkanCall or Errc::MissingFeature; plan() returns
// Errc::VulkanCall when a map, the atlas, the frame's instance buffer or a moment pass's pipeline
// cannot be made, and planVirtual() when a pool, its buffers or the compute pipelines cannot;
// record() returns the graph's errors. A frame whose passes will not run after all (the host
// dropped the graph) is forgotten with discardFrame(). Caller
// mistakes are PENUMBRA_CHECKs: an unknown format, a caster without buffers, plan() before
// beginFrame(), the same id twice in a frame, a virtual map's marking of a depth buffer that is
// not D32_SFLOAT or D16_UNORM, a virtual pool in the atlas that does not fit there.
#pragma once

#include <penumbra/context.h>
#include <penumbra/graph.h>
#include <penumbra/resources.h>
#include <penumbra/shadow_atlas.h>
#include <penumbra/shadows.h>
#include <penumbra/virtual_shadow.h>

#include <array>
#include <atomic>
#include <deque>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace penumbra {

// One draw of the host's geometry into the light pass. Positions are R32G32B32_SFLOAT at
// `positionsOffset` with any stride (interleaved vertices work). Consecutive casters that differ
// only in worldFromObject (copies of one mesh) are drawn as one instanced draw.
struct ShadowCaster {
    VkBuffer positions = VK_NULL_HANDLE;
    VkDeviceSize positionsOffset = 0;
    uint32_t positionStride = 12;
    VkBuffer indices = VK_NULL_HANDLE;  // null: non-indexed
    VkDeviceSize indicesOffset = 0;
    VkIndexType indexType = VK_INDEX_TYPE_UINT32;
    uint32_t count = 0;                 // indices, or vertices when non-indexed
    uint32_t firstIndex = 0;
    int32_t vertexOffset = 0;
    glm::dmat4 worldFromObject{1.0};
    // Alpha-masked casters: R32G32_SFLOAT uvs and the texture whose alpha (x `alpha`) is tested.
    VkImageView alphaTexture = VK_NULL_HANDLE;
    VkSampler alphaSampler = VK_NULL_HANDLE;
    VkBuffer uvs = VK_NULL_HANDLE;
    VkDeviceSize uvsOffset = 0;
    uint32_t uvStride = 8;
    float alphaCutoff = 0.5f;
    float alpha = 1.0f;
};

// What plan() needs to know of one light this frame. Everything is copied: nothing here needs to
// outlive the call (the caster buffers themselves do, see above).
struct ShadowLightRequest {
    uint64_t id = 0;                        // stable across frames: the map and the cache follow it
    Light light;
    ShadowSettings settings;
    ShadowScene scene;                      // the casters' and receivers' bounds
    std::span<const ShadowCaster> casters;
    uint64_t castersVersion = 0;            // changes whenever the casters moved or changed
    // Casters that move (an engine's dynamic objects), drawn after `casters`. For a map of its own
    // they are simply more casters. For an atlas light with both kinds and ShadowAtlasInfo::
    // staticCache on, `casters` are drawn once into the light's tile of the static atlas and kept
    // there while the light, its tiles and castersVersion stay; when only dynamicCastersVersion
    // changes, the static tile is copied into the light's atlas tile and only these are drawn on it.
    std::span<const ShadowCaster> dynamicCasters;
    uint64_t dynamicCastersVersion = 0;     // changes whenever the dynamic casters moved or changed
    bool refresh = false;                   // draw the map this frame if it changed (ShadowSettings::updateEveryFrames)
    bool atlas = false;                     // spot and point lights: tiles of the shadow atlas, not a map of its own
    std::string name = "shadow";            // prefixes the passes and the map ("shadow.point.+X")
};

struct ShadowLightOutputs {
    uint64_t id = 0;
    ShadowPlan plan;           // plan.rendered false: no map, no pass, no memory (plan.reason says why)
    ShadowUniforms uniforms;   // the PenumbraShadow block (camera-relative to the view given)
    bool cached = false;       // the map was kept from an earlier frame: no light pass this frame
    bool stale = false;        // kept although its contents changed (updateEveryFrames): plan is the drawn one
    VkImage image = VK_NULL_HANDLE;     // the light's map (see the contract above)
    VkImageView view = VK_NULL_HANDLE;  // to bind; the same every frame while the map keeps its size
    ImageHandle map;           // after addPasses(): the map in that graph (read it as CompareSampled)
    // ShadowFilter::Moments on a map of its own: the blurred moments (see above); else null.
    VkImageView momentsView = VK_NULL_HANDLE;
    ImageHandle moments;       // after addPasses(): the moments in that graph (read them as Sampled)
    // Atlas lights (ShadowLightRequest::atlas): `image` and `view` are the atlas's, and each
    // layer's tile in texels (size 0: a culled face), placed by addPasses() or record(), or
    // earlier by placeAtlasTiles(). plan.resolution is then the side of every tile.
    bool inAtlas = false;
    std::array<AtlasRect, 6> tiles{};
};

// The atlas: its side in texels (a power of two) and format; the smallest tile it gives.
struct ShadowAtlasInfo {
    uint32_t size = 4096;
    VkFormat format = VK_FORMAT_D32_SFLOAT;
    uint32_t minTile = 64;
    // An atlas light whose ShadowSettings::texelsPerPixel is 0 is sized at this many map texels
    // per screen pixel of what it covers (ShadowSettings::texelsPerPixel), before the atlas's fit.
    float texelsPerPixel = 2.0f;
    // Static and dynamic casters apart (ShadowLightRequest::dynamicCasters): a second image of the
    // atlas's size and format holds the static casters' depth, made at the first light that has
    // both kinds of caster. Off: a light whose dynamic casters move draws every caster again.
    bool staticCache = true;
};

// std430 mirror of `PenumbraAtlasTile` in penumbra_atlas.glsl: one tile's light clip matrix
// (camera-relative, like ShadowUniforms) and its rectangle in atlas uv (x0, y0, width, height).
struct AtlasTileUniforms {
    glm::mat4 clipFromWorld;
    glm::vec4 rect;
};
static_assert(sizeof(AtlasTileUniforms) == 80);

// One directional light's virtual shadow map for planVirtual(). Copied like ShadowLightRequest.
// The view's projection is taken as perspective: a pixel's angle is 2 / (clipFromView[1][1] x
// height), and a point's level follows its distance from the eye (an orthographic view gets the
// levels of a perspective one with that angle).
struct VirtualShadowRequest {
    uint64_t id = 0;                        // stable across frames: the pool follows it
    Light light;                            // directional
    // format (the pool's: D32 or D16), biasConstant, biasSlope, normalOffsetTexels, strength
    // and cache (off: every page asked for is drawn again every frame) are read; the rest is for
    // maps.
    ShadowSettings settings;
    // A change of it or of the format makes a new pool. level0Extent 0: from the view, level 0's
    // texel a pixel's footprint at the near plane (rounded down to a power of two).
    VirtualShadowInfo info;
    Bounds scene;                           // casters and receivers: the light's fixed depth range
    std::span<const ShadowCaster> casters;
    // Optional, one per caster: its world bounds. A page then draws only the casters whose
    // light-space rectangle meets it; empty, every page draws every caster.
    std::span<const Bounds> casterBounds;
    uint64_t castersVersion = 0;            // changes whenever the casters changed
    // World bounds of the casters that moved since the last frame, old and new places: only
    // the resident pages they meet are drawn again. A castersVersion change with none given
    // draws every page again.
    std::span<const Bounds> moved;
    // The pool as a block of the shadow atlas (ShadowAtlasInfo) instead of an image of its own:
    // the smallest power-of-two square that holds its pages, at most half the atlas's side and
    // free beside the other pools in it (PENUMBRA_CHECKs), reserved from the first frame planned
    // until the light is no longer planned (tiles placed over it give way once, and are drawn
    // again). The pages are then of the atlas's format, settings.format is not read, and the
    // atlas's tiles are budgeted in what the block leaves. A change of it makes a new pool.
    bool poolInAtlas = false;
    std::string name = "shadow.virtual";
};

struct VirtualShadowOutputs {
    uint64_t id = 0;
    VirtualShadowMap::Stats stats;          // this frame's update() of the pool
    uint32_t marksRead = 0;                 // 1 when this frame's requests came from a completed marking, else 0
    // Levels coarser than VirtualShadowInfo::texelsPerPixel asks for, 0..4: a frame whose
    // requests overflow the pool raises it for the next, one whose requests would fit the pool
    // four times over at one level finer lowers it (pages stay valid either way).
    uint32_t resolutionBias = 0;
    VkImage pool = VK_NULL_HANDLE;          // the physical pages' image (its own, or the atlas), left in kLeftState like a map
    VkImageView poolView = VK_NULL_HANDLE;  // 2D; bind it with depthSampler()
    AtlasRect poolBlock;                    // VirtualShadowRequest::poolInAtlas: the pool's block of the atlas, else size 0
    // After addPasses(): the pool in that graph (read it as Sampled). With the pool in the atlas
    // it is the atlas's last version, ShadowPass::atlasMap().
    ImageHandle poolMap;
    VkDescriptorBufferInfo uniforms{};      // the PenumbraVirtual block for the view planned (std140)
    VkDescriptorBufferInfo table{};         // the page table (std430 uint[])
};

// The state a host gives record() for one map: where its own work left it (default: where
// Penumbra left it, or UNDEFINED for a new map).
struct ShadowMapState {
    uint64_t id = 0;
    ResourceState state;
};

class ShadowPass {
public:
    // Every map is left in this state after its frame: sampled by fragment shaders.
    static constexpr ResourceState kLeftState{VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                                              VK_ACCESS_2_SHADER_SAMPLED_READ_BIT};

    // The shadow memory budget's default: 128 MiB, a sun's four 2048^2 D32 cascades and a
    // 2048^2 point light's six faces with room to spare.
    static constexpr uint64_t kDefaultBudgetBytes = uint64_t(128) << 20;

    // `budgetBytes` bounds the bytes of every map a frame plans together (ShadowPlan::reason says
    // when a light's map was made smaller or dropped to fit, see plan()).
    static Result<std::unique_ptr<ShadowPass>> create(const Context& ctx, uint32_t framesInFlight = 2,
                                                      uint64_t budgetBytes = kDefaultBudgetBytes, const ShadowAtlasInfo& atlas = {});
    ~ShadowPass();
    ShadowPass(const ShadowPass&) = delete;
    ShadowPass& operator=(const ShadowPass&) = delete;

    // Starts frame `frameIndex` (one more than the last; a jump counts as that many frames):
    // forgets the last frame's plans and frees maps no frame in flight can still read.
    void beginFrame(uint64_t frameIndex);

    // Plans `request.light` for `view` and makes sure its map exists. A map whose plan, depth
    // knobs and castersVersion are unchanged (and ShadowSettings::cache is on) is kept: no pass.
    // The budget: lights are served in plan() order (plan the most important first); a map that
    // would take the frame's maps over the budget is planned at half the resolution, again while
    // it does not fit (down to 64), and else gets no map ("over the shadow memory budget").
    // The pointer stays valid until the next beginFrame().
    Result<const ShadowLightOutputs*> plan(const ShadowView& view, const ShadowLightRequest& request);

    // a) Adds this frame's light passes (one per face or cascade of every light that needs it)
    //    to `graph` and imports every map; fills each output's `map` handle.
    void addPasses(RenderGraph& graph);
    // b) Records this frame's light passes into `cmd` (begun by the host, submitted by the host),
    //    with barriers from each map's state in `statesIn` (by id; maps not listed: where Penumbra
    //    left them) to the depth writes and on to kLeftState. No RenderGraph is needed.
    Result<void> record(VkCommandBuffer cmd, std::span<const ShadowMapState> statesIn = {});

    // The frame's passes will not run (the host dropped the graph, or its own recording failed
    // after addPasses()): forgets what they would have drawn, so the next frame draws those maps
    // and tiles again instead of keeping contents that were never written. Call it before the
    // next beginFrame().
    void discardFrame();

    // Places this frame's atlas lights' tiles (once a frame; addPasses() and record() call it).
    // After it, an atlas light's plan and tiles are final, and a light left without room says so.
    void placeAtlasTiles();
    // record()'s statesIn entry for the atlas.
    static constexpr uint64_t kAtlasStateId = ~uint64_t(0);
    // The tile table entry of each of an atlas light's layers, for the view it was planned with.
    std::array<AtlasTileUniforms, 6> atlasTileUniforms(const ShadowLightOutputs& light) const;
    uint32_t atlasSize() const { return atlasInfo_.size; }
    size_t atlasBytes() const;                 // 0 until an atlas light was planned
    uint32_t atlasTilesDrawn() const { return atlasTilesDrawn_; }  // this frame's drawn tiles (all casters, or the dynamic ones on a copy)
    uint32_t atlasStaticTilesDrawn() const { return atlasStaticDrawn_; }  // this frame's static tiles drawn (static atlas)
    uint32_t atlasTilesCopied() const { return atlasCopied_; }  // this frame's static tiles copied under dynamic casters
    // Draw calls the light passes recorded since beginFrame() (maps and atlas; each run of
    // consecutive copies of one mesh, as a glTF node's EXT_mesh_gpu_instancing copies are, is one
    // instanced draw). Read it after the frame's passes have been recorded.
    uint32_t lightPassDrawCalls() const { return lightPassDrawCalls_.load(std::memory_order_relaxed); }
    size_t staticAtlasBytes() const;           // 0 until a light had both static and dynamic casters
    VkImageView atlasView() const { return atlasView_; }
    // Makes the atlas now (a host binding it before any atlas light has a shadow), Errc::VulkanCall
    // when it cannot be made. Once made, every addPasses() imports it.
    Result<void> reserveAtlas() { return ensureAtlas(); }
    // The atlas in the graph of the last addPasses() (invalid without an atlas).
    ImageHandle atlasMap() const { return atlasHandle_; }

    // Virtual shadow maps (see above): the light's pool, its pages and its page table this frame.
    // Errc::VulkanCall when the pool, its buffers or the compute pipelines cannot be made.
    // PENUMBRA_CHECKs: a light that is not directional, a format that is not a depth format the
    // device renders, planVirtual() before beginFrame(), the same id twice in a frame. The
    // pointer stays valid until the next beginFrame().
    Result<const VirtualShadowOutputs*> planVirtual(const ShadowView& view, const VirtualShadowRequest& request);
    // After the passes that write `depth` (the view's depth buffer, drawn with the view planned;
    // `reversedDepth`: cleared to 0, else 1): marks the pages its pixels read. Once a frame.
    void addVirtualMarking(RenderGraph& graph, uint64_t id, ImageHandle depth, bool reversedDepth = false);
    // The light's visibility 0..1 at each pixel of a G-buffer: `positions` camera-relative xyz
    // (w: covered, >= 0.5) and `normals` xyz, both float formats of one size, into a new
    // R32_SFLOAT image of that size ("<name>.mask"; 1 where nothing is covered).
    ImageHandle addVirtualMask(RenderGraph& graph, uint64_t id, ImageHandle positions, ImageHandle normals);
    const VirtualShadowOutputs* findVirtual(uint64_t id) const;
    size_t virtualBytes() const;  // the bytes of the pools that are images of their own (a pool in the atlas is in atlasBytes())

    const std::deque<ShadowLightOutputs>& lights() const { return outputs_; }  // this frame's, in plan() order
    const ShadowLightOutputs* find(uint64_t id) const;

    // Samplers to bind the map with: the comparison sampler the filter wants (binding
    // PENUMBRA_BINDING_SHADOW_MAP) and the plain nearest one (PENUMBRA_BINDING_SHADOW_DEPTH).
    VkSampler compareSampler(const ShadowSettings& settings) const;
    VkSampler depthSampler() const { return depthSampler_; }
    // ShadowFilter::Moments: the device renders and linearly filters R32G32B32A32_SFLOAT (plan()
    // of a Moments light without it is a PENUMBRA_CHECK failure), and the sampler to read the
    // moments with (linear, clamped to the edge).
    bool supportsMoments() const { return momentsSupported_; }
    VkSampler momentSampler() const { return momentSampler_; }

    size_t mapBytes() const;            // bytes held by live maps (retired ones not counted)
    uint64_t budgetBytes() const { return budget_; }
    uint64_t mapAllocations() const { return allocations_; }  // maps allocated since create()
    size_t cachedBytes() const { return mapBytes(); }

private:
    explicit ShadowPass(const Context& ctx) : ctx_(ctx) {}
    Result<void> init(uint32_t framesInFlight);
    Result<void> createPipelines(VkFormat format);
    // Draws `casters` through `lightClip`: each run of consecutive copies of one mesh (the same
    // buffers, range and alpha test) is one instanced draw, its copies' transforms relative to
    // the run's first from `instances.first` onward (writeInstances()); a caster alone reads none.
    struct InstanceData {
        VkBuffer buffer = VK_NULL_HANDLE;
        VkDeviceSize offset = 0;  // this frame's slot
        uint32_t first = 0;       // the list's first instance in the slot
    };
    void draw(VkCommandBuffer cmd, const glm::dmat4& lightClip, VkFormat format, bool depthClamp, std::span<const ShadowCaster> casters,
              const InstanceData& instances) const;
    static bool sameCopy(const ShadowCaster& a, const ShadowCaster& b);
    // The frame's instance buffer: room for `count` more transforms (plan() reserves), and a
    // list's transforms written at the cursor.
    Result<void> reserveInstances(size_t count);
    InstanceData writeInstances(std::span<const ShadowCaster> casters);
    Buffer instanceRing_{};
    mutable std::atomic<uint32_t> lightPassDrawCalls_{0};
    size_t instancesPerSlot_ = 0, instancesNeeded_ = 0, instanceCursor_ = 0;
    std::vector<std::pair<uint64_t, Buffer>> retiredBuffers_;  // (frame retired, buffer)
    struct LightMap {
        Image image{};
        VkImageView sampledView = VK_NULL_HANDLE;
        Image moments{};             // ShadowFilter::Moments: written whenever the map is drawn
        VkImageView momentsView = VK_NULL_HANDLE;
        uint64_t contentKey = 0;     // what the map holds (0: nothing yet)
        uint64_t lastFrame = 0;
        bool everRendered = false;   // its layout is kLeftState (else UNDEFINED)
        // What it was last drawn with, for frames that sample it stale (updateEveryFrames).
        ShadowPlan drawnPlan;
        Light drawnLight;
        uint64_t drawnFrame = 0;
    };
    // momentDownsample 0: no moments; 1 or 2: moments at the map's resolution or half of it.
    Result<LightMap*> mapFor(uint64_t id, const ShadowPlan& plan, VkFormat format, uint32_t momentDownsample);
    static constexpr VkFormat kMomentFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
    static bool wantsMoments(const ShadowSettings& s, LightType type) {
        return s.enabled && s.filter == ShadowFilter::Moments && type != LightType::Point;
    }
    void destroyMap(LightMap& m);
    struct Planned {
        size_t output = 0;           // index into outputs_
        ShadowSettings settings;
        std::vector<ShadowCaster> casters;
        bool render = false;
        bool wasRendered = false;    // the map held a drawing before this frame (for discardFrame)
        std::string name;
    };
    void addLightPasses(RenderGraph& graph, const Planned& p, ShadowLightOutputs& out, const ResourceState& initial);
    // The moment passes of a map drawn this frame (ShadowFilter::Moments), after its light passes.
    ImageHandle addMomentPasses(RenderGraph& graph, const Planned& p, const ShadowPlan& plan, ImageHandle map, ImageHandle moments);
    void momentPass(PassContext& ctx, VkPipeline pipe, const VkDescriptorImageInfo& source, const glm::vec4& push) const;
    // The atlas (shadow_pass_atlas.cpp).
    struct AtlasLight {
        uint64_t contentKey = 0;
        uint64_t staticKey = 0;      // what its static tile holds (0: nothing of use)
        std::array<AtlasRect, 6> tiles{};
        uint64_t lastFrame = 0;
        ShadowPlan drawnPlan;
        Light drawnLight;
        uint64_t drawnFrame = 0;
    };
    struct AtlasPlanned {
        size_t output = 0;
        ShadowSettings settings;
        ShadowLightRequest request;  // casters copied into `casters` and `dynamicCasters`
        std::vector<ShadowCaster> casters, dynamicCasters;
        ShadowView view;
        bool render = false;
        // How its tiles are drawn: every caster on a cleared tile; or the static tile (drawn
        // again first when `Static`) copied in and the dynamic casters drawn on it.
        enum class Draw { Full, Static, Overlay } how = Draw::Full;
    };
    Result<void> ensureAtlas();
    Result<void> ensureStaticAtlas();
    bool splitsCasters(const AtlasPlanned& a) const;
    Result<const ShadowLightOutputs*> planAtlas(const ShadowView& view, const ShadowLightRequest& r, ShadowLightOutputs& out);
    static uint64_t contentKeyOf(const ShadowPlan& plan, const ShadowSettings& settings, uint64_t castersVersion);
    // One version for both kinds of caster, for a light that draws them together.
    static uint64_t everyCasterVersion(uint64_t castersVersion, uint64_t dynamicVersion, size_t dynamicCount) {
        return castersVersion ^ ((dynamicVersion + uint64_t(dynamicCount)) * 0x9E3779B97F4A7C15ull);
    }
    // planShadow() again only when its inputs changed: a still light in a still view keeps its
    // plan (a point light's face culling is most of a frame's planning). Slot 1: an atlas
    // light's plan at its tiles' side.
    struct PlanMemo {
        Light light;
        ShadowScene scene;
        ShadowView view;
        ShadowSettings settings;
        ShadowPlan plan;
        uint64_t lastFrame = 0;
    };
    std::map<std::pair<uint64_t, int>, PlanMemo> planMemo_;
    const ShadowPlan& planCached(uint64_t id, int slot, const Light& light, const ShadowScene& scene, const ShadowView& view,
                                 const ShadowSettings& settings);
    ImageHandle addAtlasPass(RenderGraph& graph, const ResourceState& initial);
    void publishAtlas(ImageHandle atlas);  // the atlas lights' map handle and atlasMap()
    ShadowAtlasInfo atlasInfo_{};
    Image atlas_{};
    VkImageView atlasView_ = VK_NULL_HANDLE;
    VkImageView atlasPoolView_ = VK_NULL_HANDLE;  // 2D: the virtual pools in the atlas read through it
    std::unique_ptr<ShadowAtlasLayout> atlasLayout_;
    std::map<uint64_t, AtlasLight> atlasLights_;
    std::vector<AtlasPlanned> atlasPlanned_;
    bool atlasPlaced_ = false, atlasEverDrawn_ = false;
    bool atlasDrawnBeforeFrame_ = false, staticAtlasDrawnBeforeFrame_ = false;  // for discardFrame
    uint32_t atlasTilesDrawn_ = 0, atlasStaticDrawn_ = 0, atlasCopied_ = 0;
    Image staticAtlas_{};
    bool staticAtlasEverDrawn_ = false;
    ImageHandle atlasHandle_;

    // Virtual shadow maps (shadow_pass_virtual.cpp).
    struct VirtualLight {
        std::unique_ptr<VirtualShadowMap> map;
        VirtualShadowInfo info;
        VkFormat format = VK_FORMAT_UNDEFINED;
        Image pool{};                        // none when the pool is a block of the atlas
        AtlasRect block;                     // poolInAtlas: the pool's block of the atlas
        bool poolEverDrawn = false;
        std::vector<Buffer> marks;           // Readback, one a frame slot: a bit a window page
        Buffer ring{};                       // Upload: framesInFlight slots of the block and the page table
        VkDeviceSize marksBytes = 0, ringSlot = 0, tableOffset = 0;
        std::vector<std::vector<glm::ivec2>> slotOrigins;  // per slot: each level's window origin when marked
        std::vector<bool> slotMarked;
        std::vector<uint32_t> slotBias;      // per slot: the resolution bias it was marked with
        uint64_t castersVersion = 0;
        uint64_t lastFrame = 0;
        uint32_t resolutionBias = 0;         // levels coarser than asked, under page pressure
    };
    struct VirtualPlanned {
        size_t output = 0;
        uint64_t id = 0;
        ShadowSettings settings;
        std::vector<ShadowCaster> casters;
        std::vector<glm::dvec4> casterRects;  // light-space rectangles (VirtualShadowMap::lightRect), or none
        std::vector<VirtualPageDraw> draws;
        glm::mat4 relFromClip{1.0f};
        std::vector<glm::ivec2> origins;
        uint32_t width = 0, height = 0;
        double pixelAngle = 0;               // the view's, for the marking's reach
        std::string name;
        bool marked = false;
        bool poolWasDrawn = false;           // for discardFrame
    };
    Result<void> ensureVirtualPipelines();
    Result<VirtualLight*> virtualLightFor(const VirtualShadowRequest& r, const VirtualShadowInfo& info);
    // The pool's pages drawn; returns `atlas` after them (a pool in the atlas draws into it).
    ImageHandle addVirtualPagePass(RenderGraph& graph, VirtualPlanned& p, ImageHandle atlas);
    void retireVirtual(std::map<uint64_t, VirtualLight>::iterator it);  // its atlas block given back
    void destroyVirtual(VirtualLight& v);
    std::map<uint64_t, VirtualLight> virtualLights_;
    std::vector<std::pair<uint64_t, VirtualLight>> retiredVirtual_;  // (frame retired, light)
    std::deque<VirtualShadowOutputs> virtualOutputs_;
    std::vector<VirtualPlanned> virtualPlanned_;
    VkDescriptorSetLayout virtualSetLayout_ = VK_NULL_HANDLE;
    VkPipelineLayout virtualLayout_ = VK_NULL_HANDLE;
    VkPipeline virtualMark_ = VK_NULL_HANDLE, virtualMask_ = VK_NULL_HANDLE;

    const Context& ctx_;
    uint32_t framesInFlight_ = 2;
    uint64_t frame_ = 0;
    bool frameBegun_ = false;
    VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    // Per map format: opaque and alpha-masked casters, each drawn alone or as an instanced run.
    struct DepthPipelineSet {
        VkPipeline opaque = VK_NULL_HANDLE, masked = VK_NULL_HANDLE, opaqueRun = VK_NULL_HANDLE, maskedRun = VK_NULL_HANDLE;
    };
    // [0] without depth clamp, [1] with it (made only where the device clamps): a map whose
    // plan has no caster in front of its near plane (ShadowPlan::depthClamp false) draws
    // without, which lavapipe rasterises 5-10% faster.
    struct DepthPipelines {
        DepthPipelineSet set[2];
    };
    std::map<VkFormat, DepthPipelines> pipes_;
    // The moment pass (ShadowFilter::Moments): rows from the map, columns into the moments.
    VkDescriptorSetLayout momentSetLayout_ = VK_NULL_HANDLE;
    VkPipelineLayout momentLayout_ = VK_NULL_HANDLE;
    struct MomentPipelines {
        VkPipeline rows = VK_NULL_HANDLE, columns = VK_NULL_HANDLE;
    };
    std::map<uint32_t, MomentPipelines> momentPipes_;  // by momentKey(), made at its first plan()
    static uint32_t momentKey(uint32_t radius, uint32_t downsample) { return radius | (downsample << 5); }
    VkSampler momentSampler_ = VK_NULL_HANDLE;
    bool momentsSupported_ = false;
    Result<void> createMomentLayout();
    Result<void> ensureMomentPipelines(uint32_t radius, uint32_t downsample);
    VkSampler compareLinear_ = VK_NULL_HANDLE, compareNearest_ = VK_NULL_HANDLE, depthSampler_ = VK_NULL_HANDLE;
    std::map<uint64_t, LightMap> maps_;                     // by light id
    std::vector<std::pair<uint64_t, LightMap>> retired_;   // (frame retired, map)
    std::deque<ShadowLightOutputs> outputs_;  // a deque: plan()'s pointers survive later plans
    std::vector<Planned> planned_;
    std::unique_ptr<RenderGraph> recordGraph_;             // record()'s own graph: barriers without the host's
    uint64_t allocations_ = 0;
    uint64_t budget_ = kDefaultBudgetBytes;
    uint64_t plannedBytes_ = 0;  // this frame's maps so far
};

}  // namespace penumbra
