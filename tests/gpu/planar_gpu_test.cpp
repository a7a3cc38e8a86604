// Planar projected shadows on the GPU against the ray-cast reference: receiver pixels shadowed
// exactly where visibility toward the light is blocked (mismatch <= 0.2%, no z-fighting away from
// the shadow's edges), for both stencil-free offset paths, D32F and D16 depth; uniform darkness
// where projected triangles overlap; nothing drawn outside the receiver; no anti-shadows.
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"
#include "extreme_scenes.h"

#include "offscreen.h"
#include "reference.h"

using namespace penumbra;

namespace {

struct PlanarRun {
    tools::RenderResult frame;
    reference::ShadowMetrics metrics;
    std::vector<uint32_t> picked;  // instance per pixel, from the reference
    size_t outsideDrawn = 0;       // pixels the renderer covered where the camera ray meets nothing
    size_t aovMismatches = 0;      // pixels whose AOV describes what the reference camera does not see
};

// Renders `req` (with AOVs) and judges its receiver pixels against the reference.
PlanarRun judgeReceivers(const Scene& scene, const std::string& name, tools::RenderRequest req) {
    req.aov = true;
    PlanarRun run;
    auto frame = tools::renderOffscreen(test::device(), scene, req);
    EXPECT_TRUE(frame) << (frame ? "" : frame.error().describe());
    if (!frame) return run;
    run.frame = std::move(*frame);
    auto everything = reference::RayCaster::create(scene, false);
    auto casters = reference::RayCaster::create(scene, true);
    // What each pixel sees, from the reference's own camera rays (the scene's Camera), not from
    // the frame's matrices.
    const auto camera = reference::CameraModel::of(scene.cameras[0], req.width, req.height);
    const std::vector<reference::SurfaceSample> surfaces = reference::castCameraRays(**everything, camera);
    run.picked.resize(surfaces.size());
    for (size_t i = 0; i < surfaces.size(); ++i) run.picked[i] = surfaces[i].instance;
    std::vector<uint8_t> receiverMask(run.picked.size(), 0);
    for (size_t i = 0; i < run.picked.size(); ++i) {
        receiverMask[i] = run.picked[i] != UINT32_MAX && scene.instances[run.picked[i]].receiver;
        // A flattened shadow drawn where the camera sees no geometry at all (past the receiver's
        // outline): covered, upward-facing, shadowed. (A caster's own silhouette pixel may differ
        // between rasteriser and ray; it is lit or faces elsewhere.)
        // Pixels on the receiver's own silhouette (a neighbour sees it) are edge ties, not counted.
        const int x = int(i % req.width), y = int(i / req.width);
        bool nearReceiver = false;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int nx = x + dx, ny = y + dy;
                if (nx < 0 || ny < 0 || nx >= int(req.width) || ny >= int(req.height)) continue;
                const uint32_t p = run.picked[size_t(ny) * req.width + size_t(nx)];
                nearReceiver |= p != UINT32_MAX && scene.instances[p].receiver;
            }
        run.outsideDrawn += !nearReceiver && run.picked[i] == UINT32_MAX && run.frame.aov.position[i * 4 + 3] > 0.5f &&
                            run.frame.aov.normalVisibility[i * 4 + 1] > 0.99f && run.frame.aov.normalVisibility[i * 4 + 3] < 0.5f;
    }
    reference::CompareOptions co;
    co.softSamples = 1;
    co.mask = &receiverMask;
    const reference::Comparison cmp = reference::compareWithReference(run.frame.aov, **casters, **everything, camera, scene.lights[0], co);
    run.metrics = cmp.metrics;
    run.aovMismatches = cmp.aov.mismatches();
    std::printf("%-26s %s shadow outside the receiver %zu\n", name.c_str(), run.metrics.describe().c_str(), run.outsideDrawn);
    (void)tools::writePng(test::outDir() + "/planar_" + name + ".png", tools::encodeSrgb(run.frame.linear));
    return run;
}

