// The shadow atlas's layout: a buddy allocator over a square of power-of-two tiles, kept stable
// across frames (penumbra/shadow_atlas.h).
#include <penumbra/shadow_atlas.h>
#include <penumbra/result.h>

#include <algorithm>

namespace penumbra {

uint32_t nextPowerOfTwo(uint32_t v) {
    uint32_t p = 1;
    while (p < v && p < (1u << 31)) p <<= 1;
    return p;
}

namespace {
bool isPowerOfTwo(uint32_t v) { return v && !(v & (v - 1)); }
bool contains(const AtlasRect& outer, const AtlasRect& inner) {
    return inner.x >= outer.x && inner.y >= outer.y && inner.x + inner.size <= outer.x + outer.size &&
           inner.y + inner.size <= outer.y + outer.size;
}
bool sameRect(const AtlasRect& a, const AtlasRect& b) { return a.x == b.x && a.y == b.y && a.size == b.size; }
}  // namespace

ShadowAtlasLayout::ShadowAtlasLayout(uint32_t size, uint32_t minTile, uint32_t growFrames, uint32_t shrinkFrames)
    : size_(size), minTile_(minTile), growFrames_(growFrames), shrinkFrames_(shrinkFrames) {
    PENUMBRA_CHECK(isPowerOfTwo(size) && isPowerOfTwo(minTile) && minTile <= size,
                   "ShadowAtlasLayout: size and minTile must be powers of two with minTile <= size");
    free_.resize(levelOf(minTile_) + 1);
    free_[0].push_back({0, 0, size_});
}

uint32_t ShadowAtlasLayout::levelOf(uint32_t s) const {
    uint32_t level = 0;
    for (uint32_t t = size_; t > s; t >>= 1) ++level;
    return level;
}

// Splits `block` (at level `level`) into quadrants down to the level of `target`, keeping the
// quadrant that contains `target` and freeing the other three at each step.
static void splitTo(std::vector<std::vector<AtlasRect>>& free, AtlasRect block, uint32_t level, const AtlasRect& target) {
    while (block.size > target.size) {
        const uint32_t h = block.size / 2;
        AtlasRect keep{};
        for (uint32_t q = 0; q < 4; ++q) {
            const AtlasRect quad{block.x + (q & 1) * h, block.y + (q >> 1) * h, h};
            if (contains(quad, target)) keep = quad;
            else free[level + 1].push_back(quad);
        }
        block = keep;
        ++level;
    }
}

bool ShadowAtlasLayout::allocate(uint32_t s, AtlasRect& out, bool last) {
    const uint32_t level = levelOf(s);
    for (int64_t l = level; l >= 0; --l) {
        auto& list = free_[size_t(l)];
        if (list.empty()) continue;
        // The lowest free block (y, then x): a deterministic, compact packing. Reserved blocks
        // take the highest instead, so that they and the tiles grow toward each other.
        auto below = [](const AtlasRect& a, const AtlasRect& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; };
        auto it = last ? std::max_element(list.begin(), list.end(), below) : std::min_element(list.begin(), list.end(), below);
        const AtlasRect block = *it;
        list.erase(it);
        // The corner of the block farthest from the origin when reserving.
        out = last ? AtlasRect{block.x + block.size - s, block.y + block.size - s, s} : AtlasRect{block.x, block.y, s};
        splitTo(free_, block, uint32_t(l), out);
        return true;
    }
    return false;
}

void ShadowAtlasLayout::release(const AtlasRect& r) {
    uint32_t level = levelOf(r.size);
    AtlasRect block = r;
    // Merge with the three buddies while they are all free.
    while (level > 0) {
        const uint32_t parentSize = block.size * 2;
        const AtlasRect parent{block.x & ~(parentSize - 1), block.y & ~(parentSize - 1), parentSize};
        auto& list = free_[level];
        std::vector<size_t> buddies;
        for (size_t i = 0; i < list.size(); ++i)
            if (list[i].size == block.size && contains(parent, list[i]) && !sameRect(list[i], block)) buddies.push_back(i);
        if (buddies.size() != 3) break;
        for (auto it = buddies.rbegin(); it != buddies.rend(); ++it) list.erase(list.begin() + long(*it));
        block = parent;
        --level;
    }
    free_[level].push_back(block);
}

// Takes exactly `r` out of the free blocks, if it is free.
static bool takeBlock(std::vector<std::vector<AtlasRect>>& free, const AtlasRect& r, uint32_t rLevel) {
    for (int64_t l = rLevel; l >= 0; --l) {
        auto& list = free[size_t(l)];
        for (auto it = list.begin(); it != list.end(); ++it) {
            if (!contains(*it, r)) continue;
            const AtlasRect block = *it;
            list.erase(it);
            splitTo(free, block, uint32_t(l), r);
            return true;
        }
    }
    return false;
}

std::vector<Placement> ShadowAtlasLayout::update(const std::vector<AtlasRequest>& requests) {
    std::vector<Placement> out(requests.size());
    std::vector<uint32_t> target(requests.size());
    std::map<uint64_t, Tile> previous = std::move(tiles_);
    tiles_.clear();
    resetFree();
    // Each request's class this frame: hysteresis against the tile it had.
    for (size_t i = 0; i < requests.size(); ++i) {
        const AtlasRequest& r = requests[i];
        out[i].key = r.key;
        out[i].wantedSize = std::clamp(nextPowerOfTwo(std::max(r.wantedSize, 1u)), minTile_, size_);
        target[i] = out[i].wantedSize;
        const auto it = previous.find(r.key);
        if (it == previous.end()) continue;
        Tile& t = it->second;
        const uint32_t had = t.rect.size;
        if (target[i] > had) {
            t.shrink = 0;
            if (++t.grow < growFrames_) target[i] = had;
        } else if (target[i] < had) {
            t.grow = 0;
            if (++t.shrink < shrinkFrames_) target[i] = had;
        } else {
            t.grow = t.shrink = 0;
        }
    }
    const std::vector<uint32_t> classes = target;  // after hysteresis, before the budget
    // The budget in area: while the classes do not fit, the least important request halves
    // (down to minTile), and when every one is at minTile, the least important goes without.
    std::vector<size_t> order(requests.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return requests[a].priority > requests[b].priority; });
    auto area = [&] {
        uint64_t total = 0;
        for (uint32_t t : target) total += uint64_t(t) * t;
        return total;
    };
    while (area() > uint64_t(size_) * size_ - reservedTexels()) {
        size_t pick = SIZE_MAX;
        for (auto it = order.rbegin(); it != order.rend() && pick == SIZE_MAX; ++it)
            if (target[*it] > minTile_) pick = *it;
        if (pick != SIZE_MAX) {
            target[pick] /= 2;
            continue;
        }
        for (auto it = order.rbegin(); it != order.rend(); ++it)
            if (target[*it]) {
                target[*it] = 0;
                break;
            }
    }
    // Placement: tiles whose class holds keep their rectangle; the others go largest first (with
    // power-of-two squares whose area fits, largest-first buddy placement always succeeds). When
    // the kept tiles fragment the atlas too much, everything is placed anew.
    std::vector<size_t> bySize = order;
    std::stable_sort(bySize.begin(), bySize.end(), [&](size_t a, size_t b) { return target[a] > target[b]; });
    auto place = [&](bool keep) {
        resetFree();
        std::vector<bool> placed(requests.size(), false);
        for (size_t i = 0; keep && i < requests.size(); ++i) {
            const auto it = previous.find(requests[i].key);
            if (!target[i] || it == previous.end() || it->second.rect.size != target[i]) continue;
            if (takeBlock(free_, it->second.rect, levelOf(target[i]))) {
                out[i].rect = it->second.rect;
                placed[i] = true;
            }
        }
        for (size_t i : bySize) {
            if (placed[i] || !target[i]) continue;
            AtlasRect rect;
            if (!allocate(target[i], rect)) return false;
            out[i].rect = rect;
        }
        return true;
    };
    if (!place(true)) {
        for (Placement& p : out) p.rect = {};
        place(false);
    }
    for (size_t i = 0; i < requests.size(); ++i) {
        Placement& p = out[i];
        const auto it = previous.find(p.key);
        p.moved = p.rect.size && (it == previous.end() || !sameRect(it->second.rect, p.rect));
        if (!p.rect.size) {
            p.reason = "no tile: the " + std::to_string(size_) + "^2 atlas is full";
            continue;
        }
        if (p.rect.size < classes[i])
            p.reason = std::to_string(p.rect.size) + "^2 instead of " + std::to_string(p.wantedSize) + "^2: the atlas is full";
        Tile t;
        t.rect = p.rect;
        if (it != previous.end() && it->second.rect.size == p.rect.size) {
            t.grow = it->second.grow;
            t.shrink = it->second.shrink;
        }
        tiles_[p.key] = t;
    }
    return out;
}

