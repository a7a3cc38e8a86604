// Shadow planning against hand-derived geometry: fits that enclose what the view sees, texel
// snapping under sub-texel camera motion, the Vulkan cube-face table, split schemes, and the
// lights that must get no map.
#include <penumbra/builtin_scenes.h>
#include <penumbra/shadows.h>

#include <glm/gtc/matrix_transform.hpp>

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

using namespace penumbra;

namespace {
// A box instance of mesh 0 (a unit cube) at `c`, scaled to `size`.
void addBoxInstance(Scene& s, glm::dvec3 c, glm::dvec3 size) {
    MeshInstance inst;
    inst.worldFromObject = glm::scale(glm::translate(glm::dmat4(1.0), c), size);
    s.instances.push_back(inst);
}

ShadowScene sceneOf(const Scene& s) {
    ShadowScene out;
    for (const MeshInstance& inst : s.instances) {
        out.receivers.add(s.instanceBounds(inst));
        out.casters.add(s.instanceBounds(inst));
    }
    return out;
}
}  // namespace

// Every receiver point the camera can see lies inside (x, y and depth) the cascade its view depth
// selects, and inside the next one too where the main pass blends them (the last cascadeBlend of
// each cascade, penumbraShadow2D()). What the camera sees is decided here from the Camera's own
// fields (position, target, up, yfov, aspect), not from the planner's frustum: a grid of points
// over the receivers' bounds, kept where they project inside the view.
namespace {
// Checks one view (see the test below); returns the number of points checked and blended.
std::pair<size_t, size_t> expectCascadesCover(const Scene& s, uint32_t cascades, uint32_t W, uint32_t H) {
    const ShadowScene ss = sceneOf(s);
    ShadowSettings settings;
    settings.cascades = cascades;
    const ShadowPlan plan = planShadow(s.lights[0], ss, s.cameras[0], W, H, settings, true);
    EXPECT_TRUE(plan.rendered) << plan.reason;
    if (!plan.rendered) return {0, 0};
    EXPECT_EQ(plan.layers, cascades);
    for (uint32_t i = 1; i < plan.layers; ++i) EXPECT_GT(plan.splits[i], plan.splits[i - 1]);
    EXPECT_LT(plan.texelWorld[0], plan.texelWorld[plan.layers - 1]) << "the first cascade's texels are the finest";
    // Depth: every receiver corner inside every cascade (the depth range spans the whole scene).
    const Bounds& b = ss.receivers;
    for (uint32_t c = 0; c < plan.layers; ++c)
        for (int i = 0; i < 8; ++i) {
            const glm::dvec3 p((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
            const glm::dvec4 clip = plan.clipFromWorld[c] * glm::dvec4(p, 1.0);
            EXPECT_GE(clip.z, 0.0) << "cascade " << c << " corner " << i;
            EXPECT_LE(clip.z, 1.0) << "cascade " << c << " corner " << i;
        }
    // x and y: the visible points, by the camera's own fields: a grid over the receivers' top
    // faces (the floor, the boxes' tops) and up through their height, kept where they project
    // inside the view between its near and far planes.
    const Camera& cam = s.cameras[0];
    const glm::dvec3 fwd = glm::normalize(cam.target - cam.position), right = glm::normalize(glm::cross(fwd, cam.up)),
                     up = glm::cross(right, fwd);
    const double tanY = std::tan(cam.yfov * 0.5), aspect = double(W) / H;
    size_t checked = 0, blended = 0, failed = 0;
    auto inside = [&](uint32_t c, const glm::dvec3& p) {
        const glm::dvec4 clip = plan.clipFromWorld[c] * glm::dvec4(p, 1.0);
        return std::abs(clip.x) <= 1.0 && std::abs(clip.y) <= 1.0 && clip.z >= 0.0 && clip.z <= 1.0;
    };
    for (const MeshInstance& inst : s.instances) {
        const Bounds ib = s.instanceBounds(inst);
        constexpr int kSteps = 96;
        for (int ix = 0; ix <= kSteps; ++ix)
            for (int iz = 0; iz <= kSteps; ++iz) {
                const glm::dvec3 p(ib.min.x + (ib.max.x - ib.min.x) * ix / kSteps, ib.max.y, ib.min.z + (ib.max.z - ib.min.z) * iz / kSteps);
                const glm::dvec3 v = p - cam.position;
                const double depth = glm::dot(v, fwd);
                if (depth <= cam.znear || depth > cam.zfar) continue;
                const double x = glm::dot(v, right) / (depth * tanY * aspect), y = glm::dot(v, up) / (depth * tanY);
                if (std::abs(x) > 1 || std::abs(y) > 1) continue;
                uint32_t c = 0;
                while (c + 1 < plan.layers && depth > plan.splits[c]) ++c;
                if (!inside(c, p) && failed++ < 5) ADD_FAILURE() << "point (" << p.x << ", " << p.y << ", " << p.z << ") depth " << depth << " outside cascade " << c;
                const double start = c == 0 ? 0.0 : plan.splits[c - 1];
                const double blendStart = plan.splits[c] - (plan.splits[c] - start) * double(settings.cascadeBlend);
                if (c + 1 < plan.layers && depth > blendStart) {
                    if (!inside(c + 1, p) && failed++ < 5)
                        ADD_FAILURE() << "blended point (" << p.x << ", " << p.y << ", " << p.z << ") depth " << depth << " outside cascade " << c + 1;
                    ++blended;
                }
                ++checked;
            }
    }
    EXPECT_EQ(failed, 0u) << s.name << ": visible points outside the cascade that shades them";
    return {checked, blended};
}

// A camera with near 0.01 m and far 1 km over a 2 km ground (tools/common/extreme_scenes.h's
// deep_view): four cascades, each far narrower than the scene.
Scene deepView() {
    Scene s;
    s.name = "deep_view";
    s.meshes.push_back(makeBox({0.5f, 0.5f, 0.5f}));
    s.materials.push_back(Material{});
    auto box = [&](glm::dvec3 c, glm::dvec3 size) { addBoxInstance(s, c, size); };
    box({0, -0.5, 0}, {2000, 1.0, 2000});
    for (int i = 0; i < 8; ++i) {
        const double d = 2.0 * std::pow(2.2, i);
        box({0.3 * d, d * 0.05, -d}, glm::dvec3(d * 0.1));
    }
    Light sun = defaultSun();
    const double e = glm::radians(35.0), a = glm::radians(60.0);
    sun.direction = -glm::dvec3(std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a));
    s.lights.push_back(sun);
    Camera c;
    c.position = {0.0, 1.6, 1.0};
    c.target = {0.6, 0.0, -8.0};
    c.znear = 0.01;
    c.zfar = 1000.0;
    c.yfov = 0.9;
    s.cameras.push_back(c);
    return s;
}
}  // namespace

// Every receiver point the camera can see lies inside (x, y and depth) the cascade its view depth
// selects, and inside the next one too where the main pass blends them (the last cascadeBlend of
// each cascade, penumbraShadow2D()). What the camera sees is decided here from the Camera's own
// fields (position, target, up, yfov, aspect), not from the planner's frustum. The deep view's
// cascades are tight enough that fitting each from its split (not from the blend before it)
// leaves blended points outside.
TEST(ShadowPlan, DirectionalCascadesCoverEveryVisibleReceiverPoint) {
    const auto [checked, blended] = expectCascadesCover(*builtinScene("default"), 3, 960, 540);
    EXPECT_GT(checked, 2000u);
    EXPECT_GT(blended, 100u) << "the blend zones must be in view, or their check proves nothing";
    const auto [deepChecked, deepBlended] = expectCascadesCover(deepView(), 4, 1280, 720);
    EXPECT_GT(deepChecked, 2000u);
    EXPECT_GT(deepBlended, 100u);
}

TEST(ShadowPlan, SubTexelCameraMotionMovesTheMapByWholeTexelsOnly) {
    Scene s = *builtinScene("default");
    const ShadowScene ss = sceneOf(s);
    ShadowSettings settings;
    settings.cascades = 1;
    settings.maxDistance = 6.0f;  // a fit smaller than the scene, so it follows the camera
    Camera cam = s.cameras[0];
    const ShadowPlan first = planShadow(s.lights[0], ss, cam, 960, 540, settings, true);
    ASSERT_TRUE(first.rendered);
    const double texel = first.texelWorld[0];
    for (int step = 1; step <= 40; ++step) {
        Camera moved = cam;
        const glm::dvec3 delta = glm::dvec3(0.37, 0.11, -0.23) * texel * double(step);
        moved.position += delta;
        moved.target += delta;
        const ShadowPlan p = planShadow(s.lights[0], ss, moved, 960, 540, settings, true);
        ASSERT_TRUE(p.rendered);
        EXPECT_DOUBLE_EQ(p.texelWorld[0], texel) << "the map's world size must not change";
        // Same rotation and scale; the translation differs by whole texels (2 / res in clip x, y).
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 4; ++r) EXPECT_NEAR(p.clipFromWorld[0][c][r], first.clipFromWorld[0][c][r], 1e-12);
        for (int r = 0; r < 2; ++r) {
            const double shift = (p.clipFromWorld[0][3][r] - first.clipFromWorld[0][3][r]) * p.resolution / 2.0;
            EXPECT_NEAR(shift, std::round(shift), 1e-6) << "step " << step << " axis " << r;
        }
        EXPECT_NEAR(p.clipFromWorld[0][3][2], first.clipFromWorld[0][3][2], 1e-12);
    }
}

