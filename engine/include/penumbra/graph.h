// penumbra/graph.h: the render graph every Penumbra technique (and the host's own passes) adds
// its passes to. After Filament's FrameGraph: a pass declares what it reads and writes in a setup
// step and records commands in an execute step; a write returns a new handle version, so a stale
// handle is an error, not a silent bug; strings are debug names only. After Granite's bake:
// compile() runs as named steps (validate, cull, order, assign memory, plan barriers).
//
// Frame script:
//     graph.reset();                               // forget last frame's declarations
//     ImageHandle target = graph.importImage("swap", {...});
//     addShadowPass(graph, ...); addMainPass(graph, ...);   // each adds its passes
//     if (auto r = graph.compile(); !r) report(r.error());  // cached when nothing changed
//     graph.execute(cmd);                          // records into the host's command buffer
//
// Ownership: the graph owns its transient images, buffers and their memory, and destroys them
// framesInFlight frames after they stop being used (or in its destructor, which must only run
// once the device no longer uses them). Imported resources stay the host's.
// Threads: one thread at a time per graph. Execute callbacks run on the thread calling execute().
// Failure: compile() returns Errc::InvalidGraph listing every validation error with the names of
// the passes and resources involved, or Errc::VulkanCall if creating a transient fails.
// Misusing a handle inside an execute callback (one the pass did not declare) is a contract
// violation (PENUMBRA_CHECK).
#pragma once

#include <penumbra/result.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace penumbra {

class Context;
class RenderGraph;

// ---- Handles -----------------------------------------------------------------------------------
inline constexpr uint32_t kInvalidIndex = ~0u;

template <class Tag>
struct Handle {
    uint32_t index = kInvalidIndex;  // resource slot in this frame's graph
    uint32_t version = 0;            // bumped by each write
    uint32_t epoch = 0;              // graph frame in which the handle was made
    bool valid() const { return index != kInvalidIndex; }
    friend bool operator==(const Handle&, const Handle&) = default;
};
struct ImageTag {};
struct BufferTag {};
using ImageHandle = Handle<ImageTag>;
using BufferHandle = Handle<BufferTag>;

struct PassId {
    uint32_t index = kInvalidIndex;
    bool valid() const { return index != kInvalidIndex; }
};

// ---- How a pass uses a resource ----------------------------------------------------------------
enum class ImageRead : uint8_t {
    Sampled,          // texture() in a shader
    CompareSampled,   // through a comparison sampler (shadow lookups); depth formats only
    DepthAttachment,  // depth test without depth writes
    Storage,          // imageLoad
    TransferSrc,      // copy source
};
enum class ImageWrite : uint8_t {
    ColorAttachment,
    DepthAttachment,
    Storage,      // imageStore (contents are kept: read-modify-write)
    TransferDst,  // copy or clear destination
};
enum class BufferRead : uint8_t { Uniform, Storage, Vertex, Index, Indirect, TransferSrc };
enum class BufferWrite : uint8_t { Storage, TransferDst };

enum ShaderStage : uint8_t {
    kStageVertex = 1,
    kStageFragment = 2,
    kStageCompute = 4,
};
using ShaderStages = uint8_t;

enum class LoadOp : uint8_t { Load, Clear, DontCare };

struct AttachmentOptions {
    LoadOp load = LoadOp::Clear;
    VkClearValue clear{};      // colour, or depth/stencil
    uint32_t baseLayer = 0;    // layers rendered: [baseLayer, baseLayer + layerCount)
    uint32_t layerCount = 1;
    bool store = true;         // false: contents are discarded after the pass
};

// Describes a transient image. The graph derives its usage flags from the declared uses.
struct TransientImageDesc {
    VkFormat format = VK_FORMAT_UNDEFINED;
    uint32_t width = 0;
    uint32_t height = 0;
    uint32_t layers = 1;
    uint32_t mips = 1;
    bool cube = false;  // layers must be 6: the default view is a cube
    bool array = false; // the default view is a 2D array even with one layer (sampler2DArray*)
    VkImageUsageFlags extraUsage = 0;  // e.g. TRANSFER_SRC to allow debug dumps
};
struct TransientBufferDesc {
    VkDeviceSize size = 0;
    VkBufferUsageFlags extraUsage = 0;
};

// The synchronization state of an imported resource: where the host leaves it and where the
// graph must leave it. For buffers the layout is ignored.
struct ResourceState {
    // UNDEFINED on input: contents discarded. UNDEFINED as an import's final state: the graph
    // leaves the image in the layout its last pass used and its contents are not to be relied
    // on (the host transitions it from UNDEFINED); stages and access still order that last use.
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkPipelineStageFlags2 stages = VK_PIPELINE_STAGE_2_NONE;
    VkAccessFlags2 access = VK_ACCESS_2_NONE;
};

struct ImportedImageDesc {
    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;  // the view passes get (attachments, sampling)
    VkFormat format = VK_FORMAT_UNDEFINED;
    uint32_t width = 0, height = 0, layers = 1, mips = 1;
    VkImageUsageFlags usage = 0;  // the flags the host created it with; uses are checked
    ResourceState initial;        // as the host leaves it before execute()
    ResourceState final;          // as it must be left after execute()
};
struct ImportedBufferDesc {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    VkBufferUsageFlags usage = 0;
    ResourceState initial;
    ResourceState final;
};

