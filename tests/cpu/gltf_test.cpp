// glTF input: the shared Khronos sample models against the counts their manifest gives, glTF's
// conventions against hand-computed cases, and bad input against the messages it must give.
#include "gltf_builder.h"

#include <penumbra/gltf.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

using namespace penumbra;
using penumbra::test::GltfBuilder;

namespace {

const std::string kAssets = PENUMBRA_ASSETS_DIR;

Result<GltfScene> load(const GltfBuilder& b, const std::string& name = "test.glb") {
    const std::vector<uint8_t> bytes = b.glb();
    return loadGltfFromMemory(bytes, name);
}

void expectNear(const glm::dvec3& a, const glm::dvec3& b, double tol, const char* what) {
    EXPECT_NEAR(a.x, b.x, tol) << what;
    EXPECT_NEAR(a.y, b.y, tol) << what;
    EXPECT_NEAR(a.z, b.z, tol) << what;
}

}  // namespace

TEST(GltfAssets, EveryModelLoadsWithTheManifestCounts) {
    std::ifstream in(kAssets + "/manifest.json");
    ASSERT_TRUE(in) << "missing " << kAssets << "/manifest.json";
    const nlohmann::json manifest = nlohmann::json::parse(in);
    ASSERT_TRUE(manifest.contains("models"));
    size_t models = 0;
    for (const auto& [name, m] : manifest["models"].items()) {
        SCOPED_TRACE(name);
        auto g = loadGltf(kAssets + "/" + m["main_file"].get<std::string>());
        ASSERT_TRUE(g) << g.error().message;
        const Scene& s = g->scene;
        EXPECT_EQ(s.triangleCount(), m["triangles"].get<size_t>());
        EXPECT_EQ(s.cameras.size(), m["cameras"].get<size_t>());
        ASSERT_EQ(s.lights.size(), m["lights"].size());
        for (size_t i = 0; i < s.lights.size(); ++i) {
            EXPECT_EQ(lightTypeName(s.lights[i].type), m["lights"][i]["type"].get<std::string>());
            EXPECT_FLOAT_EQ(s.lights[i].intensity, m["lights"][i]["intensity"].get<float>());
        }
        bool uv1 = false;
        for (const MeshInstance& inst : s.instances) uv1 |= !s.meshes[inst.mesh].uv1.empty();
        EXPECT_EQ(uv1, m["texcoord1"].get<bool>());
        size_t mirrored = 0;
        for (const MeshInstance& inst : s.instances) mirrored += glm::determinant(glm::dmat3(inst.worldFromObject)) < 0;
        if (m["negative_determinant_mesh_nodes"].get<int>() > 0) EXPECT_GT(mirrored, 0u);
        else EXPECT_EQ(mirrored, 0u);
        // World bounds as the manifest gives them (rounded to 4 decimals there).
        const Bounds b = s.worldBounds();
        for (int a = 0; a < 3; ++a) {
            EXPECT_NEAR(b.min[a], m["bounds_min"][a].get<double>(), 1e-3) << "axis " << a;
            EXPECT_NEAR(b.max[a], m["bounds_max"][a].get<double>(), 1e-3) << "axis " << a;
        }
        ++models;
    }
    EXPECT_EQ(models, 9u);
}

TEST(GltfAssets, BlendMaterialsCastNoShadowAndMaskIsKept) {
    auto g = loadGltf(kAssets + "/AlphaBlendModeTest/AlphaBlendModeTest.glb");
    ASSERT_TRUE(g) << g.error().message;
    size_t blend = 0, mask = 0;
    for (const MeshInstance& inst : g->scene.instances) {
        const Material& m = g->scene.materials[inst.material];
        if (m.alphaMode == AlphaMode::Blend) {
            ++blend;
            EXPECT_FALSE(inst.castsShadow);
        }
        if (m.alphaMode == AlphaMode::Mask) {
            ++mask;
            EXPECT_TRUE(inst.castsShadow);
        }
    }
    EXPECT_GT(blend, 0u);
    EXPECT_GT(mask, 0u);
}

