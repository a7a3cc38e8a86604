// Virtual shadow maps, the CPU half (penumbra/virtual_shadow.h): the clipmap's levels and pages
// against hand-derived geometry, the page matrices against their squares, and the pool's
// caching, invalidation and eviction against what a page's contents depend on.
#include <penumbra/virtual_shadow.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>
#include <set>

using namespace penumbra;

namespace {

Bounds box(glm::dvec3 lo, glm::dvec3 hi) {
    Bounds b;
    b.add(lo);
    b.add(hi);
    return b;
}

const glm::dvec3 kSun = glm::normalize(glm::dvec3(-0.4, -1.0, -0.3));
const Bounds kScene = box({-500, -1, -500}, {500, 30, 500});

// What the marking pass does with a depth buffer, for a camera at `eye` looking along +x, 25
// degrees down, 60 degrees of vertical field at 640 x 360 over the ground (y = 0) out to 200 m:
// each pixel's ground point, at the level and page it reads.
constexpr double kFov = 1.0471975511965976, kPixelAngle = kFov / 360.0;
std::vector<VirtualPage> groundPages(const VirtualShadowMap& vsm, const glm::dvec3& eye) {
    const double pitch = -25.0 * 3.141592653589793 / 180.0;
    const glm::dvec3 f(std::cos(pitch), std::sin(pitch), 0.0), r(0.0, 0.0, 1.0), up = glm::cross(r, f);
    std::vector<VirtualPage> out;
    const double t = std::tan(kFov / 2);
    for (int y = 0; y < 360; ++y)
        for (int x = 0; x < 640; ++x) {
            const double sx = ((x + 0.5) / 640.0 * 2 - 1) * t * 640.0 / 360.0, sy = (1 - (y + 0.5) / 360.0 * 2) * t;
            const glm::dvec3 d = glm::normalize(f + r * sx + up * sy);
            if (d.y >= -1e-6) continue;  // sky
            const glm::dvec3 p = eye + d * (-eye.y / d.y);
            if (glm::length(p - eye) > 200.0) continue;
            out.push_back(vsm.pageOf(vsm.levelOf(eye, p, kPixelAngle), p));
        }
    return out;
}

}  // namespace

// A point's level is the finest whose texels cover its pixel's footprint and whose window holds
// it: one more per doubling of distance, and its page lies inside that level's window.
TEST(VirtualShadowMaps, EachPointReadsTheFinestLevelWhoseWindowHoldsIt) {
    VirtualShadowInfo info;
    VirtualShadowMap vsm(info);
    vsm.setLight(kSun, kScene);
    std::mt19937 rng(7);  // 32-bit results
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const glm::dvec3 eye(12.3, 1.7, -4.2);
    const double reach0 = info.level0Extent * (0.5 - 1.0 / info.pagesPerSide);
    for (int i = 0; i < 20000; ++i) {
        const glm::dvec3 dir = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
        const double d = std::exp2(u(rng) * 10.0) * reach0;  // 2^-10 .. 2^10 of level 0's reach
        const glm::dvec3 p = eye + dir * d;
        const uint32_t l = vsm.levelOf(eye, p, kPixelAngle);
        // The footprint d a against level 0's texel, and the window's reach, by hand.
        const double texel0 = info.level0Extent / (info.pagesPerSide * info.pageTexels);
        double want = 0;
        while (want < info.levels - 1 && (texel0 * std::exp2(want) < d * kPixelAngle || reach0 * std::exp2(want) < d)) want += 1;
        ASSERT_EQ(l, uint32_t(want)) << "distance " << d;
        EXPECT_GE(vsm.texelWorld(l) * (1 + 1e-12), std::min(d * kPixelAngle, vsm.texelWorld(info.levels - 1)));
        if (d > reach0 * std::exp2(double(info.levels - 1))) continue;  // beyond the coarsest level's window
        const VirtualPage page = vsm.pageOf(l, p);
        const glm::ivec2 o = vsm.windowOrigin(l, eye);
        EXPECT_GE(page.x, o.x);
        EXPECT_GE(page.y, o.y);
        EXPECT_LT(page.x, o.x + int32_t(info.pagesPerSide));
        EXPECT_LT(page.y, o.y + int32_t(info.pagesPerSide));
    }
    EXPECT_DOUBLE_EQ(vsm.texelWorld(3), 8.0 * info.level0Extent / (info.pagesPerSide * info.pageTexels));
}

