// Internal to the forward renderer: its limits, its shaders and the planar mask format. The
// Vulkan helpers it shares with the light pass are in pipelines.h, one layer below.
#pragma once

#include "pipelines.h"

#include <penumbra/forward.h>
#include <penumbra/shader_interface.h>

#include <algorithm>
#include <atomic>
#include <compare>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace penumbra::forward {

using namespace penumbra::detail;

// The forward renderer's shaders (shaders/lit*, shaders/planar*), embedded in penumbra_forward.
enum class Shader {
    LitVert, LitShadow2dVert, LitFrag, LitShadow2dFrag, LitShadowCubeFrag, LitAovFrag, LitShadow2dAovFrag, LitShadowCubeAovFrag,
    PlanarVert, PlanarMaskFrag, ToneMapFrag, LitClusteredFrag, LitClusteredAovFrag, LitShadowVirtualFrag, LitShadowVirtualAovFrag
};
std::span<const uint32_t> spirv(Shader id);
inline Result<VkShaderModule> createModule(const Context& ctx, Shader id, const char* name) {
    return detail::createModule(ctx, spirv(id), name);
}


// Planar masks: one channel per light, four lights a mask image; a frame with more lights has a
// mask image per four (the last one R8, RG8 or RGBA8 for what is left).
constexpr size_t kMaskChannels = 4;
constexpr size_t kMaxReceivers = 8;  // planar receivers a scene's masks take (the first eight found)
inline size_t maskGroups(size_t lights) { return (lights + kMaskChannels - 1) / kMaskChannels; }
inline size_t maskGroupLights(size_t lights, size_t group) { return std::min(kMaskChannels, lights - group * kMaskChannels); }
VkFormat planarMaskFormat(size_t lights);
// Which of the three mask formats (R8, RG8, RGBA8) a mask of that many lights takes.
inline size_t maskFormatIndex(size_t lights) { return lights <= 1 ? 0 : lights == 2 ? 1 : 2; }

// Whether `light` can reach anything in `b` (conservatively): a sun always; a point or spot light
// within its range; a spot within its cone, widened by the bounds' angular radius and a margin.
// Beyond its range and outside its cone a light's term is exactly 0 (penumbra_lights.glsl).
bool reaches(const Light& light, const Bounds& b);

// The pixels an added light can light (forward_lights.cpp): the screen rectangle of the box
// around its range, the whole view for a sun or an infinite range, 0 x 0 when off screen.
VkRect2D lightScissor(const Light& light, const glm::dmat4& clipFromWorld, uint32_t width, uint32_t height);

// A main pipeline's shadow code (MainKey::filter): the filter's shaderFilterCode, plus
// kCascadeDitherCode when a sun's cascades dither their blend band (ShadowSettings::cascadeDither;
// only the cascaded variant keeps the bit, forward_pipelines.cpp).
constexpr int kCascadeDitherCode = 1 << 8;
int mainShadowCode(const ShadowSettings& s);

}  // namespace penumbra::forward

namespace penumbra {

// The forward renderer's state, out of the installed header (ForwardRenderer holds a pointer).
struct ForwardRenderer::Impl {
    explicit Impl(const Context& ctx) : ctx_(ctx) {}
    ~Impl();
    Result<void> init(const ForwardRendererInfo& info);
    Result<void> upload(VkCommandBuffer cmd, const Scene& scene);
    void releaseUploads();
    Result<void> moveInstances(std::span<const ForwardRenderer::InstanceMove> moves);
    // What the light pass must know of each uploaded instance to move it and to tell which lights
    // a move touches (forward_motion.cpp).
    struct InstanceState {
        Bounds object;               // its mesh's object-space bounds
        glm::dmat4 worldFromObject{1.0};
        Bounds world;                // `object` through `worldFromObject`, kept with it
        bool dynamic = false, receiver = false, casts = false;  // casts: into the light pass
        int32_t draw = -1, caster = -1, dynamicCaster = -1;     // indices into draws_, casters_, dynamicCasters_
    };
    std::vector<InstanceState> instances_;
    void recordInstances(const Scene& scene);
    void recomputeShadowBounds();
    // A light's casters version: the upload, and every casting dynamic instance within its reach.
    uint64_t castersVersionFor(const Light& light, bool dynamicOnly) const;
    Result<void> uploadLightMap(VkCommandBuffer cmd, uint32_t width, uint32_t height, std::span<const float> rgba);
    Result<void> prepare(const ForwardPrepareInfo& info);
    Result<ForwardOutputs> addPasses(RenderGraph& graph, const ForwardFrame& frame);
    // ForwardFrame::virtualShadows: the sun's request this frame (forward_virtual.cpp).
    Result<const VirtualShadowOutputs*> planVirtualSun(const VirtualShadowInfo& info, bool poolInAtlas, const Light& sun, uint64_t id,
                                                       const ShadowView& view, const ShadowSettings& settings);
    size_t cachedShadowBytes() const;

