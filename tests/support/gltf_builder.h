// Builds small glTF 2.0 files in memory for tests: accessors over one binary buffer, nodes,
// meshes, morph targets, skins, animations, materials with BMP textures, lights and cameras,
// written as GLB. Hand-made inputs whose expected contents are known
// exactly (conventions, strips and fans, bad input), independent of the loader under test.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace penumbra::test {

// A unit cube (corners at +-0.5): 24 vertices with face normals, each face counter-clockwise seen
// from outside (its two triangles' cross products point along the normal).
struct BoxData {
    std::vector<float> positions, normals;
    std::vector<uint16_t> indices;
};
inline BoxData boxData() {
    BoxData d;
    for (int axis = 0; axis < 3; ++axis)
        for (float side : {-1.0f, 1.0f}) {
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            const uint16_t base = uint16_t(d.positions.size() / 3);
            const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
            for (const auto& c : corners) {
                float p[3], n[3] = {0, 0, 0};
                p[axis] = 0.5f * side;
                p[u] = 0.5f * c[0];
                p[v] = 0.5f * c[1] * side;  // mirrored on the negative side keeps the winding outward
                n[axis] = side;
                d.positions.insert(d.positions.end(), p, p + 3);
                d.normals.insert(d.normals.end(), n, n + 3);
            }
            for (int k : {0, 1, 2, 0, 2, 3}) d.indices.push_back(uint16_t(base + k));
        }
    return d;
}

class GltfBuilder {
public:
    GltfBuilder() {
        doc_["asset"] = {{"version", "2.0"}, {"generator", "penumbra tests"}};
        doc_["scenes"] = nlohmann::json::array({{{"nodes", nlohmann::json::array()}}});
        doc_["scene"] = 0;
    }

    // Appends raw floats or integers and an accessor over them; returns the accessor index.
    int floats(const std::vector<float>& v, const char* type, size_t components) {
        return accessor(v.data(), v.size() * 4, 5126, type, v.size() / components);
    }
    int indices(const std::vector<uint16_t>& v) { return accessor(v.data(), v.size() * 2, 5123, "SCALAR", v.size()); }
    // Unsigned bytes or shorts (JOINTS_n), or normalized ones (WEIGHTS_n, rotations).
    int ubytes(const std::vector<uint8_t>& v, const char* type, size_t components, bool normalized = false) {
        const int a = accessor(v.data(), v.size(), 5121, type, v.size() / components);
        if (normalized) doc_["accessors"][size_t(a)]["normalized"] = true;
        return a;
    }
    int ushorts(const std::vector<uint16_t>& v, const char* type, size_t components, bool normalized = false) {
        const int a = accessor(v.data(), v.size() * 2, 5123, type, v.size() / components);
        if (normalized) doc_["accessors"][size_t(a)]["normalized"] = true;
        return a;
    }

