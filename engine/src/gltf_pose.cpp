// Posing glTF content on the CPU at load time (gltf_pose.h): node poses sampled from one animation
// (glTF 2.0 section 3.11, Appendix C "Interpolation"), morph targets (3.7.2.2), skins (3.7.3),
// EXT_mesh_gpu_instancing transforms and KHR_texture_transform, all in double precision. The
// guard has checked every index, accessor type and count; what only the data shows (strictly
// increasing keyframe times, unit quaternions, joint indices, values within a float's range) is
// checked here, named by JSON path.
#include "gltf_pose.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

namespace penumbra::gltf_detail {

namespace {

std::string at(const std::string& path, size_t index) { return path + "[" + std::to_string(index) + "]"; }

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

bool inFloatRange(double v) { return std::isfinite(v) && std::abs(v) <= double(FLT_MAX); }
bool inFloatRange(const glm::dvec3& v) { return inFloatRange(v.x) && inFloatRange(v.y) && inFloatRange(v.z); }
bool inFloatRange(const glm::dmat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!inFloatRange(m[c][r])) return false;
    return true;
}

// How far a stored unit quaternion may be from length 1: the node check's 1e-3 for floats, and
// one step of an 8-bit normalized integer (1/127) for the integer encodings the spec allows.
double quaternionTolerance(const Loader& L, int accessor) {
    return L.model.accessors[size_t(accessor)].componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ? 1e-3 : 1.0 / 127.0;
}

// Element `e` of a VEC4 array as a quaternion (glTF stores x, y, z, w), normalized, or an error
// naming `path` when it is not of unit length.
Result<glm::dquat> unitQuaternion(const Loader& L, const double* v, double tolerance, const std::string& path, size_t e) {
    const glm::dquat q(v[3], v[0], v[1], v[2]);
    const double len = glm::length(q);
    if (!(std::abs(len - 1.0) <= tolerance))
        return L.fail(path + ": element " + std::to_string(e) + " is not a unit quaternion (length " + num(len) + ")");
    return q / len;
}

// ---- animation sampling -------------------------------------------------------------------------

enum class Interpolation { Linear, Step, CubicSpline };

struct Sampler {
    std::vector<double> times;   // strictly increasing
    std::vector<double> values;  // per keyframe: n values, or in-tangent, value, out-tangent for cubic
    size_t n = 1;
    Interpolation interpolation = Interpolation::Linear;
};

// Shortest-path spherical interpolation of unit quaternions (glTF 2.0 Appendix C).
glm::dquat slerpShortest(const glm::dquat& a, glm::dquat b, double u) {
    double d = glm::dot(a, b);
    if (d < 0) {
        b = -b;
        d = -d;
    }
    if (d > 1.0 - 1e-12) return glm::normalize(a * (1.0 - u) + b * u);  // nearly equal: sin(theta) ~ 0
    const double theta = std::acos(d), s = std::sin(theta);
    return a * (std::sin((1.0 - u) * theta) / s) + b * (std::sin(u * theta) / s);
}

// The sampler's value at time t, clamped to its first and last keyframe; quaternions come back unit.
std::vector<double> sampleAt(const Sampler& s, double t, bool quaternion) {
    const size_t n = s.n, keys = s.times.size();
    const bool cubic = s.interpolation == Interpolation::CubicSpline;
    const size_t stride = cubic ? 3 * n : n, valueAt = cubic ? n : 0;
    auto key = [&](size_t k, size_t part) { return &s.values[k * stride + part]; };
    auto copy = [&](const double* p) { return std::vector<double>(p, p + n); };
    if (t <= s.times.front()) return copy(key(0, valueAt));
    if (t >= s.times.back()) return copy(key(keys - 1, valueAt));
    const size_t k = size_t(std::upper_bound(s.times.begin(), s.times.end(), t) - s.times.begin()) - 1;
    const double td = s.times[k + 1] - s.times[k], u = (t - s.times[k]) / td;
    if (s.interpolation == Interpolation::Step) return copy(key(k, valueAt));
    std::vector<double> out(n);
    if (s.interpolation == Interpolation::Linear) {
        const double *a = key(k, 0), *b = key(k + 1, 0);
        if (quaternion) {
            const glm::dquat q = slerpShortest({a[3], a[0], a[1], a[2]}, {b[3], b[0], b[1], b[2]}, u);
            return {q.x, q.y, q.z, q.w};
        }
        for (size_t c = 0; c < n; ++c) out[c] = a[c] + (b[c] - a[c]) * u;
        return out;
    }
    // Cubic Hermite: value v, out-tangent b of keyframe k; in-tangent a, value v of k + 1.
    const double u2 = u * u, u3 = u2 * u;
    const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
    const double *v0 = key(k, n), *b0 = key(k, 2 * n), *a1 = key(k + 1, 0), *v1 = key(k + 1, n);
    for (size_t c = 0; c < n; ++c) out[c] = h00 * v0[c] + td * h10 * b0[c] + h01 * v1[c] + td * h11 * a1[c];
    if (quaternion) {
        const glm::dquat q(out[3], out[0], out[1], out[2]);
        const double len = glm::length(q);
        if (!(len > 0)) return {0.0, 0.0, 0.0, 1.0};
        for (double& v : out) v /= len;
    }
    return out;
}

// A sampler's keyframe times: strictly increasing, as glTF requires (interpolation divides by
// their differences).
Result<std::vector<double>> readTimes(const Loader& L, int accessor, const std::string& path) {
    auto times = readAccessor(L, accessor, 1, path);
    if (!times) return times;
    for (size_t k = 1; k < times->size(); ++k)
        if (!((*times)[k] > (*times)[k - 1]))
            return L.fail(path + ": keyframe times are not strictly increasing (time " + std::to_string(k) + " is " +
                          num((*times)[k]) + ", after " + num((*times)[k - 1]) + ")");
    return times;
}

// The number of morph targets of the mesh of node `node` (equal in every primitive: the guard).
size_t targetCount(const tg::Model& m, int node) {
    const int mesh = m.nodes[size_t(node)].mesh;
    if (mesh < 0 || m.meshes[size_t(mesh)].primitives.empty()) return 0;
    return m.meshes[size_t(mesh)].primitives[0].targets.size();
}

// One channel's sampler, read and checked: its output holds times x n (x 3 for cubic) values, in
// accessor elements of `vectorSize` (1 for weights, else n).
Result<Sampler> readSampler(const Loader& L, const tg::Animation& anim, const std::string& path, int index, size_t n,
                            size_t vectorSize, bool quaternion) {
    const tg::AnimationSampler& as = anim.samplers[size_t(index)];
    const std::string ps = at(path + ".samplers", size_t(index));
    Sampler s;
    s.n = n;
    if (as.interpolation == "STEP") s.interpolation = Interpolation::Step;
    else if (as.interpolation == "CUBICSPLINE") s.interpolation = Interpolation::CubicSpline;
    auto times = readTimes(L, as.input, ps + ".input");
    if (!times) return penumbra::Unexpected(times.error());
    if (times->empty()) return L.fail(ps + ".input: has no keyframes");
    auto values = readAccessor(L, as.output, vectorSize, ps + ".output");
    if (!values) return penumbra::Unexpected(values.error());
    const size_t per = s.interpolation == Interpolation::CubicSpline ? 3 * n : n;
    if (values->size() != times->size() * per)
        return L.fail(ps + ".output: holds " + std::to_string(values->size()) + " values; " +
                      std::to_string(times->size()) + " keyframes need " + std::to_string(times->size() * per));
    if (quaternion)
        for (size_t k = 0; k < times->size(); ++k) {
            const size_t e = s.interpolation == Interpolation::CubicSpline ? 3 * k + 1 : k;
            if (auto q = unitQuaternion(L, &(*values)[4 * e], quaternionTolerance(L, as.output), ps + ".output", e); !q)
                return penumbra::Unexpected(q.error());
        }
    s.times = std::move(*times);
    s.values = std::move(*values);
    return s;
}

// Applies every channel of animation `a` at time t to L.pose.
Result<void> applyAnimation(Loader& L, int a, double t) {
    const tg::Animation& anim = L.model.animations[size_t(a)];
    const std::string path = at("animations", size_t(a));
    for (size_t k = 0; k < anim.channels.size(); ++k) {
        const tg::AnimationChannel& c = anim.channels[k];
        const std::string pc = at(path + ".channels", k);
        if (c.target_node < 0) continue;  // no node: a channel for an extension (glTF: ignore it)
        if (size_t(c.target_node) >= L.model.nodes.size() || c.sampler < 0 || size_t(c.sampler) >= anim.samplers.size())
            return L.fail(pc + ": refers to a node or sampler out of range");
        const std::string& what = c.target_path;
        if (what != "translation" && what != "rotation" && what != "scale" && what != "weights") {
            L.warn(pc + ".target.path '" + what + "' is not supported; the channel is ignored");
            continue;
        }
        const bool rotation = what == "rotation";
        const size_t n = rotation ? 4 : what == "weights" ? targetCount(L.model, c.target_node) : 3;
        if (n == 0) return L.fail(pc + ": animates the weights of a node without morph targets");
        auto s = readSampler(L, anim, path, c.sampler, n, what == "weights" ? 1 : n, rotation);
        if (!s) return penumbra::Unexpected(s.error());
        const std::vector<double> v = sampleAt(*s, t, rotation);
        NodePose& p = L.pose[size_t(c.target_node)];
        if (what != "weights") L.animated[size_t(c.target_node)] = true;
        if (what == "translation") p.translation = {v[0], v[1], v[2]};
        else if (what == "scale") p.scale = {v[0], v[1], v[2]};
        else if (rotation) p.rotation = glm::dquat(v[3], v[0], v[1], v[2]);
        else p.weights = v;
    }
    return {};
}

// GltfScene::animations: names and keyframe ranges, every sampler's times checked on the way.
Result<void> describeAnimations(Loader& L) {
    for (size_t a = 0; a < L.model.animations.size(); ++a) {
        const tg::Animation& anim = L.model.animations[a];
        GltfAnimation info;
        info.name = anim.name;
        double start = HUGE_VAL, end = -HUGE_VAL;
        for (size_t s = 0; s < anim.samplers.size(); ++s) {
            auto times = readTimes(L, anim.samplers[s].input, at(at("animations", a) + ".samplers", s) + ".input");
            if (!times) return penumbra::Unexpected(times.error());
            if (times->empty()) continue;
            start = std::min(start, times->front());
            end = std::max(end, times->back());
        }
        if (start <= end) {
            info.start = start;
            info.end = end;
        }
        L.out.animations.push_back(info);
    }
    return {};
}

NodePose staticPose(const tg::Model& m, const tg::Node& n) {
    NodePose p;
    if (n.matrix.size() == 16) {
        p.hasMatrix = true;
        p.matrix = glm::make_mat4(n.matrix.data());
    }
    if (n.translation.size() == 3) p.translation = {n.translation[0], n.translation[1], n.translation[2]};
    if (n.rotation.size() == 4) p.rotation = glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    if (n.scale.size() == 3) p.scale = {n.scale[0], n.scale[1], n.scale[2]};
    if (!n.weights.empty()) p.weights = n.weights;
    else if (n.mesh >= 0 && size_t(n.mesh) < m.meshes.size()) p.weights = m.meshes[size_t(n.mesh)].weights;
    return p;
}

// Every node's world matrix along its first parent (the node that lists it first), made once for
// the skins' joints: a joint's world does not depend on which path the walk placed its mesh by.
void computeJointWorlds(Loader& L) {
    const size_t n = L.model.nodes.size();
    std::vector<int> parent(n, -1);
    for (size_t i = 0; i < n; ++i)
        for (int c : L.model.nodes[i].children)
            if (c >= 0 && size_t(c) < n && parent[size_t(c)] < 0 && size_t(c) != i) parent[size_t(c)] = int(i);
    L.jointWorld.assign(n, glm::dmat4(1.0));
    std::vector<bool> done(n, false);
    std::vector<size_t> chain;
    for (size_t i = 0; i < n; ++i) {
        chain.clear();
        for (int at = int(i); at >= 0 && !done[size_t(at)] && chain.size() <= n; at = parent[size_t(at)]) chain.push_back(size_t(at));
        for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
            const int p = parent[*it];
            L.jointWorld[*it] = (p >= 0 ? L.jointWorld[size_t(p)] : glm::dmat4(1.0)) * localMatrix(L.pose[*it]);
            done[*it] = true;
        }
    }
}

