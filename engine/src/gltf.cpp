#include <penumbra/gltf.h>

#include "gltf_guard.h"
#include "gltf_pose.h"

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

using namespace gltf_detail;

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

}  // namespace

namespace gltf_detail {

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

// Reads accessor `index` as doubles, `components` per element, with every offset checked against
// its buffer view and buffer. Sparse accessors are applied over the dense (or zero) base.
Result<std::vector<double>> readAccessor(const Loader& L, int index, size_t components, const std::string& what) {
    const tg::Model& m = L.model;
    const std::string label = what + " accessor " + std::to_string(index);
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

}  // namespace gltf_detail

namespace {

bool inFloatRange(const glm::dmat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r]) || std::abs(m[c][r]) > double(FLT_MAX)) return false;
    return true;
}

// The Scene mesh of primitive `primIndex` of mesh `meshIndex` as node `nodeIndex` poses it: one per
// distinct (primitive, skin, morph weights); a primitive that may be posed again is decoded once.
Result<uint32_t> meshFor(Loader& L, int nodeIndex, int meshIndex, int primIndex, const SkinPose* skin) {
    const tg::Node& node = L.model.nodes[size_t(nodeIndex)];
    const tg::Primitive& prim = L.model.meshes[size_t(meshIndex)].primitives[size_t(primIndex)];
    MeshKey key{meshIndex, primIndex, -1, {}};
    const std::vector<double>& weights = L.pose[size_t(nodeIndex)].weights;
    if (!prim.targets.empty() && std::any_of(weights.begin(), weights.end(), [](double w) { return w != 0; }))
        key.weights = weights;
    if (skin && prim.attributes.count("JOINTS_0")) key.skin = node.skin;
    if (auto it = L.meshOf.find(key); it != L.meshOf.end()) return it->second;
    PrimitiveData decoded;
    const PrimitiveData* data = &decoded;
    if (auto it = L.posable.find({meshIndex, primIndex}); it != L.posable.end()) {
        data = &it->second;
    } else {
        auto d = decodePrimitive(L, meshIndex, primIndex);
        if (!d) return penumbra::Unexpected(d.error());
        decoded = std::move(*d);
        if (decoded.posable()) data = &(L.posable[{meshIndex, primIndex}] = std::move(decoded));
    }
    MeshPose pose;
    pose.weights = key.weights.empty() ? nullptr : &key.weights;
    pose.skin = key.skin >= 0 ? skin : nullptr;
    pose.skinIndex = key.skin;
    if (prim.material >= 0 && size_t(prim.material) < L.materialUv.size())
        for (size_t set = 0; set < 2; ++set)
            if (L.materialUv[size_t(prim.material)].transformed[set])
                pose.uvTransform[set] = &L.materialUv[size_t(prim.material)].uvFromFile[set];
    auto mesh = poseMesh(L, *data, pose);
    if (!mesh) return penumbra::Unexpected(mesh.error());
    mesh->name = L.model.meshes[size_t(meshIndex)].name + "#" + std::to_string(primIndex);
    if (pose.weights || pose.skin) mesh->name += " (posed by node " + std::to_string(nodeIndex) + ")";
    L.out.scene.meshes.push_back(std::move(*mesh));
    return L.meshOf[key] = uint32_t(L.out.scene.meshes.size() - 1);
}

// Where one placement of a mesh node puts its mesh: the node's world, once per
// EXT_mesh_gpu_instancing instance (nodeWorld * T * R * S); for a skinned mesh, its skin's object
// space (glTF ignores the skinned node's own transform).
Result<std::vector<glm::dmat4>> meshPlacements(Loader& L, int index, const glm::dmat4& world, const SkinPose* skin) {
    const std::string label = "nodes[" + std::to_string(index) + "]";
    auto instances = instanceTransforms(L, index);
    if (!instances) return penumbra::Unexpected(instances.error());
    if (skin) {
        if (!(*instances)->empty())
            L.warn(label + ": EXT_mesh_gpu_instancing on a skinned mesh is ignored (the skin places the mesh)");
        return std::vector<glm::dmat4>{glm::translate(glm::dmat4(1.0), skin->origin)};
    }
    if ((*instances)->empty()) return std::vector<glm::dmat4>{world};
    std::vector<glm::dmat4> out;
    for (size_t i = 0; i < (*instances)->size(); ++i) {
        out.push_back(world * (**instances)[i]);
        if (!inFloatRange(out.back()))
            return L.fail(label + ".extensions.EXT_mesh_gpu_instancing: instance " + std::to_string(i) +
                          "'s world transform is out of range (overflows once composed with the node's)");
    }
    return out;
}

