// Instancing, morph targets and skins as the renderer draws them, against the ray-cast reference
// of the same geometry placed by this test's own code (issue 17): a glTF file built here is loaded
// (the loader poses it), rendered at 1280x720, and judged against a Scene the test assembles from
// the same cube with the formulas of EXT_mesh_gpu_instancing (nodeWorld * T * R * S), morph
// targets (base + w * delta) and skinning (sum of w_i * jointWorld_i * inverseBind_i), written
// out here. The reference checks the AOV's P and N against its own camera rays, so geometry the
// loader or the renderer placed wrongly fails the AOV target, and wrong shadows the accuracy ones
// (tests/gpu/shadow_accuracy.h).
#include "extreme_scenes.h"
#include "gltf_builder.h"
#include "shadow_accuracy.h"

#include <penumbra/gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>

using namespace penumbra;

namespace {

constexpr double kPi = std::numbers::pi;

glm::dmat4 translation(glm::dvec3 t) { return glm::translate(glm::dmat4(1.0), t); }
glm::dquat axisAngle(double degrees, glm::dvec3 axis) { return glm::angleAxis(glm::radians(degrees), glm::normalize(axis)); }

struct Instance {
    glm::dvec3 t, s;
    glm::dquat r;
};

// The truth: the cube's vertices moved by `move` (world space), as a mesh of its own.
void addCube(Scene& s, const std::function<glm::dvec3(const glm::dvec3&)>& move) {
    const test::BoxData d = test::boxData();
    Mesh m;
    m.name = "cube";
    for (size_t v = 0; v < d.positions.size() / 3; ++v) {
        const glm::dvec3 p(d.positions[3 * v], d.positions[3 * v + 1], d.positions[3 * v + 2]);
        m.positions.push_back(glm::vec3(move(p)));
    }
    // Face normals of the moved triangles (the reference itself uses geometric normals).
    m.normals.assign(m.positions.size(), glm::vec3(0, 1, 0));
    for (size_t k = 0; k + 2 < d.indices.size(); k += 3) {
        const glm::vec3 n = glm::normalize(glm::cross(m.positions[d.indices[k + 1]] - m.positions[d.indices[k]],
                                                      m.positions[d.indices[k + 2]] - m.positions[d.indices[k]]));
        for (int j = 0; j < 3; ++j) m.normals[d.indices[k + size_t(j)]] = n;
    }
    for (uint16_t i : d.indices) m.indices.push_back(i);
    s.meshes.push_back(std::move(m));
    MeshInstance inst;
    inst.mesh = uint32_t(s.meshes.size() - 1);
    s.instances.push_back(inst);
}

// The floor every test here stands its cubes on: in the file, the unit quad turned to face +y, 8 m
// square, centred at the origin (node 0, mesh 0); in the truth, the same four corners written out.
void addFloor(test::GltfBuilder& b) {
    b.quad();
    b.node({{"mesh", 0}, {"rotation", {-std::sin(kPi / 4), 0, 0, std::cos(kPi / 4)}}, {"scale", {8, 8, 8}}, {"translation", {-4, 0, 4}}});
}
Scene floorTruth() {
    Scene truth;
    truth.materials.push_back(Material{});
    Mesh quad;
    quad.positions = {{-4, 0, 4}, {4, 0, 4}, {4, 0, -4}, {-4, 0, -4}};  // (x, y) of the quad -> (8x - 4, 0, 4 - 8y)
    quad.normals.assign(4, glm::vec3(0, 1, 0));
    quad.indices = {0, 1, 2, 0, 2, 3};
    truth.meshes.push_back(quad);
    truth.instances.push_back({});
    return truth;
}

// The file written into the build tree (GltfPlayer reads files), its path returned.
std::string writeGlb(const test::GltfBuilder& b, const std::string& name) {
    const std::string path = test::outDir() + "/" + name;
    const std::vector<uint8_t> glb = b.glb();
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
    return path;
}

struct Built {
    std::vector<uint8_t> glb;
    Scene truth;
};

Built build() {
    Built out;
    test::GltfBuilder b;
    out.truth = floorTruth();
    Scene& truth = out.truth;
    addFloor(b);
    const int cube = b.box();

    // Instancing: a node at (-1.5, 0, -0.5), turned 20 degrees about y, with three instances.
    const glm::dmat4 nodeWorld = translation({-1.5, 0, -0.5}) * glm::mat4_cast(axisAngle(20, {0, 1, 0}));
    const std::vector<Instance> instances = {{{0, 0.5, 0}, {1, 1, 1}, axisAngle(0, {0, 1, 0})},
                                             {{1.4, 0.75, 0.4}, {0.5, 1.5, 0.5}, axisAngle(45, {0, 1, 0})},
                                             {{-0.4, 0.9, 1.3}, {0.8, 0.8, 0.8}, axisAngle(30, {1, 0, 0})}};
    std::vector<float> t, r, sc;
    for (const Instance& i : instances) {
        t.insert(t.end(), {float(i.t.x), float(i.t.y), float(i.t.z)});
        r.insert(r.end(), {float(i.r.x), float(i.r.y), float(i.r.z), float(i.r.w)});
        sc.insert(sc.end(), {float(i.s.x), float(i.s.y), float(i.s.z)});
        const glm::dmat4 world = nodeWorld * translation(i.t) * glm::mat4_cast(i.r) * glm::scale(glm::dmat4(1.0), i.s);
        addCube(truth, [&](const glm::dvec3& p) { return glm::dvec3(world * glm::dvec4(p, 1.0)); });
    }
    const glm::dquat nodeRotation = axisAngle(20, {0, 1, 0});
    b.node({{"mesh", cube},
            {"translation", {-1.5, 0, -0.5}},
            {"rotation", {nodeRotation.x, nodeRotation.y, nodeRotation.z, nodeRotation.w}},
            {"extensions",
             {{"EXT_mesh_gpu_instancing",
               {{"attributes", {{"TRANSLATION", b.floats(t, "VEC3", 3)}, {"ROTATION", b.floats(r, "VEC4", 4)}, {"SCALE", b.floats(sc, "VEC3", 3)}}}}}}}});
    b.addUsed("EXT_mesh_gpu_instancing");

    // A morph target: the cube's top raised by 1 m at weight 0.6 (the mesh's default weights),
    // the whole lifted by 0.5 so it stands on the floor, at (1.5, 0, -1).
    const test::BoxData d = test::boxData();
    std::vector<float> delta;
    for (size_t v = 0; v < d.positions.size() / 3; ++v) delta.insert(delta.end(), {0.0f, d.positions[3 * v + 1] > 0 ? 1.0f : 0.0f, 0.0f});
    const int morphed = b.box();
    b.targets(morphed, {{{"POSITION", b.floats(delta, "VEC3", 3)}}}, {0.6});
    b.node({{"mesh", morphed}, {"translation", {1.5, 0.5, -1.0}}});
    addCube(truth, [](const glm::dvec3& p) { return p + glm::dvec3(1.5, 0.5, -1.0) + glm::dvec3(0, p.y > 0 ? 0.6 : 0.0, 0); });

    // A skin: the cube at (1.2, 0.5, 1.4) with its bottom on joint 0 (at (1.2, 0, 1.4)) and its top
    // on joint 1, a child 1 m above joint 0 turned 30 degrees about z; the inverse bind matrices
    // undo the joints' rest places (translations only), so the top turns about (1.2, 1.0, 1.4).
    const glm::dvec3 skinAt(1.2, 0.5, 1.4);
    std::vector<float> skinPos, skinNrm, weights;
    std::vector<uint8_t> joints;
    for (size_t v = 0; v < d.positions.size() / 3; ++v) {
        const bool top = d.positions[3 * v + 1] > 0;
        for (int k = 0; k < 3; ++k) skinPos.push_back(d.positions[3 * v + size_t(k)] + float(skinAt[k]));
        for (int k = 0; k < 3; ++k) skinNrm.push_back(d.normals[3 * v + size_t(k)]);
        joints.insert(joints.end(), {uint8_t(top ? 1 : 0), 0, 0, 0});
        weights.insert(weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
    }
    const int skinned = b.mesh({{"POSITION", b.floats(skinPos, "VEC3", 3)}, {"NORMAL", b.floats(skinNrm, "VEC3", 3)},
                                {"JOINTS_0", b.ubytes(joints, "VEC4", 4)}, {"WEIGHTS_0", b.floats(weights, "VEC4", 4)}},
                               b.indices(d.indices));
    const glm::dvec3 j0(1.2, 0.0, 1.4), j1Offset(0, 1.0, 0);  // joint 0 under the cube, joint 1 at its top's centre
    const glm::dmat4 rest0 = translation(j0), rest1 = translation(j0 + j1Offset);
    const glm::dmat4 ibm0 = glm::inverse(rest0), ibm1 = glm::inverse(rest1);
    std::vector<float> ibm;
    for (const glm::dmat4& m : {ibm0, ibm1})
        for (int c = 0; c < 4; ++c)
            for (int k = 0; k < 4; ++k) ibm.push_back(float(m[c][k]));
    const int base = int(b.doc()["nodes"].size());
    const int skin = b.skin({base + 1, base + 2}, b.floats(ibm, "MAT4", 16));
    const glm::dquat bend = axisAngle(30, {0, 0, 1});
    b.node({{"mesh", skinned}, {"skin", skin}});
    b.node({{"translation", {j0.x, j0.y, j0.z}}, {"children", {base + 2}}});
    b.node({{"translation", {j1Offset.x, j1Offset.y, j1Offset.z}}, {"rotation", {bend.x, bend.y, bend.z, bend.w}}}, false);
    const glm::dmat4 world1 = translation(j0) * translation(j1Offset) * glm::mat4_cast(bend);
    addCube(truth, [&](const glm::dvec3& p) {
        const glm::dvec3 v = p + skinAt;
        return p.y > 0 ? glm::dvec3(world1 * ibm1 * glm::dvec4(v, 1.0)) : v;  // joint 0: rest0 * ibm0 = I
    });
    out.glb = b.glb();
    return out;
}

// The player's pose at t under the test's own sun and camera.
std::function<Result<Scene>(double)> posedUnder(GltfPlayer& player, const Light& sun, const Camera& cam) {
    return [&player, sun, cam](double t) -> Result<Scene> {
        auto g = player.at(t, 0);
        if (!g) return penumbra::Unexpected(g.error());
        g->scene.lights = {sun};
        g->scene.cameras = {cam};
        return std::move(g->scene);
    };
}

// `frames` frames 0.5 s apart played from `first` through `poseAt`, the last judged against
// `truth` (the test's own placement of what the file describes at that time).
test::Judged judgePlayed(const Scene& first, const std::string& name, const std::function<Result<Scene>(double)>& poseAt, Scene truth,
                         const Light& sun, const Camera& cam, int frames) {
    truth.lights = {sun};
    truth.cameras = {cam};
    tools::RenderRequest req;
    req.frames = uint32_t(frames);
    req.poseAt = poseAt;
    req.frameSeconds = 0.5;
    test::JudgeOptions o;
    o.truth = &truth;
    return test::judge(first, name, req, o);
}

}  // namespace

class PosedGltf : public test::GpuTest {};

TEST_F(PosedGltf, InstancedMorphedAndSkinnedCubesMatchTheReferenceOfTheirOwnFormulas) {
    Built built = build();
    auto loaded = loadGltfFromMemory(built.glb, "posed.glb");
    ASSERT_TRUE(loaded) << loaded.error().describe();
    Scene scene = std::move(loaded->scene);
    EXPECT_EQ(scene.instances.size(), built.truth.instances.size()) << "floor, 3 instances, a morphed and a skinned cube";
    Light sun = defaultSun();
    sun.direction = glm::normalize(glm::dvec3(-0.5, -0.8, -0.35));
    scene.lights = {sun};
    Camera cam = test::lookAt({4.5, 4.0, 5.5}, {0.0, 0.4, 0.0}, 0.1, 40.0);
    scene.cameras = {cam};
    built.truth.lights = scene.lights;
    built.truth.cameras = scene.cameras;
    test::JudgeOptions o;
    o.truth = &built.truth;
    const test::Judged j = test::judge(scene, "posed_gltf", tools::RenderRequest{}, o);
    const auto missed = test::violations(j);
    EXPECT_TRUE(missed.empty()) << "posed glTF misses:" << test::joined(missed) << test::whereWrong(j);
    // Each posed cube is in view and judged: the AOV agrees with the reference on most pixels.
    EXPECT_GT(j.cmp.aov.agreeing, 200000u) << j.cmp.aov.describe();
    // One light, one pass: the floor, the three instances as one instanced draw, the morphed and
    // the skinned cube (each a mesh of its own).
    ASSERT_FALSE(j.frame.frameLog.empty());
    EXPECT_EQ(j.frame.frameLog.back().mainDrawCalls, 4u) << "EXT_mesh_gpu_instancing's three copies are one instanced draw";
}

// Playback (GltfPlayer, penumbra-view --window and --frames): a cube node whose translation is
// animated (LINEAR keyframes at 0 and 2 s) over a floor, read once and posed at each frame's time.
// Frames step 0.5 s: the cube moves by moveInstances (no upload after the first frame, as it is
// the only dynamic instance), and the last frame (t = 1.5 s) is judged against the cube placed by
// the test's own interpolation, x = -1.5 + 3 t / 2.
TEST_F(PosedGltf, AnAnimatedNodePlaysFrameByFrameWhereItsKeyframesPutIt) {
    test::GltfBuilder b;
    addFloor(b);
    const int cube = b.box();
    b.node({{"mesh", cube}, {"translation", {-1.5, 0.5, 0.0}}});
    const int times = b.floats({0.0f, 2.0f}, "SCALAR", 1);
    const int values = b.floats({-1.5f, 0.5f, 0.0f, 1.5f, 0.5f, 0.0f}, "VEC3", 3);
    b.animation({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}}},
                {{{"input", times}, {"output", values}, {"interpolation", "LINEAR"}}}, "slide");
    const std::string path = writeGlb(b, "animated_node.glb");
    auto player = GltfPlayer::open(path);
    ASSERT_TRUE(player) << player.error().describe();
    ASSERT_EQ((*player)->animations().size(), 1u);
    EXPECT_EQ((*player)->animations()[0].end, 2.0);
    Light sun = defaultSun();
    sun.direction = glm::normalize(glm::dvec3(0.45, -0.7, 0.35));  // the shadow falls toward the camera
    const Camera cam = test::lookAt({3.5, 4.5, 6.0}, {0.0, 0.3, 0.0}, 0.1, 40.0);
    const auto poseAt = posedUnder(**player, sun, cam);
    auto first = poseAt(0.0);
    ASSERT_TRUE(first) << first.error().describe();
    ASSERT_EQ(first->instances.size(), 2u);
    EXPECT_FALSE(first->instances[0].dynamic) << "the floor does not move";
    EXPECT_TRUE(first->instances[1].dynamic) << "the animation moves the cube's node";
    // The truth at the last frame's time.
    constexpr int kFrames = 4;
    const double last = 0.5 * (kFrames - 1);
    Scene truth = floorTruth();
    const glm::dvec3 at(-1.5 + 3.0 * last / 2.0, 0.5, 0.0);
    addCube(truth, [&](const glm::dvec3& p) { return p + at; });
    const test::Judged j = judgePlayed(*first, "animated_gltf", poseAt, truth, sun, cam, kFrames);
    ASSERT_TRUE(j.ok);
    ASSERT_EQ(j.frame.frameLog.size(), size_t(kFrames));
    for (int f = 1; f < kFrames; ++f) {
        EXPECT_TRUE(j.frame.frameLog[size_t(f)].moved) << "frame " << f << " should move the cube";
        EXPECT_FALSE(j.frame.frameLog[size_t(f)].uploaded) << "frame " << f << " should move the cube without an upload";
    }
    const auto missed = test::violations(j);
    EXPECT_TRUE(missed.empty()) << "the played glTF misses:" << test::joined(missed) << test::whereWrong(j);
    EXPECT_GT(j.cmp.aov.agreeing, 200000u) << j.cmp.aov.describe();
}