// ---- vertices -----------------------------------------------------------------------------------

// The cofactor matrix of m's upper 3x3, signed by its determinant: proportional to the inverse
// transpose (what normals transform by), and still defined where m is singular.
glm::dmat3 normalMatrix(const glm::dmat4& m) {
    const glm::dvec3 a(m[0]), b(m[1]), c(m[2]);
    const glm::dmat3 cof(glm::cross(b, c), glm::cross(c, a), glm::cross(a, b));
    return glm::dot(a, glm::cross(b, c)) < 0 ? -cof : cof;
}

Result<void> morph(Loader& L, const PrimitiveData& d, const std::vector<double>& w, std::vector<glm::dvec3>& p,
                   std::vector<glm::dvec3>& n) {
    for (size_t k = 0; k < d.targetPositions.size() && k < w.size(); ++k) {
        if (w[k] == 0) continue;
        L.posedVertices += p.size();
        if (L.posedVertices > L.limits.maxPosedVertices) break;
        for (size_t v = 0; v < p.size() && !d.targetPositions[k].empty(); ++v) p[v] += w[k] * d.targetPositions[k][v];
        for (size_t v = 0; v < n.size() && !d.targetNormals[k].empty(); ++v) n[v] += w[k] * d.targetNormals[k][v];
    }
    if (L.posedVertices > L.limits.maxPosedVertices)
        return L.fail(d.path + ": posing makes more than " + std::to_string(L.limits.maxPosedVertices) +
                      " vertices in all (GltfLimits::maxPosedVertices)");
    return {};
}

