#include <penumbra/result.h>
#include <penumbra/virtual_shadow.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <unordered_set>

namespace penumbra {

VirtualShadowMap::VirtualShadowMap(const VirtualShadowInfo& info) : info_(info) {
    PENUMBRA_CHECK(info.levels >= 1 && info.levels <= 16, "VirtualShadowInfo::levels must be in 1..16");
    PENUMBRA_CHECK(info.level0Extent > 0 && std::isfinite(info.level0Extent), "VirtualShadowInfo::level0Extent must be positive");
    PENUMBRA_CHECK(std::has_single_bit(info.pagesPerSide) && info.pagesPerSide >= 4 && info.pagesPerSide <= 512,
                   "VirtualShadowInfo::pagesPerSide must be a power of two in 4..512");
    PENUMBRA_CHECK(std::has_single_bit(info.pageTexels) && info.pageTexels >= 16 && info.pageTexels <= 1024,
                   "VirtualShadowInfo::pageTexels must be a power of two in 16..1024");
    PENUMBRA_CHECK(info.texelsPerPixel > 0 && info.texelsPerPixel <= 16, "VirtualShadowInfo::texelsPerPixel must be in (0, 16]");
    const auto side = uint32_t(std::lround(std::sqrt(double(info.physicalPages))));
    PENUMBRA_CHECK(info.physicalPages >= 1 && info.physicalPages <= 65536 && side * side == info.physicalPages,
                   "VirtualShadowInfo::physicalPages must be a square number in 1..65536");
    freePages_.reserve(info.physicalPages);
    for (uint32_t i = info.physicalPages; i-- > 0;) freePages_.push_back(i);  // page 0 is taken first
}

uint64_t VirtualShadowMap::key(const VirtualPage& p) {
    return (uint64_t(p.level) << 56) ^ (uint64_t(uint32_t(p.x) & 0x0fffffffu) << 28) ^ uint64_t(uint32_t(p.y) & 0x0fffffffu);
}

double VirtualShadowMap::pageWorld(uint32_t level) const {
    return std::ldexp(info_.level0Extent, int(level)) / double(info_.pagesPerSide);
}

double VirtualShadowMap::texelWorld(uint32_t level) const { return pageWorld(level) / double(info_.pageTexels); }

glm::dvec2 VirtualShadowMap::toLight(const glm::dvec3& p) const { return glm::dvec2(lightView_ * glm::dvec4(p, 1.0)); }

void VirtualShadowMap::setLight(const glm::dvec3& direction, const Bounds& scene) {
    PENUMBRA_CHECK(glm::length(direction) > 0 && std::isfinite(glm::length(direction)), "VirtualShadowMap::setLight: no direction");
    const glm::dvec3 forward = glm::normalize(direction);
    const glm::dvec3 up = std::abs(forward.y) < 0.99 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    const glm::dmat4 view = glm::lookAt(glm::dvec3(0.0), forward, up);
    double nearDepth = 0, farDepth = 1;
    if (!scene.empty()) {
        nearDepth = 1e300;
        farDepth = -1e300;
        for (int i = 0; i < 8; ++i) {
            const glm::dvec3 c((i & 1) ? scene.max.x : scene.min.x, (i & 2) ? scene.max.y : scene.min.y, (i & 4) ? scene.max.z : scene.min.z);
            const double d = -(view * glm::dvec4(c, 1.0)).z;
            nearDepth = std::min(nearDepth, d);
            farDepth = std::max(farDepth, d);
        }
        // Bounds that still fit the range keep it (and the pages): a moving caster changes the
        // scene's bounds every frame. A range that must grow takes a tenth more room each side.
        if (haveLight_ && view == lightView_ && nearDepth >= nearDepth_ && farDepth <= farDepth_) return;
        const double margin = std::max(0.1 * (farDepth - nearDepth), 1e-6 * std::max(std::abs(nearDepth), std::abs(farDepth)));
        nearDepth -= margin;
        farDepth += margin;
    }
    if (haveLight_ && view == lightView_ && nearDepth == nearDepth_ && farDepth == farDepth_) return;
    lightView_ = view;
    nearDepth_ = nearDepth;
    farDepth_ = farDepth;
    haveLight_ = true;
    for (const auto& [k, r] : residentPages_) freePages_.push_back(r.physical);  // every page is stale
    residentPages_.clear();
}

uint32_t VirtualShadowMap::levelOf(const glm::dvec3& eye, const glm::dvec3& p, double pixelAngle) const {
    // Level l's window reaches at least (pagesPerSide / 2 - 1) pages from the eye's page; its
    // texels are texelWorld(0) 2^l.
    const double reach0 = info_.level0Extent * (0.5 - 1.0 / double(info_.pagesPerSide));
    const double d = glm::length(p - eye);
    const double window = d > reach0 ? std::ceil(std::log2(d / reach0)) : 0.0;
    const double footprint = d * pixelAngle / info_.texelsPerPixel;
    const double texel = footprint > texelWorld(0) ? std::ceil(std::log2(footprint / texelWorld(0))) : 0.0;
    const double l = std::max(window, texel);
    return uint32_t(std::clamp(std::isfinite(l) ? l : 0.0, 0.0, double(info_.levels - 1)));
}

VirtualPage VirtualShadowMap::pageOf(uint32_t level, const glm::dvec3& p) const {
    const glm::dvec2 lp = toLight(p) / pageWorld(level);
    return {level, int32_t(std::floor(lp.x)), int32_t(std::floor(lp.y))};
}

glm::ivec2 VirtualShadowMap::windowOrigin(uint32_t level, const glm::dvec3& eye) const {
    const VirtualPage e = pageOf(level, eye);
    const int32_t half = int32_t(info_.pagesPerSide / 2);
    return {e.x - half, e.y - half};
}

glm::dmat4 VirtualShadowMap::pageClip(const VirtualPage& page) const {
    const double w = pageWorld(page.level);
    const double x0 = double(page.x) * w, y0 = double(page.y) * w;
    // Light space to Vulkan clip: x, y of the page's square to -1..1, depth near..far to 0..1.
    glm::dmat4 m(1.0);
    m[0][0] = 2.0 / w;
    m[1][1] = 2.0 / w;
    m[2][2] = -1.0 / (farDepth_ - nearDepth_);
    m[3][0] = -1.0 - 2.0 * x0 / w;
    m[3][1] = -1.0 - 2.0 * y0 / w;
    m[3][2] = -nearDepth_ / (farDepth_ - nearDepth_);
    return m * lightView_;
}

glm::dvec4 VirtualShadowMap::lightRect(const Bounds& b) const {
    glm::dvec2 lo(1e300), hi(-1e300);
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 c((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
        const glm::dvec2 l = toLight(c);
        lo = glm::min(lo, l);
        hi = glm::max(hi, l);
    }
    return {lo.x, lo.y, hi.x, hi.y};
}

glm::dvec4 VirtualShadowMap::pageRect(const VirtualPage& page) const {
    const double w = pageWorld(page.level);
    const double x0 = double(page.x) * w, y0 = double(page.y) * w;
    return {x0, y0, x0 + w, y0 + w};
}

void VirtualShadowMap::drop(std::span<const VirtualPage> pages) {
    for (const VirtualPage& p : pages)
        if (auto it = residentPages_.find(key(p)); it != residentPages_.end()) {
            freePages_.push_back(it->second.physical);
            residentPages_.erase(it);
        }
}

std::vector<VirtualPageDraw> VirtualShadowMap::update(std::span<const VirtualPage> requested, std::span<const Bounds> moved) {
    PENUMBRA_CHECK(haveLight_, "VirtualShadowMap::update: call setLight() first");
    ++frame_;
    stats_ = {};
    // A moved caster stales every resident page its light-space rectangle meets.
    std::unordered_set<uint64_t> stale;
    std::vector<glm::dvec4> movedRects;
    for (const Bounds& b : moved)
        if (!b.empty()) movedRects.push_back(lightRect(b));
    for (const auto& [k, r] : residentPages_) {
        const glm::dvec4 page = pageRect(r.page);
        for (const glm::dvec4& m : movedRects)
            if (m.z >= page.x && m.x <= page.z && m.w >= page.y && m.y <= page.w) {
                stale.insert(k);
                break;
            }
    }
    stats_.invalidated = uint32_t(stale.size());
    // The distinct requests: resident ones are kept (and drawn again if stale), the rest wait.
    std::unordered_set<uint64_t> seen;
    std::vector<VirtualPage> missing;
    std::vector<VirtualPageDraw> draws;
    for (const VirtualPage& p : requested) {
        PENUMBRA_CHECK(p.level < info_.levels, "VirtualShadowMap::update: a page's level is out of range");
        const uint64_t k = key(p);
        if (!seen.insert(k).second) continue;
        ++stats_.requested;
        auto it = residentPages_.find(k);
        if (it == residentPages_.end()) {
            missing.push_back(p);
            continue;
        }
        it->second.lastRequested = frame_;
        if (stale.erase(k)) draws.push_back({p, it->second.physical, pageClip(p)});
        else ++stats_.cached;
    }
    // Stale pages nobody asked for are dropped: their contents are wrong.
    for (uint64_t k : stale) {
        freePages_.push_back(residentPages_.at(k).physical);
        residentPages_.erase(k);
    }
    // New pages: free physical pages first, then the least recently requested resident ones.
    std::vector<std::pair<uint64_t, uint64_t>> victims;  // (last requested, key)
    if (missing.size() > freePages_.size())
        for (const auto& [k, r] : residentPages_)
            if (r.lastRequested < frame_) victims.emplace_back(r.lastRequested, k);
    std::sort(victims.begin(), victims.end());
    size_t nextVictim = 0;
    for (const VirtualPage& p : missing) {
        uint32_t physical = 0;
        if (!freePages_.empty()) {
            physical = freePages_.back();
            freePages_.pop_back();
        } else if (nextVictim < victims.size()) {
            const uint64_t v = victims[nextVictim++].second;
            physical = residentPages_.at(v).physical;
            residentPages_.erase(v);
            ++stats_.evicted;
        } else {
            ++stats_.unserved;
            continue;
        }
        residentPages_[key(p)] = {p, physical, frame_};
        draws.push_back({p, physical, pageClip(p)});
    }
    stats_.drawn = uint32_t(draws.size());
    stats_.resident = uint32_t(residentPages_.size());
    return draws;
}

std::vector<uint32_t> VirtualShadowMap::pageTable(uint32_t level, const glm::dvec3& eye) const {
    PENUMBRA_CHECK(level < info_.levels, "VirtualShadowMap::pageTable: level out of range");
    std::vector<uint32_t> all(size_t(info_.levels) * info_.pagesPerSide * info_.pagesPerSide);
    pageTables(eye, all);
    const size_t n2 = size_t(info_.pagesPerSide) * info_.pagesPerSide;
    return {all.begin() + ptrdiff_t(level * n2), all.begin() + ptrdiff_t((level + 1) * n2)};
}

void VirtualShadowMap::pageTables(const glm::dvec3& eye, std::span<uint32_t> out) const {
    const uint32_t n = info_.pagesPerSide;
    const size_t n2 = size_t(n) * n;
    PENUMBRA_CHECK(out.size() == n2 * info_.levels, "VirtualShadowMap::pageTables: the table needs levels * pagesPerSide^2 entries");
    std::vector<glm::ivec2> origins(info_.levels);
    for (uint32_t l = 0; l < info_.levels; ++l) origins[l] = windowOrigin(l, eye);
    // Coarsest first: a level starts as the level above it (the page over each of its pages,
    // whose coordinates halve, floor), then takes its own resident pages.
    for (uint32_t l = info_.levels; l-- > 0;) {
        uint32_t* table = out.data() + l * n2;
        if (l + 1 == info_.levels) {
            std::fill(table, table + n2, kNoPage);
        } else {
            const uint32_t* above = out.data() + (l + 1) * n2;
            for (uint32_t j = 0; j < n; ++j)
                for (uint32_t i = 0; i < n; ++i) {
                    const int32_t px = ((origins[l].x + int32_t(i)) >> 1) - origins[l + 1].x;
                    const int32_t py = ((origins[l].y + int32_t(j)) >> 1) - origins[l + 1].y;
                    const bool inside = px >= 0 && py >= 0 && px < int32_t(n) && py < int32_t(n);
                    table[size_t(j) * n + i] = inside ? above[size_t(py) * n + size_t(px)] : kNoPage;
                }
        }
        for (const auto& [k, r] : residentPages_) {
            if (r.page.level != l) continue;
            const int32_t i = r.page.x - origins[l].x, j = r.page.y - origins[l].y;
            if (i >= 0 && j >= 0 && i < int32_t(n) && j < int32_t(n)) table[size_t(j) * n + size_t(i)] = r.physical | (l << 24);
        }
    }
}

uint32_t VirtualShadowMap::poolSide() const { return uint32_t(std::lround(std::sqrt(double(info_.physicalPages)))); }

VirtualShadowUniforms VirtualShadowMap::uniforms(const glm::dvec3& eye, double pixelAngle, float normalOffsetTexels, float strength) const {
    VirtualShadowUniforms u;
    glm::dmat4 rotation = lightView_;
    rotation[3] = glm::dvec4(0, 0, 0, 1);
    u.lightFromWorld = glm::mat4(rotation);
    const glm::dvec3 eyeLight = glm::dvec3(lightView_ * glm::dvec4(eye, 1.0));
    for (uint32_t l = 0; l < info_.levels; ++l) {
        const glm::ivec2 o = windowOrigin(l, eye);
        const double page = pageWorld(l);
        u.levels[l] = glm::vec4(float(eyeLight.x - double(o.x) * page), float(eyeLight.y - double(o.y) * page), float(1.0 / texelWorld(l)),
                                float(texelWorld(l)));
    }
    const double range = farDepth_ - nearDepth_;
    u.depth = glm::vec4(float((-eyeLight.z - nearDepth_) / range), float(1.0 / range), normalOffsetTexels, strength);
    u.select = glm::vec4(float(info_.level0Extent * (0.5 - 1.0 / double(info_.pagesPerSide))), float(pixelAngle / info_.texelsPerPixel),
                         float(texelWorld(0)), float(info_.levels));
    u.dims = glm::uvec4(info_.pagesPerSide, info_.pageTexels, poolSide(), info_.levels);
    return u;
}

}  // namespace penumbra
