// Rendering for tools and tests: Penumbra's forward renderer, an imported colour target (and AOV
// targets) and their readbacks, driven through one RenderGraph. FrameRenderer records one frame
// into a caller's command buffer (the window loop uses it); renderOffscreen() renders N frames
// headless and reads the last one back.
#pragma once

#include <cstdint>

#include "image_io.h"

#include <penumbra/forward.h>
#include <penumbra/graph.h>
#include <penumbra/standalone.h>

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>

namespace penumbra::tools {

struct RenderRequest {
    uint32_t width = 960, height = 540;
    uint32_t frames = 1;
    uint32_t light = 0;
    uint32_t camera = 0;
    ShadowSettings shadows{};
    PlanarSettings planar{};  // planar projected shadows (shadows.enabled is then usually false)
    std::vector<Light> moreLights;  // shaded beside `light`, any number, each with its own shadows
    LightMapSettings lightMap{};
    // The light map to upload with the scene (RGBA floats: irradiance, baked visibility), if any.
    uint32_t lightMapWidth = 0, lightMapHeight = 0;
    const std::vector<float>* lightMapTexels = nullptr;
    bool timing = false;
    bool aov = false;       // also read back the AOV targets (contracts/aov.md)
    VkFormat mainDepth = VK_FORMAT_D32_SFLOAT;  // the main pass's depth buffer
    // The host's own camera matrices instead of the scene camera's (integration style c); with
    // reversedDepth for a reversed-Z projection.
    std::optional<ViewMatrices> matrices;
    bool reversedDepth = false;
    bool mergeStaticCasters = true;  // ForwardRendererInfo::mergeStaticCasters
    bool lightList = true;           // ForwardFrame::lightList
    bool listSelectedLight = false;  // ForwardFrame::listAovLight: the selected light's V from its atlas tile
    bool staticShadowCache = true;   // ShadowAtlasInfo::staticCache
    ToneMapper toneMapper = ToneMapper::None;  // tests check linear colour; penumbra-view tone-maps
    float exposure = 0.0f;  // 0: automatic (the selected light gives about 1 at the scene's centre)
    // An animated scene (penumbra::builtinSceneAt): frame f shows poseAt(startTime + f *
    // frameSeconds), the scene given to renderOffscreen being that pose at startTime. A frame
    // whose instances moved re-uploads the scene. The lights come from each pose: `light`, and
    // when moreLights is given, as many lights beside it (lightsBeside; moreLights is taken to be
    // that list). The camera and the exposure stay those of the first frame. Empty: static.
    std::function<Result<Scene>(double)> poseAt;
    double startTime = 0.0, frameSeconds = 1.0 / 60.0;
    // A directional selected light shadowed by a virtual shadow map instead of cascades
    // (ForwardFrame::virtualShadows).
    std::optional<VirtualShadowInfo> virtualShadows;
    bool virtualMask = false;  // with virtualShadows and aov: read ForwardOutputs::virtualMask back too
    bool virtualPoolInAtlas = false;  // with virtualShadows: ForwardFrame::virtualPoolInAtlas
};

// What one frame did with each light's map, lights in shading order (the selected one first).
struct FrameShadowLog {
    double time = 0.0;        // the pose's time (animated scenes), else 0
    bool uploaded = false;    // the scene was (re-)uploaded before this frame (frame 0 always)
    bool moved = false;       // its dynamic instances were moved instead (ForwardRenderer::moveInstances)
    std::vector<bool> mapped;   // the light has a shadow map this frame
    std::vector<bool> cached;   // its map was kept: no light pass
    std::vector<bool> inAtlas;  // its shadow is in the shadow atlas (a listed light)
    std::vector<std::array<AtlasRect, 6>> tiles;  // a listed light's tiles (LightOutputs::tiles)
    ForwardOutputs::AtlasWork atlas;  // the frame's atlas tiles drawn, static tiles drawn and copied
    double lightMs = 0;         // GPU ms of the frame's light passes (every pass named shadow*), with timing
    uint32_t mainDrawCalls = 0;  // the main pass's draw calls (ForwardRenderer::mainPassDrawCalls)
    uint32_t lightDrawCalls = 0;  // the light passes' (ForwardRenderer::lightPassDrawCalls)
    std::vector<uint32_t> lightPasses;  // light passes in the frame's graph for it (faces, cascades; atlas tiles drawn)
    VirtualShadowMap::Stats virtualStats;  // RenderRequest::virtualShadows: the pool's update this frame
    uint32_t virtualResolutionBias = 0;
    AtlasRect virtualPoolBlock;  // RenderRequest::virtualPoolInAtlas: the pool's block of the atlas
};

// The per-pixel AOVs as the main pass wrote them, row 0 at the top, RGBA32F each.
struct AovImages {
    uint32_t width = 0, height = 0;
    std::vector<float> position;          // xyz world (origin added back, in double), w coverage A
    std::vector<float> relative;          // xyz camera-relative as rendered (precise far away), w A
    glm::dvec3 origin{0.0};               // world = relative + origin
    std::vector<float> normalVisibility;  // xyz geometric normal facing the camera, w V
};

struct RenderResult {
    Rgba8Image linear;                        // the colour target as rendered (linear RGB)
    std::map<std::string, double> medianMs;   // per pass, over the frames rendered
    double frameMs = 0;                       // median of the per-frame sum
    double cpuMs = 0;                         // median CPU time to declare, compile and record a frame
    size_t shadowBytes = 0;                   // the renderer's maps and atlas after the last frame
    std::string graphDot, graphText;
    GraphStats stats{};
    AovImages aov;                            // filled when RenderRequest::aov
    glm::dmat4 view{1.0}, proj{1.0};          // camera matrices used, world space
    glm::dvec3 origin{0.0};                   // camera-relative space origin
    ShadowPlan shadow;                        // the selected light's map plan
    std::vector<ShadowPlan> moreShadows;      // RenderRequest::moreLights' plans, in order
    bool shadowCached = false;
    float exposure = 1.0f;
    std::vector<FrameShadowLog> frameLog;     // one per frame rendered
    std::vector<float> virtualMask;           // RenderRequest::virtualMask: V per pixel, row 0 at the top
};

// Whether two poses of one scene differ in an instance transform or a mesh's vertices (a skin or
// a morph): then FrameRenderer::uploadScene() moves the instances or uploads the scene again.
bool poseChanged(const Scene& a, const Scene& b);

// This frame's log entry from its outputs and its compiled graph (light passes are named
// "shadow." for the first light, "shadowK." for the K-th, docs/shadow-maps.md; a light in the
// shadow atlas counts the tiles it drew in the one "shadow.atlas" pass).
FrameShadowLog shadowLogOf(const ForwardOutputs& out, const RenderGraph& graph);

// The exposure renderOffscreen() picks when none is asked for: 0.8 over the illuminance the light
// (and `more`, the lights shaded beside it) gives at the scene's centre (lux for the sun,
// candela / d^2 for point and spot lights).
float autoExposure(const Scene& scene, const Light& light, const std::vector<Light>& more = {});

// The scene's lights other than `selected`, in order, at most `max` (RenderRequest::moreLights:
// every light of the scene, each shaded with its own shadows).
std::vector<Light> lightsBeside(const Scene& scene, uint32_t selected, size_t max = SIZE_MAX);

// One scene on one device at one size: renderer, targets, readbacks and graph.
class FrameRenderer {
public:
    static Result<std::unique_ptr<FrameRenderer>> create(StandaloneDevice& device, const Scene& scene, uint32_t width,
                                                         uint32_t height, bool aov, bool timing,
                                                         VkFormat mainDepth = VK_FORMAT_D32_SFLOAT,
                                                         const RenderRequest* request = nullptr, bool reversedDepth = false);
    ~FrameRenderer();