// The Vulkan specification's cube-map face selection (table "Cube map face selection"): for major
// axis face f, sc and tc select s = (sc / |ma| + 1) / 2, t = (tc / |ma| + 1) / 2. A face rendered
// with cubeFaceView and a 90-degree projection must put that direction at NDC (sc, tc) / |ma|.
TEST(ShadowPlan, CubeFacesFollowTheVulkanFaceSelectionTable) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    const glm::dmat4 proj = glm::perspectiveRH_ZO(glm::radians(90.0), 1.0, 0.1, 10.0);
    const glm::dvec3 p(1.5, -2.0, 0.25);
    for (int i = 0; i < 2000; ++i) {
        const glm::dvec3 d(u(rng), u(rng), u(rng));
        const glm::dvec3 a = glm::abs(d);
        uint32_t face;
        double sc, tc, ma;
        if (a.x >= a.y && a.x >= a.z) { face = d.x > 0 ? 0 : 1; ma = a.x; sc = d.x > 0 ? -d.z : d.z; tc = -d.y; }
        else if (a.y >= a.z) { face = d.y > 0 ? 2 : 3; ma = a.y; sc = d.x; tc = d.y > 0 ? d.z : -d.z; }
        else { face = d.z > 0 ? 4 : 5; ma = a.z; sc = d.z > 0 ? d.x : -d.x; tc = -d.y; }
        const glm::dvec4 c = proj * cubeFaceView(p, face) * glm::dvec4(p + d * 3.0, 1.0);
        ASSERT_GT(c.w, 0.0);
        EXPECT_NEAR(c.x / c.w, sc / ma, 1e-9) << "face " << face;
        EXPECT_NEAR(c.y / c.w, tc / ma, 1e-9) << "face " << face;
    }
}