// A morph target's weight animated (0 at 0 s, 1 at 2 s): the cube's top rises 1 m times the
// weight. Playback changes the mesh's vertices, not its transform, so each later frame uploads
// the scene again; the last frame (t = 1.5 s, weight 0.75) is judged against the cube the test
// raises itself. A player whose poses were not uploaded would show weight 0 and fail the AOV.
TEST_F(PosedGltf, AMorphWeightAnimationPlaysItsVerticesFrameByFrame) {
    test::GltfBuilder b;
    addFloor(b);
    const test::BoxData d = test::boxData();
    std::vector<float> delta;
    for (size_t v = 0; v < d.positions.size() / 3; ++v) delta.insert(delta.end(), {0.0f, d.positions[3 * v + 1] > 0 ? 1.0f : 0.0f, 0.0f});
    const int cube = b.box();
    b.targets(cube, {{{"POSITION", b.floats(delta, "VEC3", 3)}}}, {0.0});
    b.node({{"mesh", cube}, {"translation", {0.0, 0.5, 0.0}}});
    b.animation({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "weights"}}}}},
                {{{"input", b.floats({0.0f, 2.0f}, "SCALAR", 1)}, {"output", b.floats({0.0f, 1.0f}, "SCALAR", 1)}, {"interpolation", "LINEAR"}}},
                "rise");
    const std::string path = writeGlb(b, "animated_morph.glb");
    auto player = GltfPlayer::open(path);
    ASSERT_TRUE(player) << player.error().describe();
    Light sun = defaultSun();
    sun.direction = glm::normalize(glm::dvec3(0.45, -0.7, 0.35));
    const Camera cam = test::lookAt({3.5, 4.5, 6.0}, {0.0, 0.6, 0.0}, 0.1, 40.0);
    const auto poseAt = posedUnder(**player, sun, cam);
    auto first = poseAt(0.0);
    ASSERT_TRUE(first) << first.error().describe();
    constexpr int kFrames = 4;
    const double weight = 0.5 * (kFrames - 1) / 2.0;  // LINEAR from 0 at 0 s to 1 at 2 s
    Scene truth = floorTruth();
    addCube(truth, [&](const glm::dvec3& p) { return p + glm::dvec3(0.0, 0.5, 0.0) + glm::dvec3(0, p.y > 0 ? weight : 0.0, 0); });
    const test::Judged j = judgePlayed(*first, "animated_morph", poseAt, truth, sun, cam, kFrames);
    ASSERT_TRUE(j.ok);
    for (int f = 1; f < kFrames; ++f) EXPECT_TRUE(j.frame.frameLog[size_t(f)].uploaded) << "frame " << f << ": the morphed vertices changed";
    const auto missed = test::violations(j);
    EXPECT_TRUE(missed.empty()) << "the played morph misses:" << test::joined(missed) << test::whereWrong(j);
    EXPECT_GT(j.cmp.aov.agreeing, 200000u) << j.cmp.aov.describe();
}