PlanarRun runPlanar(const Scene& scene, const std::string& name, PlanarOffset offset, VkFormat depth = VK_FORMAT_D32_SFLOAT,
                    float opacity = 1.0f, uint32_t width = 320, uint32_t height = 180) {
    tools::RenderRequest req;
    req.width = width;
    req.height = height;
    req.mainDepth = depth;
    req.shadows.enabled = false;
    req.planar.enabled = true;
    req.planar.offset = offset;
    req.planar.opacity = opacity;
    return judgeReceivers(scene, name, req);
}

void expectExact(const PlanarRun& r, const std::string& name) {
    EXPECT_GT(r.metrics.judged, 2000u) << name;
    EXPECT_GT(r.metrics.shadowed, 100u) << name << ": the shadow should be in view";
    EXPECT_LE(r.metrics.mismatch, 0.002) << name << ": " << r.metrics.describe();
    // Z-fighting would show as receiver pixels away from any shadow edge with the wrong answer.
    EXPECT_EQ(r.metrics.acne + r.metrics.leaks, 0u) << name << ": " << r.metrics.describe();
    EXPECT_EQ(r.outsideDrawn, 0u) << name << ": shadow drawn outside the receiver";
    EXPECT_LE(double(r.aovMismatches), 1e-4 * double(r.metrics.covered)) << name << ": the AOV is not what the camera sees";
}

Scene overlapping() {
    Scene s;
    s.name = "overlap";
    test::addBox(s, {0, -0.05, 0}, {6, 0.1, 6}, {0.8f, 0.8f, 0.8f}, true);
    test::addBox(s, {-0.2, 0.8, 0.0}, {0.8, 0.3, 0.8}, {0.7f, 0.3f, 0.2f});
    test::addBox(s, {0.25, 1.4, 0.1}, {0.8, 0.3, 0.8}, {0.2f, 0.5f, 0.7f});  // its shadow overlaps the first's
    s.meshes.push_back(makeSphere(0.4f, 32, 16));  // front and back faces project onto each other
    MeshInstance ball;
    ball.mesh = uint32_t(s.meshes.size() - 1);
    ball.material = 1;
    ball.worldFromObject = glm::translate(glm::dmat4(1.0), {1.4, 0.9, -0.8});
    s.instances.push_back(ball);
    s.lights.push_back(test::sunFromElevation(70.0, 20.0));
    s.cameras.push_back(test::lookAt({0.5, 5.5, 3.0}, {0.3, 0.0, -0.2}, 0.1, 30.0));
    return s;
}

// A floor and a wall, both receivers (the wall is a plane turned upright: an arbitrary plane),
// casters between them under a sun from the front: shadows fall on both planes and stop at each
// one's outline.
Scene floorAndWall() {
    Scene s;
    s.name = "floor_and_wall";
    test::addMesh(s, makePlane(2.0f), glm::translate(glm::dmat4(1.0), {0.0, 0.0, 0.5}), {0.8f, 0.8f, 0.75f}, true);  // z in [-1.5, 2.5]
    // Upright at z = -1.5, facing +z: +y turned by 90 degrees about x.
    test::addMesh(s, makePlane(2.0f),
                  glm::rotate(glm::translate(glm::dmat4(1.0), {0.0, 2.0, -1.5}), glm::radians(90.0), glm::dvec3(1, 0, 0)),
                  {0.7f, 0.75f, 0.8f}, true);
    test::addBox(s, {-0.4, 0.8, -0.5}, {0.5, 1.6, 0.5}, {0.7f, 0.3f, 0.2f});
    test::addBox(s, {0.8, 1.2, -0.6}, {0.6, 0.4, 0.6}, {0.2f, 0.5f, 0.7f});
    test::addBox(s, {1.0, 0.4, 1.0}, {0.5, 0.8, 0.5}, {0.3f, 0.6f, 0.3f});  // its shadow stays on the floor
    s.lights.push_back(test::sunFromElevation(40.0, 100.0));  // from the front: shadows fall toward the wall
    s.cameras.push_back(test::lookAt({4.5, 2.6, 1.5}, {-0.3, 0.6, -0.6}, 0.1, 30.0));  // from the side
    return s;
}

}  // namespace

class PlanarGpu : public penumbra::test::GpuTest {};