TEST(ShadowPlan, PracticalSplitsBlendUniformAndLogarithmic) {
    const auto uni = practicalSplits(1.0, 1000.0, 3, 0.0), log = practicalSplits(1.0, 1000.0, 3, 1.0);
    EXPECT_NEAR(uni[0], 1.0 + 999.0 / 3, 1e-9);
    EXPECT_NEAR(log[0], 10.0, 1e-9);
    EXPECT_NEAR(log[1], 100.0, 1e-9);
    EXPECT_DOUBLE_EQ(log[2], 1000.0);
    const auto mid = practicalSplits(1.0, 1000.0, 3, 0.5);
    EXPECT_NEAR(mid[0], 0.5 * 10.0 + 0.5 * (1.0 + 999.0 / 3), 1e-9);
    EXPECT_EQ(chooseCascadeCount(0.1, 5.0), 1u);
    EXPECT_EQ(chooseCascadeCount(0.1, 1000.0), 4u);
}

TEST(ShadowPlan, LightsThatCannotShadowTheViewGetNoMap) {
    Scene s = *builtinScene("spotsoft");
    const ShadowScene ss = sceneOf(s);
    ShadowSettings settings;
    Light spot = s.lights[0];
    EXPECT_TRUE(planShadow(spot, ss, s.cameras[0], 640, 360, settings, true).rendered);
    Light away = spot;
    away.direction = -spot.direction;  // pointing at the sky
    const ShadowPlan p = planShadow(away, ss, s.cameras[0], 640, 360, settings, true);
    EXPECT_FALSE(p.rendered);
    EXPECT_NE(p.reason.find("cone"), std::string::npos) << p.reason;
    Light far = spot;
    far.type = LightType::Point;
    far.position = {0, 500, 0};
    far.range = 10;
    EXPECT_FALSE(planShadow(far, ss, s.cameras[0], 640, 360, settings, true).rendered);
    Light none = spot;
    none.castsShadow = false;
    EXPECT_FALSE(planShadow(none, ss, s.cameras[0], 640, 360, settings, true).rendered);
    // Screen coverage bounds the resolution when asked.
    settings.texelsPerPixel = 1.0f;
    const ShadowPlan bounded = planShadow(spot, ss, s.cameras[0], 320, 180, settings, true);
    EXPECT_LE(bounded.resolution, 512u);
}

