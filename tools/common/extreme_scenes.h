// Synthetic scenes at the extremes (shadow tests, penumbra-bench): each built from geometry
// whose expected shadows are obvious, and checked against the ray-cast reference.
#pragma once

#include <penumbra/scene.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace penumbra::test {

// Appends `mesh` with its own plain material; returns the instance index.
inline uint32_t addMesh(Scene& s, Mesh mesh, const glm::dmat4& worldFromObject, glm::vec3 color, bool receiver = false) {
    s.meshes.push_back(std::move(mesh));
    Material m;
    m.baseColor = glm::vec4(color, 1.0f);
    s.materials.push_back(m);
    MeshInstance inst;
    inst.mesh = uint32_t(s.meshes.size() - 1);
    inst.material = uint32_t(s.materials.size() - 1);
    inst.worldFromObject = worldFromObject;
    inst.receiver = receiver;
    s.instances.push_back(inst);
    return uint32_t(s.instances.size() - 1);
}

inline uint32_t addBox(Scene& s, glm::dvec3 center, glm::dvec3 size, glm::vec3 color, bool receiver = false) {
    return addMesh(s, makeBox({0.5f, 0.5f, 0.5f}), glm::scale(glm::translate(glm::dmat4(1.0), center), size), color, receiver);
}

inline Camera lookAt(glm::dvec3 from, glm::dvec3 to, double znear, double zfar, double yfov = 0.8) {
    Camera c;
    c.position = from;
    c.target = to;
    c.znear = znear;
    c.zfar = zfar;
    c.yfov = yfov;
    return c;
}

inline Light sunFromElevation(double elevationDeg, double azimuthDeg) {
    Light l = defaultSun();
    const double e = glm::radians(elevationDeg), a = glm::radians(azimuthDeg);
    l.direction = -glm::dvec3(std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a));
    return l;
}

// Thin poles (4 cm square, 1.5 m tall) on a ground slab under a sun 3 degrees above the horizon.
inline Scene grazingPoles() {
    Scene s;
    s.name = "grazing_poles";
    addBox(s, {0, -0.05, 0}, {40, 0.1, 40}, {0.8f, 0.8f, 0.8f}, true);
    for (int i = 0; i < 5; ++i) addBox(s, {-2.0 + i, 0.75, -1.0 + 0.4 * i}, {0.04, 1.5, 0.04}, {0.7f, 0.3f, 0.2f});
    s.lights.push_back(sunFromElevation(3.0, 200.0));
    s.cameras.push_back(lookAt({9.0, 5.0, 2.0}, {-2.0, 0.0, 0.0}, 0.1, 60.0));
    return s;
}

// A slab 2 mm above the ground under a high sun: its contact shadow must stay.
inline Scene hoveringSlab() {
    Scene s;
    s.name = "hovering_slab";
    addBox(s, {0, -0.05, 0}, {8, 0.1, 8}, {0.8f, 0.8f, 0.8f}, true);
    addBox(s, {0, 0.002 + 0.025, 0}, {0.8, 0.05, 0.8}, {0.3f, 0.5f, 0.8f});
    s.lights.push_back(sunFromElevation(35.0, 225.0));  // the shadow falls toward the camera
    s.cameras.push_back(lookAt({1.6, 1.2, 1.9}, {0.0, 0.0, 0.0}, 0.05, 20.0));
    return s;
}

// A 1 cm wall with a point light behind it: no light may pass through to the floor in front.
inline Scene thinWall() {
    Scene s;
    s.name = "thin_wall";
    addBox(s, {0, -0.05, 0}, {10, 0.1, 10}, {0.8f, 0.8f, 0.8f}, true);
    addBox(s, {0, 1.0, 0}, {3.0, 2.0, 0.01}, {0.7f, 0.7f, 0.6f});
    Light p;
    p.type = LightType::Point;
    p.position = {0.3, 1.2, -0.6};
    p.intensity = 3.0f;
    s.lights.push_back(p);
    s.cameras.push_back(lookAt({2.5, 2.5, 3.5}, {0.0, 0.3, -0.5}, 0.05, 30.0));
    return s;
}

// Boxes whose +z and -z faces are exactly edge-on to the sun (its direction has no z): there the
// AOV's V must be 0 (contracts/aov.md, up to the documented edge-on epsilon), not the map's noise.
inline Scene edgeOnBoxes() {
    Scene s;
    s.name = "edge_on";
    addBox(s, {0, -0.05, 0}, {12, 0.1, 12}, {0.8f, 0.8f, 0.8f}, true);
    for (int i = 0; i < 3; ++i) addBox(s, {-1.2 + 1.2 * i, 0.5, 0.3 * i}, {0.5, 1.0, 0.6}, {0.7f, 0.4f, 0.3f});
    s.lights.push_back(sunFromElevation(40.0, 0.0));
    s.cameras.push_back(lookAt({0.8, 1.6, 5.0}, {-0.3, 0.4, 0.0}, 0.1, 40.0));
    return s;
}

// A lamp behind and beside a camera that looks away from it: only the lamp's +X and +Z cube
// faces see receivers in view (ShadowSettings::cullCubeFaces culls the other four). Boxes ahead
// of the camera cast their shadows away from the lamp, into the view.
inline Scene lampBehind() {
    Scene s;
    s.name = "lamp_behind";
    addBox(s, {0, -0.05, 0}, {20, 0.1, 20}, {0.8f, 0.8f, 0.8f}, true);
    addBox(s, {0, 0.5, 0}, {1, 1, 1}, {0.6f, 0.6f, 0.6f});
    addBox(s, {8, 0.25, 5}, {0.5, 0.5, 0.5}, {0.7f, 0.4f, 0.3f});
    addBox(s, {9.5, 0.6, 7}, {0.4, 1.2, 0.4}, {0.3f, 0.5f, 0.7f});
    Light p;
    p.type = LightType::Point;
    p.position = {0, 3, 0};
    p.intensity = 60.0f;
    s.lights.push_back(p);
    s.cameras.push_back(lookAt({8, 1, 0}, {8, 0, 6}, 0.1, 40.0));
    return s;
}

