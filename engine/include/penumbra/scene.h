// penumbra/scene.h: the scene Penumbra renders and shadows: meshes, instances, lights, cameras.
// All positions are world space in metres, +Y up (glTF's convention); matrices are GLM's
// column-major. CPU-side doubles are used where precision matters (camera position, bounds).
//
// Ownership: plain values; a Scene owns its geometry arrays.
// Threads: no shared state; any thread.
// Failure: builtinScene() returns Errc::InvalidArgument naming the unknown scene and listing the
// known ones.
#pragma once

#include <penumbra/result.h>

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace penumbra {

struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;  // object space
    std::vector<glm::vec3> normals;    // unit, object space; same count as positions
    std::vector<uint32_t> indices;     // triangle list, counter-clockwise front faces
};

struct MeshInstance {
    uint32_t mesh = 0;
    glm::mat4 worldFromObject{1.0f};
    glm::vec4 baseColor{0.8f, 0.8f, 0.8f, 1.0f};  // linear RGB
    bool castsShadow = true;
};

enum class LightType { Directional, Point, Spot };

struct Light {
    LightType type = LightType::Directional;
    glm::vec3 position{0.0f};           // point and spot
    glm::vec3 direction{0.0f, -1.0f, 0.0f};  // unit, the direction light travels
    glm::vec3 color{1.0f};
    float intensity = 1.0f;             // lux (directional) or candela (point, spot)
    float range = 0.0f;                 // 0: infinite
    float innerConeAngle = 0.0f;        // half-angles, radians
    float outerConeAngle = 0.7853982f;
    float radius = 0.0f;                // spherical source radius, metres (0: hard)
    float angularRadius = 0.0f;         // sun's angular radius, radians (0: hard)
    bool castsShadow = true;
};

struct Camera {
    glm::dvec3 position{0.0, 1.0, 5.0};
    glm::dvec3 target{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double yfov = 0.8;   // radians
    double znear = 0.05;
    double zfar = 100.0;
};

struct Bounds {
    glm::dvec3 min{1e300};
    glm::dvec3 max{-1e300};
    bool empty() const { return min.x > max.x; }
    void add(const glm::dvec3& p) { min = glm::min(min, p); max = glm::max(max, p); }
    glm::dvec3 center() const { return (min + max) * 0.5; }
    glm::dvec3 extent() const { return max - min; }
};

struct Scene {
    std::string name;
    std::vector<Mesh> meshes;
    std::vector<MeshInstance> instances;
    std::vector<Light> lights;
    std::vector<Camera> cameras;

    Bounds worldBounds() const;
    size_t triangleCount() const;  // as instanced
};

// Geometry helpers (object space, unit normals, CCW front faces).
Mesh makeBox(const glm::vec3& halfExtent, const std::string& name = "box");
Mesh makeSphere(float radius, uint32_t slices, uint32_t stacks, const std::string& name = "sphere");
Mesh makePlane(float halfSize, const std::string& name = "plane");  // y = 0, normal +y

// Built-in scenes that need no files: "default" (boxes and a sphere on a plane under a sun) and
// "cube_on_plane" (one unit cube on a plane, the first-picture test scene).
Result<Scene> builtinScene(const std::string& name);
std::vector<std::string> builtinSceneNames();

// View and projection of a camera for an aspect ratio: Vulkan clip space (y down, depth 0..1).
glm::dmat4 viewMatrix(const Camera& camera);
glm::dmat4 projectionMatrix(const Camera& camera, double aspect);

}  // namespace penumbra