TEST(ShadowPlan, SpotFrustumContainsItsCone) {
    Scene s = *builtinScene("spotsoft");
    const Light& l = s.lights[0];
    const ShadowPlan plan = planShadow(l, sceneOf(s), s.cameras[0], 640, 360, ShadowSettings{}, true);
    ASSERT_TRUE(plan.rendered);
    // Directions on the outer cone, at mid range, land inside the map.
    const glm::dvec3 d = glm::normalize(l.direction);
    const glm::dvec3 t = glm::normalize(glm::cross(d, glm::dvec3(0, 1, 0.1)));
    for (int k = 0; k < 16; ++k) {
        const double phi = k * 0.3926990817;
        const glm::dvec3 side = glm::rotate(glm::dmat4(1.0), phi, d) * glm::dvec4(t, 0.0);
        const glm::dvec3 dir = d * std::cos(double(l.outerConeAngle)) + side * std::sin(double(l.outerConeAngle));
        const glm::dvec4 c = plan.clipFromWorld[0] * glm::dvec4(l.position + dir * 3.0, 1.0);
        EXPECT_LE(std::abs(c.x / c.w), 1.0);
        EXPECT_LE(std::abs(c.y / c.w), 1.0);
    }
}

// ---- the host's own camera matrices (ShadowView) ----------------------------------------------------

namespace {
// Vulkan clip (y down) from an off-axis frustum: left/right/bottom/top at the near plane.
// Standard depth (near 0, far 1) to `far`, or reversed-Z with an infinite far plane (far = 0).
glm::dmat4 offAxis(double l, double r, double b, double t, double n, double f) {
    glm::dmat4 m(0.0);
    m[0][0] = 2 * n / (r - l);
    m[1][1] = -2 * n / (t - b);  // Vulkan: y down
    m[2][0] = (r + l) / (r - l);
    m[2][1] = -(t + b) / (t - b);
    m[2][3] = -1.0;
    if (f > 0) {  // depth n -> 0, f -> 1
        m[2][2] = f / (n - f);
        m[3][2] = n * f / (n - f);
    } else {      // reversed infinite: depth n -> 1, infinity -> 0
        m[2][2] = 0.0;
        m[3][2] = n;
    }
    return m;
}
}  // namespace

