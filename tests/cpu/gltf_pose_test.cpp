// glTF posing at load time against the glTF definitions evaluated in the tests: instancing, morph
// targets, skins, animation, texture transforms, emissive, and the posing claims of bad input.
#include "gltf_builder.h"
#include "gltf_test_support.h"

#include <penumbra/gltf.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>
#include <optional>

using namespace penumbra;
using namespace penumbra::test;

// ---- posing at load time: instancing, morph targets, skins, animation, texture transforms ---------
// Each expected value comes from the glTF definitions evaluated here in double precision with
// matrices built entry by entry, not from the loader's code paths (GLM's quaternion casts).

namespace {
using dmat4 = glm::dmat4;
using dvec3 = glm::dvec3;

dmat4 translation(const dvec3& t) {
    dmat4 m(1.0);
    m[3] = glm::dvec4(t, 1.0);
    return m;
}
dmat4 scaling(const dvec3& s) { return dmat4(glm::dvec4(s.x, 0, 0, 0), glm::dvec4(0, s.y, 0, 0), glm::dvec4(0, 0, s.z, 0), glm::dvec4(0, 0, 0, 1)); }
// The rotation matrix of the unit quaternion (x, y, z, w), written out (row r, column c as m[c][r]).
dmat4 rotation(double x, double y, double z, double w) {
    dmat4 m(1.0);
    m[0][0] = 1 - 2 * (y * y + z * z), m[1][0] = 2 * (x * y - z * w), m[2][0] = 2 * (x * z + y * w);
    m[0][1] = 2 * (x * y + z * w), m[1][1] = 1 - 2 * (x * x + z * z), m[2][1] = 2 * (y * z - x * w);
    m[0][2] = 2 * (x * z - y * w), m[1][2] = 2 * (y * z + x * w), m[2][2] = 1 - 2 * (x * x + y * y);
    return m;
}
dmat4 rotationZ(double a) { return rotation(0, 0, std::sin(a / 2), std::cos(a / 2)); }
dvec3 apply(const dmat4& m, const glm::vec3& p) { return dvec3(m * glm::dvec4(dvec3(p), 1.0)); }

Result<GltfScene> loadAt(const GltfBuilder& b, std::optional<double> time, int animation = 0) {
    GltfLoadOptions o;
    o.time = time;
    o.animation = animation;
    const std::vector<uint8_t> bytes = b.glb();
    return loadGltfFromMemory(bytes, "test.glb", {}, {}, o);
}
}  // namespace

TEST(GltfInstancing, EachOf125InstancesIsWhereNodeWorldTimesTRSPutsIt) {
    GltfBuilder b;
    b.quad();
    std::vector<float> t, r, s;
    for (int i = 0; i < 125; ++i) {
        const dvec3 axis = glm::normalize(dvec3(1, i % 3, 2));
        const double half = 0.05 * i;
        t.insert(t.end(), {float(2 * (i % 5)), float(2 * (i / 5 % 5)), float(2 * (i / 25))});
        r.insert(r.end(), {float(axis.x * std::sin(half)), float(axis.y * std::sin(half)), float(axis.z * std::sin(half)), float(std::cos(half))});
        s.insert(s.end(), {float(1 + 0.01 * i), 1.0f, float(0.5 + 0.02 * i)});
    }
    const double h = std::sin(std::numbers::pi / 12), c = std::cos(std::numbers::pi / 12);  // 30 degrees about Y
    b.node({{"mesh", 0}, {"translation", {10.0, 0.0, -3.0}}, {"rotation", {0.0, h, 0.0, c}}, {"scale", {2.0, 2.0, 2.0}},
            {"extensions", {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", b.floats(t, "VEC3", 3)},
                                                                        {"ROTATION", b.floats(r, "VEC4", 4)},
                                                                        {"SCALE", b.floats(s, "VEC3", 3)}}}}}}}});
    b.addUsed("EXT_mesh_gpu_instancing");
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    ASSERT_EQ(g->scene.instances.size(), 125u) << "one mesh instance per glTF instance, not 1 of 125";
    EXPECT_EQ(g->scene.meshes.size(), 1u);
    EXPECT_TRUE(g->unsupported.empty());
    const dmat4 node = translation({10, 0, -3}) * rotation(0, h, 0, c) * scaling({2, 2, 2});
    for (size_t i = 0; i < 125; ++i) {
        const double qx = r[4 * i], qy = r[4 * i + 1], qz = r[4 * i + 2], qw = r[4 * i + 3];
        const double len = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
        const dmat4 expected = node * translation({t[3 * i], t[3 * i + 1], t[3 * i + 2]}) *
                               rotation(qx / len, qy / len, qz / len, qw / len) * scaling({s[3 * i], s[3 * i + 1], s[3 * i + 2]});
        const MeshInstance& inst = g->scene.instances[i];
        for (const glm::vec3& p : g->scene.meshes[inst.mesh].positions)
            expectNear(apply(inst.worldFromObject, p), apply(expected, p), 1e-9, "instance corner");
    }
    GltfLimits limits;
    limits.maxInstances = 124;
    const std::vector<uint8_t> bytes = b.glb();
    auto over = loadGltfFromMemory(bytes, "test.glb", {}, limits);
    ASSERT_FALSE(over);
    EXPECT_NE(over.error().message.find("GltfLimits::maxInstances"), std::string::npos) << over.error().message;
    limits.maxInstances = 125;
    EXPECT_TRUE(loadGltfFromMemory(bytes, "test.glb", {}, limits)) << "exactly the limit loads";
}

