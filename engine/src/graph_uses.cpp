// Render graph use tables: what each declared use needs from synchronization (layout, stages,
// access) and from the resource (usage flags), and its name for messages.
#include "graph_internal.h"

namespace penumbra {

namespace {

constexpr VkPipelineStageFlags2 kDepthStages =
    VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;

VkPipelineStageFlags2 shaderStages(ShaderStages s) {
    VkPipelineStageFlags2 out = 0;
    if (s & kStageVertex) out |= VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT;
    if (s & kStageFragment) out |= VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    if (s & kStageCompute) out |= VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    return out;
}

}  // namespace

// ---- Use tables ------------------------------------------------------------------------------------

UseState useState(const UseRecord& u, VkFormat format) {
    UseState s;
    s.write = u.write;
    const VkPipelineStageFlags2 shader = shaderStages(u.stages);
    if (u.image && !u.write) {
        switch (static_cast<ImageRead>(u.kind)) {
            case ImageRead::Sampled:
            case ImageRead::CompareSampled:
                s = {VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL, shader, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, false};
                break;
            case ImageRead::DepthAttachment:
                s = {VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL, kDepthStages,
                     VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT, false};
                break;
            case ImageRead::Storage:
                s = {VK_IMAGE_LAYOUT_GENERAL, shader, VK_ACCESS_2_SHADER_STORAGE_READ_BIT, false};
                break;
            case ImageRead::TransferSrc:
                s = {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                     VK_ACCESS_2_TRANSFER_READ_BIT, false};
                break;
        }
    } else if (u.image) {
        switch (static_cast<ImageWrite>(u.kind)) {
            case ImageWrite::ColorAttachment:
                s = {VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                     VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
                         (u.readsPrevious ? VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT : 0),
                     true};
                break;
            case ImageWrite::DepthAttachment:
                s = {VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL, kDepthStages,
                     VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                         VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                     true};
                break;
            case ImageWrite::Storage:
                s = {VK_IMAGE_LAYOUT_GENERAL, shader,
                     VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, true};
                break;
            case ImageWrite::TransferDst:
                s = {VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                     VK_ACCESS_2_TRANSFER_WRITE_BIT, true};
                break;
        }
    } else if (!u.write) {
        switch (static_cast<BufferRead>(u.kind)) {
            case BufferRead::Uniform: s = {{}, shader, VK_ACCESS_2_UNIFORM_READ_BIT, false}; break;
            case BufferRead::Storage: s = {{}, shader, VK_ACCESS_2_SHADER_STORAGE_READ_BIT, false}; break;
            case BufferRead::Vertex:
                s = {{}, VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT, false};
                break;
            case BufferRead::Index:
                s = {{}, VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT, false};
                break;
            case BufferRead::Indirect:
                s = {{}, VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT, VK_ACCESS_2_INDIRECT_COMMAND_READ_BIT, false};
                break;
            case BufferRead::TransferSrc:
                s = {{}, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT, false};
                break;
        }
    } else {
        switch (static_cast<BufferWrite>(u.kind)) {
            case BufferWrite::Storage:
                s = {{}, shader, VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, true};
                break;
            case BufferWrite::TransferDst:
                s = {{}, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, true};
                break;
        }
    }
    (void)format;
    return s;
}

VkImageUsageFlags imageUsageFor(const UseRecord& u) {
    if (!u.write) {
        switch (static_cast<ImageRead>(u.kind)) {
            case ImageRead::Sampled:
            case ImageRead::CompareSampled: return VK_IMAGE_USAGE_SAMPLED_BIT;
            case ImageRead::DepthAttachment: return VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
            case ImageRead::Storage: return VK_IMAGE_USAGE_STORAGE_BIT;
            case ImageRead::TransferSrc: return VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        }
    }
    switch (static_cast<ImageWrite>(u.kind)) {
        case ImageWrite::ColorAttachment: return VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
        case ImageWrite::DepthAttachment: return VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
        case ImageWrite::Storage: return VK_IMAGE_USAGE_STORAGE_BIT;
        case ImageWrite::TransferDst: return VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    }
    return 0;
}

VkBufferUsageFlags bufferUsageFor(const UseRecord& u) {
    if (!u.write) {
        switch (static_cast<BufferRead>(u.kind)) {
            case BufferRead::Uniform: return VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT;
            case BufferRead::Storage: return VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
            case BufferRead::Vertex: return VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
            case BufferRead::Index: return VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
            case BufferRead::Indirect: return VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
            case BufferRead::TransferSrc: return VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
        }
    }
    switch (static_cast<BufferWrite>(u.kind)) {
        case BufferWrite::Storage: return VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
        case BufferWrite::TransferDst: return VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    }
    return 0;
}

const char* useName(const UseRecord& u) {
    if (u.image && !u.write) {
        constexpr const char* names[] = {"sampled", "compare-sampled", "depth read", "storage read",
                                         "transfer src"};
        return names[u.kind];
    }
    if (u.image) {
        constexpr const char* names[] = {"colour attachment", "depth attachment", "storage write",
                                         "transfer dst"};
        return names[u.kind];
    }
    if (!u.write) {
        constexpr const char* names[] = {"uniform", "storage read", "vertex", "index", "indirect",
                                         "transfer src"};
        return names[u.kind];
    }
    constexpr const char* names[] = {"storage write", "transfer dst"};
    return names[u.kind];
}

}  // namespace penumbra
