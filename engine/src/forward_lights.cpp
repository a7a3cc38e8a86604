// The light list: every added spot and point light of a frame in one main-pass draw per object
// (lit_clustered.frag). Built on the CPU each frame: each light's screen rectangle (the box
// around its range, projected) bounds the 8 x 8 pixel tiles it may light, a bit per light in
// each tile, and a bit per light in each draw whose bounds it reaches; the lights' shadows are
// tiles of the ShadowPass atlas.
#include "forward_internal.h"

#include <penumbra/shader_interface.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace penumbra {

using namespace forward;

namespace {

constexpr uint32_t kTilePixels = 8;

// std430 mirror of ListedLight in shaders/lit_clustered.frag.glsl.
struct ListedLight {
    glm::vec4 positionType;
    glm::vec4 directionRange;
    glm::vec4 colorCosOuter;
    glm::vec4 shadow;       // cos inner, strength, normal offset at 1 m, tile side
    glm::vec4 shadowColor;  // rgb, first tile
    glm::vec4 cube;         // points: near, far
};
static_assert(sizeof(ListedLight) == 96);

}  // namespace

VkRect2D forward::lightScissor(const Light& light, const glm::dmat4& clipFromWorld, uint32_t width, uint32_t height) {
    const VkRect2D whole{{0, 0}, {width, height}};
    if (light.type == LightType::Directional || !(light.range > 0.0f)) return whole;
    const double r = double(light.range);
    glm::dvec2 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 c = light.position + glm::dvec3((i & 1) ? r : -r, (i & 2) ? r : -r, (i & 4) ? r : -r);
        const glm::dvec4 p = clipFromWorld * glm::dvec4(c, 1.0);
        if (!(p.w > 1e-9)) return whole;  // the box reaches behind the eye: no bound from it
        const glm::dvec2 ndc = glm::dvec2(p) / p.w;
        lo = glm::min(lo, ndc);
        hi = glm::max(hi, ndc);
    }
    // NDC to pixels (the viewport is the whole target, y down), one pixel of margin. The box is
    // convex and in front of the eye, so its projection lies inside its corners' bounds.
    const double x0 = std::floor((lo.x * 0.5 + 0.5) * width) - 1, x1 = std::ceil((hi.x * 0.5 + 0.5) * width) + 1;
    const double y0 = std::floor((lo.y * 0.5 + 0.5) * height) - 1, y1 = std::ceil((hi.y * 0.5 + 0.5) * height) + 1;
    const double cx0 = std::clamp(x0, 0.0, double(width)), cx1 = std::clamp(x1, 0.0, double(width));
    const double cy0 = std::clamp(y0, 0.0, double(height)), cy1 = std::clamp(y1, 0.0, double(height));
    if (cx1 <= cx0 || cy1 <= cy0) return VkRect2D{{0, 0}, {0, 0}};
    return VkRect2D{{int32_t(cx0), int32_t(cy0)}, {uint32_t(cx1 - cx0), uint32_t(cy1 - cy0)}};
}

