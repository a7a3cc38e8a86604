#include <penumbra/gltf.h>

#include "gltf_guard.h"

#include <stb/stb_image.h>
#include <tiny_gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <new>

namespace penumbra {

namespace {

namespace tg = tinygltf;

// Collects the first error with the input's name in front.
struct Loader {
    std::string name;
    const tg::Model& model;
    GltfScene out;
    std::map<std::pair<int, int>, uint32_t> meshOf;  // (mesh, primitive) -> Scene mesh
    uint32_t defaultMaterial = UINT32_MAX;

    Result<void> fail(const std::string& what) const {
        return makeError(Errc::ParseError, name + ": " + what);
    }
    void warn(const std::string& what) { out.warnings.push_back(name + ": " + what); }
};

size_t componentCount(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
    }
}

size_t componentBytes(int componentType) {
    switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
    }
}

double readComponent(const uint8_t* p, int componentType, bool normalized) {
    switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        int8_t v; std::memcpy(&v, p, 1);
        return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v; std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v; std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v; std::memcpy(&v, p, 4);
        return v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float v; std::memcpy(&v, p, 4);
        return double(v);
    }
    default: return 0;
    }
}

// Reads accessor `index` as doubles, `components` per element, with every offset checked against
// its buffer view and buffer. Sparse accessors are applied over the dense (or zero) base.
Result<std::vector<double>> readAccessor(const Loader& L, int index, size_t components, const char* what) {
    const tg::Model& m = L.model;
    const std::string label = std::string(what) + " accessor " + std::to_string(index);
    if (index < 0 || size_t(index) >= m.accessors.size())
        return penumbra::Unexpected(L.fail(label + " is out of range (" + std::to_string(m.accessors.size()) + " accessors)").error());
    const tg::Accessor& a = m.accessors[size_t(index)];
    const size_t n = componentCount(a.type), bytes = componentBytes(a.componentType);
    if (n != components || bytes == 0)
        return penumbra::Unexpected(L.fail(label + " has type/component type " + std::to_string(a.type) + "/" +
                                      std::to_string(a.componentType) + ", expected " + std::to_string(components) +
                                      " components").error());
    const size_t count = a.count;
    if (count > (size_t(1) << 28)) return penumbra::Unexpected(L.fail(label + " has an implausible count " + std::to_string(count)).error());
    std::vector<double> values(count * n, 0.0);
    auto readDense = [&](int viewIndex, size_t byteOffset, size_t elements, int componentType, size_t stride0,
                         auto&& store) -> Result<void> {
        if (viewIndex < 0 || size_t(viewIndex) >= m.bufferViews.size())
            return L.fail(label + " refers to buffer view " + std::to_string(viewIndex) + ", out of range");
        const tg::BufferView& v = m.bufferViews[size_t(viewIndex)];
        if (v.buffer < 0 || size_t(v.buffer) >= m.buffers.size())
            return L.fail("buffer view " + std::to_string(viewIndex) + " refers to buffer " + std::to_string(v.buffer) + ", out of range");
        const tg::Buffer& b = m.buffers[size_t(v.buffer)];
        if (v.byteOffset > b.data.size() || v.byteLength > b.data.size() - v.byteOffset)
            return L.fail("buffer view " + std::to_string(viewIndex) + " (offset " + std::to_string(v.byteOffset) +
                          ", length " + std::to_string(v.byteLength) + ") overruns buffer " + std::to_string(v.buffer) +
                          " of " + std::to_string(b.data.size()) + " bytes");
        const size_t elemBytes = stride0;
        const size_t stride = v.byteStride ? v.byteStride : elemBytes;
        if (elements == 0) return {};
        if (stride < elemBytes) return L.fail(label + ": byte stride " + std::to_string(stride) + " is below the element size");
        const size_t last = byteOffset + (elements - 1) * stride + elemBytes;
        if (byteOffset > v.byteLength || last > v.byteLength)
            return L.fail(label + " needs " + std::to_string(last) + " bytes but buffer view " + std::to_string(viewIndex) +
                          " has " + std::to_string(v.byteLength) + " (buffer too short for its accessor)");
        const uint8_t* base = b.data.data() + v.byteOffset + byteOffset;
        for (size_t e = 0; e < elements; ++e) store(e, base + e * stride, componentType);
        return {};
    };
    if (a.bufferView >= 0) {
        auto ok = readDense(a.bufferView, a.byteOffset, count, a.componentType, n * bytes,
                            [&](size_t e, const uint8_t* p, int ct) {
                                for (size_t c = 0; c < n; ++c) values[e * n + c] = readComponent(p + c * bytes, ct, a.normalized);
                            });
        if (!ok) return penumbra::Unexpected(ok.error());
    }
    if (a.sparse.isSparse) {
        const size_t sc = size_t(std::max(a.sparse.count, 0));
        if (sc > count) return penumbra::Unexpected(L.fail(label + ": sparse count exceeds the accessor count").error());
        std::vector<size_t> where(sc);
        const int ict = a.sparse.indices.componentType;
        if (componentBytes(ict) == 0 || ict == TINYGLTF_COMPONENT_TYPE_FLOAT || ict == TINYGLTF_COMPONENT_TYPE_BYTE ||
            ict == TINYGLTF_COMPONENT_TYPE_SHORT)
            return penumbra::Unexpected(L.fail(label + ": sparse indices have an invalid component type").error());
        auto ok = readDense(a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), sc, ict, componentBytes(ict),
                            [&](size_t e, const uint8_t* p, int ct) { where[e] = size_t(readComponent(p, ct, false)); });
        if (!ok) return penumbra::Unexpected(ok.error());
        for (size_t w : where)
            if (w >= count) return penumbra::Unexpected(L.fail(label + ": sparse index " + std::to_string(w) + " is out of range").error());
        ok = readDense(a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), sc, a.componentType, n * bytes,
                       [&](size_t e, const uint8_t* p, int ct) {
                           for (size_t c = 0; c < n; ++c) values[where[e] * n + c] = readComponent(p + c * bytes, ct, a.normalized);
                       });
        if (!ok) return penumbra::Unexpected(ok.error());
    }
    for (double v : values)
        if (!std::isfinite(v)) return penumbra::Unexpected(L.fail(label + " holds a non-finite value (NaN or infinity)").error());
    return values;
}