TEST(GltfMorph, DefaultAndNodeWeightsMoveTheTargetAndSplitTheSharedPrimitive) {
    GltfBuilder b;
    const int mesh = b.quad();
    const int dp = b.floats({0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 2}, "VEC3", 3);  // lifts the top edge by 2 per unit weight
    const int dn = b.floats({0, 0, 0, 0, 0, 0, 0, -1, 0, 0, -1, 0}, "VEC3", 3);
    b.targets(mesh, {{{"POSITION", dp}, {"NORMAL", dn}}}, {0.5});
    b.node({{"mesh", mesh}});                                                         // the mesh's weights: 0.5
    b.node({{"mesh", mesh}, {"weights", {0.25}}, {"translation", {5.0, 0.0, 0.0}}});  // the node's override them
    b.node({{"mesh", mesh}, {"weights", {0.5}}});                                     // the same pose as the first
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    ASSERT_EQ(g->scene.instances.size(), 3u);
    EXPECT_EQ(g->scene.meshes.size(), 2u) << "two distinct weights, two meshes";
    EXPECT_EQ(g->scene.instances[0].mesh, g->scene.instances[2].mesh);
    for (const auto& [instance, w] : {std::pair{0, 0.5}, {1, 0.25}}) {
        const Mesh& m = g->scene.meshes[g->scene.instances[size_t(instance)].mesh];
        // pos = base + w * delta; normal = normalize(base + w * delta)
        expectNear(m.positions[1], {1, 0, 0}, 0, "unmoved vertex");
        expectNear(m.positions[2], {1, 1, 2 * w}, 1e-7, "moved vertex");
        expectNear(m.positions[3], {0, 1, 2 * w}, 1e-7, "moved vertex");
        expectNear(m.normals[2], glm::normalize(dvec3(0, -w, 1)), 1e-6, "re-normalized normal");
    }
}

