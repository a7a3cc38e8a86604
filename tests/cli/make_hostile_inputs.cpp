// Writes the hostile-input corpus (docs/robustness.md) into a directory: one file per attack a
// downloaded glTF may try, each built from its description here (not from the loader), plus the
// files beside them that the attacks point at (a FIFO, a symbolic link out of the directory, a
// directory named like a buffer). The CLI tests feed every file to penumbra-view, penumbra-dump
// and penumbra-bake: each must exit 2 with one line naming the input, write nothing, and finish
// within the test's timeout. The valid files (deep_chain_300, shared_children_ok) must load.
#include "gltf_builder.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

using penumbra::test::GltfBuilder;
using nlohmann::json;

namespace {

std::string g_dir;
bool g_ok = true;

void write(const std::string& name, const std::string& bytes) {
    std::ofstream out(g_dir + "/" + name, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    g_ok &= bool(out);
}
void write(const std::string& name, const std::vector<uint8_t>& bytes) { write(name, std::string(bytes.begin(), bytes.end())); }

GltfBuilder quadScene() {
    GltfBuilder b;
    b.quad();
    b.node({{"mesh", 0}});
    return b;
}

// A .gltf whose buffer 0 is the external `uri` (declared `byteLength`) and holds a quad.
void externalBuffer(const std::string& name, const std::string& uri, uint64_t byteLength = 48) {
    GltfBuilder b = quadScene();
    json d = b.doc();
    d["buffers"] = json::array({{{"uri", uri}, {"byteLength", byteLength}}});
    write(name, d.dump());
}

// nodes[i] lists nodes[i + 1] twice, `levels` deep, the last holding the quad: 2^levels placements.
std::string sharedChildren(int levels) {
    GltfBuilder b;
    b.quad();
    json& d = b.doc();
    for (int i = 0; i < levels; ++i) d["nodes"].push_back({{"children", {i + 1, i + 1}}});
    d["nodes"].push_back({{"mesh", 0}});
    d["scenes"][0]["nodes"] = {0};
    const std::vector<uint8_t> glb = b.glb();
    return std::string(glb.begin(), glb.end());
}

void glbAttacks() {
    {  // the BIN chunk's header claims 8 bytes more than the file holds
        std::vector<uint8_t> glb = quadScene().glb();
        const uint32_t jsonLength = uint32_t(glb[12]) | uint32_t(glb[13]) << 8 | uint32_t(glb[14]) << 16 | uint32_t(glb[15]) << 24;
        const size_t binHeader = 20 + jsonLength;
        uint32_t binLength = uint32_t(glb[binHeader]) | uint32_t(glb[binHeader + 1]) << 8;
        binLength += 8;
        glb[binHeader] = uint8_t(binLength);
        glb[binHeader + 1] = uint8_t(binLength >> 8);
        write("glb_bin_overrun.glb", glb);
    }
    {  // the header's total length is larger than the file
        std::vector<uint8_t> glb = quadScene().glb();
        glb.resize(glb.size() - 16);
        write("glb_truncated.glb", glb);
    }
    {  // 2^28 and 2^26 positions claimed over a 48-byte view
        for (const auto& [name, count] : {std::pair{"count_2_28.glb", 1u << 28}, {"count_2_26.glb", 1u << 26}}) {
            GltfBuilder b = quadScene();
            b.doc()["accessors"][0]["count"] = count;
            b.doc()["bufferViews"][0]["byteLength"] = 48;
            write(name, b.glb());
        }
    }
    {  // an accessor without a buffer view (all zeros) of 2^30 VEC3 floats
        GltfBuilder b = quadScene();
        b.doc()["accessors"][0].erase("bufferView");
        b.doc()["accessors"][0]["count"] = 1u << 30;
        write("zero_accessor_huge.glb", b.glb());
    }
    {  // an image header claiming 12000 x 12000 pixels (a PNG signature, IHDR and IEND, no data)
        std::string png("\x89PNG\r\n\x1a\n", 8);
        const unsigned char ihdr[] = {0, 0, 0, 13, 'I', 'H', 'D', 'R', 0, 0, 0x2e, 0xe0, 0, 0, 0x2e, 0xe0, 8, 6, 0, 0, 0,
                                      0, 0, 0, 0};
        png.append(reinterpret_cast<const char*>(ihdr), sizeof ihdr);
        png.append(std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12));
        write("huge.png", png);
        GltfBuilder b = quadScene();
        json d = b.doc();
        d["images"] = json::array({{{"uri", "huge.png"}}});
        d["textures"] = json::array({{{"source", 0}}});
        d["buffers"] = json::array({{{"uri", "quad.bin"}, {"byteLength", b.bin().size()}}});
        write("quad.bin", b.bin());
        write("image_huge.gltf", d.dump());
        // a 16 x 16 PNG whose IDAT chunk claims 1 GiB - 1 (stb_image would allocate it first)
        std::string idat = png.substr(0, 8 + 8) + std::string("\0\0\0\x10\0\0\0\x10", 8) + png.substr(24, 9);
        idat += std::string("\x3f\xff\xff\xffIDAT", 8) + std::string(16, 'x');
        write("idat.png", idat);
        d["images"] = json::array({{{"uri", "idat.png"}}});
        write("image_idat_forged.gltf", d.dump());
    }
}

// A valid file of 1M triangles without normals (36 MB of positions): loading it takes a few
// hundred MB, more than the out-of-memory test's address-space limit allows.
void bigValidFile() {
    GltfBuilder b;
    const size_t triangles = 1u << 20;
    std::vector<float> p(triangles * 9);
    for (size_t t = 0; t < triangles; ++t) {
        const float x = float(t % 2048), z = float(t / 2048);
        const float v[9] = {x, 0, z, x + 1, 0, z, x, 0, z + 1};
        std::copy(v, v + 9, p.begin() + long(t * 9));
    }
    b.mesh({{"POSITION", b.floats(p, "VEC3", 3)}});
    b.node({{"mesh", 0}});
    write("big_valid.glb", b.glb());
}

void jsonAttacks() {
    write("deep_nesting.gltf", "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + std::string(30000, '[') + std::string(30000, ']') + "}");
    {  // a cycle through three nodes
        GltfBuilder b;
        b.quad();
        json& d = b.doc();
        d["nodes"] = json::array({{{"children", {1}}, {"mesh", 0}}, {{"children", {2}}}, {{"children", {0}}}});
        d["scenes"][0]["nodes"] = {0};
        write("cycle.glb", b.glb());
    }
    write("shared_children_24.glb", sharedChildren(24));  // 16M placements: over the cap
    write("shared_children_60.glb", sharedChildren(60));  // 2^60 placements: must be refused at once
    write("shared_children_ok.glb", sharedChildren(8));   // 256 placements: valid
    {  // a valid chain of 300 nodes, each the only child of the one before
        GltfBuilder b;
        b.quad();
        json& d = b.doc();
        for (int i = 0; i < 300; ++i) d["nodes"].push_back({{"children", {i + 1}}, {"translation", {0.001, 0, 0}}});
        d["nodes"].push_back({{"mesh", 0}});
        d["scenes"][0]["nodes"] = {0};
        write("deep_chain_300.glb", b.glb());
    }
    auto value = [](const std::string& name, const std::function<void(json&)>& edit) {
        GltfBuilder b = quadScene();
        edit(b.doc());
        write(name, b.glb());
    };
    value("zero_quaternion.glb", [](json& d) { d["nodes"][0]["rotation"] = {0, 0, 0, 0}; });
    value("matrix_not_affine.glb", [](json& d) { d["nodes"][0]["matrix"] = {1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; });
    value("translation_huge.glb", [](json& d) { d["nodes"][0]["translation"] = {1e39, 0, 0}; });
    auto withLight = [](json& d, const json& light) {
        d["extensions"]["KHR_lights_punctual"]["lights"] = json::array({light});
        d["extensionsUsed"] = {"KHR_lights_punctual"};
        d["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
        d["scenes"][0]["nodes"].push_back(1);
    };
    value("light_colour_huge.glb", [&](json& d) { withLight(d, {{"type", "point"}, {"color", {1e39, 1, 1}}}); });
    value("light_colour_negative.glb", [&](json& d) { withLight(d, {{"type", "point"}, {"color", {-1, 1, 1}}}); });
    value("light_intensity_huge.glb", [&](json& d) { withLight(d, {{"type", "point"}, {"intensity", 1e39}}); });
    value("light_range_zero.glb", [&](json& d) { withLight(d, {{"type", "point"}, {"range", 0}}); });
    value("spot_cone_inverted.glb", [&](json& d) {
        withLight(d, {{"type", "spot"}, {"spot", {{"innerConeAngle", 0.8}, {"outerConeAngle", 0.4}}}});
    });
    value("camera_up_parallel.glb", [](json& d) {
        // columns: x = (1,0,0), y (up) = (0,0,1), z = (0,0,1): the view axis -z is parallel to up
        d["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}});
        d["nodes"].push_back({{"camera", 0}, {"matrix", {1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 5, 1}}});
        d["scenes"][0]["nodes"].push_back(1);
    });
    value("camera_fov_zero.glb", [](json& d) {
        d["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0}, {"znear", 0.1}}}}});
        d["nodes"].push_back({{"camera", 0}});
        d["scenes"][0]["nodes"].push_back(1);
    });
    value("base_colour_nan_like.glb", [](json& d) {
        d["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {1e39, 0, 0, 1}}}}}});
        d["meshes"][0]["primitives"][0]["material"] = 0;
    });
    value("stride_too_small.glb", [](json& d) { d["bufferViews"][0]["byteStride"] = 4; });
    write("number_overflow.gltf", "{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"translation\":[1e400,0,0]}]}");
}

// Claims of what the loader poses (EXT_mesh_gpu_instancing, morph targets, skins, animations) and
// of KHR_texture_transform and KHR_materials_emissive_strength: refused by the guard, or by the
// loader where only the data shows them.
void posingAttacks() {
    auto instanced = [](const std::string& name, const std::function<json(GltfBuilder&)>& attributes) {
        GltfBuilder b = quadScene();
        const json attrs = attributes(b);
        b.doc()["nodes"][0]["extensions"] = {{"EXT_mesh_gpu_instancing", {{"attributes", attrs}}}};
        b.addUsed("EXT_mesh_gpu_instancing");
        write(name, b.glb());
    };
    instanced("instancing_count_mismatch.glb", [](GltfBuilder& b) {
        return json{{"TRANSLATION", b.floats({0, 0, 0, 1, 0, 0}, "VEC3", 3)}, {"SCALE", b.floats({1, 1, 1}, "VEC3", 3)}};
    });
    instanced("instancing_rotation_nan.glb", [](GltfBuilder& b) {
        return json{{"ROTATION", b.floats({0, 0, 0, 1, 0, 0, std::nanf(""), 1}, "VEC4", 4)}};
    });
    instanced("instancing_huge.glb", [](GltfBuilder& b) {  // 2^23 instances from a view-less (all zero) accessor
        const int a = b.floats({0, 0, 0}, "VEC3", 3);
        b.doc()["accessors"][size_t(a)].erase("bufferView");
        b.doc()["accessors"][size_t(a)]["count"] = 1u << 23;
        return json{{"TRANSLATION", a}};
    });
    auto skinned = [](const std::string& name, const std::vector<uint8_t>& joints, int bindMatrices) {
        GltfBuilder b;
        const int pos = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
        const int weights = b.floats({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4", 4);
        b.mesh({{"POSITION", pos}, {"JOINTS_0", b.ubytes(joints, "VEC4", 4)}, {"WEIGHTS_0", weights}});
        const std::vector<float> identity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        std::vector<float> bind;
        for (int i = 0; i < bindMatrices; ++i) bind.insert(bind.end(), identity.begin(), identity.end());
        b.node({{"mesh", 0}, {"skin", b.skin({1, 2}, bindMatrices ? b.floats(bind, "MAT4", 16) : -1)}});
        b.node({{"children", {2}}});
        b.node(json::object(), false);
        write(name, b.glb());
    };
    skinned("skin_joint_range.glb", {0, 0, 0, 0, 5, 0, 0, 0, 1, 0, 0, 0}, 2);  // joint 5 of a two-joint skin
    skinned("skin_bind_matrices_short.glb", {0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, 1);
    {  // a morph target with 3 deltas for the quad's 4 vertices
        GltfBuilder b = quadScene();
        b.targets(0, {{{"POSITION", b.floats({0, 0, 0, 0, 0, 0, 0, 0, 1}, "VEC3", 3)}}});
        write("morph_target_count.glb", b.glb());
    }
    auto animated = [](const std::string& name, const std::vector<float>& times, const std::vector<float>& values,
                       const char* interpolation) {
        GltfBuilder b = quadScene();
        b.animation({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}},
                    {{{"input", b.floats(times, "SCALAR", 1)}, {"output", b.floats(values, "VEC3", 3)},
                      {"interpolation", interpolation}}});
        write(name, b.glb());
    };
    animated("animation_input_decreasing.glb", {0, 2, 1}, {0, 0, 0, 1, 0, 0, 2, 0, 0}, "LINEAR");
    animated("animation_cubic_count.glb", {0, 1}, {0, 0, 0, 1, 0, 0}, "CUBICSPLINE");  // 2 values, not 3 per key
    auto value = [](const std::string& name, const json& material) {
        GltfBuilder b = quadScene();
        b.doc()["materials"] = json::array({material});
        b.doc()["textures"] = json::array({json::object()});
        b.doc()["meshes"][0]["primitives"][0]["material"] = 0;
        write(name, b.glb());
    };
    value("texture_transform_huge.glb",
          {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {1e39, 0}}}}}}}}}}});
    value("emissive_strength_negative.glb", {{"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", -1}}}}}});
}

