#include <penumbra/scene.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace penumbra {

const char* lightTypeName(LightType type) {
    switch (type) {
    case LightType::Directional: return "directional";
    case LightType::Point: return "point";
    case LightType::Spot: return "spot";
    }
    return "unknown";
}

Bounds Scene::instanceBounds(const MeshInstance& inst) const {
    Bounds b;
    for (const glm::vec3& p : meshes[inst.mesh].positions)
        b.add(glm::dvec3(inst.worldFromObject * glm::dvec4(glm::dvec3(p), 1.0)));
    return b;
}

Bounds Scene::worldBounds() const {
    Bounds b;
    for (const MeshInstance& inst : instances) b.add(instanceBounds(inst));
    return b;
}

size_t Scene::triangleCount() const {
    size_t n = 0;
    for (const MeshInstance& inst : instances) n += meshes[inst.mesh].indices.size() / 3;
    return n;
}

namespace {
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(const glm::dmat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}
Result<void> bad(const Scene& s, const std::string& what) {
    return makeError(Errc::InvalidArgument, "scene '" + s.name + "': " + what);
}
}  // namespace

Result<void> validateScene(const Scene& s) {
    for (size_t i = 0; i < s.meshes.size(); ++i) {
        const Mesh& m = s.meshes[i];
        const std::string name = "mesh " + std::to_string(i) + " ('" + m.name + "')";
        if (m.normals.size() != m.positions.size())
            return bad(s, name + " has " + std::to_string(m.normals.size()) + " normals for " +
                              std::to_string(m.positions.size()) + " positions");
        if (!m.uv0.empty() && m.uv0.size() != m.positions.size()) return bad(s, name + " has a uv0 count unlike its positions");
        if (!m.uv1.empty() && m.uv1.size() != m.positions.size()) return bad(s, name + " has a uv1 count unlike its positions");
        if (m.indices.size() % 3 != 0) return bad(s, name + " has an index count that is not a multiple of 3");
        for (size_t v = 0; v < m.positions.size(); ++v)
            if (!finite(m.positions[v]) || !finite(m.normals[v]))
                return bad(s, name + " vertex " + std::to_string(v) + " is not finite (NaN or infinity)");
        for (const auto* uv : {&m.uv0, &m.uv1})
            for (size_t v = 0; v < uv->size(); ++v)
                if (!std::isfinite((*uv)[v].x) || !std::isfinite((*uv)[v].y))
                    return bad(s, name + " uv" + (uv == &m.uv0 ? "0 " : "1 ") + std::to_string(v) + " is not finite (NaN or infinity)");
        for (size_t k = 0; k < m.indices.size(); ++k)
            if (m.indices[k] >= m.positions.size())
                return bad(s, name + " index " + std::to_string(k) + " = " + std::to_string(m.indices[k]) +
                                  " is out of range (" + std::to_string(m.positions.size()) + " vertices)");
    }
    for (size_t i = 0; i < s.textures.size(); ++i) {
        const Texture& t = s.textures[i];
        if (t.width == 0 || t.height == 0 || t.rgba.size() != size_t(t.width) * t.height * 4)
            return bad(s, "texture " + std::to_string(i) + " ('" + t.name + "') has no or inconsistent texels");
    }
    for (size_t i = 0; i < s.materials.size(); ++i) {
        const Material& m = s.materials[i];
        if (m.baseColorTexture >= int32_t(s.textures.size()))
            return bad(s, "material " + std::to_string(i) + " uses texture " + std::to_string(m.baseColorTexture) +
                              ", out of range (" + std::to_string(s.textures.size()) + " textures)");
        if (m.baseColorTexCoord > 1) return bad(s, "material " + std::to_string(i) + " uses a texture coordinate set above 1");
        if (m.emissiveTexture >= int32_t(s.textures.size()))
            return bad(s, "material " + std::to_string(i) + " uses emissive texture " + std::to_string(m.emissiveTexture) +
                              ", out of range (" + std::to_string(s.textures.size()) + " textures)");
        if (m.emissiveTexCoord > 1) return bad(s, "material " + std::to_string(i) + " samples its emissive texture with a set above 1");
        if (!finite(m.emissive) || m.emissive.x < 0 || m.emissive.y < 0 || m.emissive.z < 0)
            return bad(s, "material " + std::to_string(i) + " has a negative or non-finite emissive factor");
    }
    size_t triangles = 0;
    for (size_t i = 0; i < s.instances.size(); ++i) {
        const MeshInstance& inst = s.instances[i];
        const std::string name = "instance " + std::to_string(i);
        if (inst.mesh >= s.meshes.size()) return bad(s, name + " uses mesh " + std::to_string(inst.mesh) + ", out of range");
        if (inst.material >= s.materials.size())
            return bad(s, name + " uses material " + std::to_string(inst.material) + ", out of range (" +
                              std::to_string(s.materials.size()) + " materials)");
        if (!finite(inst.worldFromObject)) return bad(s, name + " has a non-finite transform");
        const Material& mat = s.materials[inst.material];
        const Mesh& mesh = s.meshes[inst.mesh];
        if (mat.baseColorTexture >= 0 && (mat.baseColorTexCoord == 0 ? mesh.uv0 : mesh.uv1).empty())
            return bad(s, name + " has a textured material but its mesh has no TEXCOORD_" +
                              std::to_string(mat.baseColorTexCoord));
        if (mat.emissiveTexture >= 0 && (mat.emissiveTexCoord == 0 ? mesh.uv0 : mesh.uv1).empty())
            return bad(s, name + " has an emissive texture but its mesh has no TEXCOORD_" +
                              std::to_string(mat.emissiveTexCoord));
        triangles += mesh.indices.size() / 3;
    }
    if (triangles == 0) return bad(s, "has no triangles to draw");
    for (size_t i = 0; i < s.lights.size(); ++i) {
        const Light& l = s.lights[i];
        if (!finite(l.position) || !finite(l.direction) || !std::isfinite(l.intensity) || !std::isfinite(l.range))
            return bad(s, "light " + std::to_string(i) + " has a non-finite value");
        if (l.type != LightType::Point && std::abs(glm::length(l.direction) - 1.0) > 1e-6)
            return bad(s, "light " + std::to_string(i) + " has a direction that is not unit length");
        if (l.radius < 0 || l.angularRadius < 0 || l.range < 0)
            return bad(s, "light " + std::to_string(i) + " has a negative radius, angle or range");
    }
    for (size_t i = 0; i < s.cameras.size(); ++i) {
        const Camera& c = s.cameras[i];
        if (!finite(c.position) || !finite(c.target) || !finite(c.up) || !(c.znear > 0) || !(c.zfar > c.znear) ||
            glm::length(c.target - c.position) == 0.0)
            return bad(s, "camera " + std::to_string(i) + " is degenerate (needs finite values, 0 < znear < zfar, a view direction)");
    }
    return {};
}

