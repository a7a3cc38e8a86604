// Render graph introspection: names of Vulkan enums, a text dump and a Graphviz view.
#include "graph_internal.h"

#include <sstream>

namespace penumbra {

const char* layoutName(VkImageLayout layout) {
    switch (layout) {
        case VK_IMAGE_LAYOUT_UNDEFINED: return "UNDEFINED";
        case VK_IMAGE_LAYOUT_GENERAL: return "GENERAL";
        case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL: return "COLOR_ATTACHMENT_OPTIMAL";
        case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL: return "DEPTH_STENCIL_ATTACHMENT_OPTIMAL";
        case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL: return "SHADER_READ_ONLY_OPTIMAL";
        case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL: return "TRANSFER_SRC_OPTIMAL";
        case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL: return "TRANSFER_DST_OPTIMAL";
        case VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL: return "READ_ONLY_OPTIMAL";
        case VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL: return "ATTACHMENT_OPTIMAL";
        case VK_IMAGE_LAYOUT_PRESENT_SRC_KHR: return "PRESENT_SRC";
        default: return "LAYOUT(other)";
    }
}

std::string stageNames(VkPipelineStageFlags2 stages) {
    if (stages == 0) return "NONE";
    static const std::pair<VkPipelineStageFlags2, const char*> names[] = {
        {VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT, "DRAW_INDIRECT"},
        {VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, "INDEX_INPUT"},
        {VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, "VERTEX_ATTRIBUTE_INPUT"},
        {VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, "VERTEX_SHADER"},
        {VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT, "EARLY_FRAGMENT_TESTS"},
        {VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, "FRAGMENT_SHADER"},
        {VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT, "LATE_FRAGMENT_TESTS"},
        {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, "COLOR_ATTACHMENT_OUTPUT"},
        {VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, "COMPUTE_SHADER"},
        {VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, "ALL_TRANSFER"},
        {VK_PIPELINE_STAGE_2_HOST_BIT, "HOST"},
        {VK_PIPELINE_STAGE_2_ALL_GRAPHICS_BIT, "ALL_GRAPHICS"},
        {VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, "ALL_COMMANDS"},
        {VK_PIPELINE_STAGE_2_COPY_BIT, "COPY"},
        {VK_PIPELINE_STAGE_2_BOTTOM_OF_PIPE_BIT, "BOTTOM_OF_PIPE"},
        {VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, "TOP_OF_PIPE"},
    };
    std::string out;
    for (const auto& [bit, name] : names)
        if (stages & bit) {
            if (!out.empty()) out += '|';
            out += name;
        }
    return out.empty() ? "OTHER" : out;
}

std::string accessNames(VkAccessFlags2 access) {
    if (access == 0) return "NONE";
    static const std::pair<VkAccessFlags2, const char*> names[] = {
        {VK_ACCESS_2_INDIRECT_COMMAND_READ_BIT, "INDIRECT_READ"},
        {VK_ACCESS_2_INDEX_READ_BIT, "INDEX_READ"},
        {VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT, "VERTEX_READ"},
        {VK_ACCESS_2_UNIFORM_READ_BIT, "UNIFORM_READ"},
        {VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, "SAMPLED_READ"},
        {VK_ACCESS_2_SHADER_STORAGE_READ_BIT, "STORAGE_READ"},
        {VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, "STORAGE_WRITE"},
        {VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT, "COLOR_READ"},
        {VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, "COLOR_WRITE"},
        {VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT, "DEPTH_READ"},
        {VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, "DEPTH_WRITE"},
        {VK_ACCESS_2_TRANSFER_READ_BIT, "TRANSFER_READ"},
        {VK_ACCESS_2_TRANSFER_WRITE_BIT, "TRANSFER_WRITE"},
        {VK_ACCESS_2_HOST_READ_BIT, "HOST_READ"},
        {VK_ACCESS_2_HOST_WRITE_BIT, "HOST_WRITE"},
        {VK_ACCESS_2_MEMORY_READ_BIT, "MEMORY_READ"},
        {VK_ACCESS_2_MEMORY_WRITE_BIT, "MEMORY_WRITE"},
    };
    std::string out;
    for (const auto& [bit, name] : names)
        if (access & bit) {
            if (!out.empty()) out += '|';
            out += name;
        }
    return out.empty() ? "OTHER" : out;
}

namespace {

std::string describeBatch(const RenderGraph::Impl& g, const BarrierBatch& b, const char* indent) {
    std::ostringstream s;
    for (const MemoryBarrier& m : b.memory)
        s << indent << "memory (aliasing): " << stageNames(m.srcStages) << "/" << accessNames(m.srcAccess)
          << " -> " << stageNames(m.dstStages) << "/" << accessNames(m.dstAccess) << "\n";
    for (const ImageBarrier& i : b.images)
        s << indent << "image '" << g.resources[i.resource].name << "': " << layoutName(i.oldLayout) << " -> "
          << layoutName(i.newLayout) << ", " << stageNames(i.srcStages) << "/" << accessNames(i.srcAccess)
          << " -> " << stageNames(i.dstStages) << "/" << accessNames(i.dstAccess) << "\n";
    for (const BufferBarrier& i : b.buffers)
        s << indent << "buffer '" << g.resources[i.resource].name << "': " << stageNames(i.srcStages) << "/"
          << accessNames(i.srcAccess) << " -> " << stageNames(i.dstStages) << "/" << accessNames(i.dstAccess)
          << "\n";
    return s.str();
}

std::string dotEscape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out;
}

}  // namespace