TEST(GltfConventions, LightsPointDownTheirNodesMinusZWithConeHalfAngles) {
    GltfBuilder b;
    const double s = std::sin(std::numbers::pi / 4), c = std::cos(std::numbers::pi / 4);
    const int spot = b.light({{"type", "spot"}, {"intensity", 12.0}, {"range", 7.5}, {"color", {1.0, 0.5, 0.25}},
                              {"spot", {{"innerConeAngle", 0.3}, {"outerConeAngle", 0.6}}}});
    const int sun = b.light({{"type", "directional"}, {"intensity", 3.0}});
    // +90 degrees about X turns -Z into +Y: the spot points straight up from (1, 2, 3).
    b.node({{"translation", {1.0, 2.0, 3.0}}, {"rotation", {s, 0.0, 0.0, c}},
            {"extensions", {{"KHR_lights_punctual", {{"light", spot}}}}}});
    // A parent rotated +90 degrees about Y turns -Z into -X; the child adds no rotation.
    const int child = b.node({{"extensions", {{"KHR_lights_punctual", {{"light", sun}}}}}}, false);
    b.node({{"rotation", {0.0, s, 0.0, c}}, {"children", {child}}});
    b.quad();
    b.node({{"mesh", 0}});
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    ASSERT_EQ(g->scene.lights.size(), 2u);
    const Light& l0 = g->scene.lights[0];
    EXPECT_EQ(l0.type, LightType::Spot);
    expectNear(l0.position, {1, 2, 3}, 1e-12, "spot position");
    expectNear(l0.direction, {0, 1, 0}, 1e-12, "spot direction");
    EXPECT_FLOAT_EQ(l0.innerConeAngle, 0.3f);
    EXPECT_FLOAT_EQ(l0.outerConeAngle, 0.6f);
    EXPECT_FLOAT_EQ(l0.range, 7.5f);
    EXPECT_FLOAT_EQ(l0.intensity, 12.0f);
    EXPECT_FLOAT_EQ(l0.color.g, 0.5f);
    const Light& l1 = g->scene.lights[1];
    EXPECT_EQ(l1.type, LightType::Directional);
    expectNear(l1.direction, {-1, 0, 0}, 1e-12, "sun direction");
}

TEST(GltfConventions, CamerasLookDownMinusZWithPlusYUp) {
    GltfBuilder b;
    const double s = std::sin(std::numbers::pi / 4), c = std::cos(std::numbers::pi / 4);
    const int persp = b.camera({{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.25}, {"zfar", 40.0}}}});
    const int ortho = b.camera({{"type", "orthographic"}, {"orthographic", {{"xmag", 2.0}, {"ymag", 1.5}, {"znear", 0.1}, {"zfar", 9.0}}}});
    b.node({{"translation", {4.0, 5.0, 6.0}}, {"rotation", {0.0, s, 0.0, c}}, {"camera", persp}});
    // -90 degrees about X: -Z turns into -Y (looking straight down), +Y into -Z.
    b.node({{"translation", {0.0, 10.0, 0.0}}, {"rotation", {-s, 0.0, 0.0, c}}, {"camera", ortho}});
    b.quad();
    b.node({{"mesh", 0}});
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    ASSERT_EQ(g->scene.cameras.size(), 2u);
    const Camera& p = g->scene.cameras[0];
    expectNear(p.position, {4, 5, 6}, 1e-12, "camera position");
    expectNear(glm::normalize(p.target - p.position), {-1, 0, 0}, 1e-12, "camera forward");
    expectNear(p.up, {0, 1, 0}, 1e-12, "camera up");
    EXPECT_DOUBLE_EQ(p.yfov, 0.7);
    EXPECT_DOUBLE_EQ(p.znear, 0.25);
    EXPECT_DOUBLE_EQ(p.zfar, 40.0);
    const Camera& o = g->scene.cameras[1];
    EXPECT_EQ(o.projection, Projection::Orthographic);
    expectNear(glm::normalize(o.target - o.position), {0, -1, 0}, 1e-12, "ortho forward");
    expectNear(o.up, {0, 0, -1}, 1e-12, "ortho up");
    EXPECT_DOUBLE_EQ(o.ymag, 1.5);
    // The view matrix is the inverse of the camera node's world matrix.
    const glm::dvec4 inView = viewMatrix(p) * glm::dvec4(4 - 1.0, 5, 6, 1);  // one metre ahead
    expectNear(glm::dvec3(inView), {0, 0, -1}, 1e-12, "point ahead in view space");
}