// The mesh of one placement of node `index`: each triangle primitive at each of its placements.
// `animated`: the posed animation moves the node or one of its ancestors (its instances are dynamic).
Result<void> placeMesh(Loader& L, int index, const glm::dmat4& world, bool animated) {
    const tg::Model& m = L.model;
    const tg::Node& node = m.nodes[size_t(index)];
    Scene& s = L.out.scene;
    if (size_t(node.mesh) >= m.meshes.size())
        return L.fail("nodes[" + std::to_string(index) + "] refers to mesh " + std::to_string(node.mesh) +
                      ", out of range (" + std::to_string(m.meshes.size()) + " meshes)");
    bool receiver = false, dynamic = false;
    if (node.extras.IsObject() && node.extras.Has("penumbra_receiver"))
        receiver = node.extras.Get("penumbra_receiver").IsBool() && node.extras.Get("penumbra_receiver").Get<bool>();
    // A caster that moves: its shadows kept apart from the static casters' (the atlas's static cache).
    if (node.extras.IsObject() && node.extras.Has("penumbra_dynamic"))
        dynamic = node.extras.Get("penumbra_dynamic").IsBool() && node.extras.Get("penumbra_dynamic").Get<bool>();
    const SkinPose* skin = nullptr;
    if (node.skin >= 0) {
        auto r = skinPose(L, node.skin);
        if (!r) return penumbra::Unexpected(r.error());
        skin = *r;
    }
    auto placements = meshPlacements(L, index, world, skin);
    if (!placements) return penumbra::Unexpected(placements.error());
    const auto& prims = m.meshes[size_t(node.mesh)].primitives;
    for (size_t p = 0; p < prims.size(); ++p) {
        const int mode = prims[p].mode < 0 ? TINYGLTF_MODE_TRIANGLES : prims[p].mode;
        if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
            L.warn("mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p) + ": mode " +
                   std::to_string(mode) + " (points or lines) is skipped");
            continue;
        }
        const int mat = prims[p].material;
        if (mat >= int(m.materials.size()))
            return L.fail("mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p) + " uses material " +
                          std::to_string(mat) + ", out of range");
        auto mesh = meshFor(L, index, node.mesh, int(p), skin);
        if (!mesh) return penumbra::Unexpected(mesh.error());
        const bool skinned = skin && prims[p].attributes.count("JOINTS_0");
        for (const glm::dmat4& placement : *placements) {
            MeshInstance inst;
            inst.mesh = *mesh;
            inst.worldFromObject = skinned || !skin ? placement : world;
            inst.material = mat >= 0 ? uint32_t(mat) : L.defaultMaterial;
            inst.receiver = receiver;
            inst.dynamic = (dynamic || animated) && !receiver;  // a planar receiver stays where it was loaded
            const Material& material = s.materials[inst.material];
            inst.castsShadow = material.alphaMode != AlphaMode::Blend || material.castsShadowWhenBlended;
            s.instances.push_back(inst);
        }
    }
    return {};
}

// One placement of a node at `world` (its mesh primitives, camera and light); the walk below
// places its children. Indices were range-checked by the guard; they are checked again here, cheaply.
Result<void> placeNode(Loader& L, int index, const glm::dmat4& world, bool animated) {
    const tg::Model& m = L.model;
    const tg::Node& node = m.nodes[size_t(index)];
    const std::string label = "nodes[" + std::to_string(index) + "]";
    if (!inFloatRange(world))
        return L.fail(label + ": its world transform is out of range (overflows once composed with its parents)");
    Scene& s = L.out.scene;
    if (node.mesh >= 0)
        if (auto r = placeMesh(L, index, world, animated); !r) return r;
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
    struct Visit {
        int index;
        glm::dmat4 parent;
        bool animated;  // an ancestor moves with the animation
    };
    std::vector<Visit> stack;
    for (auto r = roots.rbegin(); r != roots.rend(); ++r) stack.push_back({*r, glm::dmat4(1.0), false});
    while (!stack.empty()) {
        const Visit v = stack.back();
        stack.pop_back();
        if (v.index < 0 || size_t(v.index) >= L.model.nodes.size())
            return L.fail("node " + std::to_string(v.index) + " is out of range (" + std::to_string(L.model.nodes.size()) + " nodes)");
        const tg::Node& node = L.model.nodes[size_t(v.index)];
        const glm::dmat4 world = v.parent * localMatrix(L.pose[size_t(v.index)]);
        const bool animated = v.animated || L.animated[size_t(v.index)];
        if (auto ok = placeNode(L, v.index, world, animated); !ok) return ok;
        for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) stack.push_back({*c, world, animated});
    }
    return {};
}

