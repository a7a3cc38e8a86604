// The first picture: a lit cube on a plane rendered headless on lavapipe, read back and compared
// per pixel with analytic shading computed here in double precision (ray casts against the exact
// box and plane). Attached shadows: albedo x (ambient + light x max(N.L, 0)). Then the same view
// with the shadow map on, against exact cast-shadow visibility from a CPU ray cast.
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"

#include "image_io.h"
#include "offscreen.h"

#include <glm/gtc/matrix_inverse.hpp>

#include <cmath>
#include <optional>

using namespace penumbra;

namespace {

struct Hit {
    int surface = 0;  // 0 background, 1 plane, 2.. cube faces
    glm::dvec3 p{0}, n{0};
};

// Exact ray cast against the plane (y = 0, |x|,|z| <= 4) and the box [-0.5,0.5]x[0,1]x[-0.5,0.5].
Hit castScene(const glm::dvec3& o, const glm::dvec3& d, double tMin = 1e-9) {
    Hit best;
    double tBest = 1e300;
    // Box, slab method; the face is the axis of the entering slab.
    const glm::dvec3 lo(-0.5, 0.0, -0.5), hi(0.5, 1.0, 0.5);
    double t0 = -1e300, t1 = 1e300;
    int axis = -1;
    double sign = 0;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-300) {
            if (o[a] < lo[a] || o[a] > hi[a]) t0 = 1e300;
            continue;
        }
        double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        double s = -1;
        if (ta > tb) {
            std::swap(ta, tb);
            s = 1;
        }
        if (ta > t0) {
            t0 = ta;
            axis = a;
            sign = d[a] > 0 ? -1 : 1;
            (void)s;
        }
        t1 = std::min(t1, tb);
    }
    if (t0 <= t1 && t0 > tMin && axis >= 0) {
        tBest = t0;
        best.surface = 2 + axis * 2 + (sign > 0 ? 0 : 1);
        best.p = o + d * t0;
        best.n = glm::dvec3(0);
        best.n[axis] = sign;
    }
    if (std::abs(d.y) > 1e-300) {
        const double t = -o.y / d.y;
        const glm::dvec3 p = o + d * t;
        if (t > tMin && t < tBest && std::abs(p.x) <= 4 && std::abs(p.z) <= 4) {
            tBest = t;
            best.surface = 1;
            best.p = p;
            best.n = {0, o.y > 0 ? 1 : -1, 0};
        }
    }
    return best;
}

struct View {
    glm::dmat4 worldFromClip;
    glm::dvec3 eye;
    uint32_t w, h;
    Hit cast(double px, double py) const {
        const double x = px / w * 2 - 1, y = py / h * 2 - 1;
        glm::dvec4 a = worldFromClip * glm::dvec4(x, y, 0, 1), b = worldFromClip * glm::dvec4(x, y, 1, 1);
        const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
        return castScene(eye, glm::normalize(pb - pa));
    }
};

View makeView(const Scene& s, uint32_t w, uint32_t h) {
    const Camera& c = s.cameras[0];
    return {glm::inverse(projectionMatrix(c, double(w) / h) * viewMatrix(c)), c.position, w, h};
}

glm::dvec3 albedo(const Scene& s, int surface) {
    return glm::dvec3(s.materials[s.instances[surface == 1 ? 0 : 1].material].baseColor);
}

}  // namespace

class FirstPicture : public penumbra::test::GpuTest {};