TEST(GltfGeometry, StripsAndFansBecomeCounterClockwiseLists) {
    GltfBuilder b;
    // A strip up a column of two quads and a fan, in z = 0, all facing +z.
    const int pos = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0, 1, 2, 0}, "VEC3", 3);
    b.mesh({{"POSITION", pos}}, -1, 5);  // strip: 6 vertices, 4 triangles
    const int fanPos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, -1, 0.5f, 0}, "VEC3", 3);
    b.mesh({{"POSITION", fanPos}}, -1, 6);  // fan: 5 vertices, 3 triangles
    const int pts = b.floats({0, 0, 0, 1, 1, 1}, "VEC3", 3);
    b.mesh({{"POSITION", pts}}, -1, 0);  // points: skipped with a warning
    b.node({{"mesh", 0}});
    b.node({{"mesh", 1}});
    b.node({{"mesh", 2}});
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    EXPECT_EQ(g->scene.triangleCount(), 4u + 3u);
    bool warned = false;
    for (const std::string& w : g->warnings) warned |= w.find("points or lines") != std::string::npos;
    EXPECT_TRUE(warned);
    for (const MeshInstance& inst : g->scene.instances) {
        const Mesh& m = g->scene.meshes[inst.mesh];
        for (size_t t = 0; t < m.indices.size(); t += 3) {
            const glm::vec3 a = m.positions[m.indices[t]], bb = m.positions[m.indices[t + 1]], c = m.positions[m.indices[t + 2]];
            EXPECT_GT(glm::cross(bb - a, c - a).z, 0.0f) << m.name << " triangle " << t / 3;
            // Without NORMAL, normals are flat: the triangle's own.
            EXPECT_NEAR(m.normals[m.indices[t]].z, 1.0f, 1e-6f);
        }
    }
}

TEST(GltfGeometry, NegativeScaleKeepsGeometryAndFlagsTheMirror) {
    GltfBuilder b;
    b.quad();
    b.node({{"mesh", 0}, {"scale", {-1.0, 1.0, 1.0}}});
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    ASSERT_EQ(g->scene.instances.size(), 1u);
    EXPECT_LT(glm::determinant(glm::dmat3(g->scene.instances[0].worldFromObject)), 0.0);
    const Bounds bounds = g->scene.worldBounds();
    EXPECT_DOUBLE_EQ(bounds.min.x, -1.0);
    EXPECT_DOUBLE_EQ(bounds.max.x, 0.0);
}

namespace {
void expectError(const Result<GltfScene>& r, const std::string& needle) {
    ASSERT_FALSE(r) << "expected an error mentioning '" << needle << "'";
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("test.glb"), std::string::npos) << "the message names the input: " << r.error().message;
}
}  // namespace

