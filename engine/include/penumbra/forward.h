// penumbra/forward.h: Penumbra's own forward renderer, used by penumbra-view, the samples and the
// tests: per light (up to four) a depth-only light pass into its shadow map, planar shadow masks,
// and a lit main pass that samples them, all as render-graph passes. A host with its own main pass uses only the light pass and the GLSL include
// (docs/embedding.md).
//
// Ownership: ForwardRenderer owns its pipelines, samplers, geometry buffers and uniform ring, and
// destroys them in its destructor, which the caller runs only once the GPU is done with them.
// Threads: one thread at a time.
// Failure: create() and upload() return Errc::VulkanCall or Errc::MissingFeature; addPasses()
// checks its arguments (PENUMBRA_CHECK) and records nothing until the graph executes.
#pragma once

#include <penumbra/context.h>
#include <penumbra/graph.h>
#include <penumbra/planar.h>
#include <penumbra/resources.h>
#include <penumbra/scene.h>
#include <penumbra/shadow_pass.h>
#include <penumbra/shadows.h>

#include <map>
#include <memory>
#include <span>
#include <vector>

namespace penumbra {

struct ForwardRendererInfo {
    VkFormat colorFormat = VK_FORMAT_R8G8B8A8_UNORM;
    VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;  // the main pass's depth buffer
    uint32_t framesInFlight = 2;                  // uniform ring slots
    bool aov = false;  // the main pass also writes AOV targets (contracts/aov.md), every frame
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

struct FrameView {
    Camera camera;
    uint32_t width = 0, height = 0;
    glm::vec3 ambient{0.18f, 0.2f, 0.24f};
    glm::vec4 clearColor{0.55f, 0.7f, 0.9f, 1.0f};
    float exposure = 1.0f;  // scales the light's intensity (lux or candela) into display units
};

// Targets the main pass also writes when AOVs are wanted: both R32G32B32A32_SFLOAT, view-sized.
// position: xyz camera-relative world position (add ForwardOutputs::origin), w coverage (0 or 1).
// normalVisibility: xyz geometric normal facing the camera, w the light's visibility V.
struct AovTargets {
    ImageHandle position;
    ImageHandle normalVisibility;
};

struct ForwardOutputs {
    ImageHandle color;      // new version of the colour target
    ImageHandle depth;      // main-pass depth
    ImageHandle shadowMap;  // invalid when the light got no shadow map
    AovTargets aov;         // new versions of the AOV targets, when asked for
    glm::dvec3 origin{0.0}; // world position of camera-relative space (the camera)
    glm::dmat4 view{1.0}, proj{1.0};  // the camera's matrices, world space
    ShadowPlan shadow;      // the light's map: projections, size, and why it got one or not
    std::vector<ShadowPlan> moreShadows;  // the same for each of moreLights
    bool shadowCached = false;  // the map was kept from an earlier frame: no light pass ran
};

class ForwardRenderer {
public:
    static Result<std::unique_ptr<ForwardRenderer>> create(const Context& ctx, const ForwardRendererInfo& info = {});
    ~ForwardRenderer();
    ForwardRenderer(const ForwardRenderer&) = delete;
    ForwardRenderer& operator=(const ForwardRenderer&) = delete;

    // Records the upload of `scene`'s geometry and textures into `cmd`. The staging memory is
    // freed by releaseUploads() once `cmd` has completed. Replaces any earlier scene. The scene
    // is checked with validateScene() first.
    Result<void> upload(VkCommandBuffer cmd, const Scene& scene);
    void releaseUploads();

    // Adds the light passes the plans call for (planShadow(): none when a light casts no shadow
    // or cannot reach the view, none when its cached map is still valid) and the main pass.
    // `light` is the first light (the AOV's V is its visibility); `moreLights`, up to three, are
    // shaded beside it, each with its own shadow map or planar shadows and one more draw of the
    // scene added on (all lights on opaque surfaces first, then on blended ones; light-mapped
    // surfaces, when light maps are on, take no added light: their static light is baked). `color` must be a colour image of
    // view.width x view.height in info.colorFormat; `aov` is given exactly when info.aov.
    // Pipelines for a light type upload() did not see are made here, once.
    ForwardOutputs addPasses(RenderGraph& graph, ImageHandle color, const FrameView& view,
                             const Light& light, const ShadowSettings& settings,
                             const AovTargets* aov = nullptr, const PlanarSettings& planar = {},
                             const LightMapSettings& lightMap = {}, std::span<const Light> moreLights = {});

    // Uploads a light map: RGBA float texels (rgb irradiance in lux, a the baked visibility of
    // light 0), row 0 first. Replaces any earlier one; freed with the renderer.
    Result<void> uploadLightMap(VkCommandBuffer cmd, uint32_t width, uint32_t height, std::span<const float> rgba);