// ---- Compile products, exposed for tests, tools and the Graphviz view --------------------------
struct ImageBarrier {
    uint32_t resource = kInvalidIndex;
    VkPipelineStageFlags2 srcStages = 0, dstStages = 0;
    VkAccessFlags2 srcAccess = 0, dstAccess = 0;
    VkImageLayout oldLayout = VK_IMAGE_LAYOUT_UNDEFINED, newLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    friend bool operator==(const ImageBarrier&, const ImageBarrier&) = default;
};
struct BufferBarrier {
    uint32_t resource = kInvalidIndex;
    VkPipelineStageFlags2 srcStages = 0, dstStages = 0;
    VkAccessFlags2 srcAccess = 0, dstAccess = 0;
    friend bool operator==(const BufferBarrier&, const BufferBarrier&) = default;
};
// A global memory barrier, used where two transients share memory (aliasing).
struct MemoryBarrier {
    VkPipelineStageFlags2 srcStages = 0, dstStages = 0;
    VkAccessFlags2 srcAccess = 0, dstAccess = 0;
    friend bool operator==(const MemoryBarrier&, const MemoryBarrier&) = default;
};
// One vkCmdPipelineBarrier2 call, placed before pass `beforePass` (an index into order()), or
// after the last pass when beforePass == kInvalidIndex (the final transitions of imports).
struct BarrierBatch {
    uint32_t beforePass = kInvalidIndex;
    std::vector<MemoryBarrier> memory;
    std::vector<ImageBarrier> images;
    std::vector<BufferBarrier> buffers;
};

struct MemoryRequirements {
    VkDeviceSize size = 0;
    VkDeviceSize alignment = 1;
    uint32_t memoryTypeBits = ~0u;
};
// Where a transient lives: block `block` at byte `offset`.
struct MemoryPlacement {
    uint32_t resource = kInvalidIndex;
    uint32_t block = 0;
    VkDeviceSize offset = 0;
    VkDeviceSize size = 0;
};

struct GraphStats {
    uint32_t passes = 0;            // declared
    uint32_t culledPasses = 0;
    uint32_t barrierBatches = 0;    // vkCmdPipelineBarrier2 calls per frame
    uint32_t barriers = 0;          // image + buffer + memory barriers per frame
    uint32_t transients = 0;        // transient resources that got memory
    VkDeviceSize transientBytesAliased = 0;    // memory actually allocated
    VkDeviceSize transientBytesUnaliased = 0;  // what one allocation per resource would take
    uint64_t compiles = 0;          // compile() calls that did the work (cache misses)
    uint64_t cacheHits = 0;
};

struct PassTiming {
    std::string pass;
    double ms = 0;
};

// Every field is part of compile()'s cache key: the last plan is reused only when the
// declarations and these options are the same. Callbacks cannot be compared, so they are keyed
// by `callbacksKey`: give each distinct memoryModel/formatFeatures behaviour its own non-zero
// key; with a callback set and the key 0, compile() always plans anew.
struct CompileOptions {
    bool aliasTransients = true;
    // CPU-only graphs (no Context) take memory requirements from this; with a Context the
    // graph asks the driver. Unset: size = texels x bytes per texel, 256-byte alignment.
    std::function<MemoryRequirements(uint32_t resource)> memoryModel;
    // Optional format check; with a Context the graph asks the device.
    std::function<VkFormatFeatureFlags2(VkFormat)> formatFeatures;
    uint64_t callbacksKey = 0;
};

struct GraphOptions {
    uint32_t framesInFlight = 2;  // retired transients are destroyed this many frames later
    bool timing = false;          // per-pass timestamp queries (needs timestampPeriod > 0)
    uint32_t maxTimedPasses = 256;
};

// ---- Pass declaration ----------------------------------------------------------------------------
class PassBuilder {
public:
    ImageHandle createImage(std::string_view name, const TransientImageDesc& desc);
    BufferHandle createBuffer(std::string_view name, const TransientBufferDesc& desc);

    // Reads return the handle read (unchanged); writes return the new version.
    ImageHandle read(ImageHandle image, ImageRead how, ShaderStages stages = kStageFragment);
    BufferHandle read(BufferHandle buffer, BufferRead how, ShaderStages stages = kStageVertex);
    ImageHandle write(ImageHandle image, ImageWrite how, ShaderStages stages = kStageFragment);
    BufferHandle write(BufferHandle buffer, BufferWrite how, ShaderStages stages = kStageCompute);

    // Attachments of a rendering pass: the graph begins dynamic rendering around execute().
    ImageHandle writeColor(ImageHandle image, const AttachmentOptions& options = {});
    ImageHandle writeDepth(ImageHandle image, const AttachmentOptions& options = {});
    // Depth test against an attachment without writing it (stays the same version).
    ImageHandle readDepth(ImageHandle image);

