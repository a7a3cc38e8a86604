// Render graph declaration and compile. compile() runs as named steps, each a short function:
// validate, cull, order, assign memory, plan barriers (after Granite's RenderGraph::bake).
#include "graph_internal.h"

#include <algorithm>
#include <queue>
#include <type_traits>
#include <sstream>

namespace penumbra {

namespace {

constexpr VkAccessFlags2 kWriteAccess =
    VK_ACCESS_2_SHADER_WRITE_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT |
    VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
    VK_ACCESS_2_TRANSFER_WRITE_BIT | VK_ACCESS_2_HOST_WRITE_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT;

// FNV-1a over the raw bytes of plain values.
struct Hasher {
    uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, size_t n) {
        auto* c = static_cast<const unsigned char*>(p);
        for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
    }
    // Only for types without padding: padding bytes are indeterminate.
    template <class T>
    void value(const T& v) {
        static_assert(std::has_unique_object_representations_v<T> || std::is_floating_point_v<T>,
                      "hash members one by one");
        bytes(&v, sizeof v);
    }
    void value(bool v) { value(static_cast<uint8_t>(v)); }
    void state(const ResourceState& s) { value(s.layout); value(s.stages); value(s.access); }
    void text(const std::string& s) { value(s.size()); bytes(s.data(), s.size()); }
};

std::string quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

// ---- Declaration ---------------------------------------------------------------------------------

RenderGraph::RenderGraph(const Context* context, const GraphOptions& options)
    : impl_(std::make_unique<Impl>()) {
    impl_->ctx = context;
    impl_->options = options;
    PENUMBRA_CHECK(options.framesInFlight >= 1, "GraphOptions::framesInFlight must be at least 1");
}

RenderGraph::~RenderGraph() {
    if (impl_->ctx) {
        impl_->destroyPhysical(impl_->physical);
        impl_->collectRetired(true);
    }
}

void RenderGraph::reset() {
    Impl& g = *impl_;
    g.passes.clear();
    g.resources.clear();
    g.declarationErrors.clear();
    g.dependencies.clear();
    ++g.epoch;
}

uint64_t RenderGraph::frame() const { return impl_->epoch; }

ImageHandle RenderGraph::importImage(std::string_view name, const ImportedImageDesc& desc) {
    ResourceNode node;
    node.name = name;
    node.image = true;
    node.imported = true;
    node.importedImage = desc;
    if (!desc.image || desc.width == 0 || desc.height == 0 || desc.layers == 0)
        impl_->declarationErrors.push_back("imported image " + quoted(node.name) +
                                           " needs a VkImage and a non-zero size");
    impl_->resources.push_back(std::move(node));
    return {static_cast<uint32_t>(impl_->resources.size() - 1), 0, impl_->epoch};
}

BufferHandle RenderGraph::importBuffer(std::string_view name, const ImportedBufferDesc& desc) {
    ResourceNode node;
    node.name = name;
    node.image = false;
    node.imported = true;
    node.importedBuffer = desc;
    if (!desc.buffer || desc.size == 0)
        impl_->declarationErrors.push_back("imported buffer " + quoted(node.name) +
                                           " needs a VkBuffer and a non-zero size");
    impl_->resources.push_back(std::move(node));
    return {static_cast<uint32_t>(impl_->resources.size() - 1), 0, impl_->epoch};
}

uint32_t RenderGraph::beginPass(std::string_view name) {
    PassNode node;
    node.name = name;
    impl_->passes.push_back(std::move(node));
    return static_cast<uint32_t>(impl_->passes.size() - 1);
}

void RenderGraph::endPass(uint32_t pass, std::shared_ptr<void> data, ExecuteFn execute) {
    impl_->passes[pass].data = std::move(data);
    impl_->passes[pass].execute = std::move(execute);
}

PassId RenderGraph::addPass(std::string_view name, const std::function<void(PassBuilder&)>& setup,
                            ExecuteFn execute) {
    uint32_t pass = beginPass(name);
    PassBuilder builder(*this, pass);
    setup(builder);
    endPass(pass, nullptr, std::move(execute));
    return {pass};
}

void RenderGraph::addDependency(PassId before, PassId after) {
    const auto n = static_cast<uint32_t>(impl_->passes.size());
    PENUMBRA_CHECK(before.index < n && after.index < n, "addDependency: unknown pass");
    impl_->dependencies.emplace_back(before.index, after.index);
}

bool RenderGraph::Impl::checkHandle(uint32_t pass, uint32_t index, uint32_t epochOf, bool image,
                                    const char* what) {
    const std::string passText = "pass " + quoted(passes[pass].name);
    if (index != kInvalidIndex && epochOf != epoch) {
        declarationErrors.push_back(passText + " " + what + " a handle from an earlier frame");
        return false;
    }
    if (index == kInvalidIndex || index >= resources.size()) {
        declarationErrors.push_back(passText + " " + what + " an invalid handle");
        return false;
    }
    if (resources[index].image != image) {
        declarationErrors.push_back(passText + " " + what + " " + quoted(resources[index].name) +
                                    " as the wrong kind of resource");
        return false;
    }
    return true;
}

ImageHandle PassBuilder::createImage(std::string_view name, const TransientImageDesc& desc) {
    auto& g = *graph_.impl_;
    ResourceNode node;
    node.name = name;
    node.image = true;
    node.image_ = desc;
    node.creator = pass_;
    if (desc.width == 0 || desc.height == 0 || desc.layers == 0 || desc.mips == 0 ||
        desc.format == VK_FORMAT_UNDEFINED)
        g.declarationErrors.push_back("pass " + quoted(g.passes[pass_].name) + " creates image " +
                                      quoted(node.name) + " with a zero size or no format");
    if (desc.cube && desc.layers % 6 != 0)
        g.declarationErrors.push_back("cube image " + quoted(node.name) + " needs 6n layers");
    g.resources.push_back(std::move(node));
    return {static_cast<uint32_t>(g.resources.size() - 1), 0, g.epoch};
}

BufferHandle PassBuilder::createBuffer(std::string_view name, const TransientBufferDesc& desc) {
    auto& g = *graph_.impl_;
    ResourceNode node;
    node.name = name;
    node.image = false;
    node.buffer_ = desc;
    node.creator = pass_;
    if (desc.size == 0)
        g.declarationErrors.push_back("pass " + quoted(g.passes[pass_].name) + " creates buffer " +
                                      quoted(node.name) + " with size 0");
    g.resources.push_back(std::move(node));
    return {static_cast<uint32_t>(g.resources.size() - 1), 0, g.epoch};
}

namespace {

// Records a use; returns the handle's new version for writes. Stale handles become errors.
template <class H>
H declareUse(RenderGraph::Impl& g, uint32_t pass, H handle, bool image, bool write, uint8_t kind,
             ShaderStages stages, bool attachment, const AttachmentOptions& att, bool readsPrevious,
             const char* verb) {
    if (!g.checkHandle(pass, handle.index, handle.epoch, image, verb)) return {};
    ResourceNode& r = g.resources[handle.index];
    if (handle.version != r.version) {
        const uint32_t newer = r.writerOf[handle.version + 1];
        g.declarationErrors.push_back(
            "pass " + quoted(g.passes[pass].name) + " " + verb + " " + quoted(r.name) + " version " +
            std::to_string(handle.version) + ", but pass " + quoted(g.passes[newer].name) +
            " already wrote that version" +
            (write ? ": two unordered writers; use the handle that write returned"
                   : ": stale handle; read the handle the last write returned"));
        return {};
    }
    UseRecord use;
    use.resource = handle.index;
    use.version = handle.version;
    use.image = image;
    use.write = write;
    use.kind = kind;
    use.stages = stages;
    use.attachment = attachment;
    use.att = att;
    use.readsPrevious = readsPrevious;
    g.passes[pass].uses.push_back(use);
    if (!write) return handle;
    ++r.version;
    r.writerOf.push_back(pass);
    return {handle.index, r.version, handle.epoch};
}

}  // namespace

ImageHandle PassBuilder::read(ImageHandle image, ImageRead how, ShaderStages stages) {
    return declareUse(*graph_.impl_, pass_, image, true, false, static_cast<uint8_t>(how), stages,
                      false, {}, true, "reads");
}
BufferHandle PassBuilder::read(BufferHandle buffer, BufferRead how, ShaderStages stages) {
    return declareUse(*graph_.impl_, pass_, buffer, false, false, static_cast<uint8_t>(how), stages,
                      false, {}, true, "reads");
}
ImageHandle PassBuilder::write(ImageHandle image, ImageWrite how, ShaderStages stages) {
    const bool keeps = how == ImageWrite::Storage;
    return declareUse(*graph_.impl_, pass_, image, true, true, static_cast<uint8_t>(how), stages,
                      false, {}, keeps, "writes");
}
BufferHandle PassBuilder::write(BufferHandle buffer, BufferWrite how, ShaderStages stages) {
    const bool keeps = how == BufferWrite::Storage;
    return declareUse(*graph_.impl_, pass_, buffer, false, true, static_cast<uint8_t>(how), stages,
                      false, {}, keeps, "writes");
}
namespace {
// An attachment write keeps earlier contents when it loads them, or when it renders only some
// layers of an image something already wrote (the other layers survive: a cube face, a cascade).
bool keepsContents(const RenderGraph::Impl& g, ImageHandle image, const AttachmentOptions& options) {
    if (options.load == LoadOp::Load) return true;
    if (image.index >= g.resources.size()) return false;
    const ResourceNode& r = g.resources[image.index];
    const bool partial = options.baseLayer != 0 || options.layerCount < r.layers();
    const bool written = image.version > 0 || (r.imported && r.image && r.importedImage.initial.layout != VK_IMAGE_LAYOUT_UNDEFINED);
    return partial && written;
}
}  // namespace

ImageHandle PassBuilder::writeColor(ImageHandle image, const AttachmentOptions& options) {
    return declareUse(*graph_.impl_, pass_, image, true, true,
                      static_cast<uint8_t>(ImageWrite::ColorAttachment), 0, true, options,
                      keepsContents(*graph_.impl_, image, options), "writes");
}
ImageHandle PassBuilder::writeDepth(ImageHandle image, const AttachmentOptions& options) {
    return declareUse(*graph_.impl_, pass_, image, true, true,
                      static_cast<uint8_t>(ImageWrite::DepthAttachment), 0, true, options,
                      keepsContents(*graph_.impl_, image, options), "writes");
}
ImageHandle PassBuilder::readDepth(ImageHandle image) {
    AttachmentOptions att;
    att.load = LoadOp::Load;
    att.store = false;
    return declareUse(*graph_.impl_, pass_, image, true, false,
                      static_cast<uint8_t>(ImageRead::DepthAttachment), 0, true, att, true, "reads");
}
void PassBuilder::sideEffect() { graph_.impl_->passes[pass_].sideEffect = true; }

// ---- Compile ---------------------------------------------------------------------------------------

uint64_t RenderGraph::Impl::hashDeclarations() const {
    Hasher h;
    h.value(resources.size());
    for (const ResourceNode& r : resources) {
        h.value(r.image);
        h.value(r.imported);
        h.value(r.version);
        if (r.imported && r.image) {
            const auto& d = r.importedImage;
            h.value(d.image); h.value(d.view); h.value(d.format); h.value(d.width);
            h.value(d.height); h.value(d.layers); h.value(d.mips); h.value(d.usage);
            h.state(d.initial); h.state(d.final);
        } else if (r.imported) {
            const auto& d = r.importedBuffer;
            h.value(d.buffer); h.value(d.size); h.value(d.usage); h.state(d.initial); h.state(d.final);
        } else if (r.image) {
            const auto& d = r.image_;
            h.value(d.format); h.value(d.width); h.value(d.height); h.value(d.layers);
            h.value(d.mips); h.value(d.cube); h.value(d.array); h.value(d.extraUsage);
        } else {
            h.value(r.buffer_.size);
            h.value(r.buffer_.extraUsage);
        }
    }
    h.value(passes.size());
    for (const PassNode& p : passes) {
        h.text(p.name);
        h.value(p.sideEffect);
        h.value(p.uses.size());
        for (const UseRecord& u : p.uses) {
            h.value(u.resource); h.value(u.version); h.value(u.write); h.value(u.kind);
            h.value(u.stages); h.value(u.attachment); h.value(u.readsPrevious);
            h.value(u.att.load); h.value(u.att.baseLayer); h.value(u.att.layerCount);
            h.value(u.att.store);
        }
    }
    for (const auto& [before, after] : dependencies) {
        h.value(before);
        h.value(after);
    }
    return h.h;
}

// validate: every error a frame can be declared with, named by pass and resource, before anything
// is planned, so later steps may assume a well-formed graph.
void RenderGraph::Impl::validate(std::vector<std::string>& errors, const CompileOptions& compileOptions) const {
    for (const PassNode& p : passes) {
        for (size_t i = 0; i < p.uses.size(); ++i) {
            const UseRecord& u = p.uses[i];
            const ResourceNode& r = resources[u.resource];
            const std::string where = "pass " + quoted(p.name) + " uses " + quoted(r.name) + " as " + useName(u);
            // Storage writes to a fresh resource are how compute fills it; only reads and
            // load-op attachments need earlier contents.
            const bool readsContents = !u.write || (u.attachment && u.readsPrevious);
            const bool initialValid = r.imported && (r.image ? r.importedImage.initial.layout !=
                                                                   VK_IMAGE_LAYOUT_UNDEFINED
                                                             : true);
            if (readsContents && u.version == 0 && !initialValid)
                errors.push_back(where + ", but nothing wrote it before" +
                                 (r.imported ? " (imported with UNDEFINED layout)" : ""));
            for (size_t j = 0; j < i; ++j) {
                const UseRecord& v = p.uses[j];
                if (v.resource != u.resource) continue;
                const VkImageLayout a = useState(u, r.format()).layout, b = useState(v, r.format()).layout;
                if ((u.write || v.write) && (u.write != v.write || u.kind != v.kind))
                    errors.push_back("pass " + quoted(p.name) + " both reads and writes " +
                                     quoted(r.name) + " (" + useName(v) + ", " + useName(u) +
                                     "): a feedback loop");
                else if (r.image && a != b)
                    errors.push_back("pass " + quoted(p.name) + " uses " + quoted(r.name) +
                                     " in two layouts (" + layoutName(b) + ", " + layoutName(a) + ")");
            }
            if (!r.image) {
                const VkBufferUsageFlags need = bufferUsageFor(u);
                if (r.imported && !(r.importedBuffer.usage & need))
                    errors.push_back(where + ", but its usage flags lack that (imported)");
                continue;
            }
            const VkFormat f = r.format();
            const bool depth = isDepthFormat(f);
            const auto kind = u.kind;
            if (u.write && kind == uint8_t(ImageWrite::ColorAttachment) && depth)
                errors.push_back(where + ", but " + formatName(f) + " is a depth format");
            if (((u.write && kind == uint8_t(ImageWrite::DepthAttachment)) ||
                 (!u.write && (kind == uint8_t(ImageRead::DepthAttachment) ||
                               kind == uint8_t(ImageRead::CompareSampled)))) && !depth)
                errors.push_back(where + ", but " + formatName(f) + " is not a depth format");
            if (r.imported && !(r.importedImage.usage & imageUsageFor(u)))
                errors.push_back(where + ", but its usage flags lack that (imported)");
            if (u.attachment && u.att.baseLayer + u.att.layerCount > r.layers())
                errors.push_back(where + " with layers [" + std::to_string(u.att.baseLayer) + ", " +
                                 std::to_string(u.att.baseLayer + u.att.layerCount) + "), but it has " +
                                 std::to_string(r.layers()));
            if (compileOptions.formatFeatures) {
                const VkFormatFeatureFlags2 have = compileOptions.formatFeatures(f);
                VkFormatFeatureFlags2 need = 0;
                const VkImageUsageFlags usage = imageUsageFor(u);
                if (usage & VK_IMAGE_USAGE_SAMPLED_BIT) need |= VK_FORMAT_FEATURE_2_SAMPLED_IMAGE_BIT;
                if (!u.write && kind == uint8_t(ImageRead::CompareSampled))
                    need |= VK_FORMAT_FEATURE_2_SAMPLED_IMAGE_DEPTH_COMPARISON_BIT;
                if (usage & VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT)
                    need |= VK_FORMAT_FEATURE_2_DEPTH_STENCIL_ATTACHMENT_BIT;
                if (usage & VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT) need |= VK_FORMAT_FEATURE_2_COLOR_ATTACHMENT_BIT;
                if (usage & VK_IMAGE_USAGE_STORAGE_BIT) need |= VK_FORMAT_FEATURE_2_STORAGE_IMAGE_BIT;
                if (usage & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) need |= VK_FORMAT_FEATURE_2_TRANSFER_SRC_BIT;
                if (usage & VK_IMAGE_USAGE_TRANSFER_DST_BIT) need |= VK_FORMAT_FEATURE_2_TRANSFER_DST_BIT;
                if ((have & need) != need)
                    errors.push_back(where + ", but the device does not support that for " + formatName(f));
            }
        }
    }
}

// cull: a pass survives when it produces the final version of an imported resource, has a side
// effect, or produces something a surviving pass consumes. Everything else costs nothing.
void RenderGraph::Impl::cull(CompiledGraph& out) const {
    out.alive.assign(passes.size(), 0);
    std::vector<uint32_t> work;
    auto keep = [&](uint32_t p) {
        if (p != kInvalidIndex && !out.alive[p]) {
            out.alive[p] = 1;
            work.push_back(p);
        }
    };
    for (uint32_t p = 0; p < passes.size(); ++p)
        if (passes[p].sideEffect) keep(p);
    for (const ResourceNode& r : resources)
        if (r.imported && r.version > 0) keep(r.writerOf[r.version]);
    while (!work.empty()) {
        const uint32_t p = work.back();
        work.pop_back();
        for (const UseRecord& u : passes[p].uses)
            if (!u.write || u.readsPrevious) keep(resources[u.resource].writerOf[u.version]);
        for (const auto& [before, after] : dependencies)
            if (after == p) keep(before);
    }
}

// order: a topological order of the surviving passes (producers before consumers, readers of a
// version before its next writer, explicit dependencies), declaration order breaking ties.
void RenderGraph::Impl::orderPasses(CompiledGraph& out, std::vector<std::string>& errors) const {
    const auto n = static_cast<uint32_t>(passes.size());
    std::vector<std::vector<uint32_t>> next(n);
    std::vector<uint32_t> indegree(n, 0);
    auto edge = [&](uint32_t from, uint32_t to) {
        if (from == kInvalidIndex || to == kInvalidIndex || from == to) return;
        if (!out.alive[from] || !out.alive[to]) return;
        next[from].push_back(to);
        ++indegree[to];
    };
    for (uint32_t p = 0; p < n; ++p) {
        if (!out.alive[p]) continue;
        for (const UseRecord& u : passes[p].uses) {
            const ResourceNode& r = resources[u.resource];
            edge(r.writerOf[u.version], p);                        // RAW, WAW
            if (!u.write && u.version + 1 < r.writerOf.size())
                edge(p, r.writerOf[u.version + 1]);                // WAR
        }
    }
    for (const auto& [before, after] : dependencies) edge(before, after);
    std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<>> ready;
    for (uint32_t p = 0; p < n; ++p)
        if (out.alive[p] && indegree[p] == 0) ready.push(p);
    out.order.clear();
    while (!ready.empty()) {
        const uint32_t p = ready.top();
        ready.pop();
        out.order.push_back(p);
        for (uint32_t q : next[p])
            if (--indegree[q] == 0) ready.push(q);
    }
    const auto aliveCount = static_cast<size_t>(std::count(out.alive.begin(), out.alive.end(), 1));
    if (out.order.size() != aliveCount) {
        std::string names;
        for (uint32_t p = 0; p < n; ++p)
            if (out.alive[p] && indegree[p] > 0) {
                if (!names.empty()) names += ", ";
                names += quoted(passes[p].name);
            }
        errors.push_back("a cycle runs through passes " + names);
    }
}

void RenderGraph::Impl::computeLifetimes(CompiledGraph& out) const {
    const size_t n = resources.size();
    out.firstUse.assign(n, kInvalidIndex);
    out.lastUse.assign(n, kInvalidIndex);
    out.imageUsage.assign(n, 0);
    out.bufferUsage.assign(n, 0);
    for (uint32_t pos = 0; pos < out.order.size(); ++pos) {
        for (const UseRecord& u : passes[out.order[pos]].uses) {
            if (out.firstUse[u.resource] == kInvalidIndex) out.firstUse[u.resource] = pos;
            out.lastUse[u.resource] = pos;
            if (u.image) out.imageUsage[u.resource] |= imageUsageFor(u);
            else out.bufferUsage[u.resource] |= bufferUsageFor(u);
        }
    }
    for (uint32_t r = 0; r < n; ++r) {
        if (resources[r].image) out.imageUsage[r] |= resources[r].image_.extraUsage;
        else out.bufferUsage[r] |= resources[r].buffer_.extraUsage;
    }
}

// assign memory: transients whose lifetimes (first..last use in the order) do not overlap may
// share bytes. Largest first, each at the lowest offset of its memory type's block that collides
// with no lifetime-overlapping resource placed before it.
void RenderGraph::Impl::assignMemory(CompiledGraph& out, const CompileOptions& compileOptions,
                                     const std::vector<MemoryRequirements>& requirements) const {
    out.placements.clear();
    out.blockSizes.clear();
    out.blockTypes.clear();
    std::vector<uint32_t> todo;
    for (uint32_t r = 0; r < resources.size(); ++r)
        if (!resources[r].imported && out.firstUse[r] != kInvalidIndex) todo.push_back(r);
    std::stable_sort(todo.begin(), todo.end(), [&](uint32_t a, uint32_t b) {
        return requirements[a].size > requirements[b].size;
    });
    VkDeviceSize unaliased = 0;
    for (uint32_t r : todo) {
        const MemoryRequirements& req = requirements[r];
        unaliased += req.size;
        uint32_t type = 0;
        while (type < 32 && !(req.memoryTypeBits & (1u << type))) ++type;
        if (ctx) {
            if (auto t = ctx->findMemoryType(req.memoryTypeBits, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT))
                type = *t;
        }
        uint32_t block = 0;
        while (block < out.blockTypes.size() && out.blockTypes[block] != type) ++block;
        if (block == out.blockTypes.size()) {
            out.blockTypes.push_back(type);
            out.blockSizes.push_back(0);
        }
        // Intervals already placed in this block whose lifetimes overlap r's.
        std::vector<std::pair<VkDeviceSize, VkDeviceSize>> taken;
        for (const MemoryPlacement& p : out.placements) {
            const bool overlap = !compileOptions.aliasTransients ||
                                 !(out.lastUse[p.resource] < out.firstUse[r] ||
                                   out.lastUse[r] < out.firstUse[p.resource]);
            if (p.block == block && overlap) taken.emplace_back(p.offset, p.offset + p.size);
        }
        std::sort(taken.begin(), taken.end());
        const VkDeviceSize align = std::max<VkDeviceSize>(req.alignment, 1);
        VkDeviceSize offset = 0;
        for (const auto& [begin, end] : taken) {
            if (offset + req.size <= begin) break;
            offset = std::max(offset, (end + align - 1) / align * align);
        }
        out.placements.push_back({r, block, offset, req.size});
        out.blockSizes[block] = std::max(out.blockSizes[block], offset + req.size);
    }
    std::sort(out.placements.begin(), out.placements.end(),
              [](const MemoryPlacement& a, const MemoryPlacement& b) { return a.resource < b.resource; });
    out.stats.transients = static_cast<uint32_t>(todo.size());
    out.stats.transientBytesUnaliased = unaliased;
    out.stats.transientBytesAliased = 0;
    for (VkDeviceSize s : out.blockSizes) out.stats.transientBytesAliased += s;
}

namespace {

// What the graph knows of a resource between passes while planning barriers.
struct Track {
    VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkPipelineStageFlags2 writeStages = 0;  // last write (or layout transition), not yet waited on by all
    VkAccessFlags2 writeAccess = 0;
    VkPipelineStageFlags2 readStages = 0;   // reads since the last write
    VkPipelineStageFlags2 visibleStages = 0;
    VkAccessFlags2 visibleAccess = 0;
    bool touched = false;
};

void splitInitial(Track& t, const ResourceState& s) {
    t.layout = s.layout;
    if (s.access & kWriteAccess) {
        t.writeStages = s.stages;
        t.writeAccess = s.access & kWriteAccess;
    } else {
        t.readStages = s.stages;
    }
}

}  // namespace

// plan barriers: walk the order once, keeping each resource's last writer, readers since, and what
// those writes were made visible to. A barrier is emitted only for a layout change, a hazard
// (RAW, WAR, WAW) or a read by a stage the last write was not yet made visible to; all barriers
// before one pass go into one vkCmdPipelineBarrier2.
void RenderGraph::Impl::planBarriers(CompiledGraph& out) const {
    std::vector<Track> tracks(resources.size());
    for (uint32_t r = 0; r < resources.size(); ++r) {
        const ResourceNode& node = resources[r];
        if (node.imported) splitInitial(tracks[r], node.image ? node.importedImage.initial : node.importedBuffer.initial);
    }
    // Aliasing: the passes that last used a resource's bytes before it, per resource.
    std::vector<MemoryBarrier> aliasWait(resources.size());
    for (const MemoryPlacement& a : out.placements) {
        for (const MemoryPlacement& b : out.placements) {
            if (a.block != b.block || a.resource == b.resource) continue;
            const bool bytesOverlap = a.offset < b.offset + b.size && b.offset < a.offset + a.size;
            if (!bytesOverlap || out.lastUse[b.resource] >= out.firstUse[a.resource]) continue;
            for (const UseRecord& u : passes[out.order[out.lastUse[b.resource]]].uses) {
                if (u.resource != b.resource) continue;
                const UseState s = useState(u, resources[b.resource].format());
                aliasWait[a.resource].srcStages |= s.stages;
                aliasWait[a.resource].srcAccess |= s.access & kWriteAccess;
            }
        }
    }

    out.batches.clear();
    out.batchBefore.assign(out.order.size(), -1);
    for (uint32_t pos = 0; pos < out.order.size(); ++pos) {
        const PassNode& pass = passes[out.order[pos]];
        BarrierBatch batch;
        batch.beforePass = pos;
        // Combine this pass's uses per resource (validate() ensured one layout each).
        std::vector<std::pair<uint32_t, UseState>> combined;
        for (const UseRecord& u : pass.uses) {
            const UseState s = useState(u, resources[u.resource].format());
            auto it = std::find_if(combined.begin(), combined.end(), [&](auto& c) { return c.first == u.resource; });
            if (it == combined.end()) {
                combined.emplace_back(u.resource, s);
            } else {
                it->second.stages |= s.stages;
                it->second.access |= s.access;
                it->second.write |= s.write;
            }
        }
        for (const auto& [r, s] : combined) {
            Track& t = tracks[r];
            const bool image = resources[r].image;
            const bool firstUse = !t.touched;
            t.touched = true;
            VkPipelineStageFlags2 src = 0;
            VkAccessFlags2 srcAccess = 0;
            bool need = false;
            VkImageLayout oldLayout = t.layout;
            if (firstUse && aliasWait[r].srcStages) {
                MemoryBarrier m = aliasWait[r];
                m.dstStages = s.stages;
                m.dstAccess = s.access;
                batch.memory.push_back(m);
                src |= m.srcStages;
            }
            if (image && t.layout != s.layout) {
                need = true;
                src |= t.writeStages | t.readStages;
                srcAccess = t.writeAccess;
            } else if (s.write) {
                need = (t.writeStages | t.readStages) != 0;
                src |= t.writeStages | t.readStages;
                srcAccess = t.writeAccess;
            } else {
                const bool visible = (s.stages & ~t.visibleStages) == 0 && (s.access & ~t.visibleAccess) == 0;
                need = t.writeStages != 0 && !visible;
                src |= t.writeStages;
                srcAccess = t.writeAccess;
            }
            if (need) {
                if (image) {
                    ImageBarrier b;
                    b.resource = r;
                    b.srcStages = src ? src : VK_PIPELINE_STAGE_2_NONE;
                    b.srcAccess = srcAccess;
                    b.dstStages = s.stages;
                    b.dstAccess = s.access;
                    b.oldLayout = oldLayout;
                    b.newLayout = s.layout;
                    batch.images.push_back(b);
                } else {
                    batch.buffers.push_back({r, src, s.stages, srcAccess, s.access});
                }
            }
            const bool transitioned = image && oldLayout != s.layout;
            t.layout = s.layout;
            if (s.write) {
                t.writeStages = s.stages;
                t.writeAccess = s.access & kWriteAccess;
                t.readStages = 0;
                t.visibleStages = 0;
                t.visibleAccess = 0;
            } else {
                if (transitioned) {
                    // The transition is a write that happened before s.stages.
                    t.writeStages = s.stages;
                    t.writeAccess = 0;
                    t.visibleStages = 0;
                    t.visibleAccess = 0;
                }
                t.readStages |= s.stages;
                t.visibleStages |= s.stages;
                t.visibleAccess |= s.access;
            }
        }
        if (!batch.images.empty() || !batch.buffers.empty() || !batch.memory.empty()) {
            out.batchBefore[pos] = static_cast<int32_t>(out.batches.size());
            out.batches.push_back(std::move(batch));
        }
    }

    // Leave every import where the host asked.
    BarrierBatch last;
    for (uint32_t r = 0; r < resources.size(); ++r) {
        const ResourceNode& node = resources[r];
        if (!node.imported) continue;
        const Track& t = tracks[r];
        const ResourceState& fin = node.image ? node.importedImage.final : node.importedBuffer.final;
        // A final layout of UNDEFINED asks for no transition (a barrier may not target UNDEFINED).
        const VkImageLayout finalLayout = fin.layout == VK_IMAGE_LAYOUT_UNDEFINED ? t.layout : fin.layout;
        const bool layoutChange = node.image && t.layout != finalLayout;
        const bool hazard = t.touched && (t.writeStages | t.readStages) && fin.stages;
        if (!layoutChange && !hazard) continue;
        const VkPipelineStageFlags2 src = t.writeStages | t.readStages;
        if (node.image)
            last.images.push_back({r, src ? src : VK_PIPELINE_STAGE_2_NONE, fin.stages, t.writeAccess,
                                   fin.access, t.layout, finalLayout});
        else
            last.buffers.push_back({r, src, fin.stages, t.writeAccess, fin.access});
    }
    out.finalBatch = -1;
    if (!last.images.empty() || !last.buffers.empty()) {
        out.finalBatch = static_cast<int32_t>(out.batches.size());
        out.batches.push_back(std::move(last));
    }
    out.stats.barrierBatches = static_cast<uint32_t>(out.batches.size());
    out.stats.barriers = 0;
    for (const BarrierBatch& b : out.batches)
        out.stats.barriers += static_cast<uint32_t>(b.images.size() + b.buffers.size() + b.memory.size());
}

// The cache key's share of the options. Callbacks count by their key; unkeyed ones make the plan
// unreusable (the caller is told so in graph.h).
uint64_t hashOptions(const CompileOptions& o, bool& reusable) {
    Hasher h;
    h.value(o.aliasTransients);
    h.value(bool(o.memoryModel));
    h.value(bool(o.formatFeatures));
    h.value(o.callbacksKey);
    reusable = o.callbacksKey != 0 || (!o.memoryModel && !o.formatFeatures);
    return h.h;
}

Result<void> RenderGraph::compile(const CompileOptions& options) {
    Impl& g = *impl_;
    bool reusable = true;
    const uint64_t hash = g.hashDeclarations() ^ (hashOptions(options, reusable) * 0x9E3779B97F4A7C15ull);
    if (reusable && g.compiled.valid && g.compiled.hash == hash && g.declarationErrors.empty()) {
        g.compiledEpoch = g.epoch;
        ++g.counters.cacheHits;
        return {};
    }
    std::vector<std::string> errors = g.declarationErrors;
    CompileOptions effective = options;
    if (!effective.formatFeatures && g.ctx) {
        const Context* ctx = g.ctx;
        effective.formatFeatures = [ctx](VkFormat f) {
            VkFormatProperties3 props3{VK_STRUCTURE_TYPE_FORMAT_PROPERTIES_3};
            VkFormatProperties2 props{VK_STRUCTURE_TYPE_FORMAT_PROPERTIES_2, &props3};
            ctx->vk().vkGetPhysicalDeviceFormatProperties2(ctx->physicalDevice(), f, &props);
            return props3.optimalTilingFeatures;
        };
    }
    if (errors.empty()) g.validate(errors, effective);
    CompiledGraph planned;
    if (errors.empty()) {
        g.cull(planned);
        g.orderPasses(planned, errors);
    }
    if (!errors.empty()) {
        g.compiled.valid = false;
        std::string text = std::to_string(errors.size()) + " error(s) in the render graph:";
        for (const std::string& e : errors) text += "\n  - " + e;
        return makeError(Errc::InvalidGraph, text);
    }
    g.computeLifetimes(planned);

    std::vector<MemoryRequirements> requirements(g.resources.size());
    if (g.ctx) {
        auto made = g.createPhysical(planned);
        if (!made) return penumbra::Unexpected(made.error());
        requirements = std::move(*made);
    } else {
        for (uint32_t r = 0; r < g.resources.size(); ++r) {
            if (effective.memoryModel) {
                requirements[r] = effective.memoryModel(r);
                continue;
            }
            const ResourceNode& node = g.resources[r];
            requirements[r].alignment = 256;
            requirements[r].size = node.image ? VkDeviceSize(node.image_.width) * node.image_.height *
                                                    node.image_.layers * bytesPerTexel(node.image_.format)
                                              : node.buffer_.size;
        }
    }
    g.assignMemory(planned, effective, requirements);
    g.planBarriers(planned);
    if (g.ctx) {
        if (auto bound = g.bindPhysical(planned); !bound) return penumbra::Unexpected(bound.error());
    }
    planned.hash = hash;
    planned.valid = true;
    planned.stats.passes = static_cast<uint32_t>(g.passes.size());
    planned.stats.culledPasses = planned.stats.passes - static_cast<uint32_t>(planned.order.size());
    g.compiled = std::move(planned);
    g.compiledEpoch = g.epoch;
    ++g.counters.compiles;
    return {};
}

const GraphStats& RenderGraph::stats() const {
    impl_->compiled.stats.compiles = impl_->counters.compiles;
    impl_->compiled.stats.cacheHits = impl_->counters.cacheHits;
    return impl_->compiled.stats;
}
const std::vector<uint32_t>& RenderGraph::order() const { return impl_->compiled.order; }
const std::vector<BarrierBatch>& RenderGraph::barriers() const { return impl_->compiled.batches; }
const std::vector<MemoryPlacement>& RenderGraph::placements() const { return impl_->compiled.placements; }
bool RenderGraph::culled(PassId pass) const {
    PENUMBRA_CHECK(pass.index < impl_->compiled.alive.size(), "culled(): unknown pass or not compiled");
    return !impl_->compiled.alive[pass.index];
}
RenderGraph::ImageInfo RenderGraph::imageInfo(ImageHandle image) const {
    PENUMBRA_CHECK(image.index < impl_->resources.size() && impl_->resources[image.index].image,
                   "RenderGraph::imageInfo: not an image handle of this frame");
    const ResourceNode& r = impl_->resources[image.index];
    return {r.name, r.format(), r.width(), r.height(), r.layers(), !r.imported && r.image_.cube, r.imported};
}

std::string RenderGraph::passName(uint32_t pass) const {
    return pass < impl_->passes.size() ? impl_->passes[pass].name : "(final)";
}
std::string RenderGraph::resourceName(uint32_t resource) const {
    return resource < impl_->resources.size() ? impl_->resources[resource].name : "(none)";
}

}  // namespace penumbra