Result<ForwardRenderer::Impl::ListedLights> ForwardRenderer::Impl::buildLightList(const std::vector<ListEntry>& entries,
                                                                                  const ShadowSettings& settings,
                                                                                  const glm::dmat4& clipFromWorld, const glm::dvec3& origin,
                                                                                  float exposure, uint32_t width, uint32_t height,
                                                                                  uint32_t slot) {
    ListedLights out;
    out.hardCompare = settings.filter == ShadowFilter::Hard;
    out.draws.assign(draws_.size(), false);
    const uint32_t tilesX = (width + kTilePixels - 1) / kTilePixels, tilesY = (height + kTilePixels - 1) / kTilePixels;
    std::vector<ListedLight> lights;
    std::vector<VkRect2D> rects;
    std::vector<glm::dvec3> sphereCentre;  // the range sphere (radius 0: infinite)
    std::vector<double> sphereRadius;
    std::vector<std::vector<bool>> drawsReached;  // per light: which draws it reaches
    std::vector<AtlasTileUniforms> tiles;
    int32_t x0 = int32_t(width), y0 = int32_t(height), x1 = 0, y1 = 0;
    uint32_t aovLight = 0;  // the AOV light's index in `lights` plus one (0: none)
    for (const ListEntry& e : entries) {
        const Light& l = *e.light;
        const VkRect2D r = lightScissor(l, clipFromWorld, width, height);
        if (r.extent.width == 0 || r.extent.height == 0) continue;  // lights nothing in view
        bool reachesAny = false;
        std::vector<bool> reached(draws_.size(), false);
        for (size_t k = 0; k < draws_.size(); ++k) {
            reached[k] = reaches(l, instances_[draws_[k].instance].world);
            out.draws[k] = out.draws[k] || reached[k];
            reachesAny = reachesAny || reached[k];
        }
        if (!reachesAny) continue;
        const bool point = l.type == LightType::Point;
        ListedLight g{};
        g.positionType = glm::vec4(glm::vec3(l.position - origin), float(point ? PENUMBRA_LIGHT_POINT : PENUMBRA_LIGHT_SPOT));
        g.directionRange = glm::vec4(glm::vec3(glm::normalize(l.direction)), l.range);
        g.colorCosOuter = glm::vec4(l.color * l.intensity * exposure, std::cos(l.outerConeAngle));
        const ShadowPlan& plan = e.shadow->plan;
        const bool shadowed = plan.rendered && e.shadow->inAtlas && settings.strength > 0.0f;
        // The normal offset's world length per metre: a spot's texel at 1 m, or a cube face's
        // (2 / resolution at 1 m along the face axis), times the offset in texels.
        const double texelAt1 = point ? 2.0 / std::max(plan.resolution, 1u) : plan.texelWorld[0];
        g.shadow = glm::vec4(std::cos(l.innerConeAngle), shadowed ? settings.strength : 0.0f,
                             float(double(settings.normalOffsetTexels) * texelAt1), float(plan.resolution));
        g.shadowColor = glm::vec4(settings.color, shadowed ? float(tiles.size()) : -1.0f);
        g.cube = glm::vec4(float(plan.nearPlane), float(plan.farPlane), 0.0f, 0.0f);
        if (shadowed) {
            const std::array<AtlasTileUniforms, 6> t = shadowPass_->atlasTileUniforms(*e.shadow);
            tiles.insert(tiles.end(), t.begin(), t.begin() + (point ? 6 : 1));
            out.atlas = e.shadow->map;
        }
        if (e.aov) aovLight = uint32_t(lights.size()) + 1;
        lights.push_back(g);
        rects.push_back(r);
        sphereCentre.push_back(l.position);
        drawsReached.push_back(std::move(reached));
        sphereRadius.push_back(l.range > 0 ? double(l.range) : 0.0);
        x0 = std::min(x0, r.offset.x);
        y0 = std::min(y0, r.offset.y);
        x1 = std::max(x1, r.offset.x + int32_t(r.extent.width));
        y1 = std::max(y1, r.offset.y + int32_t(r.extent.height));
    }
    if (lights.empty()) return out;
    out.any = true;
    out.scissor = {{x0, y0}, {uint32_t(x1 - x0), uint32_t(y1 - y0)}};
    // Per tile, a bit per light that may light some pixel of it.
    const size_t tileCount = size_t(tilesX) * tilesY, words = (lights.size() + 31) / 32;
    // Then per draw, the same words for the lights that reach it (the shader ands them in).
    const size_t drawBase = tileCount * words;
    std::vector<uint32_t> data(drawBase + draws_.size() * words, 0);
    for (size_t li = 0; li < drawsReached.size(); ++li)
        for (size_t k = 0; k < draws_.size(); ++k)
            if (drawsReached[li][k]) data[drawBase + k * words + li / 32] |= 1u << (li % 32);
    // Consecutive draws with the same words may share an instanced draw (drawMain).
    out.sameWords.assign(draws_.size(), false);
    for (size_t k = 1; k < draws_.size(); ++k)
        out.sameWords[k] = std::equal(data.begin() + std::ptrdiff_t(drawBase + k * words), data.begin() + std::ptrdiff_t(drawBase + (k + 1) * words),
                                      data.begin() + std::ptrdiff_t(drawBase + (k - 1) * words));
    // A tile takes a light when the light's range sphere meets each of the tile's four side
    // planes' inner half-spaces (the planes through the eye and the tile's edges, from the
    // clip-space rows: x / w = ndc is the plane (row0 - ndc row3) . p = 0). Where the sphere
    // reaches behind the eye (w <= 0) every tile of its rectangle takes it.
    const glm::dmat4 m = glm::transpose(clipFromWorld);  // m[i]: row i
    auto sideOf = [&](const glm::dvec4& plane, const glm::dvec3& c) { return glm::dot(plane, glm::dvec4(c, 1.0)) / glm::length(glm::dvec3(plane)); };
    for (uint32_t li = 0; li < rects.size(); ++li) {
        const VkRect2D& r = rects[li];
        const uint32_t tx0 = uint32_t(r.offset.x) / kTilePixels, ty0 = uint32_t(r.offset.y) / kTilePixels;
        const uint32_t tx1 = (uint32_t(r.offset.x) + r.extent.width - 1) / kTilePixels;
        const uint32_t ty1 = (uint32_t(r.offset.y) + r.extent.height - 1) / kTilePixels;
        const glm::dvec3 centre = sphereCentre[li];
        const double radius = sphereRadius[li];
        const bool fine = radius > 0 && sideOf(m[3], centre) > radius;  // wholly in front of the eye
        // Per tile column edge k (pixel x = k * tile): the sphere's signed distances past it.
        std::vector<uint8_t> colIn(tx1 - tx0 + 1, 1), rowIn(ty1 - ty0 + 1, 1);
        if (fine) {
            for (uint32_t tx = tx0; tx <= tx1; ++tx) {
                const double left = 2.0 * double(tx * kTilePixels) / width - 1.0, right = 2.0 * double((tx + 1) * kTilePixels) / width - 1.0;
                // Inside the column: x/w >= left and x/w <= right (w > 0 over the sphere).
                colIn[tx - tx0] = sideOf(m[0] - left * m[3], centre) >= -radius && sideOf(right * m[3] - m[0], centre) >= -radius;
            }
            for (uint32_t ty = ty0; ty <= ty1; ++ty) {
                const double top = 2.0 * double(ty * kTilePixels) / height - 1.0, bottom = 2.0 * double((ty + 1) * kTilePixels) / height - 1.0;
                rowIn[ty - ty0] = sideOf(m[1] - top * m[3], centre) >= -radius && sideOf(bottom * m[3] - m[1], centre) >= -radius;
            }
        }
        for (uint32_t ty = ty0; ty <= ty1; ++ty)
            for (uint32_t tx = tx0; tx <= tx1; ++tx)
                if (colIn[tx - tx0] && rowIn[ty - ty0]) data[(size_t(ty) * tilesX + tx) * words + li / 32] |= 1u << (li % 32);
    }
    if (tiles.empty()) tiles.push_back({});  // a buffer range may not be empty
    // Three ranges of one ring slot, each at the device's storage offset alignment.
    const VkDeviceSize align = std::max<VkDeviceSize>(ctx_.caps().limits.minStorageBufferOffsetAlignment, 16);
    auto up = [&](VkDeviceSize v) { return (v + align - 1) / align * align; };
    const VkDeviceSize lightBytes = lights.size() * sizeof(ListedLight), tileBytes = tiles.size() * sizeof(AtlasTileUniforms);
    const VkDeviceSize gridBytes = 32 + data.size() * sizeof(uint32_t);
    const VkDeviceSize total = up(lightBytes) + up(tileBytes) + up(gridBytes);
    lightList_.stride = uint32_t(align);
    if (auto ok = reserve(lightList_, size_t(total / align), "penumbra.forward.light_list", VK_BUFFER_USAGE_STORAGE_BUFFER_BIT); !ok)
        return penumbra::Unexpected(ok.error());
    const VkDeviceSize base = lightList_.offset(slot, 0);
    char* mapped = static_cast<char*>(lightList_.buffer.mapped) + base;
    std::memcpy(mapped, lights.data(), lightBytes);
    std::memcpy(mapped + up(lightBytes), tiles.data(), tileBytes);
    const uint32_t grid[8] = {tilesX, kTilePixels, uint32_t(words), uint32_t(lights.size()), uint32_t(drawBase), aovLight, 0, 0};
    std::memcpy(mapped + up(lightBytes) + up(tileBytes), grid, sizeof grid);
    std::memcpy(mapped + up(lightBytes) + up(tileBytes) + sizeof grid, data.data(), data.size() * sizeof(uint32_t));
    out.lights = {lightList_.buffer.buffer, base, lightBytes};
    out.tiles = {lightList_.buffer.buffer, base + up(lightBytes), tileBytes};
    out.grid = {lightList_.buffer.buffer, base + up(lightBytes) + up(tileBytes), gridBytes};
    return out;
}