std::string RenderGraph::dumpText() const {
    const Impl& g = *impl_;
    const CompiledGraph& c = g.compiled;
    std::ostringstream s;
    if (!c.valid) return "render graph: not compiled\n";
    s << "render graph: " << g.passes.size() << " passes (" << c.stats.culledPasses << " culled), "
      << c.stats.barrierBatches << " barrier batches, " << c.stats.barriers << " barriers, transients "
      << c.stats.transientBytesAliased << " bytes aliased / " << c.stats.transientBytesUnaliased
      << " unaliased\n";
    for (uint32_t pos = 0; pos < c.order.size(); ++pos) {
        if (c.batchBefore[pos] >= 0) s << "  barrier\n" << describeBatch(g, c.batches[c.batchBefore[pos]], "    ");
        const PassNode& p = g.passes[c.order[pos]];
        s << "  pass " << pos << " '" << p.name << "'" << (p.sideEffect ? " [side effect]" : "") << "\n";
        for (const UseRecord& u : p.uses)
            s << "    " << (u.write ? "writes " : "reads  ") << "'" << g.resources[u.resource].name << "' v"
              << u.version << (u.write ? "->v" + std::to_string(u.version + 1) : std::string()) << " as "
              << useName(u) << "\n";
    }
    if (c.finalBatch >= 0) s << "  final barrier\n" << describeBatch(g, c.batches[c.finalBatch], "    ");
    for (uint32_t p = 0; p < g.passes.size(); ++p)
        if (!c.alive[p]) s << "  culled '" << g.passes[p].name << "'\n";
    for (const MemoryPlacement& m : c.placements)
        s << "  memory '" << g.resources[m.resource].name << "': block " << m.block << " offset " << m.offset
          << " size " << m.size << " (passes " << c.firstUse[m.resource] << ".." << c.lastUse[m.resource] << ")\n";
    return s.str();
}

std::string RenderGraph::dumpDot() const {
    const Impl& g = *impl_;
    const CompiledGraph& c = g.compiled;
    std::ostringstream s;
    s << "digraph penumbra {\n  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n";
    for (uint32_t p = 0; p < g.passes.size(); ++p) {
        const bool alive = c.valid && p < c.alive.size() && c.alive[p];
        s << "  p" << p << " [shape=box, style=\"rounded,filled\", fillcolor=\""
          << (alive ? "#ffd27f" : "#dddddd") << "\", fontcolor=\"" << (alive ? "black" : "#888888")
          << "\", label=\"" << dotEscape(g.passes[p].name) << (alive ? "" : "\\n(culled)") << "\"];\n";
    }
    for (uint32_t r = 0; r < g.resources.size(); ++r) {
        const ResourceNode& n = g.resources[r];
        for (uint32_t v = 0; v <= n.version; ++v) {
            s << "  r" << r << "_" << v << " [shape=ellipse, style=filled, fillcolor=\""
              << (n.imported ? "#9fd5ff" : "#c8f0c8") << "\", label=\"" << dotEscape(n.name) << " v" << v;
            if (n.image) s << "\\n" << n.width() << "x" << n.height() << " " << formatName(n.format());
            s << "\"];\n";
        }
    }
    // Barrier text per (pass, resource) for edge labels.
    auto barrierLabel = [&](uint32_t p, uint32_t r) -> std::string {
        if (!c.valid) return {};
        for (uint32_t pos = 0; pos < c.order.size(); ++pos) {
            if (c.order[pos] != p || c.batchBefore[pos] < 0) continue;
            for (const ImageBarrier& b : c.batches[c.batchBefore[pos]].images)
                if (b.resource == r) return std::string(layoutName(b.oldLayout)) + "->" + layoutName(b.newLayout);
            for (const BufferBarrier& b : c.batches[c.batchBefore[pos]].buffers)
                if (b.resource == r) return stageNames(b.srcStages) + "->" + stageNames(b.dstStages);
        }
        return {};
    };
    for (uint32_t p = 0; p < g.passes.size(); ++p) {
        for (const UseRecord& u : g.passes[p].uses) {
            const std::string label = dotEscape(barrierLabel(p, u.resource));
            const std::string attrs = label.empty() ? "" : " [label=\"" + label + "\", color=\"#c0392b\"]";
            if (u.write) {
                if (u.readsPrevious) s << "  r" << u.resource << "_" << u.version << " -> p" << p << attrs << ";\n";
                s << "  p" << p << " -> r" << u.resource << "_" << (u.version + 1)
                  << (u.readsPrevious ? std::string() : attrs) << ";\n";
            } else {
                s << "  r" << u.resource << "_" << u.version << " -> p" << p << attrs << ";\n";
            }
        }
    }
    for (const auto& [before, after] : g.dependencies)
        s << "  p" << before << " -> p" << after << " [style=dashed];\n";
    s << "}\n";
    return s.str();
}

}  // namespace penumbra
