#include <penumbra/planar_receivers.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace penumbra {

namespace {

std::vector<glm::dvec3> worldVertices(const Scene& scene, const MeshInstance& inst) {
    const Mesh& m = scene.meshes[inst.mesh];
    std::vector<glm::dvec3> out;
    out.reserve(m.indices.size());
    for (uint32_t i : m.indices) out.push_back(glm::dvec3(inst.worldFromObject * glm::dvec4(glm::dvec3(m.positions[i]), 1.0)));
    return out;
}

Bounds boundsOf(const std::vector<glm::dvec3>& points) {
    Bounds b;
    for (const glm::dvec3& p : points) b.add(p);
    return b;
}

struct Flat {
    glm::dvec3 normal{0.0}, point{0.0};
};

// The plane of the largest triangle, if every vertex lies within `tolerance` of it.
std::optional<Flat> planeOf(const std::vector<glm::dvec3>& tri, double tolerance) {
    double best = 0;
    Flat f;
    for (size_t t = 0; t + 2 < tri.size(); t += 3) {
        const glm::dvec3 n = glm::cross(tri[t + 1] - tri[t], tri[t + 2] - tri[t]);
        const double area = glm::length(n);
        if (area > best) {
            best = area;
            f.normal = n / area;
            f.point = tri[t];
        }
    }
    if (best == 0) return std::nullopt;
    for (const glm::dvec3& p : tri)
        if (std::abs(glm::dot(f.normal, p - f.point)) > tolerance) return std::nullopt;
    return f;
}

struct Rect {
    glm::dvec2 min{1e300}, max{-1e300};
    void add(const glm::dvec2& p) { min = glm::min(min, p); max = glm::max(max, p); }
    double area() const { return max.x > min.x && max.y > min.y ? (max.x - min.x) * (max.y - min.y) : 0.0; }
};

double overlapArea(const Rect& a, const Rect& b) {
    Rect r;
    r.min = glm::max(a.min, b.min);
    r.max = glm::min(a.max, b.max);
    return r.area();
}

}  // namespace

PlanarReceiverSearch findPlanarReceivers(const Scene& scene, const PlanarReceiverOptions& o) {
    PlanarReceiverSearch out;
    const size_t n = scene.instances.size();
    std::vector<std::vector<glm::dvec3>> verts(n);
    std::vector<std::optional<Flat>> flat(n);
    for (size_t i = 0; i < n; ++i) {
        const MeshInstance& inst = scene.instances[i];
        if (inst.mesh >= scene.meshes.size()) continue;
        verts[i] = worldVertices(scene, inst);
        const Bounds b = boundsOf(verts[i]);
        if (b.empty()) continue;
        flat[i] = planeOf(verts[i], o.flatness * glm::length(b.extent()));
    }
    // The casters the receivers must take: solid (non-planar) casting geometry.
    Bounds solid;
    for (size_t i = 0; i < n; ++i)
        if (scene.instances[i].castsShadow && !flat[i] && !verts[i].empty()) {
            solid.add(boundsOf(verts[i]));
            ++out.casters;
        }
    for (size_t i = 0; i < n; ++i) {
        if (!flat[i]) continue;
        PlanarReceiverCandidate c;
        c.instance = uint32_t(i);
        Bounds casters = solid;
        if (out.casters == 0)  // every mesh is planar: stand it against the other casting ones
            for (size_t k = 0; k < n; ++k)
                if (k != i && scene.instances[k].castsShadow && !verts[k].empty()) casters.add(boundsOf(verts[k]));
        if (casters.empty()) {
            c.reason = "planar, but no caster to take shadows from";
            out.planar.push_back(c);
            continue;
        }
        glm::dvec3 normal = flat[i]->normal;
        const glm::dvec3 p0 = flat[i]->point;
        if (glm::dot(normal, casters.center() - p0) < 0) normal = -normal;
        c.normal = normal;
        c.offset = -glm::dot(normal, p0);
        // The casters' bounds: every corner on the plane's front side (or touching it).
        const double diag = glm::length(casters.extent());
        const glm::dvec3 helper = std::abs(normal.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
        const glm::dvec3 u = glm::normalize(glm::cross(helper, normal)), v = glm::cross(normal, u);
        double deepest = 0;
        Rect footprint, own;
        for (int k = 0; k < 8; ++k) {
            const glm::dvec3 corner((k & 1) ? casters.max.x : casters.min.x, (k & 2) ? casters.max.y : casters.min.y,
                                    (k & 4) ? casters.max.z : casters.min.z);
            deepest = std::min(deepest, glm::dot(normal, corner) + c.offset);
            footprint.add({glm::dot(corner - p0, u), glm::dot(corner - p0, v)});
        }
        for (const glm::dvec3& p : verts[i]) own.add({glm::dot(p - p0, u), glm::dot(p - p0, v)});
        c.coverage = overlapArea(own, footprint) / std::max(footprint.area(), 1e-300);
        char why[160];
        if (-deepest > o.behind * diag) {
            std::snprintf(why, sizeof why, "planar, but the casters lie on both sides of it (%.3g m behind)", -deepest);
        } else if (c.coverage < o.coverage) {
            std::snprintf(why, sizeof why, "planar, but covers %.0f%% of the casters' footprint (< %.0f%%)", 100 * c.coverage,
                          100 * o.coverage);
        } else {
            c.chosen = true;
            std::snprintf(why, sizeof why, "planar, the casters on its side, covers %.0f%% of their footprint", 100 * c.coverage);
            out.chosen.push_back(c.instance);
        }
        c.reason = why;
        out.planar.push_back(c);
    }
    return out;
}

PlanarReceiverSearch markPlanarReceivers(Scene& scene, const PlanarReceiverOptions& options) {
    for (const MeshInstance& inst : scene.instances)
        if (inst.receiver) return {};
    PlanarReceiverSearch found = findPlanarReceivers(scene, options);
    for (uint32_t i : found.chosen) scene.instances[i].receiver = true;
    return found;
}

}  // namespace penumbra