glm::dmat4 localMatrix(const tg::Node& n) {
    if (n.matrix.size() == 16) return glm::make_mat4(n.matrix.data());
    glm::dmat4 m(1.0);
    if (n.translation.size() == 3) m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    if (n.rotation.size() == 4) {
        const glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF stores x, y, z, w
        m = m * glm::mat4_cast(glm::normalize(q));
    }
    if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return m;
}

Result<uint32_t> loadPrimitive(Loader& L, int meshIndex, int primIndex) {
    if (auto it = L.meshOf.find({meshIndex, primIndex}); it != L.meshOf.end()) return it->second;
    const tg::Primitive& p = L.model.meshes[size_t(meshIndex)].primitives[size_t(primIndex)];
    const std::string label = "mesh " + std::to_string(meshIndex) + " primitive " + std::to_string(primIndex);
    const auto pos = p.attributes.find("POSITION");
    if (pos == p.attributes.end()) return penumbra::Unexpected(L.fail(label + " has no POSITION").error());
    auto positions = readAccessor(L, pos->second, 3, "POSITION");
    if (!positions) return penumbra::Unexpected(positions.error());
    const size_t vertexCount = positions->size() / 3;
    std::vector<double> normals, uv[2];
    if (auto it = p.attributes.find("NORMAL"); it != p.attributes.end()) {
        auto r = readAccessor(L, it->second, 3, "NORMAL");
        if (!r) return penumbra::Unexpected(r.error());
        normals = std::move(*r);
    }
    for (int set = 0; set < 2; ++set) {
        if (auto it = p.attributes.find("TEXCOORD_" + std::to_string(set)); it != p.attributes.end()) {
            auto r = readAccessor(L, it->second, 2, set == 0 ? "TEXCOORD_0" : "TEXCOORD_1");
            if (!r) return penumbra::Unexpected(r.error());
            uv[set] = std::move(*r);
        }
    }
    for (const auto* attr : {&normals, &uv[0], &uv[1]}) {
        const size_t per = attr == &normals ? 3 : 2;
        if (!attr->empty() && attr->size() / per != vertexCount)
            return penumbra::Unexpected(L.fail(label + " has attributes of unequal counts").error());
    }
    std::vector<uint32_t> indices;
    if (p.indices >= 0) {
        auto r = readAccessor(L, p.indices, 1, "indices");
        if (!r) return penumbra::Unexpected(r.error());
        const int ct = L.model.accessors[size_t(p.indices)].componentType;
        if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            return penumbra::Unexpected(L.fail(label + " has indices of a non-unsigned-integer type").error());
        indices.reserve(r->size());
        for (size_t k = 0; k < r->size(); ++k) {
            const double v = (*r)[k];
            if (v >= double(vertexCount))
                return penumbra::Unexpected(L.fail(label + " index " + std::to_string(k) + " = " + std::to_string(uint64_t(v)) +
                                              " is out of range (" + std::to_string(vertexCount) + " vertices)").error());
            indices.push_back(uint32_t(v));
        }
    } else {
        for (size_t v = 0; v < vertexCount; ++v) indices.push_back(uint32_t(v));
    }
    // Strips and fans become lists; the winding of each strip triangle alternates back.
    std::vector<uint32_t> list;
    const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        list = indices;
        list.resize(list.size() / 3 * 3);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (size_t i = 2; i < indices.size(); ++i) {
            if (i % 2 == 0) list.insert(list.end(), {indices[i - 2], indices[i - 1], indices[i]});
            else list.insert(list.end(), {indices[i - 1], indices[i - 2], indices[i]});
        }
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        for (size_t i = 2; i < indices.size(); ++i) list.insert(list.end(), {indices[0], indices[i - 1], indices[i]});
    } else {
        return penumbra::Unexpected(L.fail(label + " has unsupported primitive mode " + std::to_string(mode)).error());
    }
    Mesh mesh;
    mesh.name = L.model.meshes[size_t(meshIndex)].name + "#" + std::to_string(primIndex);
    auto vec3At = [](const std::vector<double>& v, size_t i) { return glm::vec3(float(v[3 * i]), float(v[3 * i + 1]), float(v[3 * i + 2])); };
    auto vec2At = [](const std::vector<double>& v, size_t i) { return glm::vec2(float(v[2 * i]), float(v[2 * i + 1])); };
    if (normals.empty()) {
        // No normals: the spec asks for flat shading, so every triangle gets its own vertices.
        for (size_t t = 0; t + 2 < list.size(); t += 3) {
            const glm::dvec3 a(vec3At(*positions, list[t])), b(vec3At(*positions, list[t + 1])), c(vec3At(*positions, list[t + 2]));
            const glm::dvec3 cr = glm::cross(b - a, c - a);
            const glm::vec3 n = glm::length(cr) > 0 ? glm::vec3(glm::normalize(cr)) : glm::vec3(0, 1, 0);
            for (int k = 0; k < 3; ++k) {
                const uint32_t src = list[t + size_t(k)];
                mesh.indices.push_back(uint32_t(mesh.positions.size()));
                mesh.positions.push_back(vec3At(*positions, src));
                mesh.normals.push_back(n);
                if (!uv[0].empty()) mesh.uv0.push_back(vec2At(uv[0], src));
                if (!uv[1].empty()) mesh.uv1.push_back(vec2At(uv[1], src));
            }
        }
    } else {
        for (size_t v = 0; v < vertexCount; ++v) {
            mesh.positions.push_back(vec3At(*positions, v));
            glm::vec3 n = vec3At(normals, v);
            const float len = glm::length(n);
            mesh.normals.push_back(len > 0 ? n / len : glm::vec3(0, 1, 0));
            if (!uv[0].empty()) mesh.uv0.push_back(vec2At(uv[0], v));
            if (!uv[1].empty()) mesh.uv1.push_back(vec2At(uv[1], v));
        }
        mesh.indices = std::move(list);
    }
    L.out.scene.meshes.push_back(std::move(mesh));
    const auto id = uint32_t(L.out.scene.meshes.size() - 1);
    L.meshOf[{meshIndex, primIndex}] = id;
    return id;
}

