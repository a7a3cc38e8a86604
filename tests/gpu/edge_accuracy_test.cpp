// Shadow edges at the size users render (1280x720) against the ray-cast reference's own view
// (docs/testing.md): the contact under the hovering slab, and proof that the accuracy targets see
// each fault they are meant to catch. Every fault is injected through a public knob or the
// test-only ShadowSettings::testLookupShiftTexels, and each test expects the targets to fail on
// the scenes named, printing the figures that failed.
#include <penumbra/builtin_scenes.h>
#include "extreme_scenes.h"
#include "shadow_accuracy.h"

#include <algorithm>
#include <functional>

using namespace penumbra;

namespace {

Scene hardBuiltin(const char* name) {
    Scene s = *builtinScene(name);
    for (Light& l : s.lights) l.radius = 0;  // hard: exact visibility is 0 or 1
    return s;
}

std::function<Scene()> sceneNamed(const std::string& name) {
    if (name == "hovering_slab") return test::hoveringSlab;
    if (name == "thin_wall") return test::thinWall;
    if (name == "deep_view") return test::deepView;
    if (name == "seam_room") return test::seamRoom;
    return [name] { return hardBuiltin(name.c_str()); };
}

// Renders each scene with `settings` and expects at least one missed target on each; when
// `needle` is given, one of the missed targets must start with it (the target meant to catch
// the fault, not a side effect).
void expectCaught(const std::string& fault, const ShadowSettings& settings, const std::vector<std::string>& scenes,
                  const std::string& needle = "") {
    for (const std::string& name : scenes) {
        tools::RenderRequest req;
        req.shadows = settings;
        const test::Judged j = test::judge(sceneNamed(name)(), fault + "_" + name, req);
        const auto missed = test::violations(j);
        std::printf("  %s on %s: %zu targets missed%s\n", fault.c_str(), name.c_str(), missed.size(), test::joined(missed).c_str());
        EXPECT_FALSE(missed.empty()) << fault << " passes every target on " << name;
        if (!needle.empty()) {
            EXPECT_TRUE(std::any_of(missed.begin(), missed.end(), [&](const std::string& m) { return m.rfind(needle, 0) == 0; }))
                << fault << " on " << name << " is not caught by '" << needle << "'" << test::joined(missed);
        }
    }
}

// The contact of a caster with the floor, along every image column that crosses the caster's
// lower outline onto the floor: walking down the column from the outline, where the shadow starts
// (the lit gap) and where that first shadow run ends, rendered (V < 0.5) and exact (the
// reference), each as a floor distance from the outline across the light's rays, in texels.
struct Contact {
    size_t columns = 0;
    std::vector<double> errors;  // per column, max(|gap error|, |end error|), texels
    double median = 0, p95 = 0;
};

Contact contactAlong(const test::Judged& j, uint32_t caster, uint32_t floor, const Light& light,
                     const reference::TexelGridAt& grid) {
    Contact c;
    const uint32_t w = j.frame.aov.width, h = j.frame.aov.height;
    const glm::dvec3 l = glm::normalize(light.direction);
    constexpr uint32_t kWalk = 200;  // pixels down the column
    for (uint32_t x = 0; x < w; ++x) {
        uint32_t y = 0;
        while (y + 1 < h && !(j.cmp.surfaces[size_t(y) * w + x].instance == caster &&
                              j.cmp.surfaces[size_t(y + 1) * w + x].instance == floor))
            ++y;
        if (y + 1 >= h) continue;
        const glm::dvec3 foot = j.cmp.surfaces[size_t(y + 1) * w + x].p;
        const double texel = grid(foot).texel;
        auto across = [&](const glm::dvec3& p) {
            const glm::dvec3 d = p - foot;
            return glm::length(d - l * glm::dot(d, l)) / texel;
        };
        // First shadow run from the outline: start (gap) and end, for rendered and exact.
        double gap[2] = {-1, -1}, end[2] = {-1, -1};
        bool done[2] = {false, false};
        for (uint32_t k = y + 1; k < std::min(h, y + 1 + kWalk); ++k) {
            const size_t i = size_t(k) * w + x;
            if (j.cmp.surfaces[i].instance != floor || j.cmp.exact[i] < 0) break;
            const bool shadow[2] = {j.frame.aov.normalVisibility[i * 4 + 3] < 0.5f, j.cmp.exact[i] < 0.5f};
            for (int r = 0; r < 2; ++r) {
                if (done[r]) continue;
                if (shadow[r] && gap[r] < 0) gap[r] = across(j.cmp.surfaces[i].p);
                if (shadow[r]) end[r] = across(j.cmp.surfaces[i].p);
                if (!shadow[r] && gap[r] >= 0) done[r] = true;
            }
        }
        if (gap[1] < 0 || !done[1]) continue;  // no exact shadow run beside the outline here
        ++c.columns;
        const double err = gap[0] < 0 ? 1e9 : std::max(std::abs(gap[0] - gap[1]), std::abs(end[0] - end[1]));
        c.errors.push_back(err);
    }
    std::vector<double> e = c.errors;
    std::sort(e.begin(), e.end());
    if (!e.empty()) {
        c.median = e[e.size() / 2];
        c.p95 = e[std::min(e.size() - 1, size_t(0.95 * double(e.size() - 1) + 0.5))];
    }
    return c;
}

// The hovering slab (2 mm above the floor, 5 cm thick) seen up close from both sides (35 cm away:
// a pixel is about half a texel of the map fitted to that view): from the shadow side the shadow starts at the slab and runs
// 5 cm out; from the sun side the camera sees 7 mm under the slab, lit for the first 2 mm under
// the edge (light passes through the gap), shadowed beyond. The contact is right within a
// texel: the median error at most half a texel, the 95th percentile at most one. Returns the
// missed targets.
std::vector<std::string> slabContact(const ShadowSettings& settings, const std::string& label) {
    Scene s = test::hoveringSlab();
    s.cameras = {test::lookAt({0.15, 0.10, 0.75}, {0.15, 0.0, 0.38}, 0.01, 10.0, 0.8),     // shadow side (+z)
                 test::lookAt({-0.15, 0.10, -0.75}, {-0.15, 0.0, -0.38}, 0.01, 10.0, 0.8)};  // sun side (-z)
    std::vector<std::string> missed;
    for (uint32_t cam = 0; cam < 2; ++cam) {
        tools::RenderRequest req;
        req.shadows = settings;
        req.camera = cam;
        const std::string name = label + (cam == 0 ? "_shadow_side" : "_sun_side");
        const test::Judged j = test::judge(s, name, req);
        if (!j.ok) return {"the slab did not render"};
        const auto camera = reference::CameraModel::of(s.cameras[cam], 1280, 720);
        const Contact c = contactAlong(j, 1, 0, s.lights[0], reference::texelGridOf(j.frame.shadow, s.lights[0], camera));
        std::printf("  %s: contact over %zu columns, error median %.3f p95 %.3f texels\n", name.c_str(), c.columns, c.median, c.p95);
        char buf[200];
        if (c.columns < 200) {
            std::snprintf(buf, sizeof buf, "%s: contact seen on %zu columns (< 200)", name.c_str(), c.columns);
            missed.push_back(buf);
        }
        if (c.median > 0.5 || c.p95 > 1.0) {
            std::snprintf(buf, sizeof buf, "%s: contact error median %.3f p95 %.3f texels (> 0.5, 1)", name.c_str(), c.median, c.p95);
            missed.push_back(buf);
        }
    }
    return missed;
}

}  // namespace