// Linear blend skinning: v' = sum_i w_i * (objectFromBind of joint_i) * v; normals by the blended
// matrix's inverse transpose. `flip` marks vertices whose blended matrix mirrors.
Result<void> skin(const Loader& L, const PrimitiveData& d, const MeshPose& pose, std::vector<glm::dvec3>& p,
                  std::vector<glm::dvec3>& n, std::vector<bool>& flip) {
    const std::vector<glm::dmat4>& joints = pose.skin->objectFromBind;
    flip.assign(p.size(), false);
    for (size_t v = 0; v < p.size(); ++v) {
        glm::dmat4 m(0.0);
        for (size_t set = 0; set < d.joints.size(); ++set)
            for (int c = 0; c < 4; ++c) {
                const double j = d.joints[set][v][c];
                if (j >= double(joints.size()))
                    return L.fail(d.path + ".attributes.JOINTS_" + std::to_string(set) + ": vertex " + std::to_string(v) +
                                  " names joint " + num(j) + ", but skins[" + std::to_string(pose.skinIndex) + "] has " +
                                  std::to_string(joints.size()) + " joints");
                m += d.weights[set][v][c] * joints[size_t(j)];
            }
        p[v] = glm::dvec3(m * glm::dvec4(p[v], 1.0));
        if (!n.empty()) n[v] = normalMatrix(m) * n[v];
        flip[v] = glm::determinant(glm::dmat3(m)) < 0;
    }
    return {};
}