void uriAttacks() {
    GltfBuilder quad = quadScene();
    write("quad.bin", quad.bin());
    externalBuffer("uri_ok.gltf", "quad.bin", quad.bin().size());  // valid: must load
    externalBuffer("uri_traversal.gltf", "../../../../../../../etc/passwd");
    externalBuffer("uri_traversal_percent.gltf", "%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/etc/passwd");
    externalBuffer("uri_absolute.gltf", "/etc/passwd");
    externalBuffer("uri_scheme.gltf", "file:///etc/passwd");
    externalBuffer("uri_dot.gltf", ".");
    externalBuffer("uri_wrong_length.gltf", "quad.bin", 4096);
    externalBuffer("uri_nul.gltf", "quad.bin%00.png");
    ::unlink((g_dir + "/outside.bin").c_str());
    g_ok &= ::symlink("/etc/passwd", (g_dir + "/outside.bin").c_str()) == 0;
    externalBuffer("uri_symlink_out.gltf", "outside.bin");
    ::unlink((g_dir + "/pipe.bin").c_str());
    g_ok &= ::mkfifo((g_dir + "/pipe.bin").c_str(), 0600) == 0;
    externalBuffer("uri_fifo.gltf", "pipe.bin");
    ::unlink((g_dir + "/input.fifo.gltf").c_str());
    g_ok &= ::mkfifo((g_dir + "/input.fifo.gltf").c_str(), 0600) == 0;  // a FIFO as the input itself
    externalBuffer("uri_data_bad.gltf", "data:application/octet-stream;base64,@@@@");
    ::unlink((g_dir + "/out.fifo").c_str());
    g_ok &= ::mkfifo((g_dir + "/out.fifo").c_str(), 0600) == 0;  // a FIFO as an output
    write("broken_icd.json", std::string("{\"file_format_version\": "));  // a truncated Vulkan ICD manifest
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: penumbra_make_hostile_inputs DIR\n");
        return 2;
    }
    g_dir = argv[1];
    ::mkdir(g_dir.c_str(), 0755);
    glbAttacks();
    jsonAttacks();
    posingAttacks();
    uriAttacks();
    bigValidFile();
    if (!g_ok) {
        std::fprintf(stderr, "penumbra_make_hostile_inputs: cannot write into %s\n", g_dir.c_str());
        return 1;
    }
    return 0;
}