void ShadowAtlasLayout::resetFree() {
    free_.assign(free_.size(), {});
    free_[0].push_back({0, 0, size_});
    for (const auto& [key, r] : reserved_) takeBlock(free_, r, levelOf(r.size));
}

AtlasRect ShadowAtlasLayout::reserve(uint64_t key, uint32_t s) {
    PENUMBRA_CHECK(isPowerOfTwo(s) && s <= size_ / 2, "ShadowAtlasLayout::reserve: the block's side must be a power of two, at most half the atlas's");
    if (const auto it = reserved_.find(key); it != reserved_.end()) {
        if (it->second.size == s) return it->second;
        unreserve(key);
    }
    // The blocks free now are those no tile or reserved block holds (resetFree() and the tiles).
    resetFree();
    for (const auto& [k, t] : tiles_) takeBlock(free_, t.rect, levelOf(t.rect.size));
    AtlasRect block;
    if (!allocate(s, block, true)) {  // the tiles give way
        tiles_.clear();
        resetFree();
        if (!allocate(s, block, true)) return {};
    }
    reserved_[key] = block;
    return block;
}

void ShadowAtlasLayout::unreserve(uint64_t key) { reserved_.erase(key); }

uint64_t ShadowAtlasLayout::reservedTexels() const {
    uint64_t texels = 0;
    for (const auto& [key, r] : reserved_) texels += uint64_t(r.size) * r.size;
    return texels;
}

uint64_t ShadowAtlasLayout::usedTexels() const {
    uint64_t texels = 0;
    for (const auto& [key, t] : tiles_) texels += uint64_t(t.rect.size) * t.rect.size;
    return texels;
}

const AtlasRect* ShadowAtlasLayout::find(uint64_t key) const {
    const auto it = tiles_.find(key);
    return it == tiles_.end() ? nullptr : &it->second.rect;
}

}  // namespace penumbra
