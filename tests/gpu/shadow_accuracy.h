// Shared by the shadow accuracy tests (docs/testing.md): render a scene with AOVs, judge it
// against the ray-cast reference's own camera rays (reference::compareWithReference), measure its
// shadow edges (reference::measureEdges), write the frame and a comparison picture to the build
// tree, and list every target the frame misses (violations()), so that a test can expect none at
// the defaults and a fault-injection test can expect the ones its fault must trip.
#pragma once

#include "gpu_fixture.h"

#include "offscreen.h"
#include "reference.h"

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace penumbra::test {

struct Judged {
    bool ok = false;
    std::string name;
    tools::RenderResult frame;
    reference::Comparison cmp;
    bool edgesMeasured = false;    // hard light with a map
    reference::EdgeMetrics edges;
};

struct JudgeOptions {
    uint32_t width = 1280, height = 720;  // the size users render (issue 19)
    int softSamples = 64;
    // The normal offset the edge fit attributes to the technique by design (EdgeOptions): the
    // documented default, whatever the frame used, so that a wrong offset shows as a shift.
    double documentedNormalOffset = 0.5;
    // The scene the reference casts its rays against, when the test built the truth itself (a
    // posed glTF file placed again by the test's own code); default: the rendered scene.
    const Scene* truth = nullptr;
};

// The targets at the default settings, and why each is where it is (docs/testing.md).
struct Targets {
    size_t acne = 0;                // exactly lit, 2 px from any exact boundary (sub-pixel checked), yet V < 0.5
    double leakFraction = 0.0005;   // of judged pixels: the reverse
    double meanAbsError = 0.01;     // catches partial acne (V 0.75 on a lit wall) the 0.5 threshold misses
    // Mismatched pixels per exact edge pixel: an edge within half a pixel everywhere mismatches at
    // most a quarter of the pixels on either side of it; where a texel covers k > 1 pixels the
    // edge's own half texel is k / 2 pixels, so the bound is a quarter times max(1, k).
    double mismatchPerEdgePixel = 0.25;
    // Edge distance in the coarser of a texel and a pixel: the median within half, the 95th
    // percentile within one and a half.
    double edgeMedian = 0.5, edgeP95 = 1.5;
    // 2D maps, where the edges in view run in enough directions (conditioning >= 0.1): the fitted
    // slide of the lookup, after the normal offset's own, within a quarter texel.
    double shiftTexels = 0.25, minConditioning = 0.1;
    // The AOV against the reference camera: pixels it describes wrongly (not ties), of covered.
    double aovMismatchFraction = 1e-4;
    size_t minShadowed = 50;        // shadows must be in view, or the frame proves nothing
};

// A picture of the comparison: grey lit, dark shadowed (exact), red where V says lit but the light
// is blocked, blue where V says shadowed but the light is visible, light grey where not judged.
inline tools::Rgba8Image comparisonPicture(const Judged& j) {
    const uint32_t w = j.frame.aov.width, h = j.frame.aov.height;
    tools::Rgba8Image img{w, h, std::vector<uint8_t>(size_t(w) * h * 4, 255)};
    for (size_t i = 0; i < j.cmp.exact.size(); ++i) {
        uint8_t* px = &img.pixels[i * 4];
        const float e = j.cmp.exact[i];
        if (e < 0) {
            px[0] = px[1] = px[2] = 230;
            continue;
        }
        const bool lit = e >= 0.5f, v = j.frame.aov.normalVisibility[i * 4 + 3] >= 0.5f;
        px[0] = px[1] = px[2] = lit ? 170 : 60;
        if (v && !lit) px[0] = 255, px[1] = px[2] = 0;
        if (!v && lit) px[2] = 255, px[0] = px[1] = 0;
    }
    return img;
}

inline Judged judge(const Scene& scene, const std::string& name, const tools::RenderRequest& base, const JudgeOptions& o = {}) {
    Judged j;
    j.name = name;
    tools::RenderRequest req = base;
    req.width = o.width;
    req.height = o.height;
    req.aov = true;
    auto frame = tools::renderOffscreen(device(), scene, req);
    EXPECT_TRUE(frame) << name << ": " << (frame ? "" : frame.error().describe());
    if (!frame) return j;
    j.frame = std::move(*frame);
    const Scene& truth = o.truth ? *o.truth : scene;
    auto casters = reference::RayCaster::create(truth, true);
    auto everything = reference::RayCaster::create(truth, false);
    EXPECT_TRUE(casters && everything) << name;
    if (!casters || !everything) return j;
    const Light& light = scene.lights[req.light];
    const auto camera = reference::CameraModel::of(scene.cameras[req.camera], req.width, req.height);
    reference::CompareOptions co;
    co.softSamples = o.softSamples;
    const bool soft = (light.type == LightType::Directional ? light.angularRadius : light.radius) > 0;
    const bool mapped = !soft && j.frame.shadow.rendered;
    if (mapped) co.grid = reference::texelGridOf(j.frame.shadow, light, camera, double(req.shadows.cascadeBlend));
    j.cmp = reference::compareWithReference(j.frame.aov, **casters, **everything, camera, light, co);
    if (mapped) {
        reference::EdgeOptions eo;
        eo.normalOffsetTexels = o.documentedNormalOffset;
        j.edges = reference::measureEdges(j.cmp, j.frame.aov, **casters, **everything, camera, light, co.grid, eo);
        j.edgesMeasured = true;
    }
    const std::string stem = outDir() + "/accuracy_" + name;
    (void)tools::writePng(stem + ".png", tools::encodeSrgb(j.frame.linear));
    (void)tools::writePng(stem + "_compare.png", comparisonPicture(j));
    std::printf("%-24s %ux%u %s\n  exact edge pixels %zu, %s\n  %s\n", name.c_str(), req.width, req.height,
                j.cmp.metrics.describe().c_str(), j.cmp.exactEdgePixels, j.cmp.aov.describe().c_str(),
                j.edgesMeasured ? j.edges.describe().c_str() : "edges not measured");
    j.ok = true;
    return j;
}

// Every target `j` misses, each a line naming the target and the figure.
inline std::vector<std::string> violations(const Judged& j, const Targets& t = {}) {
    std::vector<std::string> out;
    if (!j.ok) return {"the frame did not render or could not be judged"};
    char buf[256];
    // A macro, not a lambda, so that -Wformat checks every format against its arguments.
#define PENUMBRA_TARGET(failed, ...)                          \
    do {                                                      \
        if (failed) {                                         \
            std::snprintf(buf, sizeof buf, __VA_ARGS__);      \
            out.push_back(buf);                               \
        }                                                     \
    } while (false)
    const reference::ShadowMetrics& m = j.cmp.metrics;
    const reference::AovAgreement& a = j.cmp.aov;
    PENUMBRA_TARGET(m.judged < 1000, "judged %zu pixels (< 1000)", m.judged);
    PENUMBRA_TARGET(m.shadowed < t.minShadowed, "shadowed %zu pixels (< %zu): no shadow in view", m.shadowed,
                    t.minShadowed);
    PENUMBRA_TARGET(double(a.mismatches()) > t.aovMismatchFraction * double(a.referenceCovered),
                    "AOV wrong on %zu pixels (> %.4f%% of %zu)", a.mismatches(), t.aovMismatchFraction * 100,
                    a.referenceCovered);
    PENUMBRA_TARGET(m.acne > t.acne, "acne %zu (> %zu)", m.acne, t.acne);
    PENUMBRA_TARGET(m.leakFraction > t.leakFraction, "leaks %.4f%% (> %.4f%%)", m.leakFraction * 100,
                    t.leakFraction * 100);
    PENUMBRA_TARGET(!(m.meanAbsError < t.meanAbsError), "mean abs error %.4f (>= %.4f)", m.meanAbsError, t.meanAbsError);
    const reference::EdgeMetrics& e = j.edges;
    const bool measured = j.edgesMeasured;
    const double perEdge = t.mismatchPerEdgePixel * std::max(1.0, measured ? e.medianPixelsPerTexel : 1.0);
    PENUMBRA_TARGET(double(m.mismatches) > perEdge * double(j.cmp.exactEdgePixels),
                    "mismatches %zu (> %.2f x %zu exact edge pixels)", m.mismatches, perEdge, j.cmp.exactEdgePixels);
    PENUMBRA_TARGET(measured && e.samples < 100, "edge samples %zu (< 100)", e.samples);
    PENUMBRA_TARGET(measured && e.medianAbsCoarser > t.edgeMedian, "edge median %.3f (> %.2f texel or pixel)",
                    e.medianAbsCoarser, t.edgeMedian);
    PENUMBRA_TARGET(measured && e.p95AbsCoarser > t.edgeP95, "edge p95 %.3f (> %.2f texel or pixel)", e.p95AbsCoarser,
                    t.edgeP95);
    const bool map2D = j.frame.shadow.type != LightType::Point;
    PENUMBRA_TARGET(measured && map2D && e.conditioning >= t.minConditioning && glm::length(e.shiftTexels) > t.shiftTexels,
                    "edge shift (%+.3f, %+.3f) texels (|.| > %.2f)", e.shiftTexels.x, e.shiftTexels.y, t.shiftTexels);
#undef PENUMBRA_TARGET
    return out;
}

// Where the first few acne and leak pixels are, for the failure message.
inline std::string whereWrong(const Judged& j, size_t count = 5) {
    std::string s;
    char buf[200];
    for (const auto& [label, list] : {std::pair{"acne", &j.cmp.acnePixels}, {"leak", &j.cmp.leakPixels}})
        for (size_t k = 0; k < list->size() && k < count; ++k) {
            const size_t i = (*list)[k];
            const reference::SurfaceSample& p = j.cmp.surfaces[i];
            std::snprintf(buf, sizeof buf, "\n    %s pixel (%zu, %zu): instance %u at (%.4f, %.4f, %.4f), normal (%.2f, %.2f, %.2f), V %.3f",
                          label, i % j.frame.aov.width, i / j.frame.aov.width, p.instance, p.p.x, p.p.y, p.p.z, p.n.x, p.n.y, p.n.z,
                          double(j.frame.aov.normalVisibility[i * 4 + 3]));
            s += buf;
        }
    return s;
}

inline std::string joined(const std::vector<std::string>& lines) {
    std::string s;
    for (const std::string& l : lines) s += "\n    " + l;
    return s;
}

}  // namespace penumbra::test
