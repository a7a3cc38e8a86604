// The shadow atlas's layout (penumbra/shadow_atlas.h), checked by geometry: tiles are powers of
// two inside the atlas and never overlap, important requests are served first, sizes change
// with hysteresis, and unchanged requests keep their rectangles.
#include <penumbra/shadow_atlas.h>

#include <gtest/gtest.h>

#include <random>

using namespace penumbra;

namespace {
void expectDisjointInside(const std::vector<Placement>& ps, uint32_t atlas) {
    for (size_t i = 0; i < ps.size(); ++i) {
        const AtlasRect& a = ps[i].rect;
        if (!a.size) continue;
        EXPECT_EQ(a.size & (a.size - 1), 0u) << "power of two";
        EXPECT_EQ(a.x % a.size, 0u) << "aligned to its size";
        EXPECT_EQ(a.y % a.size, 0u);
        EXPECT_LE(a.x + a.size, atlas);
        EXPECT_LE(a.y + a.size, atlas);
        for (size_t j = i + 1; j < ps.size(); ++j) {
            const AtlasRect& b = ps[j].rect;
            if (!b.size) continue;
            const bool apart = a.x + a.size <= b.x || b.x + b.size <= a.x || a.y + a.size <= b.y || b.y + b.size <= a.y;
            EXPECT_TRUE(apart) << "tiles " << i << " and " << j << " overlap";
        }
    }
}
}  // namespace

TEST(ShadowAtlas, RandomRequestsNeverOverlapAndFillWhatFits) {
    std::mt19937 rng(7);
    ShadowAtlasLayout atlas(4096, 64, 1, 1);
    for (int frame = 0; frame < 200; ++frame) {
        std::vector<AtlasRequest> rs;
        const int n = 1 + int(rng() % 80);
        for (int k = 0; k < n; ++k) rs.push_back({uint64_t(rng() % 100), 32u + uint32_t(rng() % 3000), float(rng() % 1000)});
        std::sort(rs.begin(), rs.end(), [](auto& a, auto& b) { return a.key < b.key; });
        rs.erase(std::unique(rs.begin(), rs.end(), [](auto& a, auto& b) { return a.key == b.key; }), rs.end());
        const auto ps = atlas.update(rs);
        ASSERT_EQ(ps.size(), rs.size());
        expectDisjointInside(ps, 4096);
        uint64_t texels = 0;
        for (const Placement& p : ps) texels += uint64_t(p.rect.size) * p.rect.size;
        EXPECT_EQ(atlas.usedTexels(), texels);
        EXPECT_LE(texels, uint64_t(4096) * 4096);
        // Whoever got nothing was less important than everyone who got the smallest tile or more.
        for (const Placement& p : ps) {
            if (p.rect.size) continue;
            const float pr = rs[size_t(&p - ps.data())].priority;
            for (size_t j = 0; j < ps.size(); ++j)
                if (ps[j].rect.size) {
                    EXPECT_GE(rs[j].priority, pr) << "a less important request took the place";
                }
        }
    }
}

TEST(ShadowAtlas, TheMostImportantAreServedInFullAndTheRestDegrade) {
    ShadowAtlasLayout atlas(2048, 64, 1, 1);
    // Five lights wanting 1024^2 in a 2048^2 atlas (room for four): the least important halves.
    std::vector<AtlasRequest> rs;
    for (uint64_t k = 0; k < 5; ++k) rs.push_back({k, 1024, float(10 - k)});
    const auto ps = atlas.update(rs);
    expectDisjointInside(ps, 2048);
    uint32_t full = 0;
    for (size_t k = 0; k < 4; ++k) full += ps[k].rect.size == 1024;
    EXPECT_EQ(full, 3u) << "three of the four most important keep 1024^2; the fourth shares its quadrant";
    EXPECT_EQ(ps[0].rect.size, 1024u);
    EXPECT_LT(ps[4].rect.size, 1024u);
    EXPECT_GT(ps[4].rect.size, 0u);
    EXPECT_NE(ps[4].reason.find("the atlas is full"), std::string::npos) << ps[4].reason;
}