// Accessor `accessor` as N-vectors; `count` (unless SIZE_MAX) is the element count it must have.
template <int N>
Result<std::vector<glm::vec<N, double>>> readVectors(const Loader& L, int accessor, const std::string& path, size_t count) {
    auto r = readAccessor(L, accessor, size_t(N), path);
    if (!r) return penumbra::Unexpected(r.error());
    const size_t elements = r->size() / size_t(N);
    if (count != SIZE_MAX && elements != count)
        return L.fail(path + ": has " + std::to_string(elements) + " elements for the primitive's " + std::to_string(count) +
                      " vertices (attributes of unequal counts)");
    std::vector<glm::vec<N, double>> out(elements);
    for (size_t e = 0; e < elements; ++e)
        for (int c = 0; c < N; ++c) out[e][c] = (*r)[e * size_t(N) + size_t(c)];
    return out;
}

// The primitive's triangles as a counter-clockwise list: strips and fans become lists, the winding
// of every other strip triangle turned back.
Result<std::vector<uint32_t>> triangleList(const Loader& L, const tg::Primitive& p, size_t vertexCount, const std::string& path) {
    std::vector<uint32_t> indices;
    if (p.indices >= 0) {
        auto r = readAccessor(L, p.indices, 1, path + ".indices");
        if (!r) return penumbra::Unexpected(r.error());
        const int ct = L.model.accessors[size_t(p.indices)].componentType;
        if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            return L.fail(path + " has indices of a non-unsigned-integer type");
        indices.reserve(r->size());
        for (size_t k = 0; k < r->size(); ++k) {
            if ((*r)[k] >= double(vertexCount))
                return L.fail(path + " index " + std::to_string(k) + " = " + std::to_string(uint64_t((*r)[k])) +
                              " is out of range (" + std::to_string(vertexCount) + " vertices)");
            indices.push_back(uint32_t((*r)[k]));
        }
    } else {
        for (size_t v = 0; v < vertexCount; ++v) indices.push_back(uint32_t(v));
    }
    std::vector<uint32_t> list;
    const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        list = std::move(indices);
        list.resize(list.size() / 3 * 3);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (size_t i = 2; i < indices.size(); ++i) {
            if (i % 2 == 0) list.insert(list.end(), {indices[i - 2], indices[i - 1], indices[i]});
            else list.insert(list.end(), {indices[i - 1], indices[i - 2], indices[i]});
        }
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        for (size_t i = 2; i < indices.size(); ++i) list.insert(list.end(), {indices[0], indices[i - 1], indices[i]});
    } else {
        return L.fail(path + " has unsupported primitive mode " + std::to_string(mode));
    }
    return list;
}