void ForwardRenderer::Impl::drawLightList(PassContext& ctx, const ListedLights& listed, const std::vector<VkPipeline>& pipelines,
                                          const VkDescriptorBufferInfo& frameUbo, ImageHandle atlas, bool blendPhase) const {
    const VulkanFunctions& vk = ctx.context().vk();
    std::array<VkWriteDescriptorSet, 5> writes{};
    for (VkWriteDescriptorSet& w : writes) {
        w = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.descriptorCount = 1;
        w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    }
    writes[0].dstBinding = PENUMBRA_BINDING_FRAME_UBO;
    writes[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    writes[0].pBufferInfo = &frameUbo;
    // The atlas: a hard filter compares at texel centres, every other takes the 2x2 compare.
    ShadowSettings filter;
    filter.filter = listed.hardCompare ? ShadowFilter::Hard : ShadowFilter::Bilinear;
    const VkDescriptorImageInfo atlasInfo{shadowPass_->compareSampler(filter), atlas.valid() ? ctx.view(atlas) : shadowPass_->atlasView(),
                                          VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL};
    writes[1].dstBinding = PENUMBRA_BINDING_SHADOW_ATLAS;
    writes[1].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    writes[1].pImageInfo = &atlasInfo;
    writes[2].dstBinding = PENUMBRA_BINDING_ATLAS_TILES;
    writes[2].pBufferInfo = &listed.tiles;
    writes[3].dstBinding = PENUMBRA_BINDING_LIGHT_LIST;
    writes[3].pBufferInfo = &listed.lights;
    writes[4].dstBinding = PENUMBRA_BINDING_LIGHT_TILES;
    writes[4].pBufferInfo = &listed.grid;
    vk.vkCmdPushDescriptorSetKHR(ctx.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, layoutClustered_, PENUMBRA_SET_FRAME, uint32_t(writes.size()),
                                 writes.data());
    vk.vkCmdSetScissor(ctx.cmd(), 0, 1, &listed.scissor);
    MainDraw how;
    how.pipelines = &pipelines;
    how.blendPhase = blendPhase;
    how.only = &listed.draws;
    how.sameWords = &listed.sameWords;
    how.instances = listed.instances;
    how.instanceOffset = listed.instanceOffset;
    drawMain(ctx.cmd(), Clustered, how);
    const VkRect2D whole{{0, 0}, ctx.renderArea()};
    vk.vkCmdSetScissor(ctx.cmd(), 0, 1, &whole);
}

}  // namespace penumbra