namespace {
// A strip of 2 x 5 vertices up y = 0..2 bound to two joints: joint 0 at the origin, joint 1 at
// (0, 1, 0), weights 1 - y/2 and y/2. Nodes: 0 the skinned mesh, 1 and 2 the joints.
struct Strip {
    GltfBuilder b;
    std::vector<float> positions;
    std::vector<double> w1;  // joint 1's weight per vertex
};
Strip skinnedStrip(int copies = 1) {
    Strip s;
    std::vector<float> normals, weights;
    std::vector<uint8_t> joints;
    std::vector<uint16_t> idx;
    for (int k = 0; k < 5; ++k)
        for (float x : {-0.1f, 0.1f}) {
            const float y = 0.5f * float(k);
            s.positions.insert(s.positions.end(), {x, y, 0.0f});
            normals.insert(normals.end(), {0.6f, 0, 0.8f});  // tilted: blended rotations scale it unevenly
            joints.insert(joints.end(), {0, 1, 0, 0});
            weights.insert(weights.end(), {1 - y / 2, y / 2, 0, 0});
            s.w1.push_back(y / 2);
        }
    for (uint16_t k = 0; k < 4; ++k) {
        const uint16_t a = uint16_t(2 * k);
        idx.insert(idx.end(), {a, uint16_t(a + 1), uint16_t(a + 3), a, uint16_t(a + 3), uint16_t(a + 2)});
    }
    GltfBuilder& b = s.b;
    const int mesh = b.mesh({{"POSITION", b.floats(s.positions, "VEC3", 3)}, {"NORMAL", b.floats(normals, "VEC3", 3)},
                             {"JOINTS_0", b.ubytes(joints, "VEC4", 4)}, {"WEIGHTS_0", b.floats(weights, "VEC4", 4)}},
                            b.indices(idx));
    // Inverse bind matrices: the joints' rest worlds are the identity and translate(0, 1, 0).
    const int ibm = b.floats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1}, "MAT4", 16);
    for (int i = 0; i < copies; ++i) {
        const int base = int(b.doc()["nodes"].size());
        const int skin = b.skin({base + 1, base + 2}, ibm);
        b.node({{"mesh", mesh}, {"skin", skin}, {"translation", {100.0, 100.0, 100.0}}});  // ignored, as glTF says
        b.node({{"translation", {3.0 * (i + 1), 0.0, 0.0}}, {"children", {base + 2}}});
        b.node({{"translation", {0.0, 1.0, 0.0}}, {"rotation", {0.0, 0.0, std::sin(std::numbers::pi / 4), std::cos(std::numbers::pi / 4)}}}, false);
    }
    return s;
}

// Compares the loaded skinned strip with sum_i w_i * (jointWorld_i * inverseBind_i) * v and
// normals with the blended matrix's inverse transpose, both evaluated here.
void expectSkinned(const GltfScene& g, const Strip& s, const dmat4& joint0, const dmat4& joint1) {
    ASSERT_EQ(g.scene.instances.size(), 1u);
    const MeshInstance& inst = g.scene.instances[0];
    const Mesh& m = g.scene.meshes[inst.mesh];
    ASSERT_EQ(m.positions.size(), 10u);
    const dmat4 bind1 = translation({0, -1, 0});
    for (size_t v = 0; v < 10; ++v) {
        const dmat4 blended = (1 - s.w1[v]) * joint0 + s.w1[v] * (joint1 * bind1);
        const dvec3 p(s.positions[3 * v], s.positions[3 * v + 1], s.positions[3 * v + 2]);
        expectNear(apply(inst.worldFromObject, m.positions[v]), dvec3(blended * glm::dvec4(p, 1)), 2e-6, "skinned vertex");
        const dvec3 n = glm::normalize(glm::inverse(glm::transpose(glm::dmat3(blended))) * dvec3(0.6f, 0, 0.8f));
        expectNear(dvec3(m.normals[v]), n, 1e-6, "skinned normal");
    }
}
}  // namespace

TEST(GltfSkin, AStripBentByTwoJointsMatchesTheSkinningFormula) {
    const Strip s = skinnedStrip();
    auto g = load(s.b);
    ASSERT_TRUE(g) << g.error().message;
    const dmat4 joint0 = translation({3, 0, 0}), joint1 = joint0 * translation({0, 1, 0}) * rotationZ(std::numbers::pi / 2);
    expectSkinned(*g, s, joint0, joint1);
    // The joint 1 end of the strip (y = 2, weight 1) turns 90 degrees about (3, 1, 0): x = 3 - 1.
    const Mesh& m = g->scene.meshes[g->scene.instances[0].mesh];
    EXPECT_NEAR(apply(g->scene.instances[0].worldFromObject, m.positions[8]).x, 2.0, 1e-6);
}

