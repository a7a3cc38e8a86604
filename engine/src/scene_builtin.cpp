// The built-in scenes: small, file-free, each made for one technique (samples/README.md).
#include <penumbra/builtin_scenes.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

namespace penumbra {

namespace {

glm::dmat4 at(glm::dvec3 p, double yaw = 0, glm::dvec3 scale = glm::dvec3(1)) {
    glm::dmat4 m = glm::translate(glm::dmat4(1.0), p);
    m = glm::rotate(m, yaw, glm::dvec3(0, 1, 0));
    return glm::scale(m, scale);
}

// Builds scenes one material per call: add(mesh, transform, colour).
struct Builder {
    Scene s;
    uint32_t mesh(Mesh m) {
        s.meshes.push_back(std::move(m));
        return uint32_t(s.meshes.size() - 1);
    }
    MeshInstance& add(uint32_t mesh, const glm::dmat4& m, glm::vec3 color, const std::string& name = {}) {
        Material mat;
        mat.name = name.empty() ? s.meshes[mesh].name : name;
        mat.baseColor = glm::vec4(color, 1.0f);
        s.materials.push_back(mat);
        MeshInstance inst;
        inst.mesh = mesh;
        inst.worldFromObject = m;
        inst.material = uint32_t(s.materials.size() - 1);
        s.instances.push_back(inst);
        return s.instances.back();
    }
    // A closed room of inner size w x d x h (10 cm slabs) around the origin; the floor receives.
    void room(uint32_t unitBox, double w, double d, double h, glm::vec3 floor, glm::vec3 wall) {
        const double t = 0.1;
        add(unitBox, at({0, -t / 2, 0}, 0, {w + 2 * t, t, d + 2 * t}), floor, "floor").receiver = true;
        add(unitBox, at({0, h + t / 2, 0}, 0, {w + 2 * t, t, d + 2 * t}), wall, "ceiling");
        add(unitBox, at({-(w + t) / 2, h / 2, 0}, 0, {t, h, d}), wall, "wall.west");
        add(unitBox, at({(w + t) / 2, h / 2, 0}, 0, {t, h, d}), wall, "wall.east");
        add(unitBox, at({0, h / 2, -(d + t) / 2}, 0, {w + 2 * t, h, t}), wall, "wall.north");
        add(unitBox, at({0, h / 2, (d + t) / 2}, 0, {w + 2 * t, h, t}), wall, "wall.south");
    }
    void camera(glm::dvec3 pos, glm::dvec3 target, double znear, double zfar, double yfov = 0.8) {
        Camera c;
        c.name = s.name;
        c.position = pos;
        c.target = target;
        c.znear = znear;
        c.zfar = zfar;
        c.yfov = yfov;
        s.cameras.push_back(c);
    }
};

Scene defaultScene() {
    Builder b;
    b.s.name = "default";
    const uint32_t plane = b.mesh(makePlane(6.0f)), box = b.mesh(makeBox({0.5f, 0.5f, 0.5f}));
    const uint32_t sphere = b.mesh(makeSphere(0.6f, 48, 24));
    b.add(plane, glm::dmat4(1.0), {0.75f, 0.75f, 0.72f}).receiver = true;
    b.add(box, at({-1.2, 0.5, 0.3}, 0.4), {0.80f, 0.32f, 0.25f});
    b.add(box, at({0.9, 0.75, -0.9}, -0.3, {0.7, 1.5, 0.7}), {0.28f, 0.45f, 0.80f});
    b.add(sphere, at({0.8, 0.6, 1.0}), {0.85f, 0.75f, 0.30f});
    b.s.lights.push_back(defaultSun());
    b.camera({3.8, 3.2, 5.2}, {0.0, 0.4, 0.0}, 0.1, 50.0);
    return b.s;
}

Scene cubeOnPlane() {
    Builder b;
    b.s.name = "cube_on_plane";
    const uint32_t plane = b.mesh(makePlane(4.0f)), box = b.mesh(makeBox({0.5f, 0.5f, 0.5f}));
    b.add(plane, glm::dmat4(1.0), {0.8f, 0.8f, 0.8f}).receiver = true;
    b.add(box, at({0, 0.5, 0}), {0.9f, 0.5f, 0.3f});
    Light sun = defaultSun();
    sun.direction = glm::normalize(glm::dvec3(0.3, -1.0, 0.5));
    b.s.lights.push_back(sun);
    b.camera({2.5, 2.0, 3.0}, {0.0, 0.3, 0.0}, 0.1, 30.0);
    return b.s;
}

// Casters over a receiver plane, a point light close above them: planar projection's scene.
Builder planarGeometry() {
    Builder b;
    const uint32_t plane = b.mesh(makePlane(4.0f)), box = b.mesh(makeBox({0.5f, 0.5f, 0.5f}));
    const uint32_t sphere = b.mesh(makeSphere(0.35f, 40, 20));
    b.add(plane, glm::dmat4(1.0), {0.78f, 0.78f, 0.74f}).receiver = true;
    b.add(box, at({-0.7, 0.6, 0.0}, 0.5, {0.6, 1.2, 0.6}), {0.75f, 0.30f, 0.25f});
    b.add(box, at({0.6, 0.25, 0.6}, -0.2, {0.9, 0.5, 0.5}), {0.30f, 0.55f, 0.35f});
    b.add(sphere, at({0.5, 0.95, -0.5}), {0.85f, 0.75f, 0.30f});
    b.camera({3.2, 3.4, 4.2}, {0.0, 0.3, 0.0}, 0.1, 30.0);
    return b;
}

// A point light `name` at `position`, `candela` bright.
Light pointLight(const std::string& name, glm::dvec3 position, float candela, glm::vec3 color = glm::vec3(1.0f)) {
    Light l;
    l.name = name;
    l.type = LightType::Point;
    l.position = position;
    l.intensity = candela;
    l.color = color;
    return l;
}

Scene planarScene() {
    Builder b = planarGeometry();
    b.s.name = "planar";
    b.s.lights.push_back(pointLight("bulb", {0.1, 2.4, 0.2}, 5.0f));  // about 0.9 lux on the floor below
    return b.s;
}

// The planar scene under three lights (the bulb, a low sun, a warm lamp): planar shadows of
// several lights at once, each light with its own shadows.
Scene planarLights() {
    Builder b = planarGeometry();
    b.s.name = "planar_lights";
    b.s.lights.push_back(pointLight("bulb", {0.1, 2.4, 0.2}, 3.0f));  // about 0.55 lux on the floor below
    Light sun = defaultSun();
    sun.name = "low sun";
    sun.direction = glm::normalize(glm::dvec3(0.8, -0.55, -0.25));
    sun.intensity = 0.35f;
    sun.color = {0.75f, 0.85f, 1.0f};
    b.s.lights.push_back(sun);
    b.s.lights.push_back(pointLight("lamp", {-1.5, 1.5, 1.3}, 1.2f, {1.0f, 0.75f, 0.45f}));
    return b.s;
}

// A furnished room lit by a point light: needs the cube shadow map.
Scene pointRoom() {
    Builder b;
    b.s.name = "pointroom";
    const uint32_t unit = b.mesh(makeBox({0.5f, 0.5f, 0.5f}, "box"));
    const uint32_t ball = b.mesh(makeSphere(0.25f, 32, 16));
    const glm::vec3 wood{0.55f, 0.38f, 0.24f};
    b.room(unit, 6.0, 6.0, 3.0, {0.6f, 0.58f, 0.55f}, {0.82f, 0.80f, 0.76f});
    // A table with four legs, two chairs, a cabinet and a ball.
    b.add(unit, at({0.4, 0.75, -0.3}, 0, {1.6, 0.06, 0.9}), wood, "table.top");
    for (int i = 0; i < 4; ++i)
        b.add(unit, at({0.4 + ((i & 1) ? 0.7 : -0.7), 0.36, -0.3 + ((i & 2) ? 0.37 : -0.37)}, 0, {0.06, 0.72, 0.06}),
              wood, "table.leg");
    for (int c = 0; c < 2; ++c) {
        const double x = c == 0 ? -0.7 : 1.5, yaw = c == 0 ? 0.3 : -0.2;
        b.add(unit, at({x, 0.45, 0.5}, yaw, {0.45, 0.05, 0.45}), {0.35f, 0.42f, 0.6f}, "chair.seat");
        b.add(unit, at({x, 0.225, 0.5}, yaw, {0.35, 0.45, 0.35}), {0.3f, 0.36f, 0.52f}, "chair.base");
        b.add(unit, at({x, 0.8, 0.72}, yaw, {0.45, 0.7, 0.05}), {0.35f, 0.42f, 0.6f}, "chair.back");
    }
    b.add(unit, at({-2.4, 0.9, -2.6}, 0, {1.0, 1.8, 0.6}), {0.5f, 0.45f, 0.4f}, "cabinet");
    b.add(ball, at({-1.2, 0.25, -1.0}), {0.85f, 0.3f, 0.2f}, "ball");
    Light point;
    point.name = "ceiling lamp";
    point.type = LightType::Point;
    point.position = {0.2, 2.3, 0.1};
    point.intensity = 5.0f;
    b.s.lights.push_back(point);
    b.camera({2.6, 2.2, 2.7}, {-0.4, 0.6, -0.8}, 0.05, 20.0, 1.1);
    return b.s;
}

// A spot light with a radius over casters: PCSS's umbra and penumbra.
Scene spotSoft() {
    Builder b;
    b.s.name = "spotsoft";
    const uint32_t plane = b.mesh(makePlane(5.0f)), box = b.mesh(makeBox({0.5f, 0.5f, 0.5f}));
    const uint32_t sphere = b.mesh(makeSphere(0.4f, 40, 20));
    b.add(plane, glm::dmat4(1.0), {0.78f, 0.78f, 0.76f}).receiver = true;
    b.add(box, at({-0.6, 0.9, 0.0}, 0.3, {0.15, 1.8, 0.15}), {0.7f, 0.7f, 0.7f}, "pole");
    b.add(box, at({0.5, 0.3, -0.4}, -0.4, {0.8, 0.6, 0.8}), {0.30f, 0.45f, 0.75f});
    b.add(sphere, at({0.3, 0.9, 0.7}), {0.85f, 0.55f, 0.25f});
    Light spot;
    spot.name = "soft spot";
    spot.type = LightType::Spot;
    spot.position = {1.2, 4.0, 1.5};
    spot.direction = glm::normalize(glm::dvec3(0.0, 0.4, 0.0) - spot.position);
    spot.innerConeAngle = 0.45f;
    spot.outerConeAngle = 0.6f;
    spot.radius = 0.15f;
    spot.intensity = 18.0f;  // candela: about 1 lux at the floor
    b.s.lights.push_back(spot);
    b.camera({3.5, 3.0, 4.5}, {0.0, 0.4, 0.0}, 0.1, 30.0);
    return b.s;
}

// A closed room of static geometry with a light through the window gap and a lamp: the light-map
// path. The sphere is dynamic: it is shadow-mapped, never baked.
Scene lightmapped() {
    Builder b;
    b.s.name = "lightmapped";
    const uint32_t unit = b.mesh(makeBox({0.5f, 0.5f, 0.5f}, "box"));
    const uint32_t ball = b.mesh(makeSphere(0.3f, 32, 16));
    b.room(unit, 5.0, 4.0, 2.6, {0.62f, 0.55f, 0.45f}, {0.8f, 0.78f, 0.72f});
    b.add(unit, at({-1.2, 0.4, -0.8}, 0.4, {0.8, 0.8, 0.8}), {0.7f, 0.35f, 0.3f}, "crate");
    b.add(unit, at({1.3, 0.6, -1.2}, -0.2, {0.5, 1.2, 0.5}), {0.35f, 0.5f, 0.7f}, "pillar");
    b.add(ball, at({0.4, 0.3, 0.6}), {0.9f, 0.8f, 0.35f}, "ball").dynamic = true;
    Light lamp;
    lamp.name = "lamp";
    lamp.type = LightType::Point;
    lamp.position = {0.0, 2.2, 0.0};
    lamp.intensity = 4.0f;
    lamp.radius = 0.1f;
    b.s.lights.push_back(lamp);
    b.camera({2.2, 1.9, 1.8}, {-0.5, 0.5, -0.8}, 0.05, 20.0, 1.1);
    return b.s;
}

// The default scene 100 km from the origin: float world coordinates there step in 8 mm.
Scene farScene() {
    Scene s = defaultScene();
    s.name = "far";
    const glm::dvec3 offset(100000.0, 0.0, 0.0);
    for (MeshInstance& inst : s.instances) inst.worldFromObject = glm::translate(glm::dmat4(1.0), offset) * inst.worldFromObject;
    for (Camera& c : s.cameras) {
        c.position += offset;
        c.target += offset;
    }
    for (Light& l : s.lights) l.position += offset;
    return s;
}

// The animated scene (docs/scenes-and-viewer.md, "The animated scene"): a ball orbiting a block
// under one spot, a still spot over a crate that the ball never reaches, and a sun that turns.
// Every motion is a closed form of t, so tests recompute the truth from the formulas.
constexpr double kTwoPi = 6.283185307179586;
constexpr double kOrbitRadius = 1.1, kOrbitHeight = 0.9, kBallRadius = 0.35;
constexpr double kLapSeconds = 1.5, kOrbitPeriod = 2.0;  // one lap in 1.5 s, then 0.5 s at rest
constexpr double kSunElevation = 0.8726646259971648;     // 50 degrees
constexpr double kSunAzimuth0 = 0.6, kSunTurnSeconds = 20.0;
const glm::dvec3 kOrbitCentre{-2.0, kOrbitHeight, 0.0};

double orbitAngle(double t) {
    const double u = t - kOrbitPeriod * std::floor(t / kOrbitPeriod);
    return kTwoPi * std::min(u / kLapSeconds, 1.0);
}

Light spotDown(const std::string& name, glm::dvec3 position, float outer, float candela) {
    Light l;
    l.name = name;
    l.type = LightType::Spot;
    l.position = position;
    l.direction = {0.0, -1.0, 0.0};
    l.innerConeAngle = outer * 0.8f;
    l.outerConeAngle = outer;
    l.intensity = candela;
    return l;
}

Scene animatedScene(double t) {
    Builder b;
    b.s.name = "animated";
    const uint32_t plane = b.mesh(makePlane(5.0f)), box = b.mesh(makeBox({0.5f, 0.5f, 0.5f}));
    const uint32_t ball = b.mesh(makeSphere(float(kBallRadius), 40, 20, "ball"));
    b.add(plane, glm::dmat4(1.0), {0.76f, 0.76f, 0.74f}, "ground").receiver = true;
    // The pillar is the tallest static caster (2 m): the ball stays inside the static casters'
    // bounds, so no light's plan (near, far, fit) changes as it moves.
    b.add(box, at({0.3, 1.0, -2.5}, 0.2, {0.4, 2.0, 0.4}), {0.45f, 0.5f, 0.6f}, "pillar");
    b.add(box, at({-2.0, 0.3, 0.0}, 0.5, {0.6, 0.6, 0.6}), {0.8f, 0.35f, 0.25f}, "block");
    b.add(box, at({2.4, 0.35, 1.3}, 0.3, {0.7, 0.7, 0.7}), {0.3f, 0.55f, 0.35f}, "crate");
    const double theta = orbitAngle(t);
    const glm::dvec3 ballAt = kOrbitCentre + kOrbitRadius * glm::dvec3(std::cos(theta), 0.0, std::sin(theta));
    b.add(ball, at(ballAt), {0.9f, 0.8f, 0.3f}, "ball").dynamic = true;
    b.s.lights.push_back(spotDown("orbit spot", {-2.0, 4.0, 0.0}, 0.6f, 8.0f));  // 0.5 lux on the ground below
    b.s.lights.push_back(spotDown("still spot", {2.5, 3.5, 1.5}, 0.45f, 6.0f));  // 0.49 lux below
    Light sun = defaultSun();
    sun.name = "turning sun";
    const double phi = kSunAzimuth0 + kTwoPi * t / kSunTurnSeconds;
    sun.direction = -glm::dvec3(std::cos(kSunElevation) * std::cos(phi), std::sin(kSunElevation),
                                std::cos(kSunElevation) * std::sin(phi));
    sun.intensity = 1.0f;
    b.s.lights.push_back(sun);
    b.camera({0.5, 5.5, 8.0}, {0.0, 0.4, 0.0}, 0.1, 40.0);
    return b.s;
}

const std::map<std::string, std::function<Scene()>>& registry() {
    static const std::map<std::string, std::function<Scene()>> scenes = {
        {"default", defaultScene}, {"cube_on_plane", cubeOnPlane}, {"planar", planarScene},
        {"pointroom", pointRoom},  {"spotsoft", spotSoft},         {"lightmapped", lightmapped},
        {"far", farScene},         {"planar_lights", planarLights}, {"animated", [] { return animatedScene(0.0); }}};
    return scenes;
}

}  // namespace

std::vector<std::string> builtinSceneNames() {
    return {"default", "cube_on_plane", "planar", "planar_lights", "pointroom", "spotsoft", "lightmapped", "far", "animated"};
}

bool builtinSceneAnimated(const std::string& name) { return name == "animated"; }

Result<Scene> builtinScene(const std::string& name) {
    if (auto it = registry().find(name); it != registry().end()) return it->second();
    std::string known;
    for (const std::string& n : builtinSceneNames()) {
        if (!known.empty()) known += ", ";
        known += n;
    }
    return makeError(Errc::InvalidArgument, "unknown built-in scene '" + name + "' (known: " + known + ")");
}

Result<Scene> builtinSceneAt(const std::string& name, double t) {
    if (!std::isfinite(t)) return makeError(Errc::InvalidArgument, "builtinSceneAt: time " + std::to_string(t) + " is not finite");
    if (name == "animated") return animatedScene(t);
    return builtinScene(name);
}

}  // namespace penumbra
