// penumbra/virtual_shadow.h: virtual shadow maps for a directional light (after Unreal 5's): the
// CPU half, the clipmap, its page table and the physical page pool. ShadowPass::planVirtual
// (penumbra/shadow_pass.h) gives it its GPU half: the marking pass over the depth buffer, the
// page draws and the page table the lookup in penumbra_virtual.glsl reads (docs/shadow-maps.md,
// "Virtual shadow maps").
//
// The virtual map. `levels` clipmap levels, each a square in light space (x and y across the
// light's direction) centred on the camera: level l is `level0Extent * 2^l` world units wide and
// `pagesPerSide * pageTexels` texels (16384 by default), so its texels are twice level l - 1's. A
// point at distance d from the camera, seen through pixels of angle a, reads the finest level
// whose texels are no smaller than its pixel's footprint d a (one texel a pixel; coarser with
// `texelsPerPixel` below 1) and whose square still holds it (clamped to the last level): the
// texel size grows with d as a pixel's footprint does. Pages are named by their level and their global light-space coordinates (the
// page grid is fixed in light space, not in the window), so a camera that moves only shifts
// which pages the window holds: a page seen last frame keeps its contents. Depth is the light's
// orthographic depth over a range fixed from the scene's bounds, so it too stays put.
//
// The physical pool: `physicalPages` pages of pageTexels^2, laid out as a square grid in one
// depth image (the caller's; e.g. 32 x 32 pages of 128^2 in a 4096^2 image, 64 MiB at D32).
// update() takes this frame's requested pages (marked from the depth buffer: every pixel's page
// at its level) and the bounds of casters that moved; it keeps every resident page that is still
// valid, draws again the ones a moved caster touches, gives each requested page that is not
// resident a free physical page or the least recently requested one, and returns what to draw.
// A request the pool cannot hold (more pages requested this frame than exist) gets no page; the
// page table then points its texels at the finest coarser resident page that covers them.
//
// Ownership: plain values. Threads: one thread at a time per VirtualShadowMap.
// Failure: none at run time (a request that finds no room is counted in Stats::unserved); bad
// construction arguments are PENUMBRA_CHECKs.
#pragma once

#include <penumbra/scene.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace penumbra {

struct VirtualShadowInfo {
    uint32_t levels = 8;             // clipmap levels, 1..16
    double level0Extent = 8.0;       // world width of level 0's square (metres), > 0
    uint32_t pagesPerSide = 128;     // pages across a level, a power of two 4..512
    uint32_t pageTexels = 128;       // texels across a page, a power of two 16..1024
    uint32_t physicalPages = 1024;   // pages in the pool (a square number), 1..65536
    double texelsPerPixel = 1.0;     // texels across a pixel's footprint at most, (0, 16]
    friend bool operator==(const VirtualShadowInfo&, const VirtualShadowInfo&) = default;
};

// A page of the virtual map: its level and global light-space page coordinates.
struct VirtualPage {
    uint32_t level = 0;
    int32_t x = 0, y = 0;
    bool operator==(const VirtualPage&) const = default;
};

// std140 mirror of `PenumbraVirtual` in penumbra_virtual.glsl (glsl.contract.reflection checks the
// offsets): what a shader needs to find a camera-relative point's texel in the pool. Formed in
// double from the eye (VirtualShadowMap::uniforms), so world positions never reach the GPU.
struct VirtualShadowUniforms {
    static constexpr uint32_t kMaxLevels = 16;
    glm::mat4 lightFromWorld{1.0f};  // rotation only: camera-relative world -> light x, y, z
    // Per level: xy the eye's light-space x, y minus the level window's origin (world units),
    // z 1 / texel size (1/m), w texel size (m).
    glm::vec4 levels[kMaxLevels]{};
    glm::vec4 depth{0.0f};   // x the eye's depth 0..1 in the light's range, y 1 / range (1/m), z normal offset (texels), w strength
    glm::vec4 select{0.0f};  // x level 0's reach (m), y pixel angle / texelsPerPixel, z level 0's texel (m), w levels
    glm::uvec4 dims{0u};     // x pages per side, y texels per page, z pool side (pages), w levels
    glm::uvec4 pool{0u};     // xy the pool's first texel in the image it lives in (0, 0 own; a shadow atlas block's corner)
};
static_assert(sizeof(VirtualShadowUniforms) == 384);

// One page to draw this frame: its light clip matrix (world space, Vulkan clip, depth 0..1) and
// where it goes in the pool.
struct VirtualPageDraw {
    VirtualPage page;
    uint32_t physical = 0;          // index into the pool (row-major in its grid)
    glm::dmat4 clipFromWorld{1.0};
};

