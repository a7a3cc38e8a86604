// The GLSL contract against the compiled SPIR-V: the bindings table in docs/embedding.md, the
// shader_interface.h defaults, PenumbraShadow's std140 offsets against ShadowUniforms, push
// constant sizes and the filter's specialization constant, all read from `spirv-cross --reflect`
// of the shaders the build compiled (and of a host probe that moves every slot).
// Arguments (from ctest): SPIRV_CROSS GLSLANG SPV_DIR DOCS_EMBEDDING PROBE_SOURCE GLSL_DIR... OUT_DIR
#include <penumbra/shader_interface.h>
#include <penumbra/shadow_pass.h>
#include <penumbra/shadows.h>
#include <penumbra/virtual_shadow.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Paths {
    std::string spirvCross, glslang, spvDir, docs, probe, outDir;
    std::vector<std::string> includeDirs;
} g_paths;

std::string run(const std::string& command) {
    std::string out;
    FILE* p = ::popen(command.c_str(), "r");
    if (!p) return out;
    std::array<char, 4096> buf{};
    while (size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
    const int rc = ::pclose(p);
    EXPECT_EQ(rc, 0) << command;
    return out;
}

nlohmann::json reflect(const std::string& spv) {
    const std::string text = run("'" + g_paths.spirvCross + "' '" + spv + "' --reflect");
    return nlohmann::json::parse(text, nullptr, false);
}

// The SPIR-V file of a table row's shader ("lit_shadow2d.frag" -> SPV_DIR/lit_shadow2d_frag.spv;
// the probe is compiled here).
std::string spvOf(const std::string& shader) {
    if (shader == "override_probe.frag") return g_paths.outDir + "/override_probe.frag.spv";
    std::string ident = shader;
    for (char& c : ident)
        if (c == '.') c = '_';
    return g_paths.spvDir + "/" + ident + ".spv";
}

struct Row {
    std::string shader;
    int set = -1, binding = -1;
    std::string glslType, descriptorType, layout, state;
};

std::vector<Row> bindingsTable() {
    std::ifstream in(g_paths.docs);
    std::string line;
    bool inside = false;
    std::vector<Row> rows;
    while (std::getline(in, line)) {
        if (line.find("<!-- bindings -->") != std::string::npos) inside = true;
        else if (line.find("<!-- /bindings -->") != std::string::npos) inside = false;
        else if (inside && line.rfind("| ", 0) == 0 && line.find("---") == std::string::npos && line.find("| shader") != 0) {
            std::vector<std::string> cells;
            std::stringstream ss(line.substr(1));
            for (std::string cell; std::getline(ss, cell, '|');) {
                while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
                while (!cell.empty() && cell.back() == ' ') cell.pop_back();
                cells.push_back(cell);
            }
            if (cells.size() < 6) continue;
            rows.push_back({cells[0], std::stoi(cells[1]), std::stoi(cells[2]), cells[3], cells[4], cells[5],
                            cells.size() > 6 ? cells[6] : ""});
        }
    }
    return rows;
}

// Every descriptor a reflection lists: (set, binding) -> (GLSL type, descriptor type).
std::map<std::pair<int, int>, std::pair<std::string, std::string>> descriptors(const nlohmann::json& r) {
    std::map<std::pair<int, int>, std::pair<std::string, std::string>> out;
    for (const char* kind : {"textures", "ubos", "ssbos", "images", "separate_images", "separate_samplers"}) {
        if (!r.contains(kind)) continue;
        for (const auto& d : r[kind]) {
            std::string type = d.value("type", "");
            if (std::string(kind) == "ubos" || std::string(kind) == "ssbos") type = d.value("name", "");
            const std::string descriptor = std::string(kind) == "textures" ? "COMBINED_IMAGE_SAMPLER"
                                           : std::string(kind) == "ubos"   ? "UNIFORM_BUFFER"
                                           : std::string(kind) == "ssbos"  ? "STORAGE_BUFFER"
                                                                           : kind;
            out[{d.value("set", 0), d.value("binding", 0)}] = {type, descriptor};
        }
    }
    return out;
}

const nlohmann::json* typeNamed(const nlohmann::json& r, const std::string& name) {
    for (const auto& [id, t] : r["types"].items())
        if (t.value("name", "") == name) return &t;
    return nullptr;
}

class GlslContract : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        // The probe: a host shader with every slot moved.
        std::string cmd = "'" + g_paths.glslang + "' -V --target-env vulkan1.2 -DPENUMBRA_SPEC_ID_FILTER=7";
        for (const std::string& d : g_paths.includeDirs) cmd += " -I'" + d + "'";
        cmd += " -o '" + g_paths.outDir + "/override_probe.frag.spv' '" + g_paths.probe + "'";
        run(cmd + " > /dev/null");
    }
};

}  // namespace