// The images tinygltf decoded (through loadImage below) as RGBA8 textures; per image, its texture
// or -1 where it could not be decoded.
std::vector<int32_t> loadTextures(Loader& L) {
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
    return textureOfImage;
}

// A material's texture reference: the texture, the UV set it samples and its KHR_texture_transform
// (the guard checked the numbers; its texCoord overrides the reference's).
struct TextureRef {
    bool used = false;  // the file references a texture here
    int32_t texture = -1;
    uint32_t set = 0;
    glm::dmat3 uvFromFile{1.0};
};

Result<TextureRef> textureRef(Loader& L, const tg::TextureInfo& info, const std::vector<int32_t>& textureOfImage,
                              const std::string& path) {
    TextureRef ref;
    if (info.index < 0) return ref;
    const tg::Model& m = L.model;
    if (size_t(info.index) >= m.textures.size())
        return L.fail(path + ".index: texture " + std::to_string(info.index) + " is out of range");
    const int src = m.textures[size_t(info.index)].source;
    if (src >= int(m.images.size()))
        return L.fail("texture " + std::to_string(info.index) + " uses image " + std::to_string(src) + ", out of range");
    ref.used = true;
    if (src >= 0) ref.texture = textureOfImage[size_t(src)];
    int set = info.texCoord;
    if (const auto it = info.extensions.find("KHR_texture_transform"); it != info.extensions.end() && it->second.IsObject()) {
        const tg::Value& t = it->second;
        auto pair = [&](const char* key, glm::dvec2 fallback) {
            if (!t.Has(key) || t.Get(key).ArrayLen() != 2) return fallback;
            return glm::dvec2(t.Get(key).Get(0).GetNumberAsDouble(), t.Get(key).Get(1).GetNumberAsDouble());
        };
        const double rotation = t.Has("rotation") ? t.Get("rotation").GetNumberAsDouble() : 0.0;
        ref.uvFromFile = textureTransform(pair("offset", {0.0, 0.0}), rotation, pair("scale", {1.0, 1.0}));
        if (t.Has("texCoord") && t.Get("texCoord").IsNumber()) set = t.Get("texCoord").GetNumberAsInt();
    }
    if (set < 0 || set > 1) {
        L.warn(path + " samples TEXCOORD_" + std::to_string(set) + ", but Penumbra reads TEXCOORD_0 and _1 only: ignored");
        return TextureRef{};
    }
    ref.set = uint32_t(set);
    return ref;
}

// The KHR_texture_transform each UV set of the material's primitives gets baked in: the base
// colour texture's, else the emissive texture's. Two different transforms on one set cannot both
// be baked: the base colour's wins, with a warning.
MaterialUv bakedUvs(Loader& L, const TextureRef& base, const TextureRef& emissive, const std::string& path) {
    MaterialUv uv;
    for (const TextureRef* ref : {&base, &emissive}) {
        if (!ref->used || ref->uvFromFile == glm::dmat3(1.0)) continue;
        if (ref == &emissive && base.used && base.set == emissive.set) continue;
        uv.transformed[ref->set] = true;
        uv.uvFromFile[ref->set] = ref->uvFromFile;
    }
    if (base.used && emissive.used && base.set == emissive.set && base.uvFromFile != emissive.uvFromFile)
        L.warn(path + ".emissiveTexture: samples TEXCOORD_" + std::to_string(emissive.set) +
               " as the base colour texture does, with another KHR_texture_transform; the base colour's is baked into "
               "the coordinates, so the emissive texture is sampled with it");
    return uv;
}