    // Records one frame into `cmd`: the graph's passes, then (with `readback`) copies of the
    // targets into host buffers. The colour target ends in TRANSFER_SRC_OPTIMAL.
    // `beforeCompile` may add passes to the frame (dumps, readbacks of the shadow map).
    Result<ForwardOutputs> record(VkCommandBuffer cmd, const FrameView& view, const Light& light,
                                  const ShadowSettings& shadows, bool readback,
                                  const std::function<void(RenderGraph&, const ForwardOutputs&)>& beforeCompile = {},
                                  const PlanarSettings& planar = {}, const LightMapSettings& lightMap = {},
                                  std::span<const Light> moreLights = {});
    // After the frame's command buffer completed: its pass timings, then the read-back pixels.
    std::vector<PassTiming> timings() { return graph_->readTimings(); }
    Result<void> readPixels(RenderResult& result, const glm::dvec3& origin);
    // Replaces the scene before the next record() (an animated scene's new pose). When it differs
    // from the last one only in dynamic instances' transforms, they are moved
    // (ForwardRenderer::moveInstances: nothing uploaded, only the lights they reach draw their maps
    // again); else it is uploaded, waiting for the device, so call it between frames, with no frame
    // of this renderer in flight. The maps stay; the renderer's cache rules decide which are kept.
    Result<void> uploadScene(const Scene& scene, const RenderRequest* request = nullptr);
    bool lastUploadMoved() const { return lastMoved_; }  // the last uploadScene() only moved dynamic instances

    const Image& target() const { return target_; }
    RenderGraph& graph() { return *graph_; }
    ForwardRenderer& renderer() { return *renderer_; }

private:
    FrameRenderer(StandaloneDevice& device) : device_(device) {}
    StandaloneDevice& device_;
    std::unique_ptr<ForwardRenderer> renderer_;
    std::unique_ptr<RenderGraph> graph_;
    Image target_{}, aovImages_[2]{};
    Buffer readback_{}, aovReadback_[2]{}, virtualReadback_{};
    std::optional<VirtualShadowInfo> virtualShadows_;
    bool virtualMask_ = false, virtualPoolInAtlas_ = false;
    uint32_t width_ = 0, height_ = 0;
    bool aov_ = false;
    std::tuple<int, bool, bool, size_t> prepared_{-2, false, false, 0};  // (filter code, cascade dither, planar, lights) prepared
    bool lightList_ = true, listAovLight_ = false;
    Scene uploaded_;  // the scene as the renderer holds it (for uploadScene's moves)
    bool lastMoved_ = false;
};

class Offscreen {
public:
    static Result<std::unique_ptr<Offscreen>> create(const StandaloneOptions& options);
    ~Offscreen();

    StandaloneDevice& device() { return *device_; }
    Result<RenderResult> render(const Scene& scene, const RenderRequest& request);

private:
    Offscreen() = default;
    std::unique_ptr<StandaloneDevice> device_;
};

// Renders `scene` on `device` (tests pass their own validated device).
Result<RenderResult> renderOffscreen(StandaloneDevice& device, const Scene& scene, const RenderRequest& request);

// Linear RGB -> sRGB-encoded 8-bit, for PNG previews.
Rgba8Image encodeSrgb(const Rgba8Image& linear);

}  // namespace penumbra::tools