TEST(GltfSkin, EightyFourSkinnedCopiesGoToEightyFourPlaces) {
    auto g = load(skinnedStrip(84).b);
    ASSERT_TRUE(g) << g.error().message;
    ASSERT_EQ(g->scene.instances.size(), 84u);
    std::vector<double> x;
    for (const MeshInstance& inst : g->scene.instances) x.push_back(g->scene.instanceBounds(inst).min.x);
    for (size_t i = 0; i < 84; ++i) EXPECT_NEAR(x[i], 3.0 * double(i + 1) - 1.0, 1e-5) << "copy " << i;  // its tip at x = root - 1
}

namespace {
// Five quads, each animated on one path by animation 0: translation (LINEAR), scale (STEP),
// rotation (LINEAR, slerp), translation (CUBICSPLINE, x = t^3), morph weights of three targets (LINEAR).
GltfBuilder animatedQuads() {
    GltfBuilder b;
    const int quad = b.quad();
    const int morphed = b.mesh(b.doc()["meshes"][0]["primitives"][0]["attributes"], 2);
    const int still = b.floats(std::vector<float>(12, 0.0f), "VEC3", 3);  // three targets: only the first moves
    b.targets(morphed, {{{"POSITION", b.floats({0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 2}, "VEC3", 3)}}, {{"POSITION", still}}, {{"POSITION", still}}});
    for (int i = 0; i < 4; ++i) b.node({{"mesh", quad}, {"translation", {7.0, 7.0, 7.0}}});
    b.node({{"mesh", morphed}});
    const double s = std::sin(std::numbers::pi / 4), c = std::cos(std::numbers::pi / 4);
    const nlohmann::json samplers = {
        {{"input", b.floats({0, 1, 3}, "SCALAR", 1)}, {"output", b.floats({0, 0, 0, 2, 0, 0, 2, 4, 0}, "VEC3", 3)}},
        {{"input", b.floats({0, 1}, "SCALAR", 1)}, {"output", b.floats({1, 1, 1, 3, 3, 3}, "VEC3", 3)}, {"interpolation", "STEP"}},
        // 0 to 90 degrees about Y; the second key negated (the same rotation) must still take the short way
        {{"input", b.floats({0, 2}, "SCALAR", 1)}, {"output", b.floats({0, 0, 0, 1, 0, float(-s), 0, float(-c)}, "VEC4", 4)}},
        // in-tangent, value, out-tangent per key: x(t) = t^3 has x(0) = 0, x'(0) = 0, x(2) = 8, x'(2) = 12
        {{"input", b.floats({0, 2}, "SCALAR", 1)},
         {"output", b.floats({0, 0, 0, 0, 0, 0, 0, 0, 0, 12, 0, 0, 8, 0, 0, 0, 0, 0}, "VEC3", 3)},
         {"interpolation", "CUBICSPLINE"}},
        {{"input", b.floats({0, 2}, "SCALAR", 1)}, {"output", b.floats({0, 0.5f, 0.5f, 1, 0.5f, 0.5f}, "SCALAR", 1)}}};
    const nlohmann::json channels = {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                                     {{"sampler", 1}, {"target", {{"node", 1}, {"path", "scale"}}}},
                                     {{"sampler", 2}, {"target", {{"node", 2}, {"path", "rotation"}}}},
                                     {{"sampler", 3}, {"target", {{"node", 3}, {"path", "translation"}}}},
                                     {{"sampler", 4}, {"target", {{"node", 4}, {"path", "weights"}}}}};
    b.animation(channels, samplers, "walk");
    return b;
}
}  // namespace