    // A mesh with one primitive; attributes name -> accessor. Returns the mesh index.
    int mesh(const nlohmann::json& attributes, int indexAccessor = -1, int mode = 4, int material = -1) {
        nlohmann::json prim = {{"attributes", attributes}, {"mode", mode}};
        if (indexAccessor >= 0) prim["indices"] = indexAccessor;
        if (material >= 0) prim["material"] = material;
        doc_["meshes"].push_back({{"primitives", nlohmann::json::array({prim})}});
        return int(doc_["meshes"].size() - 1);
    }
    // A node; `extra` is merged in (translation, rotation, scale, matrix, mesh, camera, children,
    // extensions, extras). Root nodes are added to the scene.
    int node(const nlohmann::json& extra, bool root = true) {
        doc_["nodes"].push_back(extra);
        const int i = int(doc_["nodes"].size() - 1);
        if (root) doc_["scenes"][0]["nodes"].push_back(i);
        return i;
    }
    int light(const nlohmann::json& l) {
        doc_["extensions"]["KHR_lights_punctual"]["lights"].push_back(l);
        addUsed("KHR_lights_punctual");
        return int(doc_["extensions"]["KHR_lights_punctual"]["lights"].size() - 1);
    }
    int camera(const nlohmann::json& c) {
        doc_["cameras"].push_back(c);
        return int(doc_["cameras"].size() - 1);
    }
    // Morph targets (a list of {attribute: accessor}) on every primitive of `mesh`, with default weights.
    void targets(int mesh, const nlohmann::json& targets, const std::vector<double>& weights = {}) {
        for (auto& prim : doc_["meshes"][size_t(mesh)]["primitives"]) prim["targets"] = targets;
        if (!weights.empty()) doc_["meshes"][size_t(mesh)]["weights"] = weights;
    }
    int skin(const std::vector<int>& joints, int inverseBindMatrices = -1) {
        nlohmann::json s = {{"joints", joints}};
        if (inverseBindMatrices >= 0) s["inverseBindMatrices"] = inverseBindMatrices;
        doc_["skins"].push_back(s);
        return int(doc_["skins"].size() - 1);
    }
    // An animation of channels {node, path, sampler} over samplers {input, output, interpolation}.
    int animation(const nlohmann::json& channels, const nlohmann::json& samplers, const std::string& name = {}) {
        nlohmann::json a = {{"channels", channels}, {"samplers", samplers}};
        if (!name.empty()) a["name"] = name;
        doc_["animations"].push_back(a);
        return int(doc_["animations"].size() - 1);
    }
    int material(const nlohmann::json& m) {
        doc_["materials"].push_back(m);
        return int(doc_["materials"].size() - 1);
    }
    // A width x height 24-bit BMP of one colour in the binary buffer, as image and texture; returns the texture.
    int bmpTexture(int width, int height, uint8_t r, uint8_t g, uint8_t b) {
        const uint32_t row = uint32_t(width * 3 + 3) / 4 * 4, size = 54 + row * uint32_t(height);
        std::string bmp(size, '\0');
        auto put = [&](size_t at, uint32_t v, int bytes) { for (int i = 0; i < bytes; ++i) bmp[at + size_t(i)] = char(v >> (8 * i)); };
        bmp[0] = 'B', bmp[1] = 'M';
        put(2, size, 4), put(10, 54, 4), put(14, 40, 4), put(18, uint32_t(width), 4), put(22, uint32_t(height), 4);
        put(26, 1, 2), put(28, 24, 2);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) put(54 + size_t(y) * row + size_t(x) * 3, uint32_t(b) | uint32_t(g) << 8 | uint32_t(r) << 16, 3);
        while (bin_.size() % 4) bin_ += '\0';
        doc_["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bmp.size()}});
        bin_ += bmp;
        doc_["images"].push_back({{"bufferView", int(doc_["bufferViews"].size() - 1)}, {"mimeType", "image/bmp"}});
        doc_["textures"].push_back({{"source", int(doc_["images"].size() - 1)}});
        return int(doc_["textures"].size() - 1);
    }
    void addUsed(const std::string& ext) {
        for (const auto& e : doc_["extensionsUsed"]) if (e == ext) return;
        doc_["extensionsUsed"].push_back(ext);
    }
    nlohmann::json& doc() { return doc_; }
    std::string& bin() { return bin_; }

    // A unit quad in the z = 0 plane facing +z, as an indexed triangle list; returns the mesh.
    int quad() {
        const int pos = floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3", 3);
        const int nrm = floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3", 3);
        return mesh({{"POSITION", pos}, {"NORMAL", nrm}}, indices({0, 1, 2, 0, 2, 3}));
    }

    // boxData() as a mesh; returns the mesh index.
    int box(int material = -1) {
        const BoxData d = boxData();
        return mesh({{"POSITION", floats(d.positions, "VEC3", 3)}, {"NORMAL", floats(d.normals, "VEC3", 3)}}, indices(d.indices), 4,
                    material);
    }

    std::vector<uint8_t> glb() const {
        nlohmann::json d = doc_;
        if (!bin_.empty()) d["buffers"] = nlohmann::json::array({{{"byteLength", bin_.size()}}});
        std::string json = d.dump();
        while (json.size() % 4) json += ' ';
        std::string bin = bin_;
        while (bin.size() % 4) bin += '\0';
        std::vector<uint8_t> out;
        auto u32 = [&](uint32_t v) { for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i))); };
        const uint32_t total = 12 + 8 + uint32_t(json.size()) + (bin.empty() ? 0 : 8 + uint32_t(bin.size()));
        u32(0x46546C67);  // "glTF"
        u32(2);
        u32(total);
        u32(uint32_t(json.size()));
        u32(0x4E4F534A);  // "JSON"
        out.insert(out.end(), json.begin(), json.end());
        if (!bin.empty()) {
            u32(uint32_t(bin.size()));
            u32(0x004E4942);  // "BIN\0"
            out.insert(out.end(), bin.begin(), bin.end());
        }
        return out;
    }

private:
    int accessor(const void* data, size_t bytes, int componentType, const char* type, size_t count) {
        while (bin_.size() % 4) bin_ += '\0';
        const size_t offset = bin_.size();
        bin_.append(static_cast<const char*>(data), bytes);
        doc_["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}});
        doc_["accessors"].push_back({{"bufferView", int(doc_["bufferViews"].size() - 1)},
                                     {"componentType", componentType}, {"count", count}, {"type", type}});
        return int(doc_["accessors"].size() - 1);
    }

    nlohmann::json doc_;
    std::string bin_;
};

}  // namespace penumbra::test