// Instanced draws in both passes: a node of 25 EXT_mesh_gpu_instancing copies of a cube, marked
// dynamic ({"penumbra_dynamic": true}: not merged into the static casters), over a floor, under one
// spot. The light pass draws the merged floor and the 25 copies as one instanced draw (2 draws),
// the main pass the floor and the copies (2 draws); the shadows are judged at 1280x720 against the
// cubes placed by the test's own formula.
TEST_F(PosedGltf, InstancedDynamicCopiesAreOneInstancedDrawInBothPassesAndShadowRight) {
    test::GltfBuilder b;
    addFloor(b);
    const int cube = b.box();
    std::vector<float> t, sc;
    Scene truth = floorTruth();
    for (int k = 0; k < 25; ++k) {
        const glm::dvec3 at(-2.0 + 1.0 * (k % 5), 0.5 + 0.1 * (k % 3), -2.0 + 1.0 * (k / 5));
        t.insert(t.end(), {float(at.x), float(at.y), float(at.z)});
        sc.insert(sc.end(), {0.4f, 0.4f, 0.4f});
        addCube(truth, [&](const glm::dvec3& p) { return glm::dvec3(glm::vec3(at)) + p * double(0.4f); });  // T * S
    }
    b.node({{"mesh", cube},
            {"extras", {{"penumbra_dynamic", true}}},
            {"extensions",
             {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", b.floats(t, "VEC3", 3)}, {"SCALE", b.floats(sc, "VEC3", 3)}}}}}}}});
    b.addUsed("EXT_mesh_gpu_instancing");
    auto loaded = loadGltfFromMemory(b.glb(), "instanced_dynamic.glb");
    ASSERT_TRUE(loaded) << loaded.error().describe();
    Scene scene = std::move(loaded->scene);
    ASSERT_EQ(scene.instances.size(), 26u);
    Light spot;
    spot.type = LightType::Spot;
    spot.position = {1.0, 5.0, 1.5};
    spot.direction = glm::normalize(glm::dvec3(-0.2, -1.0, -0.3));
    spot.outerConeAngle = 0.8f;
    spot.innerConeAngle = 0.6f;
    spot.intensity = 60.0f;
    scene.lights = {spot};
    scene.cameras = {test::lookAt({4.5, 5.5, 6.5}, {0.0, 0.3, 0.0}, 0.1, 40.0)};
    truth.lights = scene.lights;
    truth.cameras = scene.cameras;
    test::JudgeOptions o;
    o.truth = &truth;
    const test::Judged j = test::judge(scene, "instanced_dynamic", tools::RenderRequest{}, o);
    const auto missed = test::violations(j);
    EXPECT_TRUE(missed.empty()) << "instanced dynamic copies miss:" << test::joined(missed) << test::whereWrong(j);
    ASSERT_FALSE(j.frame.frameLog.empty());
    EXPECT_EQ(j.frame.frameLog.back().lightDrawCalls, 2u) << "the merged floor and one instanced draw of the 25 copies";
    EXPECT_EQ(j.frame.frameLog.back().mainDrawCalls, 2u) << "the floor and one instanced draw of the 25 copies";
}