TEST(GltfAnimation, ChannelsSampledAtSeveralTimesMatchHandComputedValues) {
    const GltfBuilder b = animatedQuads();
    auto still = loadAt(b, std::nullopt);
    ASSERT_TRUE(still) << still.error().message;
    expectNear(dvec3(still->scene.instances[0].worldFromObject[3]), {7, 7, 7}, 0, "no time: the static pose");
    ASSERT_EQ(still->animations.size(), 1u);
    EXPECT_EQ(still->animations[0].name, "walk");
    EXPECT_DOUBLE_EQ(still->animations[0].start, 0.0);
    EXPECT_DOUBLE_EQ(still->animations[0].end, 3.0);
    struct Expect { double t; dvec3 translation; double scale, degreesY, cubicX, weight; };
    for (const Expect& e : {Expect{0.0, {0, 0, 0}, 1, 0, 0, 0}, Expect{0.5, {1, 0, 0}, 1, 22.5, 0.125, 0.25},
                            Expect{1.0, {2, 0, 0}, 3, 45, 1, 0.5}, Expect{1.5, {2, 1, 0}, 3, 67.5, 3.375, 0.75},
                            Expect{2.0, {2, 2, 0}, 3, 90, 8, 1}, Expect{10.0, {2, 4, 0}, 3, 90, 8, 1}}) {
        SCOPED_TRACE("t = " + std::to_string(e.t));
        auto g = loadAt(b, e.t);
        ASSERT_TRUE(g) << g.error().message;
        const auto& inst = g->scene.instances;
        expectNear(dvec3(inst[0].worldFromObject[3]), e.translation, 1e-6, "LINEAR translation");
        EXPECT_NEAR(inst[1].worldFromObject[0][0], e.scale, 1e-7) << "STEP scale";
        const double a = e.degreesY * std::numbers::pi / 180;  // Ry(a): x axis to (cos a, 0, -sin a)
        expectNear(dvec3(inst[2].worldFromObject[0]), {std::cos(a), 0, -std::sin(a)}, 1e-6, "slerp rotation");
        EXPECT_NEAR(inst[3].worldFromObject[3].x, e.cubicX, 1e-5) << "CUBICSPLINE x = t^3";
        EXPECT_NEAR(g->scene.meshes[inst[4].mesh].positions[2].z, 2 * e.weight, 1e-6) << "LINEAR weight";
    }
}

TEST(GltfAnimation, SkinsFollowTheAnimatedJointsAndBadOptionsAreNamed) {
    Strip s = skinnedStrip();
    const float h = float(std::sin(std::numbers::pi / 8)), c = float(std::cos(std::numbers::pi / 8));
    s.b.animation({{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}},
                  {{{"input", s.b.floats({0, 1}, "SCALAR", 1)}, {"output", s.b.floats({0, 0, 0, 1, 0, 0, h, c}, "VEC4", 4)}}});
    auto g = loadAt(s.b, 1.0);  // joint 1 turned 45 degrees about Z
    ASSERT_TRUE(g) << g.error().message;
    const dmat4 joint0 = translation({3, 0, 0});
    expectSkinned(*g, s, joint0, joint0 * translation({0, 1, 0}) * rotationZ(std::numbers::pi / 4));
    auto nan = loadAt(s.b, std::nan(""));
    ASSERT_FALSE(nan);
    EXPECT_EQ(nan.error().code, Errc::InvalidArgument);
    EXPECT_NE(nan.error().message.find("GltfLoadOptions::time"), std::string::npos) << nan.error().message;
    EXPECT_FALSE(loadAt(s.b, -1.0));
    auto range = loadAt(s.b, 0.0, 1);
    ASSERT_FALSE(range);
    EXPECT_EQ(range.error().code, Errc::InvalidArgument);
    EXPECT_NE(range.error().message.find("animation 1 is out of range: the file has 1 animation(s)"), std::string::npos)
        << range.error().message;
}

