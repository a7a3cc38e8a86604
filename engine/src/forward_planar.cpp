// The forward renderer's planar projected shadows: receivers found at upload; a mask pass before
// the main pass marks, per light, where flattened casters cover each receiver; the main pass's
// receivers read the mask and take that light's direct term away.
#include <penumbra/forward.h>
#include <penumbra/shader_interface.h>

#include "forward_internal.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cstring>

namespace penumbra {

using namespace forward;

namespace {

constexpr uint32_t kMaxEdges = 8;

// std140 mirror of PlanarUniforms in shaders/include/penumbra_planar.glsl.
struct PlanarUniforms {
    glm::mat4 shadowFromWorld;
    glm::vec4 clipBeyondLight, clipLightSide, plane, axisU, axisV;
    glm::vec4 edges[kMaxEdges];
    glm::vec4 counts;
};

// Convex hull (Andrew's monotone chain), counter-clockwise.
std::vector<glm::dvec2> convexHull(std::vector<glm::dvec2> p) {
    std::sort(p.begin(), p.end(), [](const glm::dvec2& a, const glm::dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    p.erase(std::unique(p.begin(), p.end(), [](const glm::dvec2& a, const glm::dvec2& b) { return glm::length(a - b) < 1e-12; }), p.end());
    if (p.size() < 3) return p;
    auto cross = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
        return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    std::vector<glm::dvec2> h(2 * p.size());
    size_t k = 0;
    for (size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
        while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
        h[k++] = p[i - 1];
    }
    h.resize(k - 1);
    return h;
}

}  // namespace

void ForwardRenderer::Impl::buildReceivers(const Scene& scene) {
    receivers_.clear();
    for (const MeshInstance& inst : scene.instances) {
        if (!inst.receiver || receivers_.size() == kMaxReceivers) continue;
        const Mesh& m = scene.meshes[inst.mesh];
        // The face that looks most upward (+Y): a plane's only face, a slab's top.
        double best = -2;
        glm::dvec3 bestN(0, 1, 0);
        std::vector<glm::dvec3> world(m.positions.size());
        for (size_t i = 0; i < m.positions.size(); ++i)
            world[i] = glm::dvec3(inst.worldFromObject * glm::dvec4(glm::dvec3(m.positions[i]), 1.0));
        const bool mirrored = glm::determinant(glm::dmat3(inst.worldFromObject)) < 0;
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            glm::dvec3 n = glm::cross(world[m.indices[t + 1]] - world[m.indices[t]], world[m.indices[t + 2]] - world[m.indices[t]]);
            if (glm::length(n) == 0) continue;
            n = glm::normalize(mirrored ? -n : n);
            if (n.y > best + 1e-9) {
                best = n.y;
                bestN = n;
            }
        }
        Receiver r;
        auto plane = makePlane(bestN, glm::dvec3(0.0));
        if (!plane) continue;
        r.plane = *plane;
        std::vector<glm::dvec3> faceVerts;
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            glm::dvec3 n = glm::cross(world[m.indices[t + 1]] - world[m.indices[t]], world[m.indices[t + 2]] - world[m.indices[t]]);
            if (glm::length(n) == 0) continue;
            n = glm::normalize(mirrored ? -n : n);
            if (glm::dot(n, bestN) < 1 - 1e-9) continue;
            for (int k = 0; k < 3; ++k) faceVerts.push_back(world[m.indices[t + size_t(k)]]);
        }
        if (faceVerts.empty()) continue;
        r.plane.d = -glm::dot(bestN, faceVerts[0]);
        r.origin = faceVerts[0];
        const glm::dvec3 helper = std::abs(bestN.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
        r.axisU = glm::normalize(glm::cross(helper, bestN));
        r.axisV = glm::cross(bestN, r.axisU);
        std::vector<glm::dvec2> uv;
        for (const glm::dvec3& p : faceVerts) uv.push_back({glm::dot(p - r.origin, r.axisU), glm::dot(p - r.origin, r.axisV)});
        r.outline = convexHull(uv);
        if (r.outline.size() < 3 || r.outline.size() > kMaxEdges) continue;
        glm::dvec2 mean{0.0};
        for (const glm::dvec2& q : r.outline) mean += q / double(r.outline.size());
        r.centre = r.origin + mean.x * r.axisU + mean.y * r.axisV;
        receivers_.push_back(r);
    }
}

VkFormat forward::planarMaskFormat(size_t lights) {
    return lights <= 1 ? VK_FORMAT_R8_UNORM : lights == 2 ? VK_FORMAT_R8G8_UNORM : VK_FORMAT_R8G8B8A8_UNORM;
}

namespace {

size_t maskChannels(size_t lights) { return lights <= 2 ? std::max<size_t>(lights, 1) : 4; }
}  // namespace

Result<void> ForwardRenderer::Impl::ensurePlanarPipelines(size_t lights) {
    for (size_t g = 0; g < maskGroups(lights); ++g)
        if (auto ok = ensureMaskPipelines(maskFormatIndex(maskGroupLights(lights, g))); !ok) return ok;
    return {};
}

Result<void> ForwardRenderer::Impl::ensureMaskPipelines(size_t formatIndex) {
    MaskPipelines& pipes = maskPipes_[formatIndex];
    if (pipes.depth) return {};
    const size_t lights = formatIndex + 1 == 3 ? kMaskChannels : formatIndex + 1;  // R8: 1, RG8: 2, RGBA8: 4
    if (!ctx_.caps().shaderClipDistance)
        return makeError(Errc::MissingFeature, "planar shadows need the shaderClipDistance feature (enabled by the host)");
    Error err;
    if (!setLayoutPlanar_) {  // shared by every mask format: layouts and the receivers' uniforms
        const VkDescriptorSetLayoutBinding binding{PENUMBRA_BINDING_PLANAR_UBO, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                                                   VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
        auto set = createPushSetLayout(ctx_, std::span(&binding, 1), "penumbra.planar.set");
        if (!set) return penumbra::Unexpected(set.error());
        setLayoutPlanar_ = *set;
        layoutPlanar_ = take(createLayout(ctx_, setLayoutPlanar_, 128, VK_SHADER_STAGE_VERTEX_BIT, "penumbra.planar.layout"), err);
        layoutMaskDepth_ = take(createLayout(ctx_, VK_NULL_HANDLE, 80, VK_SHADER_STAGE_VERTEX_BIT, "penumbra.planar.depth.layout"), err);
        const auto align = uint32_t(ctx_.caps().limits.minUniformBufferOffsetAlignment);
        planarUniforms_.stride = (uint32_t(sizeof(PlanarUniforms)) + align - 1) / align * align;
        if (err.message.empty())
            if (auto ok = reserve(planarUniforms_, kMaskChannels * kMaxReceivers, "penumbra.planar.uniforms"); !ok) err = ok.error();
        if (!err.message.empty()) return penumbra::Unexpected(err);
    }
    VkShaderModule vert = take(forward::createModule(ctx_, forward::Shader::PlanarVert, "planar.vert"), err);
    VkShaderModule frag = take(forward::createModule(ctx_, forward::Shader::PlanarMaskFrag, "planar_mask.frag"), err);
    VkShaderModule depthVert = take(detail::createModule(ctx_, detail::CoreShader::DepthVert, "depth.vert"), err);
    MaskPipelines made;
    if (err.message.empty()) {
        PipelineDesc d;
        d.layout = layoutMaskDepth_;
        d.vert = depthVert;
        d.colorCount = 1;
        d.color = planarMaskFormat(lights);  // R8, RG8 or RGBA8
        d.depth = info_.depthFormat;  // the main pass's format: the bias is measured for it
        d.reversedDepth = info_.reversedDepth;
        d.attributes = false;
        d.writeMask = 0;  // depth only
        made.depth = take(createPipeline(ctx_, d, "penumbra.planar.receivers"), err);
        d.layout = layoutPlanar_;
        d.vert = vert;
        d.frag = frag;
        d.depthWrite = false;
        for (size_t k = 0; k < maskChannels(lights) && err.message.empty(); ++k) {
            d.writeMask = VkColorComponentFlags(1u << k);  // this light's channel
            d.depthBias = true;
            d.depthTest = true;
            made.shadow[int(PlanarOffset::DepthBias)][k] = take(createPipeline(ctx_, d, "penumbra.planar.bias"), err);
            d.depthBias = false;
            d.depthTest = false;
            made.shadow[int(PlanarOffset::Ordering)][k] = take(createPipeline(ctx_, d, "penumbra.planar.ordered"), err);
        }
    }
    for (VkShaderModule m : {vert, frag, depthVert})
        if (m) ctx_.vk().vkDestroyShaderModule(ctx_.device(), m, nullptr);
    if (!err.message.empty()) {  // nothing half-made is kept: the next frame tries again
        destroyMaskPipelines(made);
        return penumbra::Unexpected(err);
    }
    pipes = made;
    return {};
}

void ForwardRenderer::Impl::destroyMaskPipelines(MaskPipelines& p) const {
    if (p.depth) ctx_.vk().vkDestroyPipeline(ctx_.device(), p.depth, nullptr);
    for (auto& channels : p.shadow)
        for (VkPipeline q : channels) if (q) ctx_.vk().vkDestroyPipeline(ctx_.device(), q, nullptr);
    p = {};
}

namespace {
// The DepthBias path's lift (PlanarSettings::lift): depth scaled toward the camera by eight steps
// of a float depth, wherever the pixel is (a float's step at depth d is between d 2^-24 and
// d 2^-23), for a standard (toward 0) or reversed (toward 1) mapping. Done on clip-space z, it
// moves nothing on screen. Lifting the projection plane along its normal instead (as before)
// shortened every shadow by lift / tan(elevation): under a sun 3 degrees high, 19 times the
// lift, a pixel or more at 1280x720 across a wide floor (docs/planar-shadows.md).
float planarLiftFactor(bool lift, bool reversed) {
    constexpr double kSteps = 8.0, kStep = 1.0 / 8388608.0;  // 2^-23
    if (!lift) return 1.0f;
    return float(reversed ? 1.0 + kSteps * kStep : 1.0 - kSteps * kStep);
}
}  // namespace

void ForwardRenderer::Impl::drawPlanarMasks(VkCommandBuffer cmd, const glm::dvec3& origin,
                                      const glm::dmat4& clipFromWorldRel, const std::vector<Light>& lights, size_t first,
                                      size_t count, const PlanarSettings& s, uint32_t slot) const {
    const MaskPipelines& pipes = maskPipes_[maskFormatIndex(count)];
    const VulkanFunctions& vk = ctx_.vk();
    const VkDeviceSize zero = 0;
    vk.vkCmdBindVertexBuffers(cmd, 0, 1, &positions_.buffer, &zero);
    vk.vkCmdBindIndexBuffer(cmd, indices_.buffer, 0, VK_INDEX_TYPE_UINT32);
    vk.vkCmdSetCullMode(cmd, VK_CULL_MODE_NONE);
    vk.vkCmdSetFrontFace(cmd, VK_FRONT_FACE_COUNTER_CLOCKWISE);
    const glm::dmat4 relative = glm::translate(glm::dmat4(1.0), -origin);
    // The receivers' depth, so that masks land only where the receiver is what the camera sees.
    vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.depth);
    for (const DrawItem& d : draws_) {
        if (!d.receiver) continue;
        const struct { glm::mat4 m; glm::vec4 unused; } push{glm::mat4(clipFromWorldRel * relative * d.worldFromObject), {}};
        vk.vkCmdPushConstants(cmd, layoutMaskDepth_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof push, &push);
        vk.vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, d.vertexOffset, 0);
    }
    for (size_t channel = 0; channel < count; ++channel) {
        const size_t li = first + channel;
        const Light& light = lights[li];
        const glm::dvec4 lightH = light.type == LightType::Directional ? glm::dvec4(-glm::normalize(light.direction), 0.0)
                                                                        : glm::dvec4(light.position - origin, 1.0);
        vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.shadow[int(s.offset)][channel]);
        // The bias pulls toward the camera: toward smaller depths, or greater ones when reversed.
        const float biasSign = info_.reversedDepth ? -1.0f : 1.0f;
        if (s.offset == PlanarOffset::DepthBias) vk.vkCmdSetDepthBias(cmd, biasSign * s.biasConstant, 0.0f, biasSign * s.biasSlope);
        for (size_t ri = 0; ri < receivers_.size(); ++ri) {
            const Receiver& r = receivers_[ri];
            // Camera-relative plane; the lit side is the side its normal points to.
            Plane rel = r.plane;
            rel.d = r.plane.d + glm::dot(r.plane.normal, origin);
            if (glm::dot(glm::dvec4(rel.normal, rel.d), lightH) <= 0) continue;  // the light is not on the lit side
            auto shadowM = planarShadowMatrix(rel, lightH);
            if (!shadowM) continue;
            const PlanarClip clip = clipDistances(rel, lightH);
            PlanarUniforms u{};
            u.shadowFromWorld = glm::mat4(*shadowM);
            u.clipBeyondLight = glm::vec4(clip.beyondLight);
            u.clipLightSide = glm::vec4(clip.lightSide);
            u.plane = glm::vec4(glm::vec3(rel.normal), float(rel.d));
            const glm::dvec3 o = r.origin - origin;
            u.axisU = glm::vec4(glm::vec3(r.axisU), float(glm::dot(o, r.axisU)));
            u.axisV = glm::vec4(glm::vec3(r.axisV), float(glm::dot(o, r.axisV)));
            const size_t n = r.outline.size();
            for (size_t e = 0; e < n; ++e) {
                const glm::dvec2 a = r.outline[e], b = r.outline[(e + 1) % n];
                const glm::dvec2 normal = glm::normalize(glm::dvec2(b.y - a.y, a.x - b.x));  // outward for CCW
                u.edges[e] = glm::vec4(glm::vec2(normal), float(glm::dot(normal, a)), 0.0f);
            }
            // DepthBias path: on top of the raster bias (D32F constant bias is nearly a no-op), the lift.
            u.counts = glm::vec4(float(n), planarLiftFactor(s.offset == PlanarOffset::DepthBias && s.lift, info_.reversedDepth), 0, 0);
            const VkDeviceSize offset = planarUniforms_.offset(slot, li * kMaxReceivers + ri);
            std::memcpy(static_cast<char*>(planarUniforms_.buffer.mapped) + offset, &u, sizeof u);
            pushUniform(ctx_, cmd, layoutPlanar_, PENUMBRA_BINDING_PLANAR_UBO, {planarUniforms_.buffer.buffer, offset, sizeof(PlanarUniforms)});
            for (const DrawItem& d : draws_) {
                if (!d.castsShadow || d.receiver) continue;
                const glm::dmat4 model = relative * d.worldFromObject;
                const glm::mat4 push[2] = {glm::mat4(clipFromWorldRel * *shadowM * model), glm::mat4(model)};
                vk.vkCmdPushConstants(cmd, layoutPlanar_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof push, push);
                vk.vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, d.vertexOffset, 0);
            }
        }
    }
}

}  // namespace penumbra