Result<void> loadMaterial(Loader& L, size_t i, const std::vector<int32_t>& textureOfImage) {
    const tg::Material& gm = L.model.materials[i];
    const std::string path = "materials[" + std::to_string(i) + "]";
    Material mat;
    mat.name = gm.name;
    const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4) mat.baseColor = glm::vec4(float(f[0]), float(f[1]), float(f[2]), float(f[3]));
    auto base = textureRef(L, gm.pbrMetallicRoughness.baseColorTexture, textureOfImage, path + ".pbrMetallicRoughness.baseColorTexture");
    if (!base) return penumbra::Unexpected(base.error());
    mat.baseColorTexture = base->texture;
    mat.baseColorTexCoord = base->set;
    auto emissive = textureRef(L, gm.emissiveTexture, textureOfImage, path + ".emissiveTexture");
    if (!emissive) return penumbra::Unexpected(emissive.error());
    mat.emissiveTexture = emissive->texture;
    mat.emissiveTexCoord = emissive->set;
    double strength = 1.0;
    if (const auto it = gm.extensions.find("KHR_materials_emissive_strength"); it != gm.extensions.end() && it->second.Has("emissiveStrength"))
        strength = it->second.Get("emissiveStrength").GetNumberAsDouble();
    if (gm.emissiveFactor.size() == 3)
        mat.emissive = glm::vec3(glm::dvec3(gm.emissiveFactor[0], gm.emissiveFactor[1], gm.emissiveFactor[2]) * strength);
    L.materialUv.push_back(bakedUvs(L, *base, *emissive, path));
    if (gm.alphaMode == "MASK") mat.alphaMode = AlphaMode::Mask;
    else if (gm.alphaMode == "BLEND") mat.alphaMode = AlphaMode::Blend;
    mat.alphaCutoff = float(gm.alphaCutoff);
    mat.doubleSided = gm.doubleSided;
    L.out.scene.materials.push_back(mat);
    return {};
}

Result<void> loadMaterials(Loader& L) {
    const std::vector<int32_t> textureOfImage = loadTextures(L);
    for (size_t i = 0; i < L.model.materials.size(); ++i)
        if (auto r = loadMaterial(L, i, textureOfImage); !r) return r;
    Material fallback;
    fallback.name = "default";
    L.out.scene.materials.push_back(fallback);
    L.defaultMaterial = uint32_t(L.out.scene.materials.size() - 1);
    return {};
}

// Drops textures of primitives without the coordinate set they sample (validateScene would
// reject them), with a warning.
void untextureMissingUvs(Loader& L) {
    Scene& s = L.out.scene;
    for (MeshInstance& inst : s.instances) {
        const Material& mat = s.materials[inst.material];
        const Mesh& mesh = s.meshes[inst.mesh];
        const bool base = mat.baseColorTexture >= 0 && (mat.baseColorTexCoord == 0 ? mesh.uv0 : mesh.uv1).empty();
        const bool emissive = mat.emissiveTexture >= 0 && (mat.emissiveTexCoord == 0 ? mesh.uv0 : mesh.uv1).empty();
        if (!base && !emissive) continue;
        L.warn("mesh '" + mesh.name + "' has no TEXCOORD_" + std::to_string(base ? mat.baseColorTexCoord : mat.emissiveTexCoord) +
               " for its material's " + (base ? "texture" : "emissive texture") + "; drawn without it");
        Material copy = mat;
        if (base) copy.baseColorTexture = -1;
        if (emissive) copy.emissiveTexture = -1;
        s.materials.push_back(copy);
        inst.material = uint32_t(s.materials.size() - 1);
    }
}

// Names every extension the file uses or requires that Penumbra does not implement (warnings and
// GltfScene::unsupported); a required one that encodes data Penumbra cannot decode is an error.
Result<void> checkExtensions(Loader& L) {
    static const char* const implemented[] = {"KHR_lights_punctual", "KHR_mesh_quantization", "KHR_texture_transform",
                                              "EXT_mesh_gpu_instancing", "KHR_materials_emissive_strength"};
    static const char* const undecodable[] = {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                              "KHR_texture_basisu", "EXT_texture_webp"};
    auto in = [](const auto& list, const std::string& e) { return std::find(std::begin(list), std::end(list), e) != std::end(list); };
    for (const std::string& ext : L.model.extensionsRequired)
        if (in(undecodable, ext)) return L.fail("requires extension " + ext + ", which encodes data Penumbra cannot decode");
    std::vector<std::string> names = L.model.extensionsUsed;
    names.insert(names.end(), L.model.extensionsRequired.begin(), L.model.extensionsRequired.end());
    for (const std::string& ext : names) {
        if (in(implemented, ext) || in(L.out.unsupported, ext)) continue;
        L.out.unsupported.push_back(ext);
        if (in(L.model.extensionsRequired, ext))
            L.warn("required extension " + ext + " is not supported; it only changes appearance, so the file loads without it");
        else
            L.warn("extension " + ext + " is not supported; what it adds is ignored");
    }
    return {};
}