// A page's clip matrix maps its own square to -1..1 and the scene's depth range into 0..1: the
// point it was named from lands inside it, the light's direction is its depth axis.
TEST(VirtualShadowMaps, APagesMatrixMapsItsSquareAndTheScenesDepth) {
    VirtualShadowMap vsm;
    vsm.setLight(kSun, kScene);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-400.0, 400.0);
    for (int i = 0; i < 2000; ++i) {
        const glm::dvec3 p(u(rng), std::abs(u(rng)) / 20.0, u(rng));
        const uint32_t level = uint32_t(i % 8);
        const glm::dvec4 c = vsm.pageClip(vsm.pageOf(level, p)) * glm::dvec4(p, 1.0);
        EXPECT_NEAR(c.w, 1.0, 1e-12);
        EXPECT_GE(c.x, -1.0 - 1e-9);
        EXPECT_LE(c.x, 1.0 + 1e-9);
        EXPECT_GE(c.y, -1.0 - 1e-9);
        EXPECT_LE(c.y, 1.0 + 1e-9);
        EXPECT_GT(c.z, 0.0);
        EXPECT_LT(c.z, 1.0);
        // Along the light, depth grows: a point 1 m further along kSun is deeper by 1 / range.
        const glm::dvec4 c2 = vsm.pageClip(vsm.pageOf(level, p)) * glm::dvec4(p + kSun * 1.0, 1.0);
        EXPECT_GT(c2.z, c.z);
        EXPECT_NEAR(c2.x, c.x, 1e-9);
        EXPECT_NEAR(c2.y, c.y, 1e-9);
    }
}

// The target: under a slowly moving camera (1 cm a frame over a ground seen to 200 m),
// at least 90% of each frame's pages are cached; the pages drawn are exactly the ones not
// resident before; a still camera draws none.
TEST(VirtualShadowMaps, ASlowCameraFindsNineTenthsOfItsPagesCached) {
    VirtualShadowInfo info;
    info.physicalPages = 4096;
    VirtualShadowMap vsm(info);
    vsm.setLight(kSun, kScene);
    glm::dvec3 eye(0.0, 1.8, 0.0);
    const auto first = vsm.update(groundPages(vsm, eye), {});
    EXPECT_EQ(first.size(), vsm.stats().requested);
    EXPECT_EQ(vsm.stats().unserved, 0u);
    double worst = 1.0;
    uint32_t drawnTotal = 0;
    for (int f = 0; f < 60; ++f) {
        eye += glm::dvec3(0.01, 0.0, 0.004);
        const std::vector<VirtualPage> want = groundPages(vsm, eye);
        std::set<std::tuple<uint32_t, int32_t, int32_t>> before;
        for (const VirtualPage& p : want)
            if (vsm.resident(p)) before.insert({p.level, p.x, p.y});
        const auto drawn = vsm.update(want, {});
        const auto& s = vsm.stats();
        worst = std::min(worst, double(s.cached) / double(s.requested));
        drawnTotal += s.drawn;
        EXPECT_EQ(s.cached + s.drawn, s.requested);
        for (const VirtualPageDraw& d : drawn) EXPECT_FALSE(before.count({d.page.level, d.page.x, d.page.y})) << "a cached page drawn again";
    }
    std::printf("slow camera: %u pages requested a frame, worst cached share %.4f, %u drawn over 60 frames\n", vsm.stats().requested,
                worst, drawnTotal);
    EXPECT_GE(worst, 0.90);
    vsm.update(groundPages(vsm, eye), {});
    EXPECT_EQ(vsm.stats().drawn, 0u) << "a still camera draws nothing";
}

// A moved caster redraws exactly the resident pages its light-space footprint meets (judged here
// by each page's own clip matrix: the caster's corners' box against -1..1), drops the stale ones
// no pixel asks for, and leaves every other page cached.
TEST(VirtualShadowMaps, AMovedCasterRedrawsOnlyThePagesItsShadowMeets) {
    VirtualShadowInfo info;
    info.physicalPages = 4096;
    VirtualShadowMap vsm(info);
    vsm.setLight(kSun, kScene);
    const glm::dvec3 eye(0.0, 1.8, 0.0);
    const std::vector<VirtualPage> want = groundPages(vsm, eye);
    vsm.update(want, {});
    const Bounds mover = box({6.0, 0.0, 1.0}, {6.5, 1.0, 1.5});
    std::set<std::tuple<uint32_t, int32_t, int32_t>> expected;
    for (const VirtualPage& p : want) {
        glm::dvec2 lo(1e300), hi(-1e300);
        for (int i = 0; i < 8; ++i) {
            const glm::dvec3 c((i & 1) ? mover.max.x : mover.min.x, (i & 2) ? mover.max.y : mover.min.y, (i & 4) ? mover.max.z : mover.min.z);
            const glm::dvec2 n(vsm.pageClip(p) * glm::dvec4(c, 1.0));
            lo = glm::min(lo, n);
            hi = glm::max(hi, n);
        }
        if (hi.x >= -1 && lo.x <= 1 && hi.y >= -1 && lo.y <= 1) expected.insert({p.level, p.x, p.y});
    }
    ASSERT_FALSE(expected.empty());
    const auto drawn = vsm.update(want, std::span(&mover, 1));
    std::set<std::tuple<uint32_t, int32_t, int32_t>> got;
    for (const VirtualPageDraw& d : drawn) got.insert({d.page.level, d.page.x, d.page.y});
    EXPECT_EQ(got, expected);
    EXPECT_EQ(vsm.stats().cached + vsm.stats().drawn, vsm.stats().requested);
    // The same move with the pages not asked for: they are dropped, not kept stale.
    vsm.update({}, std::span(&mover, 1));
    for (const auto& [l, x, y] : expected) EXPECT_FALSE(vsm.resident({l, x, y}));
}

