// glTF input: the shared Khronos sample models against the counts their manifest gives, glTF's
// conventions against hand-computed cases, and bad input against the messages it must give.
#include "gltf_builder.h"
#include "gltf_test_support.h"

#include <penumbra/gltf.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <numbers>
#include <random>

using namespace penumbra;
using namespace penumbra::test;

namespace {

const std::string kAssets = PENUMBRA_ASSETS_DIR;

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

TEST(GltfBadInput, EachProblemGetsAMessageNamingItsElement) {
    EXPECT_EQ(loadGltf("/no/such/file.gltf").error().code, Errc::Io);
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}});
        std::vector<uint8_t> bytes = b.glb();
        bytes.resize(bytes.size() / 2);
        expectError(loadGltfFromMemory(bytes, "test.glb"), "truncated");
    }
    {
        const std::string text = "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [";
        expectError(loadGltfFromMemory(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()), "test.glb"),
                    "not valid JSON");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}});
        b.doc()["accessors"][0]["count"] = 400;  // 4 positions stored, 400 claimed
        expectError(load(b), "accessors[0]: 400 elements of 12 bytes (stride 12, offset 0) do not fit buffer view 0 of 48 bytes");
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
        expectError(load(b), "meshes[0].primitives[0].mode: 9 is an unsupported primitive mode");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}, {"extensions", {{"KHR_lights_punctual", {{"light", 3}}}}}});
        b.light({{"type", "point"}});
        expectError(load(b), "nodes[0].extensions.KHR_lights_punctual.light: 3 is out of range: the file has 1 lights");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 0}, {"camera", 2}});
        expectError(load(b), "nodes[0].camera: 2 is out of range: the file has 0 cameras");
    }
    {
        GltfBuilder b;
        b.quad();
        b.node({{"mesh", 5}});
        expectError(load(b), "nodes[0].mesh: 5 is out of range: the file has 1 meshes");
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

// ---- untrusted input (docs/robustness.md) ---------------------------------------------------------

namespace {
// A scene whose node i lists node i + 1 `copies` times, `levels` deep, the last holding the quad.
GltfBuilder sharedChildren(int levels, int copies) {
    GltfBuilder b;
    b.quad();
    nlohmann::json& d = b.doc();
    for (int i = 0; i < levels; ++i) d["nodes"].push_back({{"children", std::vector<int>(size_t(copies), i + 1)}});
    d["nodes"].push_back({{"mesh", 0}, {"translation", {1.0, 0.0, 0.0}}});
    d["scenes"][0]["nodes"] = {0};
    return b;
}
}  // namespace

TEST(GltfUntrusted, DeepChainsLoadWithTheirComposedTransform) {
    // 300 nested nodes, each translated by 1 mm (deeper than any recursion limit a walker might
    // have): the quad ends up 0.3 m along x, by exact arithmetic.
    GltfBuilder b;
    b.quad();
    nlohmann::json& d = b.doc();
    const int depth = 300;
    for (int i = 0; i < depth; ++i) d["nodes"].push_back({{"children", {i + 1}}, {"translation", {0.001, 0.0, 0.0}}});
    d["nodes"].push_back({{"mesh", 0}});
    d["scenes"][0]["nodes"] = {0};
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    ASSERT_EQ(g->scene.instances.size(), 1u);
    EXPECT_NEAR(g->scene.instances[0].worldFromObject[3].x, depth * 0.001, 1e-12);
}

TEST(GltfConventions, ThePenumbraDynamicExtraMarksANodesInstancesDynamic) {
    // Two nodes of one quad: the second says it moves ({"penumbra_dynamic": true}), a third says
    // so with a string, which is not a bool and marks nothing.
    GltfBuilder b;
    b.quad();
    nlohmann::json& d = b.doc();
    d["nodes"] = nlohmann::json::array();
    d["nodes"].push_back({{"mesh", 0}});
    d["nodes"].push_back({{"mesh", 0}, {"translation", {2.0, 0.0, 0.0}}, {"extras", {{"penumbra_dynamic", true}}}});
    d["nodes"].push_back({{"mesh", 0}, {"translation", {4.0, 0.0, 0.0}}, {"extras", {{"penumbra_dynamic", "yes"}}}});
    d["scenes"][0]["nodes"] = {0, 1, 2};
    auto g = load(b);
    ASSERT_TRUE(g) << g.error().message;
    ASSERT_EQ(g->scene.instances.size(), 3u);
    for (const MeshInstance& i : g->scene.instances)
        EXPECT_EQ(i.dynamic, i.worldFromObject[3].x == 2.0) << "the instance at x = " << i.worldFromObject[3].x;
}

TEST(GltfUntrusted, SharedChildrenArePlacedOncePerPath) {
    auto g = load(sharedChildren(8, 2));  // 2^8 paths reach the quad
    ASSERT_TRUE(g) << g.error().message;
    EXPECT_EQ(g->scene.instances.size(), 256u);
    EXPECT_EQ(g->scene.meshes.size(), 1u) << "the mesh is shared, not copied";
    for (const MeshInstance& i : g->scene.instances) EXPECT_EQ(i.worldFromObject[3].x, 1.0);
}

TEST(GltfUntrusted, ExponentialNodeGraphsAreRefusedByTheirCount) {
    GltfLimits limits;
    limits.maxNodePlacements = 1000;
    const std::vector<uint8_t> ok = sharedChildren(8, 3).glb();  // 1 + 3 + ... + 3^8 = 9841 placements
    auto r = loadGltfFromMemory(ok, "test.glb", {}, limits);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("maxNodePlacements"), std::string::npos) << r.error().message;
    limits.maxNodePlacements = 9841;
    EXPECT_TRUE(loadGltfFromMemory(ok, "test.glb", {}, limits)) << "exactly the limit loads";
    limits.maxNodePlacements = 9840;
    EXPECT_FALSE(loadGltfFromMemory(ok, "test.glb", {}, limits)) << "one over the limit does not";
    // 2^62 paths: refused from the counts alone (a walk would never end).
    const std::vector<uint8_t> huge = sharedChildren(62, 2).glb();
    auto h = loadGltfFromMemory(huge, "test.glb");
    ASSERT_FALSE(h);
    EXPECT_NE(h.error().message.find("maxNodePlacements"), std::string::npos) << h.error().message;
}