TEST_F(PlanarGpu, ReceiverPixelsMatchTheRayCastForBothOffsetPathsAndDepthFormats) {
    const Scene planar = *builtinScene("planar");
    for (PlanarOffset offset : {PlanarOffset::DepthBias, PlanarOffset::Ordering})
        for (VkFormat depth : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D16_UNORM}) {
            const std::string name = std::string(offset == PlanarOffset::DepthBias ? "bias" : "order") +
                                     (depth == VK_FORMAT_D16_UNORM ? "_d16" : "_d32");
            expectExact(runPlanar(planar, name, offset, depth), name);
        }
}

TEST_F(PlanarGpu, TheExtremes) {
    // A sun 3 degrees above the horizon: long shadows, clipped to the receiver.
    Scene grazing = test::grazingPoles();
    expectExact(runPlanar(grazing, "grazing", PlanarOffset::DepthBias), "grazing");
    // A point light 1 mm above the tallest caster, beside a pole taller than the light (the pole's
    // top must cast no anti-shadow).
    Scene close = *builtinScene("planar");
    close.lights[0].position = {0.1, 1.201, 0.2};  // the tallest box reaches 1.2 m
    test::addBox(close, {-1.6, 1.5, 1.2}, {0.1, 3.0, 0.1}, {0.6f, 0.6f, 0.6f});
    expectExact(runPlanar(close, "light_1mm_above", PlanarOffset::DepthBias), "light_1mm_above");
    // The default scene 100 km from the origin.
    expectExact(runPlanar(*builtinScene("far"), "far", PlanarOffset::DepthBias), "far");
    // A light below the receiver: nothing to shadow on its lit side, so planar shadows must draw
    // nothing: the frame equals the same frame without planar shadows, pixel for pixel (V is 0
    // on every receiver pixel there, as it faces away, so comparing V alone would prove nothing).
    Scene below = *builtinScene("planar");
    below.lights[0].position = {0.1, -1.0, 0.2};
    const PlanarRun r = runPlanar(below, "light_below", PlanarOffset::DepthBias);
    tools::RenderRequest plain;
    plain.width = 320;
    plain.height = 180;
    plain.aov = true;
    plain.shadows.enabled = false;
    auto without = tools::renderOffscreen(test::device(), below, plain);
    ASSERT_TRUE(without) << without.error().describe();
    ASSERT_EQ(without->linear.pixels.size(), r.frame.linear.pixels.size());
    size_t differ = 0, lit = 0;
    for (size_t i = 0; i < without->linear.pixels.size(); i += 4) {
        for (int c = 0; c < 3; ++c) differ += without->linear.pixels[i + size_t(c)] != r.frame.linear.pixels[i + size_t(c)] ? 1 : 0;
        lit += without->aov.normalVisibility[i + 3] > 0.5f;
    }
    (void)tools::writePng(test::outDir() + "/planar_light_below_without.png", tools::encodeSrgb(without->linear));
    EXPECT_EQ(differ, 0u) << "planar shadows drew something for a light below the receiver";
    EXPECT_GT(lit, 100u) << "the light below must light something (the casters' undersides), or the frames prove nothing";
}

// Under a sun 3 degrees above the horizon at the size users render (1280x720): the projection is
// exact at pixel centres, so planar shadows must be at least as exact on the receiver as the
// shadow map at its defaults, within 1 in 10^5 of exact, with no z-fighting.
TEST_F(PlanarGpu, GrazingEdgesAtTheSizeUsersRenderAreAsExactAsTheMap) {
    // The poles on their 40 m slab, and on a 400 m one whose centre lies 30 m past the poles: a
    // receiver far larger than the view, as a terrain or a level's floor is.
    Scene wide = test::grazingPoles();
    wide.instances[0].worldFromObject = glm::scale(glm::translate(glm::dmat4(1.0), {-30.0, -0.05, 0.0}), {400.0, 0.1, 400.0});
    for (const auto& [label, grazing] : {std::pair<std::string, Scene>{"grazing", test::grazingPoles()}, {"grazing_wide", wide}})
    for (const PlanarOffset offset : {PlanarOffset::DepthBias, PlanarOffset::Ordering}) {
        const std::string name = label + (offset == PlanarOffset::DepthBias ? "_720p_bias" : "_720p_order");
        const PlanarRun planar = runPlanar(grazing, name, offset, VK_FORMAT_D32_SFLOAT, 1.0f, 1280, 720);
        tools::RenderRequest map;
        map.width = 1280;
        map.height = 720;
        const PlanarRun mapped = judgeReceivers(grazing, label + "_720p_map", map);
        EXPECT_LE(planar.metrics.mismatch, mapped.metrics.mismatch)
            << name << ": " << planar.metrics.describe() << "\n  the map: " << mapped.metrics.describe();
        // Exact at pixel centres: what is left is rounding at a pixel centre within float of an
        // edge, 1 in 10^5 at most. (Lifting the projection plane along its normal, as the bias path
        // did, shortened each shadow by the lift / tan 3 degrees: 9 pixels here, 116 on the wide
        // floor, where the lift was sized at the floor's far-away centre.)
        EXPECT_LE(double(planar.metrics.mismatches), 1e-5 * double(planar.metrics.judged)) << name << ": " << planar.metrics.describe();
        expectExact(planar, name);
    }
}