// One placement of a node at `world` (its mesh primitives, camera and light); the walk below
// places its children. Indices were range-checked by the guard; they are checked again here, cheaply.
Result<void> placeNode(Loader& L, int index, const glm::dmat4& world) {
    const tg::Model& m = L.model;
    const tg::Node& node = m.nodes[size_t(index)];
    const std::string label = "nodes[" + std::to_string(index) + "]";
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(world[c][r]) || std::abs(world[c][r]) > double(FLT_MAX))
                return L.fail(label + ": its world transform is out of range (overflows once composed with its parents)");
    Scene& s = L.out.scene;
    if (node.mesh >= 0) {
        if (size_t(node.mesh) >= m.meshes.size())
            return L.fail(label + " refers to mesh " + std::to_string(node.mesh) + ", out of range (" +
                          std::to_string(m.meshes.size()) + " meshes)");
        bool receiver = false;
        if (node.extras.IsObject() && node.extras.Has("penumbra_receiver"))
            receiver = node.extras.Get("penumbra_receiver").IsBool() && node.extras.Get("penumbra_receiver").Get<bool>();
        const auto& prims = m.meshes[size_t(node.mesh)].primitives;
        for (size_t p = 0; p < prims.size(); ++p) {
            const int mode = prims[p].mode < 0 ? TINYGLTF_MODE_TRIANGLES : prims[p].mode;
            if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
                L.warn("mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p) + ": mode " +
                       std::to_string(mode) + " (points or lines) is skipped");
                continue;
            }
            auto mesh = loadPrimitive(L, node.mesh, int(p));
            if (!mesh) return penumbra::Unexpected(mesh.error());
            const int mat = prims[p].material;
            if (mat >= int(m.materials.size()))
                return L.fail("mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p) + " uses material " +
                              std::to_string(mat) + ", out of range");
            MeshInstance inst;
            inst.mesh = *mesh;
            inst.worldFromObject = world;
            inst.material = mat >= 0 ? uint32_t(mat) : L.defaultMaterial;
            inst.receiver = receiver;
            const Material& material = s.materials[inst.material];
            inst.castsShadow = material.alphaMode != AlphaMode::Blend || material.castsShadowWhenBlended;
            s.instances.push_back(inst);
        }
    }
    if (node.camera >= 0) {
        if (size_t(node.camera) >= m.cameras.size())
            return L.fail(label + " refers to camera " + std::to_string(node.camera) + ", out of range");
        const tg::Camera& c = m.cameras[size_t(node.camera)];
        Camera cam;
        cam.name = c.name;
        cam.position = glm::dvec3(world[3]);
        const glm::dvec3 forward = glm::dvec3(world * glm::dvec4(0, 0, -1, 0));
        const glm::dvec3 up = glm::dvec3(world * glm::dvec4(0, 1, 0, 0));
        if (!(glm::length(forward) > 0) || !(glm::length(up) > 0) ||
            !(glm::length(glm::cross(glm::normalize(forward), glm::normalize(up))) > 1e-6))
            return L.fail(label + ": its camera's transform is degenerate (zero scale, or its up axis is parallel to its view axis)");
        cam.target = cam.position + glm::normalize(forward);
        cam.up = glm::normalize(up);
        if (c.type == "orthographic") {
            cam.projection = Projection::Orthographic;
            cam.xmag = c.orthographic.xmag;
            cam.ymag = c.orthographic.ymag;
            cam.znear = c.orthographic.znear;
            cam.zfar = c.orthographic.zfar;
            if (!(cam.ymag != 0) || !(cam.zfar > cam.znear) || cam.znear < 0)
                return L.fail("camera " + std::to_string(node.camera) + " has an invalid orthographic projection");
            cam.ymag = std::abs(cam.ymag);
            if (cam.znear == 0) cam.znear = std::min(1e-3, cam.zfar * 1e-4);
        } else {
            cam.yfov = c.perspective.yfov;
            cam.znear = c.perspective.znear;
            cam.zfar = c.perspective.zfar;  // 0: infinite, replaced by coverSceneWithCameras()
            if (!(cam.yfov > 0 && cam.yfov < 3.14159) || !(cam.znear > 0))
                return L.fail("camera " + std::to_string(node.camera) + " has an invalid perspective projection");
        }
        s.cameras.push_back(cam);
    }
    if (auto ext = node.extensions.find("KHR_lights_punctual"); ext != node.extensions.end()) {
        const tg::Value& v = ext->second;
        if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsNumber())
            return L.fail(label + ": KHR_lights_punctual without a light index");
        const int li = v.Get("light").GetNumberAsInt();
        if (li < 0 || size_t(li) >= m.lights.size())
            return L.fail(label + " refers to light " + std::to_string(li) + ", out of range (" +
                          std::to_string(m.lights.size()) + " lights)");
        const tg::Light& gl = m.lights[size_t(li)];
        Light light;
        light.name = gl.name;
        if (gl.type == "directional") light.type = LightType::Directional;
        else if (gl.type == "point") light.type = LightType::Point;
        else if (gl.type == "spot") light.type = LightType::Spot;
        else return L.fail("light " + std::to_string(li) + " has unknown type '" + gl.type + "'");
        light.position = glm::dvec3(world[3]);
        const glm::dvec3 dir = glm::dvec3(world * glm::dvec4(0, 0, -1, 0));
        if (glm::length(dir) == 0) return L.fail(label + ": its light transform is degenerate");
        light.direction = glm::normalize(dir);
        if (gl.color.size() == 3) light.color = glm::vec3(float(gl.color[0]), float(gl.color[1]), float(gl.color[2]));
        if (glm::length(light.color) == 0)
            L.warn("extensions.KHR_lights_punctual.lights[" + std::to_string(li) + "] has colour 0, 0, 0: it gives no light");
        light.intensity = float(gl.intensity);
        light.range = float(gl.range);
        if (light.type == LightType::Spot) {
            light.innerConeAngle = float(gl.spot.innerConeAngle);
            light.outerConeAngle = float(gl.spot.outerConeAngle);
            if (!(light.outerConeAngle > 0 && light.outerConeAngle <= 1.5707964f) ||
                !(light.innerConeAngle >= 0 && light.innerConeAngle < light.outerConeAngle))
                return L.fail("light " + std::to_string(li) + " has invalid cone angles (need 0 <= inner < outer <= pi/2)");
        }
        if (node.extras.IsObject() && node.extras.Has("penumbra_casts_shadow") && node.extras.Get("penumbra_casts_shadow").IsBool())
            light.castsShadow = node.extras.Get("penumbra_casts_shadow").Get<bool>();
        if (!(light.intensity >= 0) || !(light.range >= 0) || !std::isfinite(light.intensity))
            return L.fail("light " + std::to_string(li) + " has a negative or non-finite intensity or range");
        s.lights.push_back(light);
    }
    return {};
}