// The frustum's corners come out where the off-axis parameters put them, for a finite and for a
// reversed-Z infinite projection alike (the corners at view depth d are the near-plane window
// scaled by d / n, by similar triangles).
TEST(ShadowView, FrustumCornersFollowTheHostsProjectionAnyDepthMapping) {
    const double n = 0.1, l = -0.07, r = 0.05, b = -0.03, t = 0.04;  // off-axis: asymmetric
    for (double far : {50.0, 0.0}) {
        ShadowView v;
        v.viewFromWorld = glm::lookAtRH(glm::dvec3(1, 2, 3), glm::dvec3(0, 0, 0), glm::dvec3(0, 1, 0));
        v.clipFromView = offAxis(l, r, b, t, n, far);
        v.width = 640;
        v.height = 360;
        const ViewFrustum f = viewFrustum(v);
        EXPECT_NEAR(f.nearDistance, n, 1e-12);
        if (far > 0) EXPECT_NEAR(f.farDistance, far, 1e-9 * far);
        else EXPECT_TRUE(std::isinf(f.farDistance)) << f.farDistance;
        EXPECT_NEAR(glm::length(f.position - glm::dvec3(1, 2, 3)), 0.0, 1e-12);
        const glm::dmat4 worldFromView = glm::inverse(v.viewFromWorld);
        const auto slice = f.slice(2.0, 7.0);
        for (int i = 0; i < 8; ++i) {
            const double d = (i & 4) ? 7.0 : 2.0;
            // Clip x = -1 is the left edge; clip y = -1 is the top in Vulkan (y down).
            const glm::dvec3 vs((i & 1) ? r : l, (i & 2) ? b : t, -n);
            const glm::dvec3 expected(worldFromView * glm::dvec4(vs * (d / n), 1.0));
            EXPECT_NEAR(glm::length(slice[size_t(i)] - expected), 0.0, 1e-9) << "corner " << i << " far " << far;
        }
    }
}

// A reversed-Z infinite projection with the shadow distance of a finite one sees the same frustum,
// so the planner must fit the same cascades: the depth mapping is not the planner's business.
TEST(ShadowView, ReversedInfiniteProjectionPlansTheCascadesOfTheSameFrustum) {
    Scene s = *builtinScene("default");
    const ShadowScene ss = sceneOf(s);
    const Camera& cam = s.cameras[0];
    ShadowSettings settings;
    settings.cascades = 3;
    const ShadowPlan finite = planShadow(s.lights[0], ss, cam, 960, 540, settings, true);
    ShadowView v = shadowView(cam, 960, 540);
    const double ty = std::tan(cam.yfov * 0.5) * cam.znear, tx = ty * 960.0 / 540.0;
    v.clipFromView = offAxis(-tx, tx, -ty, ty, cam.znear, 0.0);
    v.maxShadowDistance = cam.zfar;
    const ShadowPlan reversed = planShadow(s.lights[0], ss, v, settings, true);
    ASSERT_TRUE(finite.rendered && reversed.rendered);
    EXPECT_EQ(reversed.layers, finite.layers);
    EXPECT_EQ(reversed.resolution, finite.resolution);
    for (uint32_t i = 0; i < finite.layers; ++i) {
        EXPECT_NEAR(reversed.splits[i], finite.splits[i], 1e-9 * finite.splits[i]);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                EXPECT_NEAR(reversed.clipFromWorld[i][c][r], finite.clipFromWorld[i][c][r], 1e-9) << "cascade " << i;
    }
}

