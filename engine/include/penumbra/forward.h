// penumbra/forward.h: Penumbra's own forward renderer, used by penumbra-view, the samples and the
// tests: a depth-only light pass into a shadow map and a lit main pass that samples it, both as
// render-graph passes. A host with its own main pass uses only the light pass and the GLSL include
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
#include <penumbra/resources.h>
#include <penumbra/scene.h>

#include <map>
#include <memory>

namespace penumbra {

struct ForwardRendererInfo {
    VkFormat colorFormat = VK_FORMAT_R8G8B8A8_UNORM;
    VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;  // the main pass's depth buffer
    uint32_t framesInFlight = 2;                  // uniform ring slots
    bool aov = false;  // also build the main-pass pipelines that write AOV targets (contracts/aov.md)
};

// Shadow-map knobs of the shadowed light.
struct ShadowSettings {
    bool enabled = true;
    uint32_t resolution = 2048;
    VkFormat format = VK_FORMAT_D32_SFLOAT;
    float biasConstant = 0.0f;       // raster depth bias, in units of the format's minimum step
    float biasSlope = 1.5f;          // raster slope bias (vkCmdSetDepthBias slope factor)
    float normalOffsetTexels = 1.5f; // receiver offset along N, in shadow-map texels of world size
    float strength = 1.0f;           // 0: no darkening, 1: full
    bool filterLinear = true;        // hardware 2x2 PCF through a comparison sampler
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
    glm::dmat4 lightClipFromWorld{1.0};
    std::string shadowReason;  // why the light got, or did not get, a map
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

    // Adds the light pass (if the light casts shadows and settings.enabled) and the main pass.
    // `color` must be a colour image of view.width x view.height in info.colorFormat. With `aov`,
    // the main pass also writes those targets (requires info.aov).
    ForwardOutputs addPasses(RenderGraph& graph, ImageHandle color, const FrameView& view,
                             const Light& light, const ShadowSettings& settings,
                             const AovTargets* aov = nullptr);

    size_t textureBytes() const { return textureBytes_; }

private:
    explicit ForwardRenderer(const Context& ctx) : ctx_(ctx) {}
    Result<void> init(const ForwardRendererInfo& info);
    Result<void> createDepthPipelines(VkFormat format);
    Result<void> uploadTextures(VkCommandBuffer cmd, const Scene& scene);
    void drawMain(VkCommandBuffer cmd, bool aov, bool shadowed, const glm::dvec3& origin) const;
    void drawDepth(VkCommandBuffer cmd, const glm::dmat4& lightClip, VkFormat format) const;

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
    };
    struct MainPipelines { VkPipeline opaque = VK_NULL_HANDLE, blend = VK_NULL_HANDLE; };
    const Context& ctx_;
    ForwardRendererInfo info_{};
    Buffer positions_{}, attributes_{}, indices_{}, uniforms_{};
    std::vector<Buffer> staging_;
    std::vector<Image> textures_;
    Image white_{};
    size_t textureBytes_ = 0;
    std::vector<DrawItem> draws_;  // opaque and masked first, then blended
    Bounds bounds_{};
    VkDescriptorSetLayout setLayoutLit_ = VK_NULL_HANDLE, setLayoutShadowed_ = VK_NULL_HANDLE,
                          setLayoutDepth_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutLit_ = VK_NULL_HANDLE, layoutShadowed_ = VK_NULL_HANDLE, layoutDepth_ = VK_NULL_HANDLE;
    MainPipelines main_[2][2]{};  // [aov][shadowed]
    std::map<VkFormat, std::pair<VkPipeline, VkPipeline>> depthPipes_;  // opaque, alpha-masked
    VkSampler shadowSamplerLinear_ = VK_NULL_HANDLE, shadowSamplerNearest_ = VK_NULL_HANDLE,
              textureSampler_ = VK_NULL_HANDLE;
    uint32_t uniformStride_ = 256;
    uint64_t frame_ = 0;
};

// Light-space fit of a directional light around world-space bounds: an orthographic projection
// (Vulkan clip, depth 0..1) whose box encloses `bounds`, looking along `direction`.
glm::dmat4 fitDirectionalLight(const glm::dvec3& direction, const Bounds& bounds);

}  // namespace penumbra