// Morph target `t`'s POSITION and NORMAL deltas (each empty when the target has none).
Result<void> readTarget(const Loader& L, const std::map<std::string, int>& target, const std::string& path,
                        PrimitiveData& d) {
    for (const char* name : {"POSITION", "NORMAL"}) {
        std::vector<glm::dvec3> deltas;
        if (const auto it = target.find(name); it != target.end()) {
            auto r = readVectors<3>(L, it->second, path + "." + name, d.positions.size());
            if (!r) return penumbra::Unexpected(r.error());
            deltas = std::move(*r);
        }
        (name[0] == 'P' ? d.targetPositions : d.targetNormals).push_back(std::move(deltas));
    }
    return {};
}

glm::vec3 unitOr(const glm::dvec3& n, const glm::vec3& fallback) {
    const double len = glm::length(n);
    return len > 0 && std::isfinite(len) ? glm::vec3(n / len) : fallback;
}

// The Mesh: welded with the file's (posed) normals, or one vertex per triangle corner with the
// triangle's own normal where the file has none (the spec's flat shading).
Mesh assemble(const PrimitiveData& d, const std::vector<glm::dvec3>& p, const std::vector<glm::dvec3>& n,
              const std::vector<glm::dvec2> (&uv)[2], const std::vector<uint32_t>& triangles) {
    Mesh mesh;
    auto addUvs = [&](uint32_t src) {
        if (!uv[0].empty()) mesh.uv0.push_back(glm::vec2(uv[0][src]));
        if (!uv[1].empty()) mesh.uv1.push_back(glm::vec2(uv[1][src]));
    };
    if (d.normals.empty()) {
        for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
            auto corner = [&](size_t k) { return glm::dvec3(glm::vec3(p[triangles[t + k]])); };  // as stored, in float
            const glm::dvec3 a = corner(0), b = corner(1), c = corner(2);
            const glm::vec3 normal = unitOr(glm::cross(b - a, c - a), glm::vec3(0, 1, 0));
            for (int k = 0; k < 3; ++k) {
                const uint32_t src = triangles[t + size_t(k)];
                mesh.indices.push_back(uint32_t(mesh.positions.size()));
                mesh.positions.push_back(glm::vec3(p[src]));
                mesh.normals.push_back(normal);
                addUvs(src);
            }
        }
        return mesh;
    }
    for (size_t v = 0; v < p.size(); ++v) {
        mesh.positions.push_back(glm::vec3(p[v]));
        mesh.normals.push_back(unitOr(n[v], glm::vec3(0, 1, 0)));
        addUvs(uint32_t(v));
    }
    mesh.indices = triangles;
    return mesh;
}

}  // namespace

