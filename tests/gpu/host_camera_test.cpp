// Integration style c (docs/embedding.md): the host's own camera matrices. The forward renderer
// draws with a reversed-Z projection with an infinite far plane and sub-pixel jitter, the
// shadows are planned for exactly that frustum, and the result is judged against the CPU ray-cast
// reference (Embree) at the same targets as the standard projection: acne 0, leaks at most 0.05%
// of the judged pixels, mean error below 0.01.
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"

#include "offscreen.h"
#include "reference.h"

#include <cmath>

using namespace penumbra;

namespace {

// Reversed-Z, infinite far plane (depth = znear / z), Vulkan y down, jitter in pixels.
glm::dmat4 reversedInfinite(const Camera& c, uint32_t w, uint32_t h, double jx, double jy) {
    const double f = 1.0 / std::tan(c.yfov * 0.5), aspect = double(w) / h;
    glm::dmat4 p(0.0);
    p[0][0] = f / aspect;
    p[1][1] = -f;
    p[2][3] = -1.0;
    p[3][2] = c.znear;
    p[2][0] = 2.0 * jx / w;
    p[2][1] = 2.0 * jy / h;
    return p;
}

}  // namespace

class HostCamera : public penumbra::test::GpuTest {};

TEST_F(HostCamera, ReversedInfiniteJitteredProjectionMatchesTheRayCast) {
    for (const char* name : {"default", "cube_on_plane", "spotsoft", "far"}) {
        Scene s = *builtinScene(name);
        for (Light& l : s.lights) l.radius = 0;  // hard: exact visibility is 0 or 1
        const Camera& cam = s.cameras[0];
        tools::RenderRequest req;
        req.width = 320;
        req.height = 180;
        req.aov = true;
        req.reversedDepth = true;
        ViewMatrices m;
        m.viewFromWorld = viewMatrix(cam);
        m.clipFromView = reversedInfinite(cam, req.width, req.height, 0.31, -0.27);
        m.maxShadowDistance = cam.zfar;
        req.matrices = m;
        auto frame = tools::renderOffscreen(test::device(), s, req);
        ASSERT_TRUE(frame) << name << ": " << frame.error().describe();
        auto caster = reference::RayCaster::create(s);
        ASSERT_TRUE(caster);
        const reference::ShadowMetrics metrics = reference::compareVisibility(frame->aov, **caster, s.lights[0]);
        std::printf("%-10s reversed-Z infinite, jittered: %s\n", name, metrics.describe().c_str());
        (void)tools::writePng(test::outDir() + "/host_camera_" + std::string(name) + ".png", tools::encodeSrgb(frame->linear));
        EXPECT_GT(metrics.judged, 1000u) << name;
        EXPECT_GT(metrics.shadowed, 100u) << name << ": shadows should be in view";
        EXPECT_EQ(metrics.acne, 0u) << name << ": " << metrics.describe();
        EXPECT_LE(metrics.leakFraction, 0.0005) << name << ": " << metrics.describe();
        EXPECT_LT(metrics.meanAbsError, 0.01) << name << ": " << metrics.describe();
        // The picture is the host's projection's: each AOV position is the first surface its own
        // pixel's ray meets, the ray cast here from the camera basis and the off-axis, jittered
        // frustum parameters (not from the matrices). A renderer that dropped the jitter (0.3 px,
        // about 1.4e-3 of the distance here) or kept the farther surface (a wrong depth test)
        // fails the 3e-4 tolerance.
        auto everything = reference::RayCaster::create(s, false);
        ASSERT_TRUE(everything);
        const glm::dvec3 fwd = glm::normalize(cam.target - cam.position);
        const glm::dvec3 right = glm::normalize(glm::cross(fwd, cam.up)), up = glm::cross(right, fwd);
        const glm::dmat4& p = m.clipFromView;
        size_t compared = 0, onRay = 0;
        for (uint32_t py = 0; py < req.height; ++py) {
            for (uint32_t px = 0; px < req.width; ++px) {
                const size_t i = (size_t(py) * req.width + px) * 4;
                if (frame->aov.position[i + 3] < 0.5f) continue;
                const double nx = 2.0 * (px + 0.5) / req.width - 1.0, ny = 2.0 * (py + 0.5) / req.height - 1.0;
                // Clip of view (vx, vy, -1): x = p00 vx - p20, y = p11 vy - p21, w = 1 (p11 < 0: y down).
                const double vx = (nx + p[2][0]) / p[0][0], vy = (ny + p[2][1]) / p[1][1];
                const glm::dvec3 dir = glm::normalize(fwd + right * vx + up * vy);
                const auto hit = (*everything)->intersect(cam.position, dir);
                if (!hit) continue;
                const glm::dvec3 exact = cam.position + dir * hit->t;
                // Camera-relative as rendered, plus the origin in double: precise 100 km out too.
                const glm::dvec3 got = frame->aov.origin + glm::dvec3(frame->aov.relative[i], frame->aov.relative[i + 1],
                                                                      frame->aov.relative[i + 2]);
                ++compared;
                onRay += glm::length(got - exact) <= 3e-4 * hit->t;
            }
        }
        EXPECT_GT(compared, size_t(req.width) * req.height / 4) << name;
        EXPECT_GE(double(onRay), 0.99 * double(compared)) << name << ": " << onRay << " of " << compared
                                                           << " AOV positions on their pixel's ray";
        std::printf("%-10s %zu of %zu AOV positions on their own pixel's jittered ray (3e-4 of the distance)\n", name, onRay,
                    compared);
    }
}
