// The forward renderer's scene upload: geometry, textures and instances, the light pass's
// casters (the static opaque ones merged into one position-only buffer), and the staging memory
// released once the upload has completed.
#include <penumbra/forward.h>

#include "forward_internal.h"

#include <meshoptimizer.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace penumbra {

using namespace forward;

Result<void> ForwardRenderer::Impl::upload(VkCommandBuffer cmd, const Scene& scene) {
    if (auto ok = validateScene(scene); !ok) return ok;
    std::vector<glm::vec3> positions;
    std::vector<Attributes> attributes;
    std::vector<uint32_t> indices;
    std::vector<std::pair<uint32_t, int32_t>> meshStart;  // first index, vertex offset
    for (const Mesh& m : scene.meshes) {
        meshStart.emplace_back(static_cast<uint32_t>(indices.size()), static_cast<int32_t>(positions.size()));
        for (size_t i = 0; i < m.positions.size(); ++i) {
            positions.push_back(m.positions[i]);
            Attributes a{};
            std::memcpy(a.normal, &m.normals[i], sizeof a.normal);
            if (!m.uv0.empty()) std::memcpy(a.uv0, &m.uv0[i], sizeof a.uv0);
            if (!m.uv1.empty()) std::memcpy(a.uv1, &m.uv1[i], sizeof a.uv1);
            attributes.push_back(a);
        }
        indices.insert(indices.end(), m.indices.begin(), m.indices.end());
    }
    draws_.clear();
    for (uint32_t instance = 0; instance < scene.instances.size(); ++instance) {
        const MeshInstance& inst = scene.instances[instance];
        const Mesh& m = scene.meshes[inst.mesh];
        const Material& mat = scene.materials[inst.material];
        if (m.indices.empty()) continue;
        DrawItem d{instance, meshStart[inst.mesh].first, static_cast<uint32_t>(m.indices.size()), meshStart[inst.mesh].second,
                   inst.worldFromObject, mat.baseColor, mat.baseColorTexture, mat.baseColorTexCoord, mat.alphaMode,
                   mat.alphaCutoff, mat.doubleSided, inst.castsShadow, glm::determinant(glm::dmat3(inst.worldFromObject)) < 0,
                   inst.receiver, inst.lightmapped, inst.dynamic, mat.emissive, mat.emissiveTexture, mat.emissiveTexCoord};
        if (mat.alphaMode == AlphaMode::Blend && !mat.castsShadowWhenBlended) d.castsShadow = false;
        draws_.push_back(d);
    }
    std::stable_partition(draws_.begin(), draws_.end(), [](const DrawItem& d) { return d.alphaMode != AlphaMode::Blend; });
    bounds_ = scene.worldBounds();
    shadowScene_ = {};
    dynamicShadowScene_ = {};
    for (const MeshInstance& inst : scene.instances) {
        const Bounds b = scene.instanceBounds(inst);
        shadowScene_.receivers.add(b);
        const Material& mat = scene.materials[inst.material];
        if (inst.castsShadow && (mat.alphaMode != AlphaMode::Blend || mat.castsShadowWhenBlended)) {
            shadowScene_.casters.add(b);
            if (inst.dynamic) dynamicShadowScene_.casters.add(b);
        }
    }
    ++uploadGeneration_;
    virtualBounds_.clear();
    buildReceivers(scene);
    // The main-pass pipelines this scene's lights and materials need, and no others.
    hasBlend_ = std::any_of(draws_.begin(), draws_.end(), [](const DrawItem& d) { return d.alphaMode == AlphaMode::Blend; });
    hasLightMapped_ = std::any_of(draws_.begin(), draws_.end(), [](const DrawItem& d) { return d.lightmapped; });
    hasUnmapped_ = std::any_of(draws_.begin(), draws_.end(), [](const DrawItem& d) { return !d.lightmapped; });
    findFeatureSets();
    const int defaultFilter = shaderFilterCode(ShadowSettings{}.filter, false, true);
    if (auto ok = ensureMainPipelines(Unshadowed, -1); !ok) return penumbra::Unexpected(ok.error());
    for (const Light& l : scene.lights) {
        if (!l.castsShadow) continue;
        for (Variant v : shadowVariants(l.type, ShadowSettings{}))
            if (auto ok = ensureMainPipelines(v, defaultFilter); !ok) return penumbra::Unexpected(ok.error());
    }
    for (Buffer* b : {&positions_, &attributes_, &indices_}) destroyBuffer(ctx_, *b);
    const VkPipelineStageFlags2 vertexStage = VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT;
    const VkAccessFlags2 vertexAccess = VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT;
    struct Upload { std::span<const std::byte> data; VkBufferUsageFlags usage; VkPipelineStageFlags2 stage;
                    VkAccessFlags2 access; const char* name; Buffer* dst; };
    const Upload uploads[3] = {
        {std::as_bytes(std::span(positions)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, vertexStage, vertexAccess, "penumbra.forward.positions", &positions_},
        {std::as_bytes(std::span(attributes)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, vertexStage, vertexAccess, "penumbra.forward.attributes", &attributes_},
        {std::as_bytes(std::span(indices)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT,
         VK_ACCESS_2_INDEX_READ_BIT, "penumbra.forward.indices", &indices_}};
    for (const Upload& u : uploads) {
        Buffer stage;
        auto buffer = createBufferWithData(ctx_, cmd, u.data, u.usage, u.stage, u.access, u.name, stage);
        if (!buffer) return penumbra::Unexpected(buffer.error());
        *u.dst = *buffer;
        staging_.push_back(stage);
    }
    if (auto ok = uploadTextures(cmd, scene); !ok) return ok;
    mergedSource_ = indices;
    // The light pass's casters. Static opaque casters are merged into one world-space buffer
    // (relative to the scene's centre, so far-away scenes keep their precision) drawn in one call,
    // its index buffer made for positions alone (meshopt_generateShadowIndexBuffer: vertices that
    // differ only in normals or uvs are one vertex to the depth pass) and ordered for the vertex
    // cache; docs/shadow-maps.md measures both. Alpha-masked and dynamic casters stay per draw.
    casters_.clear();
    dynamicCasters_.clear();
    staticCasters_.clear();
    everyCaster_.clear();
    if (auto ok = buildMergedCasters(cmd, scene, positions); !ok) return ok;
    mergedSource_.clear();
    recordInstances(scene);
    for (const DrawItem& d : draws_) {
        if (!d.castsShadow) continue;
        const bool merged = mergedCasters_.buffer != VK_NULL_HANDLE && !d.dynamic && d.alphaMode != AlphaMode::Mask;
        ShadowCaster c;
        c.positions = positions_.buffer;
        c.indices = indices_.buffer;
        c.count = d.indexCount;
        c.firstIndex = d.firstIndex;
        c.vertexOffset = d.vertexOffset;
        c.worldFromObject = d.worldFromObject;
        if (d.alphaMode == AlphaMode::Mask) {
            c.alphaTexture = d.texture >= 0 ? textures_[size_t(d.texture)].view : white_.view;
            c.alphaSampler = textureSampler_;
            c.uvs = attributes_.buffer;
            c.uvsOffset = d.texCoord == 1 ? offsetof(Attributes, uv1) : offsetof(Attributes, uv0);
            c.uvStride = sizeof(Attributes);
            c.alphaCutoff = d.alphaCutoff;
            c.alpha = d.baseColor.a;
        }
        InstanceState& state = instances_[d.instance];
        state.casts = true;
        everyCaster_.push_back({d.instance, c});
        if (!merged) {
            state.caster = int32_t(casters_.size());
            casters_.push_back(c);
            if (!d.dynamic) staticCasters_.push_back(c);
        }
        if (d.dynamic) {
            state.dynamicCaster = int32_t(dynamicCasters_.size());
            dynamicCasters_.push_back(c);
        }
    }
    if (mergedCasters_.buffer) {
        ShadowCaster m;
        m.positions = mergedCasters_.buffer;
        m.indices = mergedCasters_.buffer;
        m.indicesOffset = mergedIndexOffset_;
        m.count = mergedIndexCount_;
        m.worldFromObject = glm::translate(glm::dmat4(1.0), mergedOrigin_);
        casters_.push_back(m);
        staticCasters_.push_back(m);
    }
    dynamicShadowScene_.receivers = shadowScene_.receivers;
    return {};
}

Result<void> ForwardRenderer::Impl::buildMergedCasters(VkCommandBuffer cmd, const Scene& scene, const std::vector<glm::vec3>& positions) {
    destroyBuffer(ctx_, mergedCasters_);
    mergedIndexCount_ = 0;
    if (!info_.mergeStaticCasters) return {};
    std::vector<glm::vec3> world;
    std::vector<uint32_t> indices;
    mergedOrigin_ = scene.worldBounds().center();
    const glm::dmat4 toCentre = glm::translate(glm::dmat4(1.0), -mergedOrigin_);
    for (const DrawItem& d : draws_) {
        if (!d.castsShadow || d.dynamic || d.alphaMode == AlphaMode::Mask) continue;
        const glm::dmat4 m = toCentre * d.worldFromObject;
        const auto base = uint32_t(world.size());
        // The mesh of this draw: its vertices are those its indices reach.
        uint32_t lo = UINT32_MAX, hi = 0;
        for (uint32_t k = 0; k < d.indexCount; ++k) {
            const uint32_t v = mergedSource_[d.firstIndex + k];
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        if (lo > hi) continue;
        for (uint32_t v = lo; v <= hi; ++v)
            world.push_back(glm::vec3(m * glm::dvec4(positions[size_t(int64_t(v) + d.vertexOffset)], 1.0)));
        for (uint32_t k = 0; k < d.indexCount; ++k) indices.push_back(base + mergedSource_[d.firstIndex + k] - lo);
    }
    mergedIndexCount_ = uint32_t(indices.size());
    if (indices.empty()) return {};
    // Positions alone decide a depth pass: one index per distinct position, then cache order.
    std::vector<uint32_t> shadow(indices.size());
    meshopt_generateShadowIndexBuffer(shadow.data(), indices.data(), indices.size(), world.data(), world.size(),
                                      sizeof(glm::vec3), sizeof(glm::vec3));
    meshopt_optimizeVertexCache(indices.data(), shadow.data(), shadow.size(), world.size());
    std::vector<std::byte> bytes(world.size() * sizeof(glm::vec3) + indices.size() * sizeof(uint32_t));
    std::memcpy(bytes.data(), world.data(), world.size() * sizeof(glm::vec3));
    mergedIndexOffset_ = world.size() * sizeof(glm::vec3);
    std::memcpy(bytes.data() + mergedIndexOffset_, indices.data(), indices.size() * sizeof(uint32_t));
    Buffer stage;
    auto buffer = createBufferWithData(ctx_, cmd, bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                       VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT | VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT,
                                       VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_2_INDEX_READ_BIT,
                                       "penumbra.forward.casters.merged", stage);
    if (!buffer) return penumbra::Unexpected(buffer.error());
    mergedCasters_ = *buffer;
    staging_.push_back(stage);
    return {};
}

void ForwardRenderer::Impl::releaseUploads() {
    for (Buffer& b : staging_) destroyBuffer(ctx_, b);
    staging_.clear();
}

}  // namespace penumbra