    size_t textureBytes() const { return textureBytes_; }
    // Bytes held by cached shadow maps (persistent across frames; transients are the graph's).
    size_t cachedShadowBytes() const;

private:
    enum Variant { Unshadowed, Shadow2D, ShadowCube, VariantCount };
    explicit ForwardRenderer(const Context& ctx) : ctx_(ctx) {}
    Result<void> init(const ForwardRendererInfo& info);

    Result<void> uploadTextures(VkCommandBuffer cmd, const Scene& scene);
    // One light's draw of the main pass: its pipelines (an added light's blend on), whether the
    // receivers read the planar mask, and which draws it covers. Opaque draws are skipped where
    // `opaque` is null, blended ones where `blend` is.
    enum class Subset { All, LightMapped, Unmapped };  // which draws (light maps on: static or dynamic)
    struct MainDraw {
        VkPipeline opaque = VK_NULL_HANDLE, blend = VK_NULL_HANDLE;
        bool planarMask = false;
        Subset subset = Subset::All;
    };
    void drawMain(VkCommandBuffer cmd, Variant variant, const MainDraw& how, const glm::dvec3& origin) const;
    // The main-pass pipelines of a variant, specialised for one shader filter code.
    struct MainPipelines {
        VkPipeline opaque = VK_NULL_HANDLE, blend = VK_NULL_HANDLE;            // the first light
        VkPipeline additive = VK_NULL_HANDLE, additiveBlend = VK_NULL_HANDLE;  // an added light
    };
    Result<MainPipelines> ensureMainPipelines(Variant variant, int filterCode, bool blend, bool additive = false);

    struct DrawItem {
        uint32_t firstIndex, indexCount;
        int32_t vertexOffset;
        glm::dmat4 worldFromObject;
        glm::vec4 baseColor;
        int32_t texture;      // -1: none
        uint32_t texCoord;
        AlphaMode alphaMode;
        float alphaCutoff;
        bool doubleSided, castsShadow, mirrored;
        bool receiver = false;
        bool lightmapped = false, dynamic = false;
    };
    // A planar-shadow receiver: its plane (the face of its mesh that looks most upward) and that
    // face's convex outline, in world space.
    struct Receiver {
        Plane plane;
        glm::dvec3 axisU{1, 0, 0}, axisV{0, 0, 1}, origin{0.0};
        std::vector<glm::dvec2> outline;  // counter-clockwise in (u, v)
        glm::dvec3 centre{0.0};           // the outline's vertex mean, world
    };
    void buildReceivers(const Scene& scene);
    // The mask pass's pipelines for a mask of `lights` channels (R8, RG8 or RGBA8), made once.
    struct MaskPipelines {
        VkPipeline depth = VK_NULL_HANDLE;  // the receivers' depth
        VkPipeline shadow[2][4]{};          // [PlanarOffset][light channel]
    };
    Result<void> ensurePlanarPipelines(size_t lights);
    void destroyMaskPipelines(MaskPipelines& p) const;
    // The planar mask pass: receivers' depth, then each light's flattened casters into its channel.
    void drawPlanarMasks(VkCommandBuffer cmd, const Camera& camera, const glm::dvec3& origin, const glm::dmat4& clipFromWorld,
                         const std::vector<Light>& lights, const PlanarSettings& planar, VkDeviceSize slot) const;
    const Context& ctx_;
    ForwardRendererInfo info_{};
    Buffer positions_{}, attributes_{}, indices_{}, uniforms_{};
    std::vector<Buffer> staging_;
    std::vector<Image> textures_;
    Image white_{};
    size_t textureBytes_ = 0;
    std::vector<DrawItem> draws_;  // opaque and masked first, then blended
    Bounds bounds_{};
    ShadowScene shadowScene_{};
    VkDescriptorSetLayout setLayoutLit_ = VK_NULL_HANDLE, setLayoutShadowed_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutLit_ = VK_NULL_HANDLE, layoutShadowed_ = VK_NULL_HANDLE;
    std::map<std::pair<int, int>, MainPipelines> main_;  // (variant, filter): made as scenes and settings need them
    bool hasBlend_ = false;
    bool hasLightMapped_ = false, hasUnmapped_ = false;  // draws with and without a light map
    std::unique_ptr<ShadowPass> shadowPass_;
    std::vector<Receiver> receivers_;
    VkDescriptorSetLayout setLayoutPlanar_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutPlanar_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutMaskDepth_ = VK_NULL_HANDLE;
    MaskPipelines maskPipes_[3]{};  // by mask format: R8, RG8, RGBA8
    Buffer planarUniforms_{};
    uint32_t planarStride_ = 0;
    std::vector<ShadowCaster> casters_, dynamicCasters_;
    ShadowScene dynamicShadowScene_{};
    Image lightMap_{};
    VkSampler lightMapSamplers_[2]{};  // nearest, linear
    uint64_t uploadGeneration_ = 0;
    VkSampler textureSampler_ = VK_NULL_HANDLE;
    uint32_t uniformStride_ = 256;
    uint64_t frame_ = 0;
};

}  // namespace penumbra