TEST_F(PlanarGpu, OverlappingShadowsAreUniformlyDark) {
    const Scene s = overlapping();
    for (PlanarOffset offset : {PlanarOffset::DepthBias, PlanarOffset::Ordering}) {
        const PlanarRun r = runPlanar(s, offset == PlanarOffset::DepthBias ? "overlap_bias" : "overlap_order", offset,
                                      VK_FORMAT_D32_SFLOAT, 0.6f);
        expectExact(r, "overlap");
        // Under a sun the receiver's shading is the same everywhere: every shadowed receiver pixel
        // (by V) must have one colour, however many projected triangles covered it.
        int lo[3] = {255, 255, 255}, hi[3] = {0, 0, 0};
        size_t n = 0;
        const uint32_t w = r.frame.aov.width, h = r.frame.aov.height;
        for (size_t i = 0; i < r.picked.size(); ++i) {
            // Interior shadow pixels: the receiver and in shadow, with all eight neighbours too.
            const int x = int(i % w), y = int(i / w);
            bool interior = x > 0 && y > 0 && x + 1 < int(w) && y + 1 < int(h);
            for (int dy = -1; dy <= 1 && interior; ++dy)
                for (int dx = -1; dx <= 1 && interior; ++dx) {
                    const size_t j = size_t(y + dy) * w + size_t(x + dx);
                    interior = r.picked[j] == 0 && r.frame.aov.normalVisibility[j * 4 + 3] < 0.5f;
                }
            if (!interior) continue;
            ++n;
            for (int c = 0; c < 3; ++c) {
                lo[c] = std::min(lo[c], int(r.frame.linear.pixels[i * 4 + size_t(c)]));
                hi[c] = std::max(hi[c], int(r.frame.linear.pixels[i * 4 + size_t(c)]));
            }
        }
        EXPECT_GT(n, 500u);
        for (int c = 0; c < 3; ++c) EXPECT_LE(hi[c] - lo[c], 1) << "channel " << c << ": shadow pixels differ";
    }
}

TEST_F(PlanarGpu, AFloorAndAnUprightWallBothReceiveAndClipTheirShadows) {
    const Scene s = floorAndWall();
    for (PlanarOffset offset : {PlanarOffset::DepthBias, PlanarOffset::Ordering}) {
        const std::string name = offset == PlanarOffset::DepthBias ? "floor_wall_bias" : "floor_wall_order";
        const PlanarRun r = runPlanar(s, name, offset);
        expectExact(r, name);
        // Both receivers must carry shadow (by the AOV's V), else the test proves nothing.
        size_t shadowed[2] = {0, 0};
        for (size_t i = 0; i < r.picked.size(); ++i)
            if (r.picked[i] < 2 && r.frame.aov.normalVisibility[i * 4 + 3] < 0.5f) ++shadowed[r.picked[i]];
        std::printf("%s: shadowed pixels on the floor %zu, on the wall %zu\n", name.c_str(), shadowed[0], shadowed[1]);
        EXPECT_GT(shadowed[0], 200u) << name;
        EXPECT_GT(shadowed[1], 200u) << name;
    }
}