// Everything uniformly scaled about the origin (x0.001 tiny, x1000 huge).
inline Scene scaled(Scene s, double k, const char* name) {
    s.name = name;
    for (MeshInstance& inst : s.instances) inst.worldFromObject = glm::scale(glm::dmat4(1.0), glm::dvec3(k)) * inst.worldFromObject;
    for (Camera& c : s.cameras) {
        c.position *= k;
        c.target *= k;
        c.znear *= k;
        c.zfar *= k;
        c.xmag *= k;
        c.ymag *= k;
    }
    for (Light& l : s.lights) {
        l.position *= k;
        l.radius *= float(k);
        if (l.range > 0) l.range *= float(k);
    }
    return s;
}

// A camera with near 0.01 m and far 1 km (ratio 1e5) over a 2 km ground with casters near and far.
inline Scene deepView() {
    Scene s;
    s.name = "deep_view";
    addBox(s, {0, -0.5, 0}, {2000, 1.0, 2000}, {0.8f, 0.8f, 0.8f}, true);
    for (int i = 0; i < 8; ++i) {
        const double d = 2.0 * std::pow(2.2, i);
        addBox(s, {0.3 * d, d * 0.05, -d}, {d * 0.1, d * 0.1, d * 0.1}, {0.7f, 0.4f, 0.3f});
    }
    s.lights.push_back(sunFromElevation(35.0, 60.0));
    s.cameras.push_back(lookAt({0.0, 1.6, 1.0}, {0.6, 0.0, -8.0}, 0.01, 1000.0, 0.9));
    return s;
}

// A wide room lit by a bare bulb in its middle, seen from near one end: the cube map's face seams
// cross the far wall as two vertical lines (|x| = |z| from the bulb) and the floor and ceiling
// as a square, and every wall meets the floor in view. Built like the pointroom (wall boxes on a
// floor slab that runs under them), with a box and a ball on the floor.
inline Scene seamRoom() {
    Scene s;
    s.name = "seam_room";
    const double w = 8.0, d = 5.0, h = 3.0, t = 0.1;
    const glm::vec3 floor{0.6f, 0.58f, 0.55f}, wall{0.82f, 0.80f, 0.76f};
    addBox(s, {0, -t / 2, 0}, {w + 2 * t, t, d + 2 * t}, floor, true);
    addBox(s, {0, h + t / 2, 0}, {w + 2 * t, t, d + 2 * t}, wall);
    addBox(s, {-(w + t) / 2, h / 2, 0}, {t, h, d}, wall);
    addBox(s, {(w + t) / 2, h / 2, 0}, {t, h, d}, wall);
    addBox(s, {0, h / 2, -(d + t) / 2}, {w + 2 * t, h, t}, wall);
    addBox(s, {0, h / 2, (d + t) / 2}, {w + 2 * t, h, t}, wall);
    addBox(s, {1.2, 0.35, -0.9}, {0.7, 0.7, 0.7}, {0.5f, 0.45f, 0.4f});
    s.meshes.push_back(makeSphere(0.3f, 32, 16));
    MeshInstance ball;
    ball.mesh = uint32_t(s.meshes.size() - 1);
    ball.material = 1;
    ball.worldFromObject = glm::translate(glm::dmat4(1.0), {-1.4, 0.3, -1.2});
    s.instances.push_back(ball);
    Light bulb;
    bulb.type = LightType::Point;
    bulb.position = {0.0, 1.5, 0.0};
    bulb.intensity = 6.0f;
    s.lights.push_back(bulb);
    s.cameras.push_back(lookAt({0.6, 1.7, 2.3}, {-0.2, 0.9, -2.5}, 0.05, 20.0, 1.2));
    return s;
}

// A ground plane and a grid of spheres (1,024 triangles each) of about `triangles` triangles in
// all, under a light of `type` (a sun, or a point or spot light above the middle looking down).
inline Scene casterField(size_t triangles, LightType type) {
    Scene s;
    s.name = "field";
    addBox(s, {0, -0.05, 0}, {24, 0.1, 24}, {0.8f, 0.8f, 0.8f}, true);
    s.meshes.push_back(makeSphere(0.3f, 32, 16));
    const uint32_t sphere = uint32_t(s.meshes.size() - 1);
    const size_t count = std::max<size_t>(1, triangles / 1024);
    const int side = int(std::ceil(std::sqrt(double(count))));
    for (size_t k = 0; k < count; ++k) {
        MeshInstance inst;
        inst.mesh = sphere;
        const double step = 20.0 / side;
        inst.worldFromObject = glm::translate(glm::dmat4(1.0), {-10 + step * (double(k / size_t(side)) + 0.5), 0.4,
                                                              -10 + step * (double(k % size_t(side)) + 0.5)}) *
                               glm::scale(glm::dmat4(1.0), glm::dvec3(std::min(1.0, step * 1.2)));
        s.instances.push_back(inst);
    }
    Light l = defaultSun();
    if (type != LightType::Directional) {
        l.type = type;
        l.position = {0.5, 6.0, 0.3};
        l.direction = {0, -1, 0};
        l.outerConeAngle = 1.1f;
        l.intensity = 30.0f;
    }
    s.lights.push_back(l);
    s.cameras.push_back(lookAt({14, 11, 14}, {0, 0, 0}, 0.5, 80.0));
    return s;
}

}  // namespace penumbra::test