TEST(GltfTextureTransform, BaseColourUvsFollowTheExtensionsMatrix) {
    GltfBuilder b;
    const int tex = b.bmpTexture(2, 2, 255, 128, 0);
    const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    const int uv0 = b.floats({uv, uv + 8}, "VEC2", 2), uv1 = b.floats({uv, uv + 8}, "VEC2", 2);
    const nlohmann::json attrs = {{"POSITION", b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3", 3)},
                                  {"NORMAL", b.floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3", 3)},
                                  {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}};
    const int quadIndices = b.indices({0, 1, 2, 0, 2, 3});
    const double ox = 0.25, oy = -0.5, rot = 0.3, sx = 2, sy = 3;
    auto transformed = [&](const nlohmann::json& t) {
        return nlohmann::json{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", tex}, {"extensions", {{"KHR_texture_transform", t}}}}}}}};
    };
    b.mesh(attrs, quadIndices, 4, b.material(transformed({{"offset", {ox, oy}}, {"rotation", rot}, {"scale", {sx, sy}}})));
    b.mesh(attrs, quadIndices, 4, b.material(transformed({{"rotation", std::numbers::pi / 2}})));
    b.mesh(attrs, quadIndices, 4, b.material(transformed({{"texCoord", 1}, {"scale", {2.0, 2.0}}})));
    for (int m = 0; m < 3; ++m) b.node({{"mesh", m}});
    b.addUsed("KHR_texture_transform");
    b.doc()["extensionsRequired"] = {"KHR_texture_transform"};
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    for (const std::string& w : g->warnings) EXPECT_EQ(w.find("KHR_texture_transform"), std::string::npos) << w;
    EXPECT_TRUE(g->unsupported.empty());
    const auto& inst = g->scene.instances;
    const Mesh& m0 = g->scene.meshes[inst[0].mesh];
    EXPECT_GE(g->scene.materials[inst[0].material].baseColorTexture, 0);
    // The spec's translation * rotation * scale, rotating counter-clockwise in UV space (v down):
    // u' = ox + cos * sx u + sin * sy v, v' = oy - sin * sx u + cos * sy v.
    for (size_t v = 0; v < 4; ++v) {
        const double u = uv[2 * v], w = uv[2 * v + 1];
        EXPECT_NEAR(m0.uv0[v].x, ox + std::cos(rot) * sx * u + std::sin(rot) * sy * w, 1e-6) << v;
        EXPECT_NEAR(m0.uv0[v].y, oy - std::sin(rot) * sx * u + std::cos(rot) * sy * w, 1e-6) << v;
        EXPECT_EQ(m0.uv1[v], glm::vec2(float(u), float(w))) << "the other set is untouched";
    }
    // A quarter turn takes u = (1, 0) to (0, -1): towards the top of the image, counter-clockwise as the image is seen.
    EXPECT_NEAR(g->scene.meshes[inst[1].mesh].uv0[1].x, 0.0, 1e-7);
    EXPECT_NEAR(g->scene.meshes[inst[1].mesh].uv0[1].y, -1.0, 1e-7);
    // texCoord in the extension overrides the reference's: the transform goes to TEXCOORD_1.
    EXPECT_EQ(g->scene.materials[inst[2].material].baseColorTexCoord, 1u);
    EXPECT_EQ(g->scene.meshes[inst[2].mesh].uv1[2], glm::vec2(2, 2));
    EXPECT_EQ(g->scene.meshes[inst[2].mesh].uv0[2], glm::vec2(1, 1));
}

TEST(GltfExtensions, EmissiveIsReadAndUnimplementedExtensionsAreNamed) {
    GltfBuilder b;
    const int tex = b.bmpTexture(1, 1, 10, 20, 30);
    const int uv = b.floats({0, 0, 1, 0, 1, 1, 0, 1}, "VEC2", 2);
    const int mat = b.material({{"emissiveFactor", {1.0, 0.5, 0.25}}, {"emissiveTexture", {{"index", tex}, {"texCoord", 1}}},
                                {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4.0}}}}}});
    b.mesh({{"POSITION", b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3", 3)}, {"TEXCOORD_0", uv}, {"TEXCOORD_1", uv}}, -1, 4, mat);
    b.node({{"mesh", 0}});
    b.doc()["extensionsUsed"] = {"KHR_materials_emissive_strength", "KHR_materials_sheen", "EXT_mesh_gpu_instancing",
                                 "KHR_made_up"};
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    const Material& m = g->scene.materials[g->scene.instances[0].material];
    EXPECT_EQ(m.emissive, glm::vec3(4, 2, 1)) << "factor x strength";
    EXPECT_EQ(m.emissiveTexture, 0);
    EXPECT_EQ(m.emissiveTexCoord, 1u);
    EXPECT_EQ(g->unsupported, (std::vector<std::string>{"KHR_materials_sheen", "KHR_made_up"}));
    for (const std::string& ext : g->unsupported) {
        bool named = false;
        for (const std::string& w : g->warnings) named |= w.find(ext) != std::string::npos;
        EXPECT_TRUE(named) << ext;
    }
}

TEST(GltfBadInput, PosingClaimsAreCheckedAndNamedByTheirJsonPath) {
    auto instanced = [](GltfBuilder& b, const nlohmann::json& attributes) {
        b.node({{"mesh", 0}, {"extensions", {{"EXT_mesh_gpu_instancing", {{"attributes", attributes}}}}}});
    };
    {
        GltfBuilder b;
        b.quad();
        instanced(b, {{"TRANSLATION", b.floats({0, 0, 0, 1, 0, 0}, "VEC3", 3)}, {"SCALE", b.floats({1, 1, 1}, "VEC3", 3)}});
        expectError(load(b), "nodes[0].extensions.EXT_mesh_gpu_instancing.attributes: its accessors have unequal counts (1 and 2)");
    }
    {
        GltfBuilder b;
        b.quad();
        instanced(b, {{"ROTATION", b.floats({0, 0, 0, 1, 0, 0, std::nanf(""), 1}, "VEC4", 4)}});
        expectError(load(b), "nodes[0].extensions.EXT_mesh_gpu_instancing.attributes.ROTATION accessor 3 holds a non-finite value");
    }
    {
        GltfBuilder b;
        b.quad();
        instanced(b, {{"ROTATION", b.floats({0, 0, 0, 2}, "VEC4", 4)}});
        expectError(load(b), "attributes.ROTATION: element 0 is not a unit quaternion (length 2)");
    }
    {
        GltfBuilder b;
        b.quad();
        instanced(b, {{"ROTATION", b.floats({0, 0, 0}, "VEC3", 3)}});
        expectError(load(b), "attributes.ROTATION: accessors[3] holds VEC3 of componentType 5126, not VEC4 float");
    }
    {
        Strip s = skinnedStrip();
        s.b.doc()["skins"][0]["joints"] = {2};  // one joint; the strip names joint 1
        s.b.doc()["skins"][0].erase("inverseBindMatrices");
        expectError(load(s.b), "meshes[0].primitives[0].attributes.JOINTS_0: vertex 0 names joint 1, but skins[0] has 1 joints");
    }
    {
        GltfBuilder b;
        const int mesh = b.quad();
        b.targets(mesh, {{{"POSITION", b.floats({0, 0, 0, 0, 0, 0, 0, 0, 1}, "VEC3", 3)}}});
        b.node({{"mesh", 0}});
        expectError(load(b), "meshes[0].primitives[0].targets[0].POSITION: has 3 elements but the primitive's POSITION has 4");
    }
    {
        GltfBuilder b = animatedQuads();
        const int input = b.floats({0, 2, 1}, "SCALAR", 1);
        b.doc()["animations"][0]["samplers"][0]["input"] = input;
        expectError(load(b), "animations[0].samplers[0].input: keyframe times are not strictly increasing (time 2 is 1, after 2)");
    }
    {
        GltfBuilder b = animatedQuads();
        b.doc()["animations"][0]["samplers"][3]["interpolation"] = "LINEAR";  // 6 values for 2 keys
        expectError(load(b), "animations[0].samplers[3].output: has 6 elements; 2 keyframes need 2");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}});
        b.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {1e39, 0}}}}}}}}}}});
        b.doc()["textures"] = nlohmann::json::array({nlohmann::json::object()});
        expectError(load(b), "materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform.offset[0]: 1e+39");
    }
}