TEST_F(GlslContract, EveryRowOfTheDocsTableIsInTheSpirvAndEveryDescriptorIsInTheTable) {
    const std::vector<Row> rows = bindingsTable();
    ASSERT_GT(rows.size(), 10u) << "no bindings table in " << g_paths.docs;
    std::map<std::string, std::vector<const Row*>> byShader;
    for (const Row& row : rows) byShader[row.shader].push_back(&row);
    for (const auto& [shader, list] : byShader) {
        const nlohmann::json r = reflect(spvOf(shader));
        ASSERT_FALSE(r.is_discarded()) << shader;
        auto found = descriptors(r);
        for (const Row* row : list) {
            const auto it = found.find({row->set, row->binding});
            ASSERT_NE(it, found.end()) << shader << ": no descriptor at set " << row->set << " binding " << row->binding;
            EXPECT_EQ(it->second.first, row->glslType) << shader << " binding " << row->binding;
            EXPECT_EQ(it->second.second, row->descriptorType) << shader << " binding " << row->binding;
            const bool shadowMap = row->glslType.find("Shadow") != std::string::npos || row->glslType == "sampler2DArray" ||
                                   row->glslType == "samplerCube";
            if (shadowMap) {
                EXPECT_EQ(row->layout, "READ_ONLY_OPTIMAL") << "shadow maps are sampled read-only: " << shader;
            }
            found.erase(it);
        }
        for (const auto& [slot, what] : found)
            ADD_FAILURE() << shader << ": set " << slot.first << " binding " << slot.second << " (" << what.first
                          << ") is missing from the table in docs/embedding.md";
    }
}

TEST_F(GlslContract, TheTablesBindingNumbersAreTheInterfaceDefaults) {
    const std::map<std::string, int> penumbraMain = {{"FrameUniforms", PENUMBRA_BINDING_FRAME_UBO},
                                                     {"sampler2DArrayShadow", PENUMBRA_BINDING_SHADOW_MAP},
                                                     {"samplerCubeShadow", PENUMBRA_BINDING_SHADOW_MAP},
                                                     {"sampler2DArray", PENUMBRA_BINDING_SHADOW_DEPTH},
                                                     {"samplerCube", PENUMBRA_BINDING_SHADOW_DEPTH}};
    // The light list pass: the atlas and its three buffers.
    const std::map<std::string, int> lightList = {{"FrameUniforms", PENUMBRA_BINDING_FRAME_UBO},
                                                  {"sampler2D", PENUMBRA_BINDING_BASE_COLOR},
                                                  {"sampler2DArrayShadow", PENUMBRA_BINDING_SHADOW_ATLAS},
                                                  {"AtlasTiles", PENUMBRA_BINDING_ATLAS_TILES},
                                                  {"LightList", PENUMBRA_BINDING_LIGHT_LIST},
                                                  {"LightTiles", PENUMBRA_BINDING_LIGHT_TILES}};
    size_t listed = 0;
    for (const Row& row : bindingsTable()) {
        if (row.shader.rfind("lit", 0) != 0) continue;
        EXPECT_EQ(row.set, PENUMBRA_SET_FRAME) << row.shader;
        const bool clustered = row.shader == "lit_clustered.frag";
        const auto& expected = clustered ? lightList : penumbraMain;
        if (row.state.find("the moments") != std::string::npos) {  // a second sampler2DArray in 2D-map passes
            EXPECT_EQ(row.binding, PENUMBRA_BINDING_SHADOW_MOMENTS) << row.shader;
        } else if (auto it = expected.find(row.glslType); it != expected.end()) {
            EXPECT_EQ(row.binding, it->second) << row.shader << " " << row.glslType;
            listed += clustered;
        }
    }
    EXPECT_EQ(listed, lightList.size()) << "every binding of the light list pass is in the table";
    const nlohmann::json masked = reflect(spvOf("depth_masked.frag"));
    EXPECT_EQ(descriptors(masked).count({PENUMBRA_SET_FRAME, PENUMBRA_BINDING_BASE_COLOR}), 1u);
}

// A GLSL struct's reflected member offsets in each of `shaders` against its C++ mirror's.
static void expectOffsets(const std::string& type, std::initializer_list<const char*> shaders, const std::map<std::string, size_t>& cpp) {
    for (const std::string shader : shaders) {
        const nlohmann::json r = reflect(spvOf(shader));
        const nlohmann::json* t = typeNamed(r, type);
        ASSERT_NE(t, nullptr) << shader << ": no " << type;
        ASSERT_EQ((*t)["members"].size(), cpp.size()) << shader << ": a member of " << type << " was added on one side only";
        for (const auto& m : (*t)["members"]) {
            const std::string name = m["name"];
            ASSERT_TRUE(cpp.count(name)) << shader << ": " << type << "." << name << " has no C++ mirror";
            EXPECT_EQ(m["offset"].get<size_t>(), cpp.at(name)) << shader << ": " << type << "." << name;
        }
    }
}