// Every receiver point a jittered, off-axis view can see lies inside (x, y and depth) the
// cascade its view depth selects. The points are the view's own pixel rays hitting the default
// scene's floor (y = 0), cast here from the off-axis parameters, not from the planner.
TEST(ShadowView, JitteredOffAxisViewIsCoveredByItsCascades) {
    Scene s = *builtinScene("default");
    const ShadowScene ss = sceneOf(s);
    const Camera& cam = s.cameras[0];
    const uint32_t W = 320, H = 180;
    const double n = cam.znear, ty = std::tan(cam.yfov * 0.5) * n, tx = ty * W / H;
    const double jx = 0.37 * 2 * tx / W, jy = -0.21 * 2 * ty / H;  // sub-pixel jitter, in near-plane units
    const double l = -tx * 0.6 + jx, r = tx * 1.4 + jx, b = -ty + jy, t = ty * 0.8 + jy;
    ShadowView v = shadowView(cam, W, H);
    v.clipFromView = offAxis(l, r, b, t, n, 0.0);
    v.maxShadowDistance = cam.zfar;
    ShadowSettings settings;
    settings.cascades = 4;
    const ShadowPlan plan = planShadow(s.lights[0], ss, v, settings, true);
    ASSERT_TRUE(plan.rendered) << plan.reason;
    const glm::dmat4 worldFromView = glm::inverse(v.viewFromWorld);
    const glm::dvec3 eye(worldFromView[3]), fwd = -glm::normalize(glm::dvec3(worldFromView[2]));
    size_t checked = 0;
    for (uint32_t py = 0; py < H; py += 4) {
        for (uint32_t px = 0; px < W; px += 4) {
            const double x = l + (r - l) * (px + 0.5) / W, y = t - (t - b) * (py + 0.5) / H;
            const glm::dvec3 dir = glm::normalize(glm::dvec3(worldFromView * glm::dvec4(x, y, -n, 0.0)));
            if (dir.y > -1e-6) continue;
            const glm::dvec3 p = eye + dir * (-eye.y / dir.y);  // on the floor y = 0
            if (std::abs(p.x) > ss.receivers.max.x || std::abs(p.z) > ss.receivers.max.z) continue;
            const double depth = glm::dot(p - eye, fwd);
            if (depth > cam.zfar) continue;
            uint32_t c = 0;
            while (c + 1 < plan.layers && depth > plan.splits[c]) ++c;
            const glm::dvec4 clip = plan.clipFromWorld[c] * glm::dvec4(p, 1.0);
            EXPECT_LE(std::abs(clip.x), 1.0) << "pixel " << px << "," << py << " cascade " << c;
            EXPECT_LE(std::abs(clip.y), 1.0) << "pixel " << px << "," << py << " cascade " << c;
            EXPECT_GE(clip.z, 0.0);
            EXPECT_LE(clip.z, 1.0);
            ++checked;
        }
    }
    EXPECT_GT(checked, 500u);
}

// Cube faces that see no receiver in view get no light pass (ShadowSettings::cullCubeFaces).
// The truth is decided here from the Camera's own fields: a dense grid over the receivers'
// surfaces, kept where it projects inside the view, and each kept point's direction from the light
// (the Vulkan table's major axis, widened by the lookup's reach). Every face such a point reaches
// must be kept; and for two views worked out by hand, the culled faces are exactly those no
// receiver can reach: a light above everything (+Y culled), and a light behind and beside a camera
// looking away from it (only +X and +Z kept).
namespace {
Scene lampScene(const Camera& cam) {
    Scene s;
    s.meshes.push_back(makeBox({0.5f, 0.5f, 0.5f}));
    s.materials.push_back(Material{});
    auto add = [&](glm::dvec3 c, glm::dvec3 size) { addBoxInstance(s, c, size); };
    add({0, -0.05, 0}, {20, 0.1, 20});  // the floor, y in [-0.1, 0]
    add({0, 0.5, 0}, {1, 1, 1});        // a box under the lamp
    add({8, 0.25, 5}, {0.5, 0.5, 0.5}); // a box in the second view
    Light lamp;
    lamp.type = LightType::Point;
    lamp.position = {0, 3, 0};
    s.lights.push_back(lamp);
    s.cameras.push_back(cam);
    return s;
}

// The faces the visible receiver surface reaches, from the camera's own fields.
uint32_t facesSeen(const Scene& s, uint32_t W, uint32_t H, double t) {
    const Camera& cam = s.cameras[0];
    const glm::dvec3 fwd = glm::normalize(cam.target - cam.position), right = glm::normalize(glm::cross(fwd, cam.up)),
                     up = glm::cross(right, fwd);
    const double tanY = std::tan(cam.yfov * 0.5), aspect = double(W) / H;
    auto visible = [&](const glm::dvec3& p) {
        const glm::dvec3 d = p - cam.position;
        const double z = glm::dot(d, fwd);
        if (z < cam.znear || z > cam.zfar) return false;
        return std::abs(glm::dot(d, right)) <= z * tanY * aspect && std::abs(glm::dot(d, up)) <= z * tanY;
    };
    uint32_t seen = 0;
    const glm::dvec3 light = s.lights[0].position;
    auto mark = [&](const glm::dvec3& p) {
        if (!visible(p)) return;
        const glm::dvec3 d = p - light;
        for (uint32_t face = 0; face < 6; ++face) {
            const int a = int(face / 2);
            const double along = (face & 1) ? -d[a] : d[a];
            if (along > 0 && std::abs(d[(a + 1) % 3]) <= t * along && std::abs(d[(a + 2) % 3]) <= t * along) seen |= 1u << face;
        }
    };
    // The floor's top and the boxes' faces, every 2 cm.
    for (double x = -10; x <= 10; x += 0.02)
        for (double z = -10; z <= 10; z += 0.02) mark({x, 0, z});
    for (size_t i = 1; i < s.instances.size(); ++i) {
        const Bounds b = s.instanceBounds(s.instances[i]);
        for (double u = 0; u <= 1; u += 0.02)
            for (double v = 0; v <= 1; v += 0.02)
                for (int axis = 0; axis < 3; ++axis)
                    for (int side = 0; side < 2; ++side) {
                        glm::dvec3 p;
                        p[axis] = side ? b.max[axis] : b.min[axis];
                        p[(axis + 1) % 3] = b.min[(axis + 1) % 3] + u * (b.max[(axis + 1) % 3] - b.min[(axis + 1) % 3]);
                        p[(axis + 2) % 3] = b.min[(axis + 2) % 3] + v * (b.max[(axis + 2) % 3] - b.min[(axis + 2) % 3]);
                        mark(p);
                    }
    }
    return seen;
}
}  // namespace