    // The light's shadow: none, a 2D map of several layers (cascades, chosen per pixel), a 2D map
    // of one layer (spot, one cascade: no cascade code at all, which lavapipe would run anyway),
    // a cube map.
    // Clustered: the light list pass, every listed light (added spots and points) in one draw.
    // ShadowVirtual: a sun's virtual shadow map (ForwardFrame::virtualShadows).
    enum Variant { Unshadowed, Shadow2D, Shadow2DOneLayer, ShadowCube, Clustered, ShadowVirtual, VariantCount };
    static std::vector<Variant> shadowVariants(LightType type, const ShadowSettings& settings);
    Result<void> uploadTextures(VkCommandBuffer cmd, const Scene& scene);
    // One light's draw of the main pass: each draw's pipeline (null: not drawn by this light, as
    // with light maps on, where static and dynamic draws take different lights), and which phase:
    // opaque draws first, then blended ones.
    enum class Subset { All, LightMapped, Unmapped };  // which draws (light maps on: static or dynamic)
    // The main pass's push constant block (lit.frag.glsl's Draw; the transform comes per instance).
    struct DrawPush {
        glm::vec4 baseColor;
        glm::vec4 material;
        glm::vec4 emission;  // rgb emissive luminance, w: the emissive texture's set
    };
    static_assert(sizeof(DrawPush) == PENUMBRA_PUSH_CONSTANT_BYTES);
    struct MainDraw {
        const std::vector<VkPipeline>* pipelines = nullptr;  // one per draws_ entry
        bool blendPhase = false;
        bool planarMask = false;
        const Light* reach = nullptr;  // an added light: only the draws it reaches
        const std::vector<bool>* only = nullptr;  // the light list: only the draws some listed light reaches
        const std::vector<bool>* sameWords = nullptr;  // the light list: draw k has draw k - 1's lights
        VkBuffer instances = VK_NULL_HANDLE;       // this frame's transforms (instanceRing_), draw k at instance k
        VkDeviceSize instanceOffset = 0;
    };
    // The draws of one light's pass: runs of consecutive draws that differ only in their
    // transform (copies of one mesh and material) are one instanced draw each.
    void drawMain(VkCommandBuffer cmd, Variant variant, const MainDraw& how) const;
    mutable std::atomic<uint32_t> mainDrawCalls_{0};  // the main pass's draw calls since the last addPasses()
    // A main-pass pipeline: the light's shadow variant and filter code, what the draw uses
    // (PENUMBRA_FEATURE_* and the alpha mode: the fragment shader's specialization constant) and
    // whether it adds a further light. Every one is made before the frame (upload(), prepare()).
    struct MainKey {
        Variant variant = Unshadowed;
        int filter = -1;
        uint32_t features = 0;
        bool additive = false;
        auto operator<=>(const MainKey&) const = default;
    };
    Result<void> ensureMainPipelines(Variant variant, int filterCode, bool additive = false);
    Result<VkPipeline> createMainPipeline(const MainKey& key, VkShaderModule vert, VkShaderModule frag);
    VkPipeline findMainPipeline(const MainKey& key) const;  // null when not prepared
    // One light's pipeline for each draw (null for draws outside `subset`); an error names what
    // was not prepared.
    Result<std::vector<VkPipeline>> mainPipelinesFor(Variant variant, int filterCode, bool additive, Subset subset, bool planarMasks,
                                                     bool lightMaps) const;

