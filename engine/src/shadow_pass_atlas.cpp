// The shadow atlas of ShadowPass (penumbra/shadow_pass.h): spot maps and point-light faces as
// tiles of one depth image, placed each frame by ShadowAtlasLayout, kept while unchanged, and
// drawn again in one depth pass, each tile through its own viewport. With static and dynamic
// casters apart, a second image of the same layout keeps each light's static casters: when only
// its dynamic casters changed, the static tile is copied in and only they are drawn on it.
#include <penumbra/shadow_pass.h>

#include "pipelines.h"

#include <algorithm>

namespace penumbra {

using namespace detail;

namespace {
// FNV-1a over a light's content key and its tiles.
struct KeyHashTiles {
    uint64_t h;
    template <class T>
    void add(const T& v) {
        const auto* p = reinterpret_cast<const unsigned char*>(&v);
        for (size_t i = 0; i < sizeof v; ++i) h = (h ^ p[i]) * 1099511628211ull;
    }
};
}  // namespace

Result<void> ShadowPass::ensureAtlas() {
    if (atlas_.image) return {};
    PENUMBRA_CHECK(pipes_.count(atlasInfo_.format), std::string("ShadowAtlasInfo::format ") + formatName(atlasInfo_.format) +
                                                        " is not a depth format this device can render");
    ImageDesc desc{atlasInfo_.format, atlasInfo_.size, atlasInfo_.size, 1, 1, false,
                   VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                       VK_IMAGE_USAGE_TRANSFER_DST_BIT};
    auto image = createImage(ctx_, desc, "penumbra.shadow.atlas");
    if (!image) return penumbra::Unexpected(image.error());
    // Sampled as a sampler2DArrayShadow of one layer, like a spot's own map.
    auto view = createImageView(ctx_, image->image, atlasInfo_.format, VK_IMAGE_VIEW_TYPE_2D_ARRAY, 0, 1, 1, "penumbra.shadow.atlas.sampled");
    if (!view) {
        destroyImage(ctx_, *image);
        return penumbra::Unexpected(view.error());
    }
    // Sampled as a sampler2D by the virtual pools it holds (penumbra_virtual.glsl).
    auto poolView = createImageView(ctx_, image->image, atlasInfo_.format, VK_IMAGE_VIEW_TYPE_2D, 0, 1, 1, "penumbra.shadow.atlas.pools");
    if (!poolView) {
        ctx_.vk().vkDestroyImageView(ctx_.device(), *view, nullptr);
        destroyImage(ctx_, *image);
        return penumbra::Unexpected(poolView.error());
    }
    atlas_ = *image;
    atlasView_ = *view;
    atlasPoolView_ = *poolView;
    atlasLayout_ = std::make_unique<ShadowAtlasLayout>(atlasInfo_.size, atlasInfo_.minTile);
    ++allocations_;
    return {};
}

Result<void> ShadowPass::ensureStaticAtlas() {
    if (staticAtlas_.image) return {};
    ImageDesc desc{atlasInfo_.format, atlasInfo_.size, atlasInfo_.size, 1, 1, false,
                   VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT};
    auto image = createImage(ctx_, desc, "penumbra.shadow.atlas.static");
    if (!image) return penumbra::Unexpected(image.error());
    staticAtlas_ = *image;
    ++allocations_;
    return {};
}

bool ShadowPass::splitsCasters(const AtlasPlanned& a) const {
    return atlasInfo_.staticCache && !a.casters.empty() && !a.dynamicCasters.empty();
}

size_t ShadowPass::atlasBytes() const {
    return atlas_.image ? size_t(atlasInfo_.size) * atlasInfo_.size * bytesPerTexel(atlasInfo_.format) : 0;
}

size_t ShadowPass::staticAtlasBytes() const {
    return staticAtlas_.image ? size_t(atlasInfo_.size) * atlasInfo_.size * bytesPerTexel(atlasInfo_.format) : 0;
}

Result<const ShadowLightOutputs*> ShadowPass::planAtlas(const ShadowView& view, const ShadowLightRequest& r, ShadowLightOutputs& out) {
    out.inAtlas = true;
    ShadowSettings settings = r.settings;
    settings.format = atlasInfo_.format;  // the atlas's, whatever the light asked for
    if (settings.texelsPerPixel <= 0) settings.texelsPerPixel = atlasInfo_.texelsPerPixel;  // sized by what it covers on screen
    out.plan = planCached(r.id, 0, r.light, r.scene, view, settings);
    out.uniforms = makeShadowUniforms(out.plan, settings, r.light, view, /*hardwareBilinear=*/true);
    if (!out.plan.rendered) return &out;
    if (auto ok = ensureAtlas(); !ok) {
        outputs_.pop_back();
        return penumbra::Unexpected(ok.error());
    }
    out.image = atlas_.image;
    out.view = atlasView_;
    AtlasPlanned a;
    a.output = outputs_.size() - 1;
    a.settings = settings;
    a.request = r;
    a.request.casters = {};
    a.request.dynamicCasters = {};
    a.casters.assign(r.casters.begin(), r.casters.end());
    a.dynamicCasters.assign(r.dynamicCasters.begin(), r.dynamicCasters.end());
    a.view = view;
    if (splitsCasters(a))
        if (auto ok = ensureStaticAtlas(); !ok) {
            outputs_.pop_back();
            return penumbra::Unexpected(ok.error());
        }
    atlasPlanned_.push_back(std::move(a));
    atlasPlaced_ = false;
    return &out;
}

void ShadowPass::placeAtlasTiles() {
    if (atlasPlaced_ || !atlasLayout_) return;
    atlasPlaced_ = true;
    // Each light's side first: its wanted side (a power of two); while the lights' tiles would
    // not fit, the least important light (planned last) that is above minTile halves, and when
    // every one is at minTile the least important still placed goes without. Power-of-two
    // squares whose areas fit pack into the quadtree, so the layout then places them all unless
    // kept tiles fragment it (it halves those further).
    const size_t n = atlasPlanned_.size();
    std::vector<uint32_t> sides(n, 0);
    std::vector<uint64_t> faceCount(n, 0);
    uint64_t total = 0;
    for (size_t i = 0; i < n; ++i) {
        const ShadowPlan& plan = outputs_[atlasPlanned_[i].output].plan;
        for (uint32_t layer = 0; layer < plan.layers; ++layer) faceCount[i] += (plan.faceMask >> layer) & 1u;
        sides[i] = std::clamp(nextPowerOfTwo(std::max(plan.resolution, 1u)), atlasInfo_.minTile, atlasInfo_.size);
        total += faceCount[i] * sides[i] * sides[i];
    }
    const uint64_t capacity = uint64_t(atlasInfo_.size) * atlasInfo_.size - atlasLayout_->reservedTexels();  // less the virtual pools
    size_t kept = n;  // lights [0, kept) keep a tile
    while (total > capacity && kept > 0) {
        size_t k = kept;
        while (k > 0 && sides[k - 1] <= atlasInfo_.minTile) --k;
        if (k > 0) {
            total -= faceCount[k - 1] * sides[k - 1] * sides[k - 1] * 3 / 4;
            sides[k - 1] /= 2;
        } else {
            --kept;
            total -= faceCount[kept] * sides[kept] * sides[kept];
            sides[kept] = 0;
        }
    }
    // One request per layer drawn.
    std::vector<AtlasRequest> requests;
    for (size_t i = 0; i < atlasPlanned_.size(); ++i) {
        const ShadowLightOutputs& out = outputs_[atlasPlanned_[i].output];
        if (!sides[i]) continue;
        for (uint32_t layer = 0; layer < out.plan.layers; ++layer)
            if (out.plan.faceMask & (1u << layer)) requests.push_back({out.id * 8 + layer, sides[i], float(atlasPlanned_.size() - i)});
    }
    const std::vector<Placement> placed = atlasLayout_->update(requests);
    size_t next = 0;
    for (size_t i = 0; i < atlasPlanned_.size(); ++i) {
        AtlasPlanned& a = atlasPlanned_[i];
        ShadowLightOutputs& out = outputs_[a.output];
        std::array<AtlasRect, 6> tiles{};
        uint32_t side = out.plan.resolution;
        bool missing = sides[i] == 0, moved = false;
        for (uint32_t layer = 0; layer < out.plan.layers && sides[i]; ++layer) {
            if (!(out.plan.faceMask & (1u << layer))) continue;
            const Placement& p = placed[next++];
            tiles[layer] = p.rect;
            missing |= p.rect.size == 0;
            moved |= p.moved;
            side = std::min(side, p.rect.size);
        }
        if (missing) {
            ShadowPlan none;
            none.type = out.plan.type;
            none.reason = "no room in the shadow atlas (" + std::to_string(atlasInfo_.size) + "^2): every less important light is at the smallest tile";
            out.plan = none;
            out.uniforms = makeShadowUniforms(out.plan, a.settings, a.request.light, a.view, true);
            out.tiles = {};
            continue;
        }
        if (side != out.plan.resolution) {  // every tile of a light at the smallest one's (power-of-two) size
            ShadowSettings smaller = a.settings;
            smaller.resolution = side;
            const uint32_t faces = out.plan.faceMask;
            const uint32_t wanted = out.plan.resolution;
            out.plan = planCached(out.id, 1, a.request.light, a.request.scene, a.view, smaller);
            out.plan.faceMask = faces;  // the faces that have tiles
            if (side < wanted) out.plan.reason += "; " + std::to_string(side) + "^2 atlas tiles instead of " + std::to_string(wanted) + "^2 to fit the atlas";
        }
        for (AtlasRect& t : tiles)
            if (t.size) t.size = side;
        out.tiles = tiles;
        out.uniforms = makeShadowUniforms(out.plan, a.settings, a.request.light, a.view, true);
        KeyHashTiles key{contentKeyOf(out.plan, a.settings,
                                              everyCasterVersion(a.request.castersVersion, a.request.dynamicCastersVersion, a.dynamicCasters.size()))};
        for (const AtlasRect& t : tiles) key.add(t);
        key.h |= 1;
        AtlasLight& e = atlasLights_[out.id];
        e.lastFrame = frame_;
        out.cached = a.settings.cache && e.contentKey == key.h && !moved;
        // updateEveryFrames, as for a map of its own: a changed light in the same tiles waits.
        if (!out.cached && a.settings.cache && e.contentKey != 0 && !a.request.refresh && !moved && e.tiles == tiles &&
            e.drawnPlan.resolution == out.plan.resolution && (out.plan.faceMask & ~e.drawnPlan.faceMask) == 0) {
            const uint32_t every = a.settings.updateEveryFrames;
            if (every == 0 || frame_ < e.drawnFrame + every) {
                out.cached = out.stale = true;
                out.plan = e.drawnPlan;
                out.uniforms = makeShadowUniforms(out.plan, a.settings, e.drawnLight, a.view, true);
            }
        }
        if (!out.stale) e.contentKey = a.settings.cache ? key.h : 0;
        if (!out.cached) {
            e.drawnPlan = out.plan;
            e.drawnLight = a.request.light;
            e.drawnFrame = frame_;
            e.tiles = tiles;
        }
        a.render = !out.cached;
        // A light whose static casters and tiles are what its static tile holds draws only its
        // dynamic casters, on a copy of that tile. The static tile is of use only while the light
        // has held the same rectangles since it was drawn (no other tile overlapped them since).
        // A light whose dynamic casters all left its reach still takes the copy (with nothing
        // drawn on it) while its static tile holds.
        if (a.render) {
            KeyHashTiles staticKey{contentKeyOf(out.plan, a.settings, a.request.castersVersion)};
            for (const AtlasRect& t : tiles) staticKey.add(t);
            staticKey.h |= 1;
            const bool holds = e.staticKey == staticKey.h && !moved;
            if (splitsCasters(a) || (atlasInfo_.staticCache && !a.casters.empty() && holds)) {
                a.how = holds ? AtlasPlanned::Draw::Overlay : AtlasPlanned::Draw::Static;
                e.staticKey = staticKey.h;
            } else {
                a.how = AtlasPlanned::Draw::Full;
                e.staticKey = 0;
            }
        }
    }
}

std::array<AtlasTileUniforms, 6> ShadowPass::atlasTileUniforms(const ShadowLightOutputs& light) const {
    std::array<AtlasTileUniforms, 6> t{};
    const float inv = 1.0f / float(atlasInfo_.size);
    for (uint32_t layer = 0; layer < 6; ++layer) {
        const AtlasRect& r = light.tiles[layer];
        t[layer].clipFromWorld = light.uniforms.clipFromWorld[layer];
        if (r.size) t[layer].rect = glm::vec4(float(r.x) * inv, float(r.y) * inv, float(r.size) * inv, float(r.size) * inv);
    }
    return t;
}

ImageHandle ShadowPass::addAtlasPass(RenderGraph& graph, const ResourceState& initial) {
    ImportedImageDesc d;
    d.image = atlas_.image;
    d.view = atlasView_;
    d.format = atlasInfo_.format;
    d.width = d.height = atlasInfo_.size;
    d.usage = atlas_.desc.usage;
    d.initial = initial;
    d.final = kLeftState;
    ImageHandle atlas = graph.importImage("shadow.atlas.map", d);
    // What to draw: each changed light's tiles, with its casters and bias; with static and
    // dynamic casters apart, its static tiles (when they changed) and the copies under its
    // dynamic casters.
    struct TileDraw {
        AtlasRect rect;
        glm::dmat4 lightClip;
        ShadowSettings settings;
        bool depthClamp = false;  // ShadowPlan::depthClamp
        std::shared_ptr<std::vector<ShadowCaster>> casters;
        InstanceData instances;
        bool clear = true;  // else drawn over the static tile copied in
    };
    std::vector<TileDraw> draws, statics;
    std::vector<VkImageCopy> copies;
    // An atlas that holds nothing yet is cleared once even with no tile to draw, so that a main
    // pass may bind it (its lights then read no tile); that frame draws every caster (a copy
    // would come before the clear).
    const bool first = !atlasEverDrawn_ && initial.layout == VK_IMAGE_LAYOUT_UNDEFINED;
    for (const AtlasPlanned& a : atlasPlanned_) {
        const ShadowLightOutputs& out = outputs_[a.output];
        if (!a.render || !out.plan.rendered) continue;
        const bool overlay = a.how != AtlasPlanned::Draw::Full && !first;
        // The casters each way draws, and their transforms (once a light, for all its tiles).
        auto every = std::make_shared<std::vector<ShadowCaster>>(a.casters);
        auto dynamic = std::make_shared<std::vector<ShadowCaster>>(a.dynamicCasters);
        auto staticOnly = a.how == AtlasPlanned::Draw::Static ? std::make_shared<std::vector<ShadowCaster>>(a.casters) : nullptr;
        if (!overlay) every->insert(every->end(), a.dynamicCasters.begin(), a.dynamicCasters.end());
        const InstanceData everyInstances = overlay ? InstanceData{} : writeInstances(*every);
        const InstanceData dynamicInstances = overlay ? writeInstances(*dynamic) : InstanceData{};
        const InstanceData staticInstances = staticOnly ? writeInstances(*staticOnly) : InstanceData{};
        for (uint32_t layer = 0; layer < out.plan.layers; ++layer) {
            const AtlasRect& r = out.tiles[layer];
            if (!r.size) continue;
            const glm::dmat4& clip = out.plan.clipFromWorld[layer];
            const bool clamp = out.plan.depthClamp;
            if (staticOnly) statics.push_back({r, clip, a.settings, clamp, staticOnly, staticInstances});
            if (!overlay) {
                draws.push_back({r, clip, a.settings, clamp, every, everyInstances});
                continue;
            }
            VkImageCopy c{};
            c.srcSubresource = c.dstSubresource = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, 1};
            c.srcOffset = c.dstOffset = {int32_t(r.x), int32_t(r.y), 0};
            c.extent = {r.size, r.size, 1};
            copies.push_back(c);
            draws.push_back({r, clip, a.settings, clamp, dynamic, dynamicInstances, false});
        }
    }
    atlasTilesDrawn_ = uint32_t(draws.size());
    atlasStaticDrawn_ = uint32_t(statics.size());
    atlasCopied_ = uint32_t(copies.size());
    // Each tile cleared (unless it was copied in) and drawn through its own viewport.
    auto drawTiles = [this](PassContext& ctx, const std::vector<TileDraw>& tiles) {
        const VulkanFunctions& vk = ctx.context().vk();
        for (const TileDraw& t : tiles) {
            const VkRect2D rect{{int32_t(t.rect.x), int32_t(t.rect.y)}, {t.rect.size, t.rect.size}};
            if (t.clear) {
                VkClearAttachment clear{VK_IMAGE_ASPECT_DEPTH_BIT, 0, {}};
                clear.clearValue.depthStencil = {1.0f, 0};
                const VkClearRect clearRect{rect, 0, 1};
                vk.vkCmdClearAttachments(ctx.cmd(), 1, &clear, 1, &clearRect);
            }
            const VkViewport viewport{float(t.rect.x), float(t.rect.y), float(t.rect.size), float(t.rect.size), 0.0f, 1.0f};
            vk.vkCmdSetViewport(ctx.cmd(), 0, 1, &viewport);
            vk.vkCmdSetScissor(ctx.cmd(), 0, 1, &rect);
            vk.vkCmdSetDepthBias(ctx.cmd(), t.settings.biasConstant, 0.0f, t.settings.biasSlope);
            draw(ctx.cmd(), t.lightClip, atlasInfo_.format, t.depthClamp, *t.casters, t.instances);
        }
    };
    struct AtlasData { ImageHandle map; };
    if (!statics.empty() || !copies.empty()) {
        // The static atlas lives between frames as a copy source.
        const ResourceState copySource{VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
        ImportedImageDesc sd = d;
        sd.image = staticAtlas_.image;
        sd.view = staticAtlas_.view;  // its static tiles are drawn through it
        sd.usage = staticAtlas_.desc.usage;
        sd.initial = staticAtlasEverDrawn_ ? copySource : ResourceState{};
        sd.final = copySource;
        ImageHandle staticAtlas = graph.importImage("shadow.atlas.static", sd);
        if (!statics.empty()) {
            const bool clearAll = !staticAtlasEverDrawn_;
            staticAtlas = graph.addPass<AtlasData>(
                "shadow.atlas.static",
                [&](PassBuilder& b, AtlasData& data) {
                    AttachmentOptions att;
                    att.load = clearAll ? LoadOp::Clear : LoadOp::Load;  // other lights' static tiles are kept
                    att.clear.depthStencil = {1.0f, 0};
                    data.map = b.writeDepth(staticAtlas, att);
                },
                [drawTiles, statics = std::move(statics)](PassContext& ctx, const AtlasData&) { drawTiles(ctx, statics); }).map;
            staticAtlasEverDrawn_ = true;
        }
        if (!copies.empty()) {
            struct CopyData { ImageHandle from, to; };
            const auto& copy = graph.addPass<CopyData>(
                "shadow.atlas.copy",
                [&](PassBuilder& b, CopyData& data) {
                    data.from = b.read(staticAtlas, ImageRead::TransferSrc);
                    data.to = b.write(atlas, ImageWrite::TransferDst);
                },
                [copies = std::move(copies)](PassContext& ctx, const CopyData& data) {
                    ctx.context().vk().vkCmdCopyImage(ctx.cmd(), ctx.image(data.from), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                                      ctx.image(data.to), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, uint32_t(copies.size()),
                                                      copies.data());
                });
            atlas = copy.to;
        }
    }
    if (!draws.empty() || first) {
        const auto& pass = graph.addPass<AtlasData>(
            "shadow.atlas",
            [&](PassBuilder& b, AtlasData& data) {
                AttachmentOptions att;
                att.load = first ? LoadOp::Clear : LoadOp::Load;  // the tiles not drawn keep what they hold
                att.clear.depthStencil = {1.0f, 0};
                data.map = b.writeDepth(atlas, att);
            },
            [drawTiles, draws = std::move(draws)](PassContext& ctx, const AtlasData&) { drawTiles(ctx, draws); });
        atlas = pass.map;
        atlasEverDrawn_ = true;
    }
    return atlas;
}

void ShadowPass::publishAtlas(ImageHandle atlas) {
    atlasHandle_ = atlas;
    for (const AtlasPlanned& a : atlasPlanned_) outputs_[a.output].map = atlas;
}

}  // namespace penumbra