TEST(ShadowPlan, CubeFacesWithNoReceiverInViewGetNoPass) {
    const uint32_t W = 1280, H = 720;
    Camera above;  // looking at the lamp's box from the front: the lamp above everything
    above.position = {0, 1.5, 6};
    above.target = {0, 0, 0};
    above.znear = 0.1;
    above.zfar = 40;
    Camera away;  // beside the lamp, looking away from it along +z
    away.position = {8, 1, 0};
    away.target = {8, 0, 6};
    away.yfov = 0.8;
    away.znear = 0.1;
    away.zfar = 40;
    const std::pair<Camera, uint32_t> cases[] = {{above, 0x3fu & ~(1u << 2)}, {away, (1u << 0) | (1u << 4)}};
    for (const auto& [cam, expected] : cases) {
        const Scene s = lampScene(cam);
        ShadowSettings settings;
        const ShadowPlan plan = planShadow(s.lights[0], sceneOf(s), cam, W, H, settings, true);
        ASSERT_TRUE(plan.rendered) << plan.reason;
        const double t = 1.0 + 2.0 * (1 + double(settings.normalOffsetTexels) + 2) / plan.resolution;  // pcf reach
        const uint32_t seen = facesSeen(s, W, H, 1.0);
        EXPECT_EQ(plan.faceMask & seen, seen) << "a face a visible receiver falls in was culled: mask " << plan.faceMask << ", seen " << seen;
        EXPECT_EQ(plan.faceMask & facesSeen(s, W, H, t), facesSeen(s, W, H, t)) << "culled within the lookup's reach";
        EXPECT_EQ(plan.faceMask, expected) << plan.reason << " (seen " << seen << ")";
        EXPECT_NE(plan.reason.find(std::to_string(6 - std::popcount(expected)) + " face(s) culled"), std::string::npos) << plan.reason;
        settings.cullCubeFaces = false;
        EXPECT_EQ(planShadow(s.lights[0], sceneOf(s), cam, W, H, settings, true).faceMask, 0x3fu) << "the knob off keeps all six";
    }
}