glm::dmat4 localMatrix(const NodePose& pose) {
    if (pose.hasMatrix) return pose.matrix;
    glm::dmat4 m = glm::translate(glm::dmat4(1.0), pose.translation);
    m = m * glm::mat4_cast(glm::normalize(pose.rotation));
    return glm::scale(m, pose.scale);
}

Result<void> poseNodes(Loader& L) {
    const tg::Model& m = L.model;
    L.pose.clear();
    for (const tg::Node& n : m.nodes) L.pose.push_back(staticPose(m, n));
    L.animated.assign(m.nodes.size(), false);
    if (auto r = describeAnimations(L); !r) return r;
    const GltfLoadOptions& o = L.options;
    if (!o.time) return {};
    if (!std::isfinite(*o.time) || *o.time < 0)
        return makeError(Errc::InvalidArgument, L.name + ": GltfLoadOptions::time " + num(*o.time) +
                                                    " is not a finite number of seconds >= 0");
    if (m.animations.empty() && o.animation == 0) return {};  // nothing moves
    if (o.animation < 0 || size_t(o.animation) >= m.animations.size())
        return makeError(Errc::InvalidArgument, L.name + ": animation " + std::to_string(o.animation) +
                                                    " is out of range: the file has " + std::to_string(m.animations.size()) +
                                                    " animation(s) (GltfLoadOptions::animation)");
    return applyAnimation(L, o.animation, *o.time);
}

Result<const SkinPose*> skinPose(Loader& L, int skinIndex) {
    if (auto it = L.skins.find(skinIndex); it != L.skins.end()) return &it->second;
    if (skinIndex < 0 || size_t(skinIndex) >= L.model.skins.size())
        return L.fail("skin " + std::to_string(skinIndex) + " is out of range");
    if (L.jointWorld.empty()) computeJointWorlds(L);
    const tg::Skin& s = L.model.skins[size_t(skinIndex)];
    const std::string path = at("skins", size_t(skinIndex));
    if (s.joints.empty()) return L.fail(path + ": has no joints");
    std::vector<double> bind;
    if (s.inverseBindMatrices >= 0) {
        auto r = readAccessor(L, s.inverseBindMatrices, 16, path + ".inverseBindMatrices");
        if (!r) return penumbra::Unexpected(r.error());
        if (r->size() < 16 * s.joints.size())
            return L.fail(path + ".inverseBindMatrices: holds fewer matrices than the skin has joints");
        bind = std::move(*r);
    }
    SkinPose pose;
    for (size_t j = 0; j < s.joints.size(); ++j) {
        const int joint = s.joints[j];
        if (joint < 0 || size_t(joint) >= L.jointWorld.size()) return L.fail(at(path + ".joints", j) + ": out of range");
        if (j == 0) pose.origin = glm::dvec3(L.jointWorld[size_t(joint)][3]);
        const glm::dmat4 jointFromBind = bind.empty() ? glm::dmat4(1.0) : glm::make_mat4(&bind[16 * j]);
        const glm::dmat4 m = glm::translate(glm::dmat4(1.0), -pose.origin) * L.jointWorld[size_t(joint)] * jointFromBind;
        if (!inFloatRange(m) || !inFloatRange(pose.origin))
            return L.fail(at(path + ".joints", j) + ": the joint's matrix is out of range once composed with its parents");
        pose.objectFromBind.push_back(m);
    }
    return &L.skins.emplace(skinIndex, std::move(pose)).first->second;
}

