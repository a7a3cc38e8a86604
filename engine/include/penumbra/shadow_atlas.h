// penumbra/shadow_atlas.h: where every shadowed light's maps live: tiles of one square depth image
// (after Godot's shadow atlas: power-of-two tiles, each light's size chosen each frame from what it
// covers on screen, moved only when its size class changes). This is the CPU half: a buddy
// allocator over the atlas with hysteresis and a priority order. ShadowPass places its atlas
// lights' tiles with it (ShadowLightRequest::atlas, penumbra/shadow_pass.h), after choosing each
// light's side so that the tiles' areas fit.
//
// Each frame the host asks for a tile per key (a light's face or cascade) with the
// size it wants and a priority; update() keeps every tile whose size class holds, gives the rest
// tiles most important first, halving a request that does not fit until it does (down to
// minTile), and leaves a request that still does not fit without a tile (`Placement::reason`).
// Size classes change with hysteresis: a tile grows only once its key has wanted the larger class
// for `growFrames` frames in a row, and shrinks at once only when it must (space), else after
// `shrinkFrames` frames; so a light whose coverage hovers on a boundary keeps its tile.
//
// A block may be reserved for something that is not a light's tile (a virtual shadow map's page
// pool, ShadowPass::planVirtual with VirtualShadowRequest::poolInAtlas): reserve() takes a
// power-of-two square out of the atlas until unreserve(); update() never places a tile over it and
// budgets the tiles in the area left.
//
// Ownership: plain values. Threads: one thread at a time per ShadowAtlasLayout.
// Failure: none at run time; a request that gets no tile says why. Bad construction arguments
// (a size that is not a power of two, minTile above size) are PENUMBRA_CHECKs.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace penumbra {

struct AtlasRect {
    uint32_t x = 0, y = 0, size = 0;  // texels; size 0: no tile
    bool operator==(const AtlasRect&) const = default;
};

struct AtlasRequest {
    uint64_t key = 0;         // stable: a light id and a face or cascade
    uint32_t wantedSize = 0;  // texels per side; rounded up to a power of two, clamped to the atlas
    float priority = 0;       // larger first (screen coverage, distance)
};

struct Placement {
    uint64_t key = 0;
    AtlasRect rect;           // size 0: no tile this frame
    uint32_t wantedSize = 0;  // after rounding
    bool moved = false;       // a new rectangle this frame (its contents must be rendered)
    std::string reason;       // when it got less than it wanted, or nothing
};

class ShadowAtlasLayout {
public:
    // `size`: texels per side of the atlas (a power of two); `minTile`: the smallest tile.
    ShadowAtlasLayout(uint32_t size, uint32_t minTile = 64, uint32_t growFrames = 8, uint32_t shrinkFrames = 30);

    // This frame's requests (keys absent are freed). Returns one placement per request, in the
    // requests' order.
    std::vector<Placement> update(const std::vector<AtlasRequest>& requests);

    // A block of `size` texels a side (a power of two, at most half the atlas's side) for `key`,
    // as far from the origin as is free (tiles pack from the origin), until unreserve(key), the same block again when the key holds one of that size. When the
    // tiles placed leave no such block free, they are all given up (the next update() places them
    // anew, `moved`). Returns the block, or size 0 when the other reserved blocks leave no room.
    AtlasRect reserve(uint64_t key, uint32_t size);
    void unreserve(uint64_t key);

    uint32_t size() const { return size_; }
    uint64_t usedTexels() const;      // the tiles placed by the last update()
    uint64_t reservedTexels() const;  // the blocks reserve() holds
    const AtlasRect* find(uint64_t key) const;

private:
    struct Tile {
        AtlasRect rect;
        uint32_t grow = 0, shrink = 0;  // consecutive frames wanting a larger / smaller class
    };
    uint32_t levelOf(uint32_t size) const;  // 0: the whole atlas
    // The lowest free block that holds `size`; `last`: the highest, at its far corner.
    bool allocate(uint32_t size, AtlasRect& out, bool last = false);
    void release(const AtlasRect& r);
    void resetFree();  // every block free but the reserved ones

    uint32_t size_, minTile_, growFrames_, shrinkFrames_;
    std::vector<std::vector<AtlasRect>> free_;  // per level: free blocks
    std::map<uint64_t, Tile> tiles_;
    std::map<uint64_t, AtlasRect> reserved_;
};

// The next power of two at or above `v` (v >= 1).
uint32_t nextPowerOfTwo(uint32_t v);

}  // namespace penumbra