    // The pass has effects the graph cannot see (readback, host-visible writes): never culled.
    void sideEffect();

private:
    friend class RenderGraph;
    PassBuilder(RenderGraph& graph, uint32_t pass) : graph_(graph), pass_(pass) {}
    RenderGraph& graph_;
    uint32_t pass_;
};

// What an execute callback sees. Valid only during that callback.
class PassContext {
public:
    VkCommandBuffer cmd() const { return cmd_; }
    const Context& context() const;
    VkImage image(ImageHandle handle) const;
    VkImageView view(ImageHandle handle) const;  // default view (2D, 2D array or cube)
    VkBuffer buffer(BufferHandle handle) const;
    VkExtent2D extent(ImageHandle handle) const;
    VkFormat format(ImageHandle handle) const;
    VkExtent2D renderArea() const { return renderArea_; }  // for rendering passes

private:
    friend class RenderGraph;
    PassContext(const RenderGraph& graph, uint32_t pass, VkCommandBuffer cmd, VkExtent2D area)
        : graph_(graph), pass_(pass), cmd_(cmd), renderArea_(area) {}
    const RenderGraph& graph_;
    uint32_t pass_;
    VkCommandBuffer cmd_;
    VkExtent2D renderArea_;
};

using ExecuteFn = std::function<void(PassContext&)>;

// ---- The graph -----------------------------------------------------------------------------------
class RenderGraph {
public:
    // `context` may be null: such a graph compiles (for tests and planning) but cannot execute.
    explicit RenderGraph(const Context* context, const GraphOptions& options = {});
    ~RenderGraph();
    RenderGraph(const RenderGraph&) = delete;
    RenderGraph& operator=(const RenderGraph&) = delete;

    // Starts a new frame's declarations. Compiled plans and transients are kept for the cache.
    void reset();
    // A counter reset() advances: modules that add passes every frame (ShadowPass) tell a new
    // frame from a second call in the same frame by it.
    uint64_t frame() const;

    ImageHandle importImage(std::string_view name, const ImportedImageDesc& desc);
    BufferHandle importBuffer(std::string_view name, const ImportedBufferDesc& desc);

    // Declares a pass. `setup(PassBuilder&, Data&)` runs now; `execute(PassContext&, const Data&)`
    // runs in execute() if the pass survives culling. Returns the pass's data (handles it made).
    template <class Data, class Setup, class Execute>
    const Data& addPass(std::string_view name, Setup&& setup, Execute&& execute);

    // Declares a pass without a data block.
    PassId addPass(std::string_view name, const std::function<void(PassBuilder&)>& setup,
                   ExecuteFn execute);

    // `after` must run after `before`, though no resource says so (host ordering constraints).
    void addDependency(PassId before, PassId after);

    Result<void> compile(const CompileOptions& options = {});

    // Records the compiled frame into `cmd`, which the caller owns, begins and submits.
    // Requires a successful compile() of the current declarations and a Context.
    Result<void> execute(VkCommandBuffer cmd);

    // Per-pass GPU times of the last executed frame, once the caller knows it has completed.
    // Empty when timing is off or the results are not available yet.
    std::vector<PassTiming> readTimings();

    // What an image handle of the current declarations is (valid right after its declaration).
    struct ImageInfo {
        std::string name;
        VkFormat format = VK_FORMAT_UNDEFINED;
        uint32_t width = 0, height = 0, layers = 1;
        bool cube = false, imported = false;
    };
    ImageInfo imageInfo(ImageHandle image) const;

    // ---- Introspection (valid after compile) ----
    const GraphStats& stats() const;
    const std::vector<uint32_t>& order() const;          // surviving passes, in execution order
    const std::vector<BarrierBatch>& barriers() const;
    const std::vector<MemoryPlacement>& placements() const;
    bool culled(PassId pass) const;
    std::string passName(uint32_t pass) const;
    std::string resourceName(uint32_t resource) const;
    std::string dumpText() const;   // passes, uses, barriers, memory, in order
    std::string dumpDot() const;    // Graphviz: culled passes grey, barriers on edges

    struct Impl;

private:
    friend class PassBuilder;
    friend class PassContext;
    uint32_t beginPass(std::string_view name);
    void endPass(uint32_t pass, std::shared_ptr<void> data, ExecuteFn execute);
    std::unique_ptr<Impl> impl_;
};

template <class Data, class Setup, class Execute>
const Data& RenderGraph::addPass(std::string_view name, Setup&& setup, Execute&& execute) {
    auto data = std::make_shared<Data>();
    Data* raw = data.get();
    uint32_t pass = beginPass(name);
    PassBuilder builder(*this, pass);
    setup(builder, *raw);
    endPass(pass, std::move(data),
            [raw, fn = std::forward<Execute>(execute)](PassContext& ctx) { fn(ctx, *raw); });
    return *raw;
}

// Names for messages and dumps.
const char* layoutName(VkImageLayout layout);
std::string stageNames(VkPipelineStageFlags2 stages);
std::string accessNames(VkAccessFlags2 access);

}  // namespace penumbra
