// Internal state of RenderGraph, shared by graph.cpp (declaration and compile), graph_execute.cpp
// (physical resources and recording) and graph_debug.cpp (dumps).
#pragma once

#include <penumbra/context.h>
#include <penumbra/graph.h>
#include <penumbra/resources.h>
#include <penumbra/timing.h>

#include <map>
#include <tuple>

namespace penumbra {

// One declared use of a resource by a pass.
struct UseRecord {
    uint32_t resource = kInvalidIndex;
    uint32_t version = 0;  // version read, or the version a write starts from
    bool image = true;
    bool write = false;
    bool attachment = false;
    bool readsPrevious = true;  // a write that keeps the old contents (load, storage)
    uint8_t kind = 0;           // ImageRead / ImageWrite / BufferRead / BufferWrite
    ShaderStages stages = 0;
    AttachmentOptions att{};
};

// Synchronization needs of one use: what a barrier must make ready for it.
struct UseState {
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkPipelineStageFlags2 stages = 0;
    VkAccessFlags2 access = 0;
    bool write = false;
};

struct PassNode {
    std::string name;
    std::vector<UseRecord> uses;
    ExecuteFn execute;
    std::shared_ptr<void> data;
    bool sideEffect = false;
    std::vector<uint32_t> after;  // explicit: these passes run before this one
};

struct ResourceNode {
    std::string name;
    bool image = true;
    bool imported = false;
    uint32_t version = 0;              // current (latest) version
    std::vector<uint32_t> writerOf{kInvalidIndex};  // writerOf[v]: pass that produced version v
    uint32_t creator = kInvalidIndex;  // pass that created a transient
    TransientImageDesc image_{};
    TransientBufferDesc buffer_{};
    ImportedImageDesc importedImage{};
    ImportedBufferDesc importedBuffer{};

    VkFormat format() const { return imported ? importedImage.format : image_.format; }
    uint32_t width() const { return imported ? importedImage.width : image_.width; }
    uint32_t height() const { return imported ? importedImage.height : image_.height; }
    uint32_t layers() const { return imported ? importedImage.layers : image_.layers; }
};

// The products of compile(), kept while the declarations hash stays the same.
struct CompiledGraph {
    uint64_t hash = 0;
    bool valid = false;
    std::vector<uint8_t> alive;          // per pass
    std::vector<uint32_t> order;         // alive passes in execution order
    std::vector<int32_t> batchBefore;    // per order position: index into batches or -1
    int32_t finalBatch = -1;
    std::vector<BarrierBatch> batches;
    std::vector<uint32_t> firstUse, lastUse;   // per resource: order positions (kInvalidIndex unused)
    std::vector<VkImageUsageFlags> imageUsage; // per resource, derived from uses
    std::vector<VkBufferUsageFlags> bufferUsage;
    std::vector<MemoryPlacement> placements;
    std::vector<VkDeviceSize> blockSizes;
    std::vector<uint32_t> blockTypes;
    GraphStats stats;
};

// Vulkan objects behind the transients of one compiled graph.
struct PhysicalSet {
    uint64_t hash = 0;
    std::vector<VkDeviceMemory> blocks;
    std::vector<VkImage> images;           // per resource (null for buffers / imports)
    std::vector<VkImageView> views;        // per resource default view
    std::vector<VkBuffer> buffers;
    std::map<std::tuple<uint32_t, uint32_t, uint32_t>, VkImageView> layerViews;  // (res, base, count)
    uint64_t retiredAtFrame = 0;
};

struct RenderGraph::Impl {
    const Context* ctx = nullptr;
    GraphOptions options;
    uint32_t epoch = 1;
    std::vector<PassNode> passes;
    std::vector<ResourceNode> resources;
    std::vector<std::string> declarationErrors;
    std::vector<std::pair<uint32_t, uint32_t>> dependencies;  // (before, after)

    CompiledGraph compiled;
    uint32_t compiledEpoch = 0;  // epoch whose declarations `compiled` matches
    PhysicalSet physical;
    std::vector<PhysicalSet> retired;
    uint64_t frame = 0;
    GraphStats counters;  // compiles / cacheHits across frames

    std::vector<std::unique_ptr<GpuTimer>> timers;  // one per frame in flight
    std::vector<uint8_t> timerRecorded;
    uint32_t lastTimer = 0;

    bool checkHandle(uint32_t pass, uint32_t index, uint32_t epochOf, bool image, const char* what);
    uint64_t hashDeclarations() const;

    // compile steps (graph.cpp)
    void validate(std::vector<std::string>& errors, const CompileOptions& compileOptions) const;
    void cull(CompiledGraph& out) const;
    void orderPasses(CompiledGraph& out, std::vector<std::string>& errors) const;
    void computeLifetimes(CompiledGraph& out) const;
    void assignMemory(CompiledGraph& out, const CompileOptions& compileOptions,
                      const std::vector<MemoryRequirements>& requirements) const;
    void planBarriers(CompiledGraph& out) const;

    // physical resources (graph_execute.cpp)
    Result<std::vector<MemoryRequirements>> createPhysical(CompiledGraph& planned);
    Result<void> bindPhysical(const CompiledGraph& planned);
    void destroyPhysical(PhysicalSet& set);
    void collectRetired(bool all);
    VkImageView attachmentView(uint32_t resource, const AttachmentOptions& att) const;
    VkImage imageOf(uint32_t resource) const;
    VkImageView viewOf(uint32_t resource) const;
    VkBuffer bufferOf(uint32_t resource) const;
};

UseState useState(const UseRecord& use, VkFormat format);
VkImageUsageFlags imageUsageFor(const UseRecord& use);
VkBufferUsageFlags bufferUsageFor(const UseRecord& use);
const char* useName(const UseRecord& use);

}  // namespace penumbra