Result<const std::vector<glm::dmat4>*> instanceTransforms(Loader& L, int nodeIndex) {
    if (auto it = L.instancesOf.find(nodeIndex); it != L.instancesOf.end()) return &it->second;
    std::vector<glm::dmat4>& out = L.instancesOf[nodeIndex];
    const tg::Node& node = L.model.nodes[size_t(nodeIndex)];
    const auto ext = node.extensions.find("EXT_mesh_gpu_instancing");
    if (ext == node.extensions.end() || !ext->second.Has("attributes") || !ext->second.Get("attributes").IsObject()) return &out;
    const tg::Value& attrs = ext->second.Get("attributes");
    const std::string path = "nodes[" + std::to_string(nodeIndex) + "].extensions.EXT_mesh_gpu_instancing.attributes";
    std::vector<double> v[3];
    int accessor[3] = {-1, -1, -1};
    size_t count = SIZE_MAX;
    const char* const names[3] = {"TRANSLATION", "ROTATION", "SCALE"};
    for (int k = 0; k < 3; ++k) {
        if (!attrs.Has(names[k]) || !attrs.Get(names[k]).IsNumber()) continue;
        accessor[k] = attrs.Get(names[k]).GetNumberAsInt();
        auto r = readAccessor(L, accessor[k], k == 1 ? 4 : 3, path + "." + names[k]);
        if (!r) return penumbra::Unexpected(r.error());
        v[k] = std::move(*r);
        const size_t n = v[k].size() / (k == 1 ? 4 : 3);
        if (count != SIZE_MAX && n != count) return L.fail(path + ": the attributes have unequal counts");
        count = n;
    }
    for (size_t i = 0; i < count && count != SIZE_MAX; ++i) {
        glm::dmat4 m(1.0);
        if (!v[0].empty()) m = glm::translate(m, glm::dvec3(v[0][3 * i], v[0][3 * i + 1], v[0][3 * i + 2]));
        if (!v[1].empty()) {
            auto q = unitQuaternion(L, &v[1][4 * i], quaternionTolerance(L, accessor[1]), path + ".ROTATION", i);
            if (!q) return penumbra::Unexpected(q.error());
            m = m * glm::mat4_cast(*q);
        }
        if (!v[2].empty()) m = glm::scale(m, glm::dvec3(v[2][3 * i], v[2][3 * i + 1], v[2][3 * i + 2]));
        out.push_back(m);
    }
    return &out;
}

Result<PrimitiveData> decodePrimitive(const Loader& L, int meshIndex, int primIndex) {
    const tg::Primitive& p = L.model.meshes[size_t(meshIndex)].primitives[size_t(primIndex)];
    PrimitiveData d;
    d.path = "meshes[" + std::to_string(meshIndex) + "].primitives[" + std::to_string(primIndex) + "]";
    auto attribute = [&](const std::string& name) {
        const auto it = p.attributes.find(name);
        return it == p.attributes.end() ? -1 : it->second;
    };
    const std::string pa = d.path + ".attributes.";
    if (attribute("POSITION") < 0) return L.fail(d.path + " has no POSITION");
    auto positions = readVectors<3>(L, attribute("POSITION"), pa + "POSITION", SIZE_MAX);
    if (!positions) return penumbra::Unexpected(positions.error());
    d.positions = std::move(*positions);
    const size_t count = d.positions.size();
    if (const int a = attribute("NORMAL"); a >= 0) {
        auto r = readVectors<3>(L, a, pa + "NORMAL", count);
        if (!r) return penumbra::Unexpected(r.error());
        d.normals = std::move(*r);
    }
    for (int set = 0; set < 2; ++set) {
        const std::string name = "TEXCOORD_" + std::to_string(set);
        if (attribute(name) < 0) continue;
        auto r = readVectors<2>(L, attribute(name), pa + name, count);
        if (!r) return penumbra::Unexpected(r.error());
        d.uv[set] = std::move(*r);
    }
    for (int set = 0; attribute("JOINTS_" + std::to_string(set)) >= 0; ++set) {
        const std::string j = "JOINTS_" + std::to_string(set), w = "WEIGHTS_" + std::to_string(set);
        if (attribute(w) < 0) return L.fail(pa + j + ": has no " + w + " beside it");
        auto joints = readVectors<4>(L, attribute(j), pa + j, count);
        if (!joints) return penumbra::Unexpected(joints.error());
        auto weights = readVectors<4>(L, attribute(w), pa + w, count);
        if (!weights) return penumbra::Unexpected(weights.error());
        d.joints.push_back(std::move(*joints));
        d.weights.push_back(std::move(*weights));
    }
    for (size_t t = 0; t < p.targets.size(); ++t)
        if (auto r = readTarget(L, p.targets[t], d.path + ".targets[" + std::to_string(t) + "]", d); !r)
            return penumbra::Unexpected(r.error());
    auto triangles = triangleList(L, p, count, d.path);
    if (!triangles) return penumbra::Unexpected(triangles.error());
    d.triangles = std::move(*triangles);
    return d;
}