// A full pool gives the least recently requested pages to new ones, never a page this frame
// asks for; requests beyond the pool go unserved; a new light direction empties it.
TEST(VirtualShadowMaps, AFullPoolEvictsTheLeastRecentlyRequestedPages) {
    VirtualShadowInfo info;
    info.physicalPages = 16;
    VirtualShadowMap vsm(info);
    vsm.setLight(kSun, kScene);
    auto pages = [](int32_t from, int32_t count) {
        std::vector<VirtualPage> out;
        for (int32_t i = 0; i < count; ++i) out.push_back({0, from + i, 0});
        return out;
    };
    vsm.update(pages(0, 8), {});   // frame 1: 0..7
    vsm.update(pages(8, 8), {});   // frame 2: 8..15 (pool full)
    vsm.update(pages(0, 4), {});   // frame 3: 0..3 again: cached
    EXPECT_EQ(vsm.stats().cached, 4u);
    const auto drawn = vsm.update(pages(100, 4), {});  // frame 4: four new pages
    EXPECT_EQ(drawn.size(), 4u);
    EXPECT_EQ(vsm.stats().evicted, 4u);
    for (int32_t x = 4; x < 8; ++x) EXPECT_FALSE(vsm.resident({0, x, 0})) << "pages 4..7 were requested longest ago";
    for (int32_t x : {0, 1, 2, 3, 8, 15, 100, 103}) EXPECT_TRUE(vsm.resident({0, x, 0})) << x;
    vsm.update(pages(200, 20), {});
    EXPECT_EQ(vsm.stats().unserved, 4u) << "20 pages asked of a pool of 16";
    vsm.setLight(glm::dvec3(0.0, -1.0, 0.1), kScene);
    EXPECT_FALSE(vsm.resident({0, 200, 0}));
    vsm.update(pages(0, 2), {});
    EXPECT_EQ(vsm.stats().drawn, 2u);
}

// Where a page is not resident, the page table points at the finest coarser page over it.
TEST(VirtualShadowMaps, ThePageTableFallsBackToTheFinestResidentCoarserPage) {
    VirtualShadowInfo info;
    info.pagesPerSide = 16;
    VirtualShadowMap vsm(info);
    vsm.setLight(kSun, kScene);
    const glm::dvec3 eye(0.3, 1.0, 0.2);
    const VirtualPage fine = vsm.pageOf(0, eye), coarse = vsm.pageOf(2, eye);
    const auto drawn = vsm.update(std::vector<VirtualPage>{fine, coarse}, {});
    ASSERT_EQ(drawn.size(), 2u);
    const std::vector<uint32_t> table = vsm.pageTable(0, eye);
    const glm::ivec2 o = vsm.windowOrigin(0, eye);
    for (uint32_t j = 0; j < 16; ++j)
        for (uint32_t i = 0; i < 16; ++i) {
            const int32_t x = o.x + int32_t(i), y = o.y + int32_t(j);
            const uint32_t e = table[j * 16 + i];
            if (x == fine.x && y == fine.y) {
                EXPECT_EQ(e, drawn[0].physical);
            } else if (int32_t(std::floor(x / 4.0)) == coarse.x && int32_t(std::floor(y / 4.0)) == coarse.y) {
                EXPECT_EQ(e, drawn[1].physical | (2u << 24)) << i << "," << j;
            } else {
                EXPECT_EQ(e, VirtualShadowMap::kNoPage) << i << "," << j;
            }
        }
}