TEST(ShadowAtlas, UnchangedRequestsKeepTheirTilesAndSizesMoveWithHysteresis) {
    ShadowAtlasLayout atlas(4096, 64, /*growFrames=*/4, /*shrinkFrames=*/6);
    std::vector<AtlasRequest> rs{{1, 512, 2}, {2, 256, 1}};
    const auto first = atlas.update(rs);
    for (int f = 0; f < 10; ++f) {
        const auto again = atlas.update(rs);
        for (size_t i = 0; i < rs.size(); ++i) {
            EXPECT_EQ(again[i].rect.x, first[i].rect.x);
            EXPECT_EQ(again[i].rect.y, first[i].rect.y);
            EXPECT_EQ(again[i].rect.size, first[i].rect.size);
            EXPECT_FALSE(again[i].moved);
        }
    }
    // Light 1 now wants 1024: it grows only on the 4th frame in a row.
    rs[0].wantedSize = 1024;
    for (int f = 1; f <= 4; ++f) {
        const auto p = atlas.update(rs);
        EXPECT_EQ(p[0].rect.size, f < 4 ? 512u : 1024u) << "frame " << f;
        EXPECT_EQ(p[0].moved, f == 4);
    }
    // A flicker between 1024 and 512 every other frame never shrinks it.
    for (int f = 0; f < 20; ++f) {
        rs[0].wantedSize = f % 2 ? 1024 : 512;
        EXPECT_EQ(atlas.update(rs)[0].rect.size, 1024u) << "frame " << f;
    }
    // Wanting less for 6 frames in a row shrinks it.
    rs[0].wantedSize = 512;
    for (int f = 1; f <= 6; ++f) EXPECT_EQ(atlas.update(rs)[0].rect.size, f < 6 ? 1024u : 512u) << "frame " << f;
    // A request that stops is freed: its space is there for others.
    const auto alone = atlas.update({{2, 256, 1}});
    EXPECT_EQ(atlas.usedTexels(), uint64_t(256) * 256);
    EXPECT_EQ(alone[0].rect.size, 256u);
}

// A reserved block (a virtual shadow map's pool) is never tiled: random requests around a 2048^2
// block reserved before any tile and a 512^2 block reserved while the tiles fill the atlas (they
// give way and are placed anew), then the large block given back: the tiles may use it again.
TEST(ShadowAtlas, ReservedBlocksAreNeverTiledAndTheTilesKeepTheRest) {
    std::mt19937 rng(11);
    const uint32_t side = 4096;
    ShadowAtlasLayout atlas(side, 64, 1, 1);
    const AtlasRect pool = atlas.reserve(1, 2048);
    ASSERT_EQ(pool.size, 2048u);
    EXPECT_EQ(atlas.reserve(1, 2048), pool) << "the same key and size keep their block";
    EXPECT_EQ(atlas.reservedTexels(), uint64_t(2048) * 2048);
    AtlasRect small{};
    bool reusedTheFreedBlock = false;
    for (int frame = 0; frame < 200; ++frame) {
        if (frame == 50) {
            small = atlas.reserve(2, 512);
            ASSERT_EQ(small.size, 512u);
        }
        if (frame == 150) atlas.unreserve(1);
        std::vector<AtlasRequest> rs;
        const int n = 1 + int(rng() % 60);
        for (int k = 0; k < n; ++k) rs.push_back({uint64_t(rng() % 100), 32u + uint32_t(rng() % 3000), float(rng() % 1000)});
        std::sort(rs.begin(), rs.end(), [](auto& a, auto& b) { return a.key < b.key; });
        rs.erase(std::unique(rs.begin(), rs.end(), [](auto& a, auto& b) { return a.key == b.key; }), rs.end());
        const auto ps = atlas.update(rs);
        std::vector<Placement> all = ps;
        if (frame < 150) all.push_back({~0ull, pool, 2048, false, {}});
        if (frame >= 50) all.push_back({~1ull, small, 512, false, {}});
        expectDisjointInside(all, side);
        EXPECT_LE(atlas.usedTexels(), uint64_t(side) * side - atlas.reservedTexels());
        if (frame == 50) {
            for (const Placement& p : ps)
                if (p.rect.size) {
                    EXPECT_TRUE(p.moved) << "a tile placed after the tiles gave way is drawn again";
                }
        }
        if (frame >= 150)
            for (const Placement& p : ps) {
                const AtlasRect& a = p.rect;
                reusedTheFreedBlock |= a.size && a.x < pool.x + pool.size && pool.x < a.x + a.size && a.y < pool.y + pool.size &&
                                       pool.y < a.y + a.size;
            }
    }
    EXPECT_TRUE(reusedTheFreedBlock) << "the block given back is tiled again";
    EXPECT_EQ(atlas.reservedTexels(), uint64_t(512) * 512);
    // No room: a block the other reserved blocks leave no space for.
    ShadowAtlasLayout full(1024, 64, 1, 1);
    for (uint64_t k = 0; k < 4; ++k) EXPECT_EQ(full.reserve(k, 512).size, 512u);
    EXPECT_EQ(full.reserve(9, 512).size, 0u);
}