Mesh makeBox(const glm::vec3& h, const std::string& name) {
    Mesh m;
    m.name = name;
    const glm::vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const glm::vec3& n : normals) {
        const glm::vec3 u = std::abs(n.y) > 0.5f ? glm::vec3(0, 0, n.y > 0 ? -1.0f : 1.0f) : glm::vec3(0, 1, 0);
        const glm::vec3 v = glm::cross(n, u);
        const auto base = static_cast<uint32_t>(m.positions.size());
        const glm::vec2 corners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (const glm::vec2& c : corners) {
            m.positions.push_back((n + v * c.x + u * c.y) * h);
            m.normals.push_back(n);
            m.uv0.push_back(c * 0.5f + 0.5f);
        }
        // Choose the order that makes the triangle normal equal n.
        const glm::vec3 p0 = m.positions[base], p1 = m.positions[base + 1], p2 = m.positions[base + 2];
        const bool ccw = glm::dot(glm::cross(p1 - p0, p2 - p0), n) > 0;
        if (ccw) m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        else m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
    }
    return m;
}

Mesh makeSphere(float radius, uint32_t slices, uint32_t stacks, const std::string& name) {
    Mesh m;
    m.name = name;
    const double pi = std::numbers::pi;
    for (uint32_t i = 0; i <= stacks; ++i) {
        const double theta = pi * i / stacks;
        for (uint32_t j = 0; j <= slices; ++j) {
            const double phi = 2 * pi * j / slices;
            const glm::vec3 n(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                              float(std::sin(theta) * std::sin(phi)));
            m.positions.push_back(n * radius);
            m.normals.push_back(n);
            m.uv0.push_back({float(j) / float(slices), float(i) / float(stacks)});
        }
    }
    for (uint32_t i = 0; i < stacks; ++i) {
        for (uint32_t j = 0; j < slices; ++j) {
            const uint32_t a = i * (slices + 1) + j, b = a + slices + 1;
            m.indices.insert(m.indices.end(), {a, a + 1, b, a + 1, b + 1, b});  // outward CCW
        }
    }
    return m;
}