// Every level's table at once (what the GPU reads) against the definition, entry by entry: the
// physical page of the finest resident page over it, found by walking up the levels.
TEST(VirtualShadowMaps, EveryLevelsTableIsTheFinestResidentPageOverEachEntry) {
    VirtualShadowInfo info;
    info.levels = 6;
    info.pagesPerSide = 16;
    info.physicalPages = 256;
    VirtualShadowMap vsm(info);
    vsm.setLight(kSun, kScene);
    const glm::dvec3 eye(3.7, 1.2, -8.1);
    std::mt19937 rng(7);  // 32-bit results
    std::vector<VirtualPage> asked;
    for (int k = 0; k < 200; ++k) {
        const uint32_t l = uint32_t(rng()) % info.levels;
        const glm::ivec2 o = vsm.windowOrigin(l, eye);
        asked.push_back({l, o.x + int32_t(uint32_t(rng()) % 16), o.y + int32_t(uint32_t(rng()) % 16)});
    }
    std::map<std::tuple<uint32_t, int32_t, int32_t>, uint32_t> physical;
    for (const VirtualPageDraw& d : vsm.update(asked, {})) physical[{d.page.level, d.page.x, d.page.y}] = d.physical;
    std::vector<uint32_t> tables(size_t(info.levels) * 256);
    vsm.pageTables(eye, tables);
    size_t fallbacks = 0;
    for (uint32_t l = 0; l < info.levels; ++l) {
        const glm::ivec2 o = vsm.windowOrigin(l, eye);
        for (uint32_t j = 0; j < 16; ++j)
            for (uint32_t i = 0; i < 16; ++i) {
                uint32_t expected = VirtualShadowMap::kNoPage;
                for (uint32_t up = l; up < info.levels && expected == VirtualShadowMap::kNoPage; ++up) {
                    const int shift = int(up - l);
                    const auto it = physical.find({up, int32_t(std::floor((o.x + int32_t(i)) / std::ldexp(1.0, shift))),
                                                   int32_t(std::floor((o.y + int32_t(j)) / std::ldexp(1.0, shift)))});
                    if (it != physical.end()) expected = it->second | (up << 24);
                }
                fallbacks += expected != VirtualShadowMap::kNoPage && (expected >> 24) != l;
                EXPECT_EQ(tables[(size_t(l) * 16 + j) * 16 + i], expected) << "level " << l << " entry " << i << "," << j;
            }
    }
    EXPECT_GT(fallbacks, 50u);  // the case the walk exists for is exercised
}

// The shader's block (VirtualShadowUniforms, in float) finds the same page and depth as the
// double-precision planner for camera-relative points, here 10 km from the origin: each point's
// window texel at its level lies in the page pageOf() names, and its depth is pageClip()'s.
TEST(VirtualShadowMaps, TheShadersBlockAddressesThePlannersPagesFarFromTheOrigin) {
    VirtualShadowInfo info;
    info.levels = 12;
    VirtualShadowMap vsm(info);
    const glm::dvec3 eye(10000.3, 2.0, -9999.7);
    vsm.setLight(kSun, box(eye - glm::dvec3(3000, 10, 3000), eye + glm::dvec3(3000, 40, 3000)));
    const VirtualShadowUniforms u = vsm.uniforms(eye, kPixelAngle, 0.5f, 1.0f);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int k = 0; k < 5000; ++k) {
        const double reach = std::ldexp(1.0, int(uint32_t(rng()) % 11));
        const glm::dvec3 p = eye + glm::dvec3(unit(rng), 0.01 * unit(rng), unit(rng)) * reach;
        const uint32_t l = vsm.levelOf(eye, p, kPixelAngle);
        const glm::vec3 rel(p - eye);
        const glm::vec3 lp = glm::vec3(u.lightFromWorld * glm::vec4(rel, 0.0f));
        const glm::vec2 t = (glm::vec2(lp) + glm::vec2(u.levels[l])) * u.levels[l].z;
        const VirtualPage page = vsm.pageOf(l, p);
        const glm::ivec2 o = vsm.windowOrigin(l, eye);
        // Within a thousandth of a texel of the page the planner names (float rounding at edges).
        const double fx = double(t.x) / info.pageTexels - (page.x - o.x), fy = double(t.y) / info.pageTexels - (page.y - o.y);
        EXPECT_GT(fx, -1e-3 / info.pageTexels) << k;
        EXPECT_LT(fx, 1.0 + 1e-3 / info.pageTexels) << k;
        EXPECT_GT(fy, -1e-3 / info.pageTexels) << k;
        EXPECT_LT(fy, 1.0 + 1e-3 / info.pageTexels) << k;
        const double depth = double(u.depth.x) - double(lp.z) * double(u.depth.y);
        const glm::dvec4 clip = vsm.pageClip(page) * glm::dvec4(p, 1.0);
        EXPECT_NEAR(depth, clip.z, 1e-6) << k;
    }
}