    struct DrawItem {
        uint32_t instance;  // index into the uploaded Scene::instances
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
        glm::vec3 emissive{0.0f};      // Material::emissive (cd/m^2)
        int32_t emissiveTexture = -1;  // -1: none
        uint32_t emissiveTexCoord = 0;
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
    // The mask pass's pipelines for `lights` lights (masks of four channels, the last R8, RG8 or
    // RGBA8), made once.
    struct MaskPipelines {
        VkPipeline depth = VK_NULL_HANDLE;  // the receivers' depth
        VkPipeline shadow[2][4]{};          // [PlanarOffset][light channel]
    };
    Result<void> ensurePlanarPipelines(size_t lights);
    void destroyMaskPipelines(MaskPipelines& p) const;
    Result<void> ensureMaskPipelines(size_t formatIndex);
    // One planar mask pass: receivers' depth, then lights [first, first + count) flattened, each
    // into its channel (light first + k into channel k).
    void drawPlanarMasks(VkCommandBuffer cmd, const glm::dvec3& origin, const glm::dmat4& clipFromWorld,
                         const std::vector<Light>& lights, size_t first, size_t count, const PlanarSettings& planar,
                         uint32_t slot) const;
    const Context& ctx_;
    ForwardRendererInfo info_{};
    Buffer positions_{}, attributes_{}, indices_{};
    // A ring of uniform blocks, framesInFlight slots of `perSlot` blocks, that grows when a frame
    // needs more (more lights, more receivers): the buffer it outgrew is kept until no frame in
    // flight can read it.
    struct UniformRing {
        Buffer buffer{};
        size_t perSlot = 0;
        uint32_t stride = 256;
        VkDeviceSize offset(uint32_t slot, size_t block) const { return (VkDeviceSize(slot) * perSlot + block) * stride; }
    };
    Result<void> reserve(UniformRing& ring, size_t perSlot, const char* name,
                         VkBufferUsageFlags usage = VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
    struct Retired {
        uint64_t frame = 0;  // retired when this frame was being recorded
        Buffer buffer{};
    };
    std::vector<Retired> retired_;
    void freeRetired();  // the buffers no frame in flight can still read
    UniformRing uniforms_{};  // the main pass's draw sets: one per light, one more with light maps
    // The light list pass's storage (forward_lights.cpp): listed lights, their atlas tiles and
    // the screen tiles' light indices, in 16-byte blocks.
    UniformRing lightList_{};
    // Per frame, each draw's camera-relative world-from-object (mat4), read as instance data.
    UniformRing instanceRing_{};
    struct ListedLights {
        bool any = false;
        VkDescriptorBufferInfo lights{}, tiles{}, grid{};
        VkRect2D scissor{};              // the union of the lights' screen rectangles
        std::vector<bool> draws;         // per draws_ entry: some listed light reaches it
        std::vector<bool> sameWords;     // per draws_ entry: the same lights' words as the draw before
        VkBuffer instances = VK_NULL_HANDLE;  // the frame's transforms (MainDraw::instances)
        VkDeviceSize instanceOffset = 0;
        ImageHandle atlas;               // the shadow atlas, when a listed light has a shadow
        bool hardCompare = false;        // ShadowFilter::Hard: nearest compares, else 2x2 PCF
    };
    // Writes this frame's light list for `lights` (ShadowPass outputs, placed) into the ring.
    struct ListEntry {
        const Light* light = nullptr;
        const ShadowLightOutputs* shadow = nullptr;
        bool aov = false;  // the AOV light (ForwardFrame::listAovLight): the clustered pass writes its V
    };
    // The light list pass's draws of one phase (opaque or blended), over the first light's.
    void drawLightList(PassContext& ctx, const ListedLights& listed, const std::vector<VkPipeline>& pipelines,
                       const VkDescriptorBufferInfo& frameUbo, ImageHandle atlas, bool blendPhase) const;
    Result<ListedLights> buildLightList(const std::vector<ListEntry>& entries, const ShadowSettings& settings, const glm::dmat4& clipFromWorld,
                                        const glm::dvec3& origin, float exposure, uint32_t width, uint32_t height, uint32_t slot);
    VkDescriptorSetLayout setLayoutClustered_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutClustered_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout setLayoutVirtual_ = VK_NULL_HANDLE;  // ShadowVirtual: the frame set with the pool, its block and table
    VkPipelineLayout layoutVirtual_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutFor(Variant v) const {
        return v == Clustered ? layoutClustered_ : v == ShadowVirtual ? layoutVirtual_ : v != Unshadowed ? layoutShadowed_ : layoutLit_;
    }
    std::vector<Buffer> staging_;
    std::vector<Image> textures_;
    Image white_{};
    size_t textureBytes_ = 0;
    std::vector<DrawItem> draws_;  // opaque and masked first, then blended
    Bounds bounds_{};
    ShadowScene shadowScene_{};
    VkDescriptorSetLayout setLayoutLit_ = VK_NULL_HANDLE, setLayoutShadowed_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutLit_ = VK_NULL_HANDLE, layoutShadowed_ = VK_NULL_HANDLE;
    std::map<MainKey, VkPipeline> main_;  // made as scenes and settings need them
    // The feature sets the scene's draws can take (with and without planar masks and light maps).
    std::vector<uint32_t> featureSets_;
    void findFeatureSets();
    bool hasBlend_ = false;
    bool hasLightMapped_ = false, hasUnmapped_ = false;  // draws with and without a light map
    std::unique_ptr<ShadowPass> shadowPass_;
    std::vector<Receiver> receivers_;
    VkDescriptorSetLayout setLayoutPlanar_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutPlanar_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutMaskDepth_ = VK_NULL_HANDLE;
    MaskPipelines maskPipes_[3]{};  // by mask format: R8, RG8, RGBA8
    UniformRing planarUniforms_{};  // per light, kMaxReceivers blocks
    bool aovBlend_ = false;          // the AOV format blends (ForwardFrame::listAovLight)
    ShadowLightOutputs noShadow_{};  // the ambient-only first pass of a listed AOV light
    std::vector<ShadowCaster> casters_, dynamicCasters_, staticCasters_;  // every caster; the dynamic ones; the others
    // Every casting draw as a caster of its own, with its instance: a light with a finite range
    // takes those within its reach (the transform is the instance's current one).
    std::vector<std::pair<uint32_t, ShadowCaster>> everyCaster_;
    // The static opaque casters merged for the light pass: world positions relative to
    // mergedOrigin_, then position-only indices at mergedIndexOffset_ (buildMergedCasters).
    Result<void> buildMergedCasters(VkCommandBuffer cmd, const Scene& scene, const std::vector<glm::vec3>& positions);
    Buffer mergedCasters_{};
    VkDeviceSize mergedIndexOffset_ = 0;
    uint32_t mergedIndexCount_ = 0;
    glm::dvec3 mergedOrigin_{0.0};
    std::vector<uint32_t> mergedSource_;  // the scene's index buffer, during upload
    ShadowScene dynamicShadowScene_{};
    Image lightMap_{};
    VkSampler lightMapSamplers_[2]{};  // nearest, linear
    uint64_t uploadGeneration_ = 0;
    std::vector<Bounds> virtualBounds_;  // per instance: where the virtual map last saw it (ForwardFrame::virtualShadows)
    VkSampler textureSampler_ = VK_NULL_HANDLE;
    // The tone mapper (ForwardRendererInfo::toneMapper): its pipeline over the HDR main pass.
    Result<void> createToneMapPipeline();
    VkDescriptorSetLayout setLayoutToneMap_ = VK_NULL_HANDLE;
    VkPipelineLayout layoutToneMap_ = VK_NULL_HANDLE;
    VkPipeline toneMap_ = VK_NULL_HANDLE;
    VkFormat mainColorFormat() const;  // what the main pass renders into
    uint64_t frame_ = 0;
};

}  // namespace penumbra