TEST(GltfUntrusted, CyclesAreNamedNodeByNode) {
    GltfBuilder b;
    b.quad();
    b.doc()["nodes"] = nlohmann::json::array({{{"children", {1}}, {"mesh", 0}}, {{"children", {2, 3}}}, nlohmann::json::object(), {{"children", {1}}}});
    b.doc()["scenes"][0]["nodes"] = {0};
    expectError(load(b), "nodes: form a cycle: 1 -> 3 -> 1");
}

TEST(GltfUntrusted, LimitsBoundDepthAndSize) {
    GltfBuilder b;
    b.quad();
    b.node({{"mesh", 0}, {"extras", {{"a", {{"b", {{"c", {1, 2}}}}}}}}});
    const std::vector<uint8_t> bytes = b.glb();
    GltfLimits limits;
    EXPECT_TRUE(loadGltfFromMemory(bytes, "test.glb", {}, limits));
    limits.maxJsonDepth = 5;  // the extras nest 6 deep: top, nodes, node, extras, a, b (c's array is 7)
    auto deep = loadGltfFromMemory(bytes, "test.glb", {}, limits);
    ASSERT_FALSE(deep);
    EXPECT_NE(deep.error().message.find("JSON nests deeper than 5 levels"), std::string::npos) << deep.error().message;
    limits = {};
    limits.maxFileBytes = bytes.size() - 1;
    auto big = loadGltfFromMemory(bytes, "test.glb", {}, limits);
    ASSERT_FALSE(big);
    EXPECT_NE(big.error().message.find("maxFileBytes"), std::string::npos) << big.error().message;
    limits = {};
    limits.maxAccessorBytes = 8 * 3 * 4 * 2;  // the quad's positions and normals in doubles, not its indices
    auto accessors = loadGltfFromMemory(bytes, "test.glb", {}, limits);
    ASSERT_FALSE(accessors);
    EXPECT_NE(accessors.error().message.find("maxAccessorBytes"), std::string::npos) << accessors.error().message;
}