// The light pass clamps depth only where a caster may lie in front of the near plane
// (ShadowPlan::depthClamp). Sound: for random spot and point lights around random caster boxes,
// a plan without clamp has no point of the box (a 9^3 grid through it) inside a layer's pyramid
// and nearer than its near plane (clip z < 0 with |x|, |y| <= w). Useful: a spot above its casters,
// a sun, and a device that cannot clamp plan none.
TEST(ShadowPlan, DepthClampOnlyWhereACasterMayLieInFrontOfTheNearPlane) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    size_t withoutClamp = 0, withClamp = 0;
    for (int k = 0; k < 300; ++k) {
        Light l;
        l.type = k % 2 ? LightType::Spot : LightType::Point;
        l.position = {3 * u(rng), 2 + 2 * u(rng), 3 * u(rng)};
        l.direction = glm::normalize(glm::dvec3(0.5 * u(rng), -1.0, 0.5 * u(rng)));
        l.outerConeAngle = float(0.3 + 0.6 * (u(rng) + 1.0));  // up to 1.5 rad
        l.innerConeAngle = l.outerConeAngle * 0.8f;
        ShadowScene ss;
        const glm::dvec3 c(2 * u(rng), 0.5 + u(rng), 2 * u(rng)), half(0.2 + std::abs(u(rng)), 0.2 + std::abs(u(rng)), 0.2 + std::abs(u(rng)));
        ss.casters.add(c - half);
        ss.casters.add(c + half);
        ss.receivers = ss.casters;
        ss.receivers.add(glm::dvec3(-6, -0.1, -6));
        ss.receivers.add(glm::dvec3(6, 0.0, 6));
        Camera cam;
        cam.position = {0, 8, 9};
        cam.target = {0, 0, 0};
        const ShadowPlan plan = planShadow(l, ss, cam, 320, 180, ShadowSettings{}, true);
        if (!plan.rendered) continue;
        (plan.depthClamp ? withClamp : withoutClamp) += 1;
        if (plan.depthClamp) continue;
        for (uint32_t layer = 0; layer < plan.layers; ++layer)
            for (int i = 0; i < 729; ++i) {
                const glm::dvec3 t(double(i % 9) / 8, double(i / 9 % 9) / 8, double(i / 81) / 8);
                const glm::dvec3 p = ss.casters.min + t * (ss.casters.max - ss.casters.min);
                const glm::dvec4 clip = plan.clipFromWorld[layer] * glm::dvec4(p, 1.0);
                const bool inside = clip.w > 0 && std::abs(clip.x) <= clip.w && std::abs(clip.y) <= clip.w;
                EXPECT_FALSE(inside && clip.z < 0) << "light " << k << " layer " << layer << ": a caster point in front of the near plane, unclamped";
            }
    }
    std::printf("%zu plans without depth clamp, %zu with\n", withoutClamp, withClamp);
    EXPECT_GT(withoutClamp, 50u);
    EXPECT_GT(withClamp, 10u);
    Light down;  // the bench's caster field: a wide spot 6 m above a 20 m field of casters up to 0.7 m
    down.type = LightType::Spot;
    down.position = {0.5, 6.0, 0.3};
    down.direction = {0, -1, 0};
    down.outerConeAngle = 1.1f;
    ShadowScene field;
    field.casters.add(glm::dvec3(-10, 0, -10));
    field.casters.add(glm::dvec3(10, 0.7, 10));
    field.receivers = field.casters;
    Camera above;
    above.position = {14, 11, 14};
    above.target = {0, 0, 0};
    EXPECT_FALSE(planShadow(down, field, above, 640, 360, ShadowSettings{}, true).depthClamp) << "a spot above its casters";
    Scene sun = *builtinScene("default");
    EXPECT_FALSE(planShadow(sun.lights[0], sceneOf(sun), sun.cameras[0], 640, 360, ShadowSettings{}, true).depthClamp) << "a sun";
    Scene room = *builtinScene("pointroom");
    const ShadowPlan inRoom = planShadow(room.lights[0], sceneOf(room), room.cameras[0], 640, 360, ShadowSettings{}, true);
    EXPECT_TRUE(inRoom.depthClamp) << "a point light inside its casters' bounds";
    EXPECT_FALSE(planShadow(room.lights[0], sceneOf(room), room.cameras[0], 640, 360, ShadowSettings{}, false).depthClamp)
        << "a device that cannot clamp";
}