TEST(GltfBadInput, EachProblemGetsAMessageNamingItsElement) {
    EXPECT_EQ(loadGltf("/no/such/file.gltf").error().code, Errc::Io);
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}});
        std::vector<uint8_t> bytes = b.glb();
        bytes.resize(bytes.size() / 2);
        expectError(loadGltfFromMemory(bytes, "test.glb"), "not a valid glTF");
    }
    {
        const std::string text = "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [";
        expectError(loadGltfFromMemory(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()), "test.glb"),
                    "not a valid glTF");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}});
        b.doc()["accessors"][0]["count"] = 400;  // 4 positions stored, 400 claimed
        expectError(load(b), "too short");
    }
    {
        GltfBuilder b;
        const int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, "VEC3", 3);
        b.mesh({{"POSITION", pos}}, b.indices({0, 1, 7}));
        b.node({{"mesh", 0}});
        expectError(load(b), "out of range");
    }
    {
        GltfBuilder b;
        const float nan = std::nanf("");
        const int pos = b.floats({0, 0, 0, nan, 0, 0, 1, 1, 0}, "VEC3", 3);
        b.mesh({{"POSITION", pos}});
        b.node({{"mesh", 0}});
        expectError(load(b), "non-finite");
    }
    {
        GltfBuilder b;
        const int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, "VEC3", 3);
        b.mesh({{"POSITION", pos}}, -1, 9);
        b.node({{"mesh", 0}});
        expectError(load(b), "unsupported primitive mode 9");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}, {"extensions", {{"KHR_lights_punctual", {{"light", 3}}}}}});
        b.light({{"type", "point"}});
        expectError(load(b), "light 3, out of range");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}, {"camera", 2}});
        expectError(load(b), "camera 2, out of range");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 5}});
        expectError(load(b), "mesh 5, out of range");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}});
        b.doc()["extensionsRequired"] = {"KHR_draco_mesh_compression"};
        expectError(load(b), "KHR_draco_mesh_compression");
    }
    {
        GltfBuilder b;  // a node that is its own child
        b.quad();
        b.node({{"mesh", 0}, {"children", {0}}});
        expectError(load(b), "cycle");
    }
}

TEST(GltfBadInput, UnknownRequiredExtensionThatOnlyChangesLooksWarns) {
    GltfBuilder b;
    b.quad();
    b.node({{"mesh", 0}});
    b.doc()["extensionsRequired"] = {"KHR_materials_made_up"};
    b.doc()["extensionsUsed"] = {"KHR_materials_made_up"};
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    bool warned = false;
    for (const std::string& w : g->warnings) warned |= w.find("KHR_materials_made_up") != std::string::npos;
    EXPECT_TRUE(warned);
}

// A generated corpus: 600 deterministic mutations (byte flips, truncations, splices, integer
// edits of the JSON) of a real model and a built one. Every load must end in a scene that passes
// validateScene() or in an error naming the input; never a crash (ASan/UBSan run this too).
TEST(GltfFuzz, MutatedFilesLoadOrFailCleanly) {
    std::vector<std::vector<uint8_t>> seeds;
    {
        std::ifstream in(kAssets + "/Box/Box.glb", std::ios::binary);
        seeds.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        ASSERT_GT(seeds.back().size(), 100u);
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}, {"scale", {-1.0, 2.0, 1.0}}});
        seeds.push_back(b.glb());
    }
    std::mt19937 rng(12345);
    size_t loaded = 0, rejected = 0;
    for (int i = 0; i < 600; ++i) {
        std::vector<uint8_t> bytes = seeds[size_t(i) % seeds.size()];
        const int kind = i % 4;
        std::uniform_int_distribution<size_t> at(0, bytes.size() - 1);
        if (kind == 0) {
            for (int k = 0; k < 1 + i % 8; ++k) bytes[at(rng)] ^= uint8_t(1u << (rng() % 8));
        } else if (kind == 1) {
            bytes.resize(at(rng));
        } else if (kind == 2) {
            const size_t a = at(rng), n = std::min<size_t>(rng() % 64, bytes.size() - a);
            bytes.insert(bytes.begin() + long(at(rng)), bytes.begin() + long(a), bytes.begin() + long(a + n));
        } else {
            // Change a digit inside the JSON chunk (counts, offsets, indices).
            for (int k = 0; k < 4; ++k) {
                const size_t p = at(rng);
                if (bytes[p] >= '0' && bytes[p] <= '9') bytes[p] = uint8_t('0' + rng() % 10);
            }
        }
        auto r = loadGltfFromMemory(bytes, "fuzz.glb");
        if (r) {
            ++loaded;
            EXPECT_TRUE(validateScene(r->scene)) << "case " << i;
        } else {
            ++rejected;
            EXPECT_NE(r.error().message.find("fuzz.glb"), std::string::npos) << "case " << i << ": " << r.error().message;
        }
    }
    std::printf("fuzz: %zu loaded, %zu rejected\n", loaded, rejected);
    EXPECT_GT(rejected, 100u);
    EXPECT_GT(loaded, 10u);
}