TEST(GltfUntrusted, ExternalFilesResolveOnlyInsideTheFilesDirectory) {
    namespace fs = std::filesystem;
    const fs::path root = fs::temp_directory_path() / ("penumbra_uri_test_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root / "model" / "sub");
    GltfBuilder b;
    b.quad();
    b.node({{"mesh", 0}});
    {
        std::ofstream(root / "model" / "sub" / "quad bin.bin", std::ios::binary) << b.bin();
        std::ofstream(root / "secret.bin", std::ios::binary) << b.bin();
    }
    fs::create_symlink(root / "secret.bin", root / "model" / "link.bin");
    auto withUri = [&](const std::string& uri) {
        nlohmann::json d = b.doc();
        d["buffers"] = nlohmann::json::array({{{"uri", uri}, {"byteLength", b.bin().size()}}});
        const std::string text = d.dump();
        return loadGltfFromMemory(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()), "test.gltf",
                                  (root / "model").string());
    };
    EXPECT_TRUE(withUri("sub/quad%20bin.bin")) << "percent-decoded, in a subdirectory";
    EXPECT_TRUE(withUri("sub/quad+bin.bin")) << "'+' is a space, as tinygltf decodes it";
    EXPECT_TRUE(withUri("./sub/../sub/quad%20bin.bin").error().message.find("'..'") != std::string::npos);
    EXPECT_TRUE(withUri("../secret.bin").error().message.find("leaves the glTF file's directory") != std::string::npos);
    EXPECT_TRUE(withUri("%2E%2E/secret.bin").error().message.find("leaves the glTF file's directory") != std::string::npos);
    EXPECT_TRUE(withUri((root / "secret.bin").string()).error().message.find("absolute") != std::string::npos);
    EXPECT_TRUE(withUri("link.bin").error().message.find("resolves outside") != std::string::npos);
    EXPECT_TRUE(withUri("missing.bin").error().message.find("does not exist") != std::string::npos);
    const std::string text = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"uri\":\"sub/quad%20bin.bin\",\"byteLength\":108}]}";
    auto noDir = loadGltfFromMemory(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()), "test.gltf");
    ASSERT_FALSE(noDir);
    EXPECT_NE(noDir.error().message.find("no directory"), std::string::npos) << noDir.error().message;
    fs::remove_all(root);
}

// Every file the fuzzer ever crashed on (tests/fuzz/corpus, all malformed) now fails with a
// ParseError naming it; under ASan/UBSan this is the regression test for each crash.
TEST(GltfUntrusted, FuzzerRegressionCorpusFailsCleanly) {
    namespace fs = std::filesystem;
    const fs::path corpus = fs::path(PENUMBRA_SOURCE_DIR) / "tests" / "fuzz" / "corpus";
    ASSERT_TRUE(fs::is_directory(corpus)) << corpus;
    size_t files = 0;
    for (const auto& entry : fs::directory_iterator(corpus)) {
        if (!entry.is_regular_file() || entry.path().extension() == ".md") continue;
        ++files;
        std::ifstream in(entry.path(), std::ios::binary);
        const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        auto r = loadGltfFromMemory(bytes, entry.path().filename().string());
        ASSERT_FALSE(r) << entry.path() << " loaded";
        EXPECT_EQ(r.error().code, Errc::ParseError) << r.error().message;
        EXPECT_NE(r.error().message.find(entry.path().filename().string()), std::string::npos) << r.error().message;
        std::printf("%s: %s\n", entry.path().filename().c_str(), r.error().message.substr(0, 160).c_str());
    }
    EXPECT_GT(files, 0u);
}