TEST_F(FirstPicture, LitCubeOnPlaneMatchesAnalyticNdotL) {
    auto scene = builtinScene("cube_on_plane");
    ASSERT_TRUE(scene);
    tools::RenderRequest req;
    req.width = 320;
    req.height = 240;
    req.exposure = 1.0f;  // the analytic shading below uses the light's intensity as is
    req.shadows.enabled = false;
    auto frame = tools::renderOffscreen(test::device(), *scene, req);
    ASSERT_TRUE(frame) << frame.error().describe();
    ASSERT_TRUE(tools::writePng(test::outDir() + "/first_picture.png", tools::encodeSrgb(frame->linear)));

    const FrameView defaults;
    const Light& sun = scene->lights[0];
    const glm::dvec3 l = -glm::normalize(glm::dvec3(sun.direction));
    const View view = makeView(*scene, req.width, req.height);
    // Tolerance: 8-bit quantisation (0.5/255) plus float interpolation; stated as 2/255.
    const double tolerance = 2.0 / 255.0;
    double maxError = 0;
    size_t compared = 0, surfaces[8] = {};
    tools::Rgba8Image expectedImage = frame->linear;
    for (uint32_t y = 0; y < req.height; ++y) {
        for (uint32_t x = 0; x < req.width; ++x) {
            const Hit c = view.cast(x + 0.5, y + 0.5);
            bool edge = false;
            for (auto [dx, dy] : {std::pair{-0.6, -0.6}, {0.6, -0.6}, {-0.6, 0.6}, {0.6, 0.6}})
                edge |= view.cast(x + 0.5 + dx, y + 0.5 + dy).surface != c.surface;
            glm::dvec3 expected = glm::dvec3(defaults.clearColor);
            if (c.surface) {
                const double ndotl = std::max(glm::dot(c.n, l), 0.0);
                expected = albedo(*scene, c.surface) *
                           (glm::dvec3(defaults.ambient) + glm::dvec3(sun.color) * double(sun.intensity) * ndotl);
            }
            expected = glm::clamp(expected, 0.0, 1.0);
            const uint8_t* px = &frame->linear.pixels[(size_t(y) * req.width + x) * 4];
            for (int ch = 0; ch < 3; ++ch) expectedImage.pixels[(size_t(y) * req.width + x) * 4 + ch] = uint8_t(std::lround(expected[ch] * 255));
            if (edge) continue;
            ++compared;
            ++surfaces[c.surface];
            for (int ch = 0; ch < 3; ++ch) maxError = std::max(maxError, std::abs(px[ch] / 255.0 - expected[ch]));
        }
    }
    ASSERT_TRUE(tools::writePng(test::outDir() + "/first_picture_expected.png", tools::encodeSrgb(expectedImage)));
    std::printf("compared %zu pixels (plane %zu, background %zu), max error %.4f (tolerance %.4f)\n", compared,
                surfaces[1], surfaces[0], maxError, tolerance);
    EXPECT_GT(surfaces[1], 10000u);
    int facesSeen = 0;
    for (int f = 2; f < 8; ++f) facesSeen += surfaces[f] > 200;
    EXPECT_EQ(facesSeen, 3) << "three cube faces should face the camera";
    EXPECT_LE(maxError, tolerance);
}

TEST_F(FirstPicture, ShadowMapMatchesRayCastVisibilityOnThePlane) {
    auto scene = builtinScene("cube_on_plane");
    ASSERT_TRUE(scene);
    tools::RenderRequest req;
    req.width = 320;
    req.height = 240;
    req.exposure = 1.0f;  // the analytic shading below uses the light's intensity as is
    auto frame = tools::renderOffscreen(test::device(), *scene, req);
    ASSERT_TRUE(frame) << frame.error().describe();
    ASSERT_TRUE(tools::writePng(test::outDir() + "/first_picture_shadowed.png", tools::encodeSrgb(frame->linear)));
    const FrameView defaults;
    const Light& sun = scene->lights[0];
    const glm::dvec3 toLight = -glm::normalize(glm::dvec3(sun.direction));
    const View view = makeView(*scene, req.width, req.height);
    auto shadowed = [&](uint32_t x, uint32_t y) -> std::optional<bool> {
        const Hit h = view.cast(x + 0.5, y + 0.5);
        if (h.surface != 1) return std::nullopt;
        return castScene(h.p + h.n * 1e-9, toLight).surface != 0;
    };
    size_t acne = 0, leaks = 0, judged = 0, inShadow = 0;
    const double lit = (glm::dvec3(defaults.ambient) + glm::dvec3(sun.color) * glm::dot(glm::dvec3(0, 1, 0), toLight)).x * 0.8;
    const double dark = double(defaults.ambient.x) * 0.8;
    for (uint32_t y = 2; y + 2 < req.height; ++y) {
        for (uint32_t x = 2; x + 2 < req.width; ++x) {
            const auto s = shadowed(x, y);
            if (!s) continue;
            bool nearBoundary = false;  // at least 2 px from a true shadow boundary or another surface
            for (int dy = -2; dy <= 2 && !nearBoundary; ++dy)
                for (int dx = -2; dx <= 2 && !nearBoundary; ++dx) nearBoundary = shadowed(x + dx, y + dy) != s;
            if (nearBoundary) continue;
            ++judged;
            inShadow += *s;
            const double r = frame->linear.pixels[(size_t(y) * req.width + x) * 4] / 255.0;
            const bool renderedShadowed = r < 0.5 * (lit + dark);
            if (!*s && renderedShadowed) ++acne;
            if (*s && !renderedShadowed) ++leaks;
        }
    }
    std::printf("judged %zu plane pixels, %zu in shadow: acne %zu, leaks %zu\n", judged, inShadow, acne, leaks);
    EXPECT_GT(inShadow, 500u) << "the cube's shadow should be in view";
    EXPECT_EQ(acne, 0u);
    EXPECT_EQ(leaks, 0u);
}