class EdgeAccuracy : public penumbra::test::GpuTest {};

TEST_F(EdgeAccuracy, TheGapUnderTheHoveringSlabIsRightWithinATexel) {
    const auto missed = slabContact(ShadowSettings{}, "slab");
    EXPECT_TRUE(missed.empty()) << test::joined(missed);
}

// Half a texel in each of the map's four directions, on a sun and a spot: the fitted edge shift.
TEST_F(EdgeAccuracy, SeesAHalfTexelLookupShift) {
    for (const glm::vec2 shift : {glm::vec2(0.5f, 0.0f), glm::vec2(-0.5f, 0.0f), glm::vec2(0.0f, 0.5f), glm::vec2(0.0f, -0.5f)}) {
        ShadowSettings s;
        s.testLookupShiftTexels = shift;
        char label[64];
        std::snprintf(label, sizeof label, "shift_%+.1f_%+.1f", double(shift.x), double(shift.y));
        expectCaught(label, s, {"default", "spotsoft"}, "edge shift");
    }
}

// No normal offset: acne on the sun, the spot and the cube map.
TEST_F(EdgeAccuracy, SeesAMissingNormalOffset) {
    ShadowSettings s;
    s.normalOffsetTexels = 0.0f;
    expectCaught("no_normal_offset", s, {"default", "spotsoft", "planar"});
}

// Four times the normal offset (2 texels): edges slide by 1.5 texels more than the documented
// offset explains, and the slab's contact opens.
TEST_F(EdgeAccuracy, SeesFourTimesTheNormalOffset) {
    ShadowSettings s;
    s.normalOffsetTexels = 2.0f;
    expectCaught("normal_offset_x4", s, {"default", "spotsoft", "hovering_slab"});
    EXPECT_FALSE(slabContact(s, "slab_normal_offset_x4").empty()) << "the contact check passes a 4x normal offset";
}

// A constant depth bias of 2000 steps: enough depth that shadows detach from their casters'
// contacts (peter-panning). Measured (docs/testing.md): on thin_wall (a point light's cube map)
// the edges move, edge p95 fails; on deep_view (a sun over a long view) the mismatches pass their
// bound. The leaks stay under their 0.05% target on both, so each scene names the target that
// must catch it.
TEST_F(EdgeAccuracy, SeesAHugeConstantBias) {
    ShadowSettings s;
    s.biasConstant = 2000.0f;
    expectCaught("bias_constant_2000", s, {"thin_wall"}, "edge p95");
    expectCaught("bias_constant_2000", s, {"deep_view"}, "mismatches");
}