Result<Mesh> poseMesh(Loader& L, const PrimitiveData& d, const MeshPose& pose) {
    std::vector<glm::dvec3> p = d.positions, n = d.normals;
    std::vector<glm::dvec2> uv[2] = {d.uv[0], d.uv[1]};
    std::vector<uint32_t> triangles = d.triangles;
    if (pose.weights || pose.skin) {
        L.posedVertices += p.size();
        if (pose.weights)
            if (auto r = morph(L, d, *pose.weights, p, n); !r) return penumbra::Unexpected(r.error());
        if (L.posedVertices > L.limits.maxPosedVertices)
            return L.fail(d.path + ": posing makes more than " + std::to_string(L.limits.maxPosedVertices) +
                          " vertices in all (GltfLimits::maxPosedVertices)");
        std::vector<bool> flip;
        if (pose.skin)
            if (auto r = skin(L, d, pose, p, n, flip); !r) return penumbra::Unexpected(r.error());
        for (size_t v = 0; v < p.size(); ++v)
            if (!inFloatRange(p[v]))
                return L.fail(d.path + ": posed vertex " + std::to_string(v) +
                              " leaves a float's range (its morph weights or joint matrices are too large)");
        // A mirroring joint matrix turns its triangles inside out: wind them back.
        for (size_t t = 0; t + 2 < triangles.size() && !flip.empty(); t += 3)
            if (int(flip[triangles[t]]) + int(flip[triangles[t + 1]]) + int(flip[triangles[t + 2]]) >= 2)
                std::swap(triangles[t + 1], triangles[t + 2]);
    }
    for (int set = 0; set < 2; ++set) {
        if (!pose.uvTransform[size_t(set)]) continue;
        for (glm::dvec2& t : uv[set]) {
            t = glm::dvec2(*pose.uvTransform[size_t(set)] * glm::dvec3(t, 1.0));
            if (!inFloatRange(t.x) || !inFloatRange(t.y))
                return L.fail(d.path + ": KHR_texture_transform maps TEXCOORD_" + std::to_string(set) + " outside a float's range");
        }
    }
    return assemble(d, p, n, uv, triangles);
}

glm::dmat3 textureTransform(const glm::dvec2& offset, double rotation, const glm::dvec2& scale) {
    const double c = std::cos(rotation), s = std::sin(rotation);
    glm::dmat3 translation(1.0), rotate(1.0), scaling(1.0);  // column-major: m[column][row]
    translation[2] = glm::dvec3(offset, 1.0);
    rotate[0] = glm::dvec3(c, -s, 0.0);  // u' = c u + s v, v' = -s u + c v: counter-clockwise with v down
    rotate[1] = glm::dvec3(s, c, 0.0);
    scaling[0][0] = scale.x;
    scaling[1][1] = scale.y;
    return translation * rotate * scaling;
}

}  // namespace penumbra::gltf_detail
