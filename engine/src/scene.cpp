#include <penumbra/scene.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <numbers>

namespace penumbra {

Bounds Scene::worldBounds() const {
    Bounds b;
    for (const MeshInstance& inst : instances) {
        const glm::dmat4 m(inst.worldFromObject);
        for (const glm::vec3& p : meshes[inst.mesh].positions) b.add(glm::dvec3(m * glm::dvec4(glm::dvec3(p), 1.0)));
    }
    return b;
}

size_t Scene::triangleCount() const {
    size_t n = 0;
    for (const MeshInstance& inst : instances) n += meshes[inst.mesh].indices.size() / 3;
    return n;
}

Mesh makeBox(const glm::vec3& h, const std::string& name) {
    Mesh m;
    m.name = name;
    // Each face: normal n, and two tangents u, v with u x v = n (so the quad winds CCW seen from n).
    const glm::vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const glm::vec3& n : normals) {
        const glm::vec3 u = std::abs(n.y) > 0.5f ? glm::vec3(0, 0, n.y > 0 ? 1.0f : -1.0f) * -1.0f
                                                  : glm::vec3(0, 1, 0);
        const glm::vec3 v = glm::cross(n, u);
        const auto base = static_cast<uint32_t>(m.positions.size());
        const glm::vec2 corners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (const glm::vec2& c : corners) {
            m.positions.push_back((n + v * c.x + u * c.y) * h);
            m.normals.push_back(n);
        }
        // v x u = -(u x v)... choose the order that makes the triangle normal equal n.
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
        }
    }
    for (uint32_t i = 0; i < stacks; ++i) {
        for (uint32_t j = 0; j < slices; ++j) {
            const uint32_t a = i * (slices + 1) + j, b = a + slices + 1;
            // Outward-facing CCW: a, a+1, b and a+1, b+1, b seen from outside.
            m.indices.insert(m.indices.end(), {a, a + 1, b, a + 1, b + 1, b});
        }
    }
    return m;
}

Mesh makePlane(float s, const std::string& name) {
    Mesh m;
    m.name = name;
    m.positions = {{-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s}};
    m.normals.assign(4, glm::vec3(0, 1, 0));
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

namespace {

Light defaultSun() {
    Light sun;
    sun.type = LightType::Directional;
    sun.direction = glm::normalize(glm::vec3(-0.55f, -0.7f, 0.45f));
    sun.color = glm::vec3(1.0f, 0.96f, 0.9f);
    sun.intensity = 1.0f;
    return sun;
}

Scene defaultScene() {
    Scene s;
    s.name = "default";
    s.meshes = {makePlane(6.0f), makeBox({0.5f, 0.5f, 0.5f}), makeSphere(0.6f, 48, 24)};
    s.instances.push_back({0, glm::mat4(1.0f), {0.75f, 0.75f, 0.72f, 1}, true});
    auto at = [](glm::vec3 p, float yaw = 0, glm::vec3 scale = glm::vec3(1)) {
        glm::mat4 m = glm::translate(glm::mat4(1.0f), p);
        m = glm::rotate(m, yaw, glm::vec3(0, 1, 0));
        return glm::scale(m, scale);
    };
    s.instances.push_back({1, at({-1.2f, 0.5f, 0.3f}, 0.4f), {0.80f, 0.32f, 0.25f, 1}, true});
    s.instances.push_back({1, at({0.9f, 0.75f, -0.9f}, -0.3f, {0.7f, 1.5f, 0.7f}), {0.28f, 0.45f, 0.80f, 1}, true});
    s.instances.push_back({2, at({0.8f, 0.6f, 1.0f}), {0.85f, 0.75f, 0.30f, 1}, true});
    s.lights.push_back(defaultSun());
    Camera cam;
    cam.position = {3.8, 3.2, 5.2};
    cam.target = {0.0, 0.4, 0.0};
    cam.znear = 0.1;
    cam.zfar = 50.0;
    s.cameras.push_back(cam);
    return s;
}

Scene cubeOnPlane() {
    Scene s;
    s.name = "cube_on_plane";
    s.meshes = {makePlane(4.0f), makeBox({0.5f, 0.5f, 0.5f})};
    s.instances.push_back({0, glm::mat4(1.0f), {0.8f, 0.8f, 0.8f, 1}, true});
    s.instances.push_back({1, glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.5f, 0)), {0.9f, 0.5f, 0.3f, 1}, true});
    Light sun = defaultSun();
    sun.direction = glm::normalize(glm::vec3(0.3f, -1.0f, 0.5f));
    s.lights.push_back(sun);
    Camera cam;
    cam.position = {2.5, 2.0, 3.0};
    cam.target = {0.0, 0.3, 0.0};
    cam.znear = 0.1;
    cam.zfar = 30.0;
    s.cameras.push_back(cam);
    return s;
}

}  // namespace

std::vector<std::string> builtinSceneNames() { return {"default", "cube_on_plane"}; }

Result<Scene> builtinScene(const std::string& name) {
    if (name == "default") return defaultScene();
    if (name == "cube_on_plane") return cubeOnPlane();
    std::string known;
    for (const std::string& n : builtinSceneNames()) {
        if (!known.empty()) known += ", ";
        known += n;
    }
    return makeError(Errc::InvalidArgument, "unknown built-in scene '" + name + "' (known: " + known + ")");
}

glm::dmat4 viewMatrix(const Camera& c) { return glm::lookAtRH(c.position, c.target, c.up); }

glm::dmat4 projectionMatrix(const Camera& c, double aspect) {
    glm::dmat4 p = glm::perspectiveRH_ZO(c.yfov, aspect, c.znear, c.zfar);
    p[1][1] *= -1.0;  // Vulkan clip space: y points down
    return p;
}

}  // namespace penumbra