Mesh makePlane(float s, const std::string& name) {
    Mesh m;
    m.name = name;
    m.positions = {{-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s}};
    m.normals.assign(4, glm::vec3(0, 1, 0));
    m.uv0 = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

void addGroundPlane(Scene& scene) {
    const Bounds b = scene.worldBounds();
    const glm::dvec3 c = b.empty() ? glm::dvec3(0) : b.center();
    const glm::dvec3 e = b.empty() ? glm::dvec3(1) : b.extent();
    const double half = std::max({e.x, e.z, e.y * 0.5, 1e-3}) * 1.5;
    const double y = b.empty() ? 0.0 : b.min.y;
    Material ground;
    ground.name = "ground";
    ground.baseColor = {0.7f, 0.7f, 0.68f, 1.0f};
    scene.materials.push_back(ground);
    scene.meshes.push_back(makePlane(1.0f, "ground"));
    MeshInstance inst;
    inst.mesh = uint32_t(scene.meshes.size() - 1);
    inst.material = uint32_t(scene.materials.size() - 1);
    inst.worldFromObject = glm::scale(glm::translate(glm::dmat4(1.0), {c.x, y, c.z}), {half, 1.0, half});
    inst.receiver = true;
    scene.instances.push_back(inst);
    const Mesh& plane = scene.meshes.back();
    for (uint32_t i : plane.indices)
        scene.extraTriangles.push_back(glm::dvec3(inst.worldFromObject * glm::dvec4(glm::dvec3(plane.positions[i]), 1.0)));
}

void addDefaultCamera(Scene& scene) {
    const Bounds b = scene.worldBounds();
    const glm::dvec3 c = b.empty() ? glm::dvec3(0) : b.center();
    const double r = std::max(b.radius(), 1e-4);
    Camera cam;
    cam.name = "default";
    cam.yfov = 0.8;
    const double dist = r / std::sin(cam.yfov * 0.5) * 1.05;
    cam.position = c + glm::normalize(glm::dvec3(0.55, 0.45, 1.0)) * dist;
    cam.target = c;
    cam.zfar = (dist + r) * 1.5;
    cam.znear = std::max(dist - r, cam.zfar * 1e-4) * 0.5;
    scene.cameras.push_back(cam);
}

Light defaultSun() {
    Light sun;
    sun.name = "default sun";
    sun.type = LightType::Directional;
    sun.direction = glm::normalize(glm::dvec3(-0.55, -0.7, 0.45));
    sun.color = glm::vec3(1.0f, 0.96f, 0.9f);
    sun.intensity = 1.0f;
    return sun;
}

void addDefaultLight(Scene& scene) { scene.lights.push_back(defaultSun()); }

void coverSceneWithCameras(Scene& scene) {
    const Bounds b = scene.worldBounds();
    if (b.empty()) return;
    for (Camera& c : scene.cameras) {
        double far = 0;
        for (int i = 0; i < 8; ++i) {
            const glm::dvec3 corner((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
            far = std::max(far, glm::length(corner - c.position));
        }
        far *= 1.01;
        if (!(c.zfar > c.znear) || c.zfar < far) c.zfar = std::max(far, c.znear * 2.0);
    }
}

glm::dmat4 viewMatrix(const Camera& c) { return glm::lookAtRH(c.position, c.target, c.up); }

glm::dmat4 projectionMatrix(const Camera& c, double aspect) {
    glm::dmat4 p = c.projection == Projection::Perspective
                       ? glm::perspectiveRH_ZO(c.yfov, aspect, c.znear, c.zfar)
                       : glm::orthoRH_ZO(-c.ymag * aspect, c.ymag * aspect, -c.ymag, c.ymag, c.znear, c.zfar);
    p[1][1] *= -1.0;  // Vulkan clip space: y points down
    return p;
}

}  // namespace penumbra