// Places every node under `roots`, depth-first with children in array order, with an explicit
// stack: a deep chain needs no deep recursion, and the guard has bounded the placements and ruled
// out cycles, so the walk takes time linear in its output.
Result<void> walkNodes(Loader& L, const std::vector<int>& roots) {
    std::vector<std::pair<int, glm::dmat4>> stack;
    for (auto r = roots.rbegin(); r != roots.rend(); ++r) stack.push_back({*r, glm::dmat4(1.0)});
    while (!stack.empty()) {
        const auto [index, parent] = stack.back();
        stack.pop_back();
        if (index < 0 || size_t(index) >= L.model.nodes.size())
            return L.fail("node " + std::to_string(index) + " is out of range (" + std::to_string(L.model.nodes.size()) + " nodes)");
        const tg::Node& node = L.model.nodes[size_t(index)];
        const glm::dmat4 world = parent * localMatrix(node);
        if (auto ok = placeNode(L, index, world); !ok) return ok;
        for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) stack.push_back({*c, world});
    }
    return {};
}

Result<void> loadMaterials(Loader& L) {
    const tg::Model& m = L.model;
    Scene& s = L.out.scene;
    std::vector<int32_t> textureOfImage(m.images.size(), -1);
    for (size_t i = 0; i < m.images.size(); ++i) {
        const tg::Image& img = m.images[i];
        if (img.image.empty() || img.width <= 0 || img.height <= 0 || img.component < 1 || img.component > 4) {
            L.warn("image " + std::to_string(i) + " ('" + img.uri + "') could not be decoded; its materials are untextured");
            continue;
        }
        const size_t bytesPer = img.bits == 16 ? 2 : 1;
        const size_t texels = size_t(img.width) * size_t(img.height);
        if (img.image.size() < texels * size_t(img.component) * bytesPer) {
            L.warn("image " + std::to_string(i) + " has fewer bytes than its size says; ignored");
            continue;
        }
        Texture t;
        t.name = img.name.empty() ? img.uri : img.name;
        t.width = uint32_t(img.width);
        t.height = uint32_t(img.height);
        t.rgba.resize(texels * 4);
        for (size_t p = 0; p < texels; ++p) {
            uint8_t c[4] = {0, 0, 0, 255};
            for (int k = 0; k < img.component; ++k)
                c[k] = img.image[(p * size_t(img.component) + size_t(k)) * bytesPer + (bytesPer - 1)];  // high byte of 16-bit
            if (img.component == 1 || img.component == 2) {  // grey (+ alpha)
                const uint8_t a = img.component == 2 ? c[1] : 255;
                c[1] = c[2] = c[0];
                c[3] = a;
            }
            std::memcpy(&t.rgba[p * 4], c, 4);
        }
        s.textures.push_back(std::move(t));
        textureOfImage[i] = int32_t(s.textures.size() - 1);
    }
    for (size_t i = 0; i < m.materials.size(); ++i) {
        const tg::Material& gm = m.materials[i];
        Material mat;
        mat.name = gm.name;
        const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
        if (f.size() == 4) mat.baseColor = glm::vec4(float(f[0]), float(f[1]), float(f[2]), float(f[3]));
        const int tex = gm.pbrMetallicRoughness.baseColorTexture.index;
        if (tex >= 0) {
            if (size_t(tex) >= m.textures.size())
                return L.fail("material " + std::to_string(i) + " uses texture " + std::to_string(tex) + ", out of range");
            const int src = m.textures[size_t(tex)].source;
            if (src >= int(m.images.size()))
                return L.fail("texture " + std::to_string(tex) + " uses image " + std::to_string(src) + ", out of range");
            if (src >= 0) mat.baseColorTexture = textureOfImage[size_t(src)];
            const int set = gm.pbrMetallicRoughness.baseColorTexture.texCoord;
            if (set < 0 || set > 1) {
                L.warn("material " + std::to_string(i) + " samples TEXCOORD_" + std::to_string(set) + "; untextured");
                mat.baseColorTexture = -1;
            } else {
                mat.baseColorTexCoord = uint32_t(set);
            }
        }
        if (gm.alphaMode == "MASK") mat.alphaMode = AlphaMode::Mask;
        else if (gm.alphaMode == "BLEND") mat.alphaMode = AlphaMode::Blend;
        mat.alphaCutoff = float(gm.alphaCutoff);
        mat.doubleSided = gm.doubleSided;
        s.materials.push_back(mat);
    }
    Material fallback;
    fallback.name = "default";
    s.materials.push_back(fallback);
    L.defaultMaterial = uint32_t(s.materials.size() - 1);
    return {};
}

