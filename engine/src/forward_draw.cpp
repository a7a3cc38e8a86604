// The main pass's draws (ForwardRenderer::Impl::drawMain): one light's pass over the scene's
// draws, runs of copies of one mesh and material as instanced draws.
#include "forward_internal.h"

namespace penumbra {

using namespace forward;

namespace {
// z: the texture coordinate set lit.vert reads (-1: untextured). The fragment shader takes the
// alpha mode, planar mask and light map from its pipeline's features (forward_pipelines.cpp); y
// and w still carry them for debuggers' sake.
glm::vec4 materialParams(float cutoff, AlphaMode mode, int32_t texture, uint32_t texCoord, bool lightmapped, bool planarReceiver) {
    return {cutoff, float(static_cast<int>(mode)), texture < 0 ? -1.0f : float(texCoord),
            float((lightmapped ? 1 : 0) + (planarReceiver ? 2 : 0))};
}
}  // namespace

void ForwardRenderer::Impl::drawMain(VkCommandBuffer cmd, Variant shadowed, const MainDraw& how) const {
    const VulkanFunctions& vk = ctx_.vk();
    const VkPipelineLayout layout = layoutFor(shadowed);
    // Binding 2: this frame's camera-relative transform of draw k at instance k.
    const VkBuffer buffers[3] = {positions_.buffer, attributes_.buffer, how.instances};
    const VkDeviceSize offsets[3] = {0, 0, how.instanceOffset};
    vk.vkCmdBindVertexBuffers(cmd, 0, 3, buffers, offsets);
    vk.vkCmdBindIndexBuffer(cmd, indices_.buffer, 0, VK_INDEX_TYPE_UINT32);
    VkPipeline bound = VK_NULL_HANDLE;
    int32_t boundTexture = -2, boundEmissive = -2;
    // A texture pushed at `binding` when it is not the one there (-1: white).
    auto pushTexture = [&](uint32_t binding, int32_t texture, int32_t& current) {
        if (texture == current) return;
        const Image& tex = texture >= 0 ? textures_[size_t(texture)] : white_;
        pushImage(ctx_, cmd, layout, binding, {textureSampler_, tex.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
        current = texture;
    };
    auto pushOf = [&](size_t k) {
        const DrawItem& d = draws_[k];
        DrawPush push{d.baseColor, materialParams(d.alphaCutoff, d.alphaMode, d.texture, d.texCoord, d.lightmapped, how.planarMask && d.receiver),
                      glm::vec4(d.emissive, float(d.emissiveTexCoord))};
        if (shadowed == Clustered) push.material.w = float(k);  // the light list's per-draw words
        return push;
    };
    auto drawable = [&](size_t k) {
        const DrawItem& d = draws_[k];
        if (!(*how.pipelines)[k] || (d.alphaMode == AlphaMode::Blend) != how.blendPhase) return false;
        if (how.reach && !reaches(*how.reach, instances_[d.instance].world)) return false;  // it would add exactly 0
        return !how.only || (*how.only)[k];
    };
    // Draw k continues the run that ends at draw k - 1 when everything but the transform is the
    // same: one instanced draw then covers both (the light list also needs the same lights' words).
    auto continues = [&](size_t k) {
        const DrawItem &a = draws_[k - 1], &b = draws_[k];
        return (*how.pipelines)[k] == (*how.pipelines)[k - 1] && a.firstIndex == b.firstIndex && a.indexCount == b.indexCount &&
               a.vertexOffset == b.vertexOffset && a.texture == b.texture && a.texCoord == b.texCoord && a.baseColor == b.baseColor &&
               a.alphaMode == b.alphaMode && a.alphaCutoff == b.alphaCutoff && a.doubleSided == b.doubleSided && a.mirrored == b.mirrored &&
               a.lightmapped == b.lightmapped && (!how.planarMask || a.receiver == b.receiver) && a.emissive == b.emissive &&
               a.emissiveTexture == b.emissiveTexture && a.emissiveTexCoord == b.emissiveTexCoord &&
               (shadowed != Clustered || (how.sameWords && (*how.sameWords)[k]));
    };
    for (size_t k = 0; k < draws_.size();) {
        if (!drawable(k)) {
            ++k;
            continue;
        }
        size_t end = k + 1;
        while (end < draws_.size() && drawable(end) && continues(end)) ++end;
        const DrawItem& d = draws_[k];
        const VkPipeline pipe = (*how.pipelines)[k];
        if (pipe != bound) {
            vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
            bound = pipe;
        }
        pushTexture(PENUMBRA_BINDING_BASE_COLOR, d.texture, boundTexture);
        if (shadowed != Clustered) pushTexture(PENUMBRA_BINDING_EMISSIVE, d.emissiveTexture, boundEmissive);  // the light list adds no emission
        vk.vkCmdSetCullMode(cmd, d.doubleSided ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT);
        // A mirroring transform (det < 0) turns counter-clockwise triangles clockwise on screen.
        vk.vkCmdSetFrontFace(cmd, d.mirrored ? VK_FRONT_FACE_CLOCKWISE : VK_FRONT_FACE_COUNTER_CLOCKWISE);
        const DrawPush push = pushOf(k);
        vk.vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, &push);
        vk.vkCmdDrawIndexed(cmd, d.indexCount, uint32_t(end - k), d.firstIndex, d.vertexOffset, uint32_t(k));
        mainDrawCalls_.fetch_add(1, std::memory_order_relaxed);
        k = end;
    }
}

}  // namespace penumbra