TEST_F(GlslContract, PenumbraShadowOffsetsAreShadowUniforms) {
    using U = penumbra::ShadowUniforms;
    expectOffsets("PenumbraShadow", {"lit_shadow2d.frag", "host.frag", "override_probe.frag"},
                  {{"clipFromWorld", offsetof(U, clipFromWorld)}, {"splits", offsetof(U, splits)},
                   {"texelWorld", offsetof(U, texelWorld)}, {"depthRange", offsetof(U, depthRange)},
                   {"params", offsetof(U, params)}, {"kernel", offsetof(U, kernel)}, {"layout_", offsetof(U, layout)},
                   {"light", offsetof(U, light)}, {"color", offsetof(U, color)}, {"viewForward", offsetof(U, viewForward)}});
}

TEST_F(GlslContract, PenumbraAtlasTileOffsetsAreAtlasTileUniforms) {
    expectOffsets("PenumbraAtlasTile", {"lit_clustered.frag", "override_probe.frag"},
                  {{"clipFromWorld", offsetof(penumbra::AtlasTileUniforms, clipFromWorld)},
                   {"rect", offsetof(penumbra::AtlasTileUniforms, rect)}});
}

TEST_F(GlslContract, PenumbraVirtualOffsetsAreVirtualShadowUniforms) {
    using U = penumbra::VirtualShadowUniforms;
    expectOffsets("PenumbraVirtual", {"virtual_mark.comp", "virtual_mask.comp", "lit_shadowvirtual.frag"},
                  {{"lightFromWorld", offsetof(U, lightFromWorld)}, {"levels", offsetof(U, levels)}, {"depth", offsetof(U, depth)},
                   {"select", offsetof(U, select)}, {"dims", offsetof(U, dims)}, {"pool", offsetof(U, pool)}});
}

TEST_F(GlslContract, PushConstantsAndTheFilterConstantMatchTheInterface) {
    auto pushBytes = [](const nlohmann::json& r) {
        size_t end = 0;
        for (const auto& pc : r.value("push_constants", nlohmann::json::array())) {
            const nlohmann::json* t = nullptr;
            for (const auto& [id, ty] : r["types"].items())
                if (id == pc["type"].get<std::string>()) t = &ty;
            if (!t) continue;
            for (const auto& m : (*t)["members"]) {
                const std::string type = m["type"];
                end = std::max(end, m["offset"].get<size_t>() + (type == "mat4" ? 64u : 16u));
            }
        }
        return end;
    };
    // The main pass's block is the fragment shader's (the transform is per instance, not pushed).
    EXPECT_EQ(pushBytes(reflect(spvOf("lit.frag"))), size_t(PENUMBRA_PUSH_CONSTANT_BYTES));
    EXPECT_EQ(pushBytes(reflect(spvOf("lit.vert"))), 0u) << "lit.vert takes its transform per instance";
    EXPECT_EQ(pushBytes(reflect(spvOf("depth.vert"))), size_t(PENUMBRA_DEPTH_PUSH_CONSTANT_BYTES));
    auto specId = [](const nlohmann::json& r) {
        for (const auto& s : r.value("specialization_constants", nlohmann::json::array()))
            if (s["name"] == "penumbraFilterSpec") return s["id"].get<int>();
        return -1;
    };
    EXPECT_EQ(specId(reflect(spvOf("lit_shadow2d.frag"))), PENUMBRA_SPEC_ID_FILTER);
    EXPECT_EQ(specId(reflect(spvOf("override_probe.frag"))), 7) << "PENUMBRA_SPEC_ID_FILTER moves the constant";
}

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc < 8) {
        std::fprintf(stderr, "usage: %s SPIRV_CROSS GLSLANG SPV_DIR DOCS PROBE OUT_DIR INCLUDE_DIR...\n", argv[0]);
        return 2;
    }
    g_paths.spirvCross = argv[1];
    g_paths.glslang = argv[2];
    g_paths.spvDir = argv[3];
    g_paths.docs = argv[4];
    g_paths.probe = argv[5];
    g_paths.outDir = argv[6];
    for (int i = 7; i < argc; ++i) g_paths.includeDirs.push_back(argv[i]);
    return RUN_ALL_TESTS();
}