// Drops textures of primitives without the coordinate set they sample (validateScene would
// reject them), with a warning.
void untextureMissingUvs(Loader& L) {
    Scene& s = L.out.scene;
    for (MeshInstance& inst : s.instances) {
        const Material& mat = s.materials[inst.material];
        const Mesh& mesh = s.meshes[inst.mesh];
        if (mat.baseColorTexture < 0 || !(mat.baseColorTexCoord == 0 ? mesh.uv0 : mesh.uv1).empty()) continue;
        L.warn("mesh '" + mesh.name + "' has no TEXCOORD_" + std::to_string(mat.baseColorTexCoord) +
               " for its material's texture; drawn untextured");
        Material copy = mat;
        copy.baseColorTexture = -1;
        s.materials.push_back(copy);
        inst.material = uint32_t(s.materials.size() - 1);
    }
}

Result<GltfScene> convert(const std::string& name, const tg::Model& model, const std::string& warnings) {
    Loader L{name, model, {}, {}, {}};
    L.out.scene.name = name;
    if (!warnings.empty()) L.warn(warnings);
    static const char* const undecodable[] = {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                              "KHR_texture_basisu", "EXT_texture_webp"};
    for (const std::string& ext : model.extensionsRequired) {
        if (std::find(std::begin(undecodable), std::end(undecodable), ext) != std::end(undecodable))
            return penumbra::Unexpected(L.fail("requires extension " + ext + ", which encodes data Penumbra cannot decode").error());
        if (ext != "KHR_lights_punctual" && ext != "KHR_mesh_quantization")
            L.warn("required extension " + ext + " is not supported; it only changes appearance, so the file loads without it");
    }
    if (auto r = loadMaterials(L); !r) return penumbra::Unexpected(r.error());
    std::vector<int> roots;
    if (!model.scenes.empty()) {
        const int si = model.defaultScene >= 0 ? model.defaultScene : 0;
        if (size_t(si) >= model.scenes.size()) return penumbra::Unexpected(L.fail("default scene " + std::to_string(si) + " is out of range").error());
        roots = model.scenes[size_t(si)].nodes;
    } else {
        std::vector<bool> isChild(model.nodes.size(), false);
        for (const tg::Node& n : model.nodes)
            for (int c : n.children)
                if (c >= 0 && size_t(c) < model.nodes.size()) isChild[size_t(c)] = true;
        for (size_t i = 0; i < model.nodes.size(); ++i)
            if (!isChild[i]) roots.push_back(int(i));
    }
    if (auto ok = walkNodes(L, roots); !ok) return penumbra::Unexpected(ok.error());
    untextureMissingUvs(L);
    coverSceneWithCameras(L.out.scene);
    if (auto ok = validateScene(L.out.scene); !ok) return penumbra::Unexpected(makeError(Errc::ParseError, ok.error().message).error());
    return std::move(L.out);
}