// The AOV describes the frame: P where the camera ray through each pixel centre first meets the
// exact box and plane, N their normal toward the camera, A the coverage, and V the exact
// visibility toward the sun away from shadow boundaries (hard shadows, one compare).
TEST_F(FirstPicture, AovPositionNormalAndVisibilityMatchTheRayCast) {
    auto scene = builtinScene("cube_on_plane");
    ASSERT_TRUE(scene);
    tools::RenderRequest req;
    req.width = 320;
    req.height = 240;
    req.aov = true;
    req.shadows.filter = ShadowFilter::Hard;
    auto frame = tools::renderOffscreen(test::device(), *scene, req);
    ASSERT_TRUE(frame) << frame.error().describe();
    const View view = makeView(*scene, req.width, req.height);
    const glm::dvec3 toLight = -glm::normalize(glm::dvec3(scene->lights[0].direction));
    size_t covered = 0, coverageMismatch = 0, vMismatch = 0, vJudged = 0;
    double maxP = 0, maxN = 0;
    for (uint32_t y = 2; y + 2 < req.height; ++y) {
        for (uint32_t x = 2; x + 2 < req.width; ++x) {
            const Hit h = view.cast(x + 0.5, y + 0.5);
            bool edge = false;
            for (auto [dx, dy] : {std::pair{-1.0, 0.0}, {1.0, 0.0}, {0.0, -1.0}, {0.0, 1.0}})
                edge |= view.cast(x + 0.5 + dx, y + 0.5 + dy).surface != h.surface;
            const size_t i = (size_t(y) * req.width + x) * 4;
            const bool a = frame->aov.position[i + 3] > 0.5f;
            if (edge) continue;
            if (a != (h.surface != 0)) ++coverageMismatch;
            if (!a || !h.surface) continue;
            ++covered;
            const glm::dvec3 p(frame->aov.position[i], frame->aov.position[i + 1], frame->aov.position[i + 2]);
            const glm::dvec3 n(frame->aov.normalVisibility[i], frame->aov.normalVisibility[i + 1], frame->aov.normalVisibility[i + 2]);
            maxP = std::max(maxP, glm::length(p - h.p) / glm::length(h.p - view.eye));
            const glm::dvec3 towardEye = glm::dot(h.n, view.eye - h.p) > 0 ? h.n : -h.n;
            maxN = std::max(maxN, glm::length(n - towardEye));
            // V: exact hard visibility, judged 2 px away from any boundary of the true shadow.
            auto exactLit = [&](double px, double py) {
                const Hit q = view.cast(px, py);
                return q.surface && glm::dot(q.n, toLight) > 0 && castScene(q.p + q.n * 1e-9, toLight).surface == 0;
            };
            const bool lit = exactLit(x + 0.5, y + 0.5);
            bool boundary = false;
            for (int dy = -2; dy <= 2 && !boundary; ++dy)
                for (int dx = -2; dx <= 2 && !boundary; ++dx)
                    boundary = exactLit(x + 0.5 + dx, y + 0.5 + dy) != lit || view.cast(x + 0.5 + dx, y + 0.5 + dy).surface != h.surface;
            if (boundary) continue;
            ++vJudged;
            vMismatch += (frame->aov.normalVisibility[i + 3] >= 0.5f) != lit;
        }
    }
    std::printf("AOV: %zu covered pixels, max |dP|/distance %.2e, max |dN| %.2e, coverage mismatches %zu, "
                "V judged %zu mismatches %zu\n", covered, maxP, maxN, coverageMismatch, vJudged, vMismatch);
    EXPECT_GT(covered, 30000u);
    EXPECT_EQ(coverageMismatch, 0u);
    // Depth interpolation in float: a relative error of 1e-5 of the distance is ample, 1e-3 fails
    // on any misplaced pixel (one pixel spans about 3e-3 of the distance here).
    EXPECT_LT(maxP, 1e-3);
    EXPECT_LT(maxN, 1e-3);
    EXPECT_GT(vJudged, 20000u);
    EXPECT_EQ(vMismatch, 0u);
}