class VirtualShadowMap {
public:
    explicit VirtualShadowMap(const VirtualShadowInfo& info = {});

    // The light and the scene's bounds (casters and receivers): a new direction, or bounds that
    // leave the light's depth range, empty the pool (every page is drawn again); the range is
    // the bounds' with a tenth of their depth more each side, kept while the bounds fit in it.
    void setLight(const glm::dvec3& direction, const Bounds& scene);
    // The level a world point reads from a camera at `eye` whose pixels subtend `pixelAngle`
    // radians (vertical field of view / height), and its page there.
    uint32_t levelOf(const glm::dvec3& eye, const glm::dvec3& p, double pixelAngle) const;
    VirtualPage pageOf(uint32_t level, const glm::dvec3& p) const;
    // The window of level `level` around `eye`: its first page (x, y); it spans pagesPerSide.
    glm::ivec2 windowOrigin(uint32_t level, const glm::dvec3& eye) const;

    struct Stats {
        uint32_t requested = 0;    // distinct pages asked for this frame
        uint32_t cached = 0;       // of them, resident and valid: nothing to draw
        uint32_t drawn = 0;        // drawn this frame (new, or touched by a moved caster)
        uint32_t invalidated = 0;  // resident pages a moved caster touched
        uint32_t evicted = 0;      // resident pages given to another page
        uint32_t unserved = 0;     // requested pages the pool had no room for
        uint32_t resident = 0;     // resident pages after the update
    };
    // This frame: the pages its pixels need (duplicates allowed) and the world bounds of casters
    // that moved since the last frame (their old and new places). Returns the pages to draw;
    // stats() says what happened.
    std::vector<VirtualPageDraw> update(std::span<const VirtualPage> requested, std::span<const Bounds> moved);
    const Stats& stats() const { return stats_; }

    // The page table of level `level` for the window around `eye`: pagesPerSide^2 entries, row
    // by row from the window's origin, each the physical page that holds the page, or the
    // physical page of the finest coarser level that is resident there, with the level in the
    // top 8 bits (kNoPage: none).
    static constexpr uint32_t kNoPage = ~0u;
    std::vector<uint32_t> pageTable(uint32_t level, const glm::dvec3& eye) const;
    // Every level's page table at once, level 0 first (levels * pagesPerSide^2 entries into
    // `out`): each level from the one above it, in time linear in the entries (what the GPU
    // reads each frame; pageTable() is one level of it).
    void pageTables(const glm::dvec3& eye, std::span<uint32_t> out) const;
    // The block a shader reads the pool with, for a camera at `eye` (the origin of its
    // camera-relative space) whose pixels subtend `pixelAngle`; normalOffsetTexels and strength
    // as ShadowSettings has them.
    VirtualShadowUniforms uniforms(const glm::dvec3& eye, double pixelAngle, float normalOffsetTexels, float strength) const;
    // The side of the pool's square grid, in pages.
    uint32_t poolSide() const;

    // The light clip matrix of a page (its square, the light's fixed depth range).
    glm::dmat4 pageClip(const VirtualPage& page) const;
    // Light-space rectangles (x0, y0, x1, y1): of a world box (its eight corners'), and of a page.
    // A page meets a box when the two overlap (closed).
    glm::dvec4 lightRect(const Bounds& b) const;
    glm::dvec4 pageRect(const VirtualPage& page) const;
    // Forgets resident pages whose drawing never happened (the frame was dropped): their
    // physical pages are free again and a later request draws them.
    void drop(std::span<const VirtualPage> pages);
    // World size of a texel at `level`.
    double texelWorld(uint32_t level) const;
    bool resident(const VirtualPage& page) const { return residentPages_.count(key(page)) != 0; }
    const VirtualShadowInfo& info() const { return info_; }

private:
    static uint64_t key(const VirtualPage& p);
    double pageWorld(uint32_t level) const;
    glm::dvec2 toLight(const glm::dvec3& p) const;

    VirtualShadowInfo info_;
    glm::dmat4 lightView_{1.0};  // world to light space: x, y across the light, -z along it
    double nearDepth_ = 0, farDepth_ = 1;  // light-space depth range (along -z)
    bool haveLight_ = false;
    struct Resident {
        VirtualPage page;
        uint32_t physical = 0;
        uint64_t lastRequested = 0;
    };
    std::unordered_map<uint64_t, Resident> residentPages_;
    std::vector<uint32_t> freePages_;
    uint64_t frame_ = 0;
    Stats stats_;
};

}  // namespace penumbra