// tinygltf's file callbacks: it reads only the external files the guard has checked and read.
struct GuardedFiles {
    const std::map<std::string, std::vector<uint8_t>>* files;
};
bool guardedExists(const std::string& path, void* user) { return static_cast<GuardedFiles*>(user)->files->count(path) != 0; }
std::string guardedExpand(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion
bool guardedRead(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    const auto& files = *static_cast<GuardedFiles*>(user)->files;
    const auto it = files.find(path);
    if (it == files.end()) {
        if (err) *err += "not a checked file";
        return false;
    }
    *out = it->second;
    return true;
}
bool refuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "penumbra never writes glTF files";
    return false;
}

// tinygltf's image callback: the size is checked against the limit before stb_image decodes.
struct ImageLimits {
    uint64_t maxPixels;
};
// stb_image sizes its PNG buffer by the IDAT lengths a file claims (up to 1 GiB) before it
// finds the data is not there: every chunk must fit in the bytes first.
bool pngChunksFit(const unsigned char* bytes, size_t size) {
    static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (size < 8 || std::memcmp(bytes, kSignature, 8) != 0) return true;  // not a PNG
    for (size_t at = 8; at < size;) {
        if (size - at < 12) return false;
        const uint64_t length = uint64_t(bytes[at]) << 24 | uint64_t(bytes[at + 1]) << 16 | uint64_t(bytes[at + 2]) << 8 | bytes[at + 3];
        if (length > size - at - 12) return false;
        if (std::memcmp(bytes + at + 4, "IEND", 4) == 0) return true;
        at += 12 + size_t(length);
    }
    return false;  // no IEND
}

bool loadImage(tg::Image* image, const int index, std::string* err, std::string*, int, int, const unsigned char* bytes,
               int size, void* user) {
    const uint64_t cap = static_cast<ImageLimits*>(user)->maxPixels;
    int w = 0, h = 0, comp = 0;
    const std::string label = "images[" + std::to_string(index) + "]";
    if (size <= 0 || !pngChunksFit(bytes, size_t(size))) {
        if (err) *err += label + ": a PNG whose chunks overrun its data (truncated or forged lengths)";
        return false;
    }
    if (!stbi_info_from_memory(bytes, size, &w, &h, &comp) || w <= 0 || h <= 0) {
        if (err) *err += label + ": not an image Penumbra can decode (PNG, JPEG, BMP, GIF): " + stbi_failure_reason();
        return false;
    }
    if (uint64_t(w) * uint64_t(h) > cap) {
        if (err) *err += label + ": " + std::to_string(w) + "x" + std::to_string(h) + " pixels, over GltfLimits::maxImagePixels";
        return false;
    }
    const bool sixteen = stbi_is_16_bit_from_memory(bytes, size) != 0;
    void* data = sixteen ? static_cast<void*>(stbi_load_16_from_memory(bytes, size, &w, &h, &comp, 0))
                         : static_cast<void*>(stbi_load_from_memory(bytes, size, &w, &h, &comp, 0));
    if (!data) {
        if (err) *err += label + ": cannot be decoded: " + std::string(stbi_failure_reason());
        return false;
    }
    const size_t bytesPer = sixteen ? 2 : 1;
    image->width = w;
    image->height = h;
    image->component = comp;
    image->bits = int(8 * bytesPer);
    image->pixel_type = sixteen ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    const auto* first = static_cast<const unsigned char*>(data);
    image->image.assign(first, first + size_t(w) * size_t(h) * size_t(comp) * bytesPer);
    stbi_image_free(data);
    return true;
}

Result<GltfScene> load(std::span<const uint8_t> bytes, const std::string& name, const std::string& baseDir,
                       const GltfLimits& limits) {
    auto guarded = gltf_detail::guardGltf(bytes, name, baseDir, limits);
    if (!guarded) return penumbra::Unexpected(guarded.error());
    tg::TinyGLTF loader;
    GuardedFiles files{&guarded->files};
    loader.SetFsCallbacks({&guardedExists, &guardedExpand, &guardedRead, &refuseWrite, &files});
    ImageLimits imageLimits{limits.maxImagePixels};
    loader.SetImageLoader(&loadImage, &imageLimits);
    tg::Model model;
    std::string err, warn;
    const std::vector<uint8_t>& b = guarded->bytes;
    const bool ok = guarded->binary
                        ? loader.LoadBinaryFromMemory(&model, &err, &warn, b.data(), unsigned(b.size()), baseDir)
                        : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(b.data()),
                                                     unsigned(b.size()), baseDir);
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        for (char& c : err) if (c == '\n') c = ';';
        return makeError(Errc::ParseError, name + ": not a valid glTF 2.0 file: " + (err.empty() ? "unknown error" : err));
    }
    while (!warn.empty() && warn.back() == '\n') warn.pop_back();
    for (char& c : warn) if (c == '\n') c = ';';
    return convert(name, model, warn);
}

// Every failure, running out of memory included, becomes a result naming the input.
template <class F>
Result<GltfScene> guarded(const std::string& name, F&& f) {
    try {
        return f();
    } catch (const std::bad_alloc&) {
        return makeError(Errc::ParseError, name + ": out of memory while loading (the file needs more memory than is available)");
    } catch (const std::exception& e) {
        return makeError(Errc::ParseError, name + ": cannot be loaded: " + e.what());
    }
}

}  // namespace

Result<GltfScene> loadGltfFromMemory(std::span<const uint8_t> bytes, const std::string& name, const std::string& baseDir,
                                     const GltfLimits& limits) {
    return guarded(name, [&] { return load(bytes, name, baseDir, limits); });
}

Result<GltfScene> loadGltf(const std::string& path, const GltfLimits& limits) {
    return guarded(path, [&]() -> Result<GltfScene> {
        auto bytes = gltf_detail::readRegularFile(path, limits.maxFileBytes, path);
        if (!bytes) return penumbra::Unexpected(bytes.error());
        std::string dir = std::filesystem::path(path).parent_path().string();
        if (dir.empty()) dir = ".";
        return load(*bytes, path, dir, limits);
    });
}

}  // namespace penumbra