Result<GltfScene> convert(const std::string& name, const tg::Model& model, const std::string& warnings,
                          const GltfLimits& limits, const GltfLoadOptions& options) {
    Loader L{.name = name, .model = model, .limits = limits, .options = options};
    L.out.scene.name = name;
    if (!warnings.empty()) L.warn(warnings);
    if (auto r = checkExtensions(L); !r) return penumbra::Unexpected(r.error());
    if (auto r = loadMaterials(L); !r) return penumbra::Unexpected(r.error());
    if (auto r = poseNodes(L); !r) return penumbra::Unexpected(r.error());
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

// The file parsed by tinygltf behind the guard, with tinygltf's warnings on one line.
struct Parsed {
    tg::Model model;
    std::string warnings;
};

Result<Parsed> parse(std::span<const uint8_t> bytes, const std::string& name, const std::string& baseDir, const GltfLimits& limits) {
    auto guarded = gltf_detail::guardGltf(bytes, name, baseDir, limits);
    if (!guarded) return penumbra::Unexpected(guarded.error());
    tg::TinyGLTF loader;
    GuardedFiles files{&guarded->files};
    loader.SetFsCallbacks({&guardedExists, &guardedExpand, &guardedRead, &refuseWrite, &files});
    ImageLimits imageLimits{limits.maxImagePixels};
    loader.SetImageLoader(&loadImage, &imageLimits);
    Parsed parsed;
    tg::Model& model = parsed.model;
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
    parsed.warnings = std::move(warn);
    return parsed;
}

Result<GltfScene> load(std::span<const uint8_t> bytes, const std::string& name, const std::string& baseDir,
                       const GltfLimits& limits, const GltfLoadOptions& options) {
    auto parsed = parse(bytes, name, baseDir, limits);
    if (!parsed) return penumbra::Unexpected(parsed.error());
    return convert(name, parsed->model, parsed->warnings, limits, options);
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
                                     const GltfLimits& limits, const GltfLoadOptions& options) {
    return guarded(name, [&] { return load(bytes, name, baseDir, limits, options); });
}

Result<GltfScene> loadGltf(const std::string& path, const GltfLimits& limits, const GltfLoadOptions& options) {
    return guarded(path, [&]() -> Result<GltfScene> {
        auto bytes = gltf_detail::readRegularFile(path, limits.maxFileBytes, path);
        if (!bytes) return penumbra::Unexpected(bytes.error());
        std::string dir = std::filesystem::path(path).parent_path().string();
        if (dir.empty()) dir = ".";
        return load(*bytes, path, dir, limits, options);
    });
}

struct GltfPlayer::Impl {
    std::string name;
    GltfLimits limits;
    tg::Model model;
    std::string warnings;
    std::vector<GltfAnimation> animations;
};

GltfPlayer::GltfPlayer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GltfPlayer::~GltfPlayer() = default;

Result<std::unique_ptr<GltfPlayer>> GltfPlayer::open(const std::string& path, const GltfLimits& limits) {
    auto impl = std::make_unique<Impl>();
    impl->name = path;
    impl->limits = limits;
    // The static pose once: every check of the file, and its animations' names and ranges.
    auto first = guarded(path, [&]() -> Result<GltfScene> {
        auto bytes = gltf_detail::readRegularFile(path, limits.maxFileBytes, path);
        if (!bytes) return penumbra::Unexpected(bytes.error());
        std::string dir = std::filesystem::path(path).parent_path().string();
        if (dir.empty()) dir = ".";
        auto parsed = parse(*bytes, path, dir, limits);
        if (!parsed) return penumbra::Unexpected(parsed.error());
        impl->model = std::move(parsed->model);
        impl->warnings = std::move(parsed->warnings);
        return convert(path, impl->model, impl->warnings, limits, {});
    });
    if (!first) return penumbra::Unexpected(first.error());
    impl->animations = first->animations;
    return std::unique_ptr<GltfPlayer>(new GltfPlayer(std::move(impl)));
}

const std::vector<GltfAnimation>& GltfPlayer::animations() const { return impl_->animations; }

Result<GltfScene> GltfPlayer::at(double time, int32_t animation) const {
    GltfLoadOptions options;
    options.time = time;
    options.animation = animation;
    return guarded(impl_->name, [&] { return convert(impl_->name, impl_->model, impl_->warnings, impl_->limits, options); });
}

}  // namespace penumbra
