// penumbra/scene.h: the scene Penumbra renders and shadows: meshes, materials, textures,
// instances, lights and cameras. Positions are world space in metres, +Y up (glTF's convention);
// matrices are GLM's column-major. Instance transforms, cameras and bounds are doubles, so a scene
// 100 km from the origin keeps millimetres (the renderer goes camera-relative before floats).
//
// Ownership: plain values; a Scene owns its geometry, material and texel arrays.
// Threads: no shared state; any thread.
// Failure: validateScene() returns Errc::InvalidArgument naming the first bad element.
// The built-in sample scenes are in penumbra/builtin_scenes.h (penumbra::forward).
#pragma once

#include <penumbra/result.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace penumbra {

struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;  // object space
    std::vector<glm::vec3> normals;    // unit, object space; same count as positions
    std::vector<glm::vec2> uv0;        // empty, or one per position (base colour)
    std::vector<glm::vec2> uv1;        // empty, or one per position (light maps, glTF TEXCOORD_1)
    std::vector<uint32_t> indices;     // triangle list, counter-clockwise front faces
};

// RGBA8 texels, row 0 at the top (glTF and image-file order, v = 0 at the top).
struct Texture {
    std::string name;
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;  // width * height * 4
    bool srgb = true;           // base colour textures are sRGB-encoded
};

// glTF alpha modes. Mask: alpha-tested everywhere, casters included. Blend: drawn blended after
// the opaque surfaces, and casts no shadow unless castsShadowWhenBlended is set (a translucent
// surface has no single depth to store in a shadow map).
enum class AlphaMode { Opaque, Mask, Blend };

struct Material {
    std::string name;
    glm::vec4 baseColor{0.8f, 0.8f, 0.8f, 1.0f};  // linear RGBA factor
    int32_t baseColorTexture = -1;                // index into Scene::textures, -1: none
    uint32_t baseColorTexCoord = 0;               // 0: uv0, 1: uv1
    AlphaMode alphaMode = AlphaMode::Opaque;
    float alphaCutoff = 0.5f;
    bool doubleSided = false;
    bool castsShadowWhenBlended = false;
    // Emission (glTF emissiveFactor times KHR_materials_emissive_strength): linear RGB luminance
    // in cd/m^2, >= 0, may exceed 1. The texture (sRGB) multiplies it. The forward renderer adds
    // pi x exposure x it to the first light's pass (docs/exposure.md, "Emission").
    glm::vec3 emissive{0.0f};
    int32_t emissiveTexture = -1;  // index into Scene::textures, -1: none
    uint32_t emissiveTexCoord = 0;  // 0: uv0, 1: uv1
};

struct MeshInstance {
    uint32_t mesh = 0;
    glm::dmat4 worldFromObject{1.0};
    uint32_t material = 0;     // index into Scene::materials
    bool castsShadow = true;
    bool receiver = false;     // a planar-shadow receiver (its mesh must be planar)
    bool dynamic = false;      // moves at run time: never baked into light maps
    bool lightmapped = false;  // uv1 addresses a baked light map (set by the baker)
};

enum class LightType { Directional, Point, Spot };
const char* lightTypeName(LightType type);  // "directional", "point", "spot"

struct Light {
    std::string name;
    LightType type = LightType::Directional;
    glm::dvec3 position{0.0};                // point and spot
    glm::dvec3 direction{0.0, -1.0, 0.0};    // unit, the direction light travels (node's -Z)
    glm::vec3 color{1.0f};
    float intensity = 1.0f;                  // lux (directional) or candela (point, spot)
    float range = 0.0f;                      // 0: infinite
    float innerConeAngle = 0.0f;             // half-angles, radians
    float outerConeAngle = 0.7853982f;
    float radius = 0.0f;                     // spherical source radius, metres (0: hard)
    float angularRadius = 0.0f;              // sun's angular radius, radians (0: hard)
    bool castsShadow = true;
    friend bool operator==(const Light&, const Light&) = default;
};

enum class Projection { Perspective, Orthographic };

struct Camera {
    std::string name;
    glm::dvec3 position{0.0, 1.0, 5.0};
    glm::dvec3 target{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    Projection projection = Projection::Perspective;
    double yfov = 0.8;       // perspective: vertical field of view, radians
    double xmag = 1.0, ymag = 1.0;  // orthographic: half-width and half-height, metres
    double znear = 0.05;
    double zfar = 100.0;
};

struct Bounds {
    glm::dvec3 min{1e300};
    glm::dvec3 max{-1e300};
    bool empty() const { return min.x > max.x; }
    void add(const glm::dvec3& p) { min = glm::min(min, p); max = glm::max(max, p); }
    void add(const Bounds& b) { if (!b.empty()) { add(b.min); add(b.max); } }
    glm::dvec3 center() const { return (min + max) * 0.5; }
    glm::dvec3 extent() const { return max - min; }
    double radius() const { return empty() ? 0.0 : glm::length(extent()) * 0.5; }
    friend bool operator==(const Bounds&, const Bounds&) = default;
};

struct Scene {
    std::string name;
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<MeshInstance> instances;
    std::vector<Light> lights;
    std::vector<Camera> cameras;
    // Triangles the viewer added that no scene file holds (a --ground plane), world space, three
    // positions per triangle; also present as instances. Reported in the stats for checkers.
    std::vector<glm::dvec3> extraTriangles;

    Bounds worldBounds() const;
    Bounds instanceBounds(const MeshInstance& instance) const;
    size_t triangleCount() const;  // as instanced
};

// Checks every index and count a renderer relies on: mesh, material and texture indices in range,
// normals/uvs sized like positions, triangle indices in range and a multiple of three, finite
// positions, normals, uvs, emissive factors and transforms, and at least one triangle.
Result<void> validateScene(const Scene& scene);

// Geometry helpers (object space, unit normals, CCW front faces, uv0 over each face).
Mesh makeBox(const glm::vec3& halfExtent, const std::string& name = "box");
Mesh makeSphere(float radius, uint32_t slices, uint32_t stacks, const std::string& name = "sphere");
Mesh makePlane(float halfSize, const std::string& name = "plane");  // y = 0, normal +y

// Appends a ground plane under the scene's bounds: a square receiver at min.y, three times the
// larger horizontal extent, recorded in extraTriangles too.
void addGroundPlane(Scene& scene);

// When the scene has no camera: one that frames the bounds from above and in front. When it has
// no light: a sun from above and to the side. Far planes always cover the whole scene.
void addDefaultCamera(Scene& scene);
void addDefaultLight(Scene& scene);
Light defaultSun();

// Pushes each camera's far plane out until no geometry of the scene is clipped (glTF allows an
// infinite far plane; Penumbra's projections are finite). The near plane is kept.
void coverSceneWithCameras(Scene& scene);

// View and projection of a camera for an aspect ratio: Vulkan clip space (y down, depth 0..1).
glm::dmat4 viewMatrix(const Camera& camera);
glm::dmat4 projectionMatrix(const Camera& camera, double aspect);

}  // namespace penumbra
