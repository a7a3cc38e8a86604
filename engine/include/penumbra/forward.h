// penumbra/forward.h: Penumbra's own forward renderer (penumbra::forward), used by penumbra-view,
// the samples and the tests, and one host of the shadow module like any engine: per light a
// depth-only light pass into its map (penumbra::ShadowPass), planar shadow masks, and a lit main
// pass that samples them, all as render-graph passes. A host with its own main pass uses only the
// light pass and the GLSL include (docs/embedding.md).
//
// Ownership: ForwardRenderer owns its pipelines, samplers, geometry buffers and uniform ring, and
// destroys them in its destructor, which the caller runs only once the GPU is done with them.
// Threads: one thread at a time.
// Failure: create(), upload() and prepare() return Errc::VulkanCall or Errc::MissingFeature;
// addPasses() returns an Error for what the driver or an unprepared pipeline refuses, and checks
// its arguments (PENUMBRA_CHECK: lights, sizes, AOV targets); it records nothing until the graph
// executes.
#pragma once

#include <penumbra/context.h>
#include <penumbra/graph.h>
#include <penumbra/planar.h>
#include <penumbra/resources.h>
#include <penumbra/scene.h>
#include <penumbra/shadow_pass.h>
#include <penumbra/shadows.h>

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace penumbra {

// How the main pass's linear colour reaches the target (docs/exposure.md).
enum class ToneMapper {
    None,        // the main pass writes the target directly: linear, clamped at 1 (tests' analytic checks)
    PbrNeutral,  // an HDR main pass, then Khronos PBR Neutral into the target: hues kept, highlights rolled off
};

struct ForwardRendererInfo {
    VkFormat colorFormat = VK_FORMAT_R8G8B8A8_UNORM;
    VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;  // the main pass's depth buffer
    uint32_t framesInFlight = 2;                  // uniform ring slots
    bool aov = false;  // the main pass also writes AOV targets (contracts/aov.md), every frame
    bool reversedDepth = false;  // the host's projections map near to depth 1 (reversed-Z): the
                                 // main pass clears depth to 0 and keeps the greater depth
    // The light pass draws the static opaque casters as one merged, position-only indexed buffer
    // (docs/shadow-maps.md measures it against one draw per instance). Costs a world-space copy
    // of their positions.
    bool mergeStaticCasters = true;
    ToneMapper toneMapper = ToneMapper::None;
    VkFormat hdrFormat = VK_FORMAT_R16G16B16A16_SFLOAT;  // the main pass's target when tone mapping
    ShadowAtlasInfo shadowAtlas{};  // the light list's shadows: size, format, smallest tile (made at first use)
};

// Light maps at run time: light-mapped instances (MeshInstance::lightmapped, uv1 into the map
// given to uploadLightMap) take their direct light from the map and their shadow-map shadows from
// dynamic casters only, so static shadows are never applied twice; the other instances take
// every caster's shadows (a second map, made only when the scene has both kinds).
struct LightMapSettings {
    bool enabled = false;
    bool linear = true;  // bilinear or nearest filtering of the map (the lecture shows both)
    enum class View { Both, LightMapOnly, BaseColourOnly } view = View::Both;  // debugging views
};

// The host's own view and projection (ShadowView's matrices): any projection, reversed-Z
// included when ForwardRendererInfo::reversedDepth says so.
struct ViewMatrices {
    glm::dmat4 viewFromWorld{1.0};
    glm::dmat4 clipFromView{1.0};
    double maxShadowDistance = 0.0;  // for an infinite far plane (ShadowView::maxShadowDistance)
};

struct FrameView {
    Camera camera;                         // the view, unless `matrices` is given
    std::optional<ViewMatrices> matrices;  // the host's own matrices, exactly as it renders
    uint32_t width = 0, height = 0;
    glm::vec3 ambient{0.18f, 0.2f, 0.24f};
    glm::vec4 clearColor{0.55f, 0.7f, 0.9f, 1.0f};
    float exposure = 1.0f;  // scales the light's intensity (lux or candela) into display units
};

// Targets the main pass also writes when AOVs are wanted: both R32G32B32A32_SFLOAT, view-sized.
// position: xyz camera-relative world position (add ForwardOutputs::origin), w coverage (0 or 1).
// normalVisibility: xyz geometric normal facing the camera, w the AOV light's visibility V.
struct AovTargets {
    ImageHandle position;
    ImageHandle normalVisibility;
};

// Everything one frame needs. No light is special: every light in `lights` is shaded, each with
// its own shadows (a map, or planar shadows); `aovLight` only says whose visibility the AOV holds.
struct ForwardFrame {
    ImageHandle color;                      // view.width x view.height, ForwardRendererInfo::colorFormat
    AovTargets aov;                         // given exactly when ForwardRendererInfo::aov
    FrameView view;
    std::span<const Light> lights;          // at least one, any number, in the order outputs come back
    std::span<const uint64_t> lightIds;     // stable ids for the lights' maps (empty: their indices)
    uint32_t aovLight = 0;                  // index into lights
    ShadowSettings shadows;
    PlanarSettings planar;
    LightMapSettings lightMap;
    // Added spot and point lights (every light but aovLight) share one draw per object, the
    // light list pass: each 8 x 8 pixel tile lists the lights whose range sphere may reach it, and
    // each light's shadow is read from its tiles of the ShadowPass atlas with the comparison
    // sampler (hard, or 2x2 PCF for every other filter). Off, or with planar masks or light
    // maps on, or on a device whose fragment shaders lack subgroup arithmetic
    // (Capabilities::subgroupFragmentArithmetic): one blended draw per light, with its own map and
    // filter.
    bool lightList = true;
    // The AOV light too is a listed light when it is a spot or point light the light list would
    // take: the first pass then draws the ambient term, depth and AOVs only, and the AOV's V is
    // that light's visibility from its atlas tile, as any listed light sees it (for checking each
    // listed light's shadow; the tests select each in turn). Off: the AOV light has a map of its own.
    // V is written where the light list shades the pixel (the light's range and cone reach the
    // pixel's tile and its draw); elsewhere it stays 0. Needs blending on R32G32B32A32_SFLOAT.
    bool listAovLight = false;
    // A directional AOV light is shadowed by a virtual shadow map instead of cascades
    // (ShadowPass::planVirtual, docs/shadow-maps.md): the main pass reads each pixel's page through
    // the page table (lit_shadowvirtual.frag, prepared by ForwardPrepareInfo::virtualShadows),
    // then "<name>.mark" marks the pages this frame's depth needs, which are drawn once a later
    // frame reads the marks (framesInFlight frames on; until then a coarser page stands in). Not
    // with light maps on. The pool counts apart from the map budget
    // (ForwardRenderer::cachedShadowBytes()).
    std::optional<VirtualShadowInfo> virtualShadows;
    // With virtualShadows and AOVs: the light's visibility at the AOV positions and normals as a
    // G-buffer pass would take it (ShadowPass::addVirtualMask), ForwardOutputs::virtualMask. The
    // AOV targets need VK_IMAGE_USAGE_SAMPLED_BIT then.
    bool virtualMask = false;
    // With virtualShadows: the pool is a block of the ShadowPass atlas the listed lights' tiles
    // share (VirtualShadowRequest::poolInAtlas; ForwardPrepareInfo's ShadowAtlasInfo sizes it),
    // not an image of its own. Its pages need a block at most half the atlas's side (a
    // PENUMBRA_CHECK: 256 pages of 128^2 in the default 4096^2 atlas).
    bool virtualPoolInAtlas = false;
};
// Lights: any number a frame. The first (ForwardFrame::aovLight) draws the scene with the ambient
// term; each further light is one more blended draw of only the instances it can reach (its range
// and cone), scissored to the screen rectangle of its range, with its own map under the
// ShadowPass's memory budget, and with planar shadows its own mask channel (four a mask image).
// The uniform ring grows to the most lights a frame has asked for (prepare() sizes it ahead).

// What one light got this frame.
struct LightOutputs {
    ShadowPlan plan;    // its map's projections, size, and why it got one or not
    ImageHandle map;    // invalid when it got no shadow map
    bool cached = false;  // the map was kept from an earlier frame: no light pass ran
    // A listed light (ForwardFrame::lightList) has its shadow in the ShadowPass atlas: `map` is
    // the atlas, and its tiles (one, or one per cube face drawn) are redrawn together in the
    // "shadow.atlas" pass when it is not cached.
    bool inAtlas = false;
    uint32_t atlasTiles = 0;
    std::array<AtlasRect, 6> tiles{};  // its tiles' rectangles in the atlas (texels), by face
};

struct ForwardOutputs {
    ImageHandle color;      // new version of the colour target
    ImageHandle depth;      // main-pass depth
    AovTargets aov;         // new versions of the AOV targets, when asked for
    glm::dvec3 origin{0.0}; // world position of camera-relative space (the camera)
    glm::dmat4 view{1.0}, proj{1.0};  // the view's matrices, world space
    std::vector<LightOutputs> lights;  // one per ForwardFrame::lights, in order
    // This frame's shadow atlas work: tiles drawn in "shadow.atlas" (every caster on a cleared
    // tile, or the dynamic casters on a copy of the static tile), static tiles drawn
    // ("shadow.atlas.static") and static tiles copied in ("shadow.atlas.copy").
    struct AtlasWork {
        uint32_t tilesDrawn = 0, staticTilesDrawn = 0, tilesCopied = 0;
    } atlas;
    // ForwardFrame::virtualShadows: the AOV light's visibility from its virtual shadow map
    // (R32_SFLOAT, view-sized, 1 where nothing is covered), and the pool's update this frame.
    ImageHandle virtualMask;
    VirtualShadowMap::Stats virtualStats;
    uint32_t virtualResolutionBias = 0;  // VirtualShadowOutputs::resolutionBias
    AtlasRect virtualPoolBlock;          // ForwardFrame::virtualPoolInAtlas: the pool's block of the atlas
};

// What prepare() makes pipelines for: every light type and shadow setting a scene will be drawn
// with (upload() prepares the scene's own light types with the default settings). Of a
// ShadowSettings, the filter, shaderBilinear and cascadeDither choose pipelines; a frame whose
// settings differ there from every prepared one fails addPasses() with InvalidArgument.
struct ForwardPrepareInfo {
    std::vector<LightType> lightTypes{LightType::Directional, LightType::Spot, LightType::Point};
    std::vector<ShadowSettings> shadows{ShadowSettings{}};
    size_t lights = 1;     // the most lights a frame shades (added-light pipelines, planar masks, uniforms)
    bool planar = false;   // planar shadow masks for that many lights
    bool virtualShadows = false;  // the main pass's variant for a sun's virtual shadow map (ForwardFrame::virtualShadows)
};

class ForwardRenderer {
public:
    static Result<std::unique_ptr<ForwardRenderer>> create(const Context& ctx, const ForwardRendererInfo& info = {});
    ~ForwardRenderer();
    ForwardRenderer(const ForwardRenderer&) = delete;
    ForwardRenderer& operator=(const ForwardRenderer&) = delete;

    // Records the upload of `scene`'s geometry and textures into `cmd`, and makes the pipelines
    // its lights need with the default settings. The staging memory is freed by releaseUploads()
    // once `cmd` has completed. Replaces any earlier scene. The scene is checked with
    // validateScene() first.
    Result<void> upload(VkCommandBuffer cmd, const Scene& scene);
    void releaseUploads();

    // Moves instances the uploaded scene marked `dynamic` (MeshInstance::dynamic) to new world
    // transforms without uploading anything: call it between frames (the transforms are read when
    // a frame's passes are recorded). Each light's map is drawn again only if a moved instance
    // casts a shadow and its old or new bounds meet the light's reach (its range, a spot's cone);
    // other lights keep theirs. Errc::InvalidArgument, nothing moved, for an index out of range,
    // an instance that is not dynamic or is a planar receiver, or a non-finite transform.
    struct InstanceMove {
        uint32_t instance = 0;  // index into the uploaded Scene::instances
        glm::dmat4 worldFromObject{1.0};
    };
    Result<void> moveInstances(std::span<const InstanceMove> moves);

    // Makes every pipeline `info` names, now: addPasses() never compiles a pipeline.
    Result<void> prepare(const ForwardPrepareInfo& info);

    // Plans and adds each light's light passes (none where a light casts no shadow, cannot reach
    // the view, or keeps its cached map), the planar masks, and the main pass. Errc::InvalidArgument
    // when a pipeline the frame needs was not prepared (the message says which: call prepare()),
    // Errc::VulkanCall when a shadow map cannot be allocated. Light-mapped surfaces (when light
    // maps are on) take no added light: their static light is baked.
    Result<ForwardOutputs> addPasses(RenderGraph& graph, const ForwardFrame& frame);

    // The frame addPasses() declared will not be executed (the host dropped its graph): the
    // shadow maps and atlas tiles it would have drawn are drawn again next frame
    // (ShadowPass::discardFrame). addPasses() does this itself when it fails.
    void discardFrame();

    // Uploads a light map: RGBA float texels (rgb irradiance in lux, a the baked visibility of
    // light 0), row 0 first. Replaces any earlier one; freed with the renderer.
    Result<void> uploadLightMap(VkCommandBuffer cmd, uint32_t width, uint32_t height, std::span<const float> rgba);

    size_t textureBytes() const;
    // Bytes held by the lights' persistent shadow maps and the shadow atlas (once made).
    size_t cachedShadowBytes() const;
    // Draw calls the main pass recorded for the last frame's passes (every light's draws; the
    // copies of one mesh and material that follow each other, as a glTF node's
    // EXT_mesh_gpu_instancing copies do, are one instanced draw). It counts while the graph
    // records the main pass and addPasses() resets it: read it after that frame's execute() and
    // before the next addPasses().
    uint32_t mainPassDrawCalls() const;
    // The same for the light passes (ShadowPass::lightPassDrawCalls): static opaque casters are
    // one merged draw, and each run of dynamic or alpha-masked copies one instanced draw.
    uint32_t lightPassDrawCalls() const;

    struct Impl;

private:
    explicit ForwardRenderer(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra
