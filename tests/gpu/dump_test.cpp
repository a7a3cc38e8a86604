// penumbra-dump's files: read back with the OpenEXR library and compared bit for bit with the GPU
// readback, and their distance channel checked against ray-cast distances (Embree) along rays
// built from the light alone, not from the plan: the sun's documented light view and fixed texel
// grid, the Vulkan cube-face table for every face of a point light's cube.
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"

#include "dump_maps.h"
#include "reference.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstring>

using namespace penumbra;

namespace {

std::vector<ExrPart> writeAndRead(const tools::MapDump& md, const std::string& name) {
    auto bytes = encodeExr(md.parts);
    EXPECT_TRUE(bytes);
    const std::string path = test::outDir() + "/" + name + ".exr";
    EXPECT_TRUE(writeFileAtomic(path, *bytes));
    auto parts = readExr(path);
    EXPECT_TRUE(parts) << (parts ? "" : parts.error().message);
    return parts ? *parts : std::vector<ExrPart>{};
}

const std::vector<float>& channel(const ExrPart& p, const std::string& name) {
    for (const ExrChannel& c : p.channels)
        if (c.name == name) return c.pixels;
    static const std::vector<float> none;
    ADD_FAILURE() << "no channel " << name;
    return none;
}

}  // namespace

class Dump : public penumbra::test::GpuTest {};

TEST_F(Dump, FilesReadBackBitExactlyWithTheirPartsAndHeader) {
    for (const char* sceneName : {"default", "pointroom", "spotsoft"}) {
        const Scene scene = *builtinScene(sceneName);
        ShadowSettings s;
        s.resolution = 256;
        s.cascades = 3;
        auto md = tools::dumpShadowMap(test::device(), scene, sceneName, 0, 0, 320, 180, s);
        ASSERT_TRUE(md) << md.error().describe();
        const auto parts = writeAndRead(*md, std::string("dump_") + sceneName);
        ASSERT_EQ(parts.size(), md->parts.size());
        const LightType type = scene.lights[0].type;
        EXPECT_EQ(parts.size(), type == LightType::Point ? 6u : type == LightType::Directional ? 3u : 1u);
        for (size_t i = 0; i < parts.size(); ++i) {
            static const char* const faces[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
            if (type == LightType::Point) {
                EXPECT_EQ(parts[i].name, faces[i]);
            }
            if (type == LightType::Directional) {
                EXPECT_EQ(parts[i].name, "cascade" + std::to_string(i));
            }
            const std::vector<float>& z = channel(parts[i], "Z");
            ASSERT_EQ(z.size(), md->rawZ[i].size());
            EXPECT_EQ(std::memcmp(z.data(), md->rawZ[i].data(), z.size() * 4), 0) << "part " << i << " is not bit-exact";
            EXPECT_EQ(std::get<int>(parts[i].attributes.at("penumbra.lightIndex")), 0);
            EXPECT_EQ(std::get<std::string>(parts[i].attributes.at("penumbra.lightType")), lightTypeName(type));
            // worldToNDC maps a world point to the texel that stores it: check the light's view axis.
            const glm::mat4 ndc = std::get<glm::mat4>(parts[i].attributes.at("worldToNDC"));
            const glm::dmat4 expected = md->plan.clipFromWorld[i];
            const glm::dvec4 p = expected * glm::dvec4(0.3, 0.2, -0.1, 1.0);
            const glm::vec4 q = ndc * glm::vec4(0.3f, 0.2f, -0.1f, 1.0f);
            EXPECT_NEAR(q.x / q.w, (p.x / p.w + 1) * 0.5, 1e-4);
            EXPECT_NEAR(q.y / q.w, (p.y / p.w + 1) * 0.5, 1e-4);
        }
    }
}

namespace {

// The rays of a map's texels, from the light alone (not from the plan's matrices):
//  - point light: face f of the Vulkan specification's cube-map face selection table (major axis
//    and sc, tc per face), texel (x, y) at s = (x + 0.5) / res, t = (y + 0.5) / res, row 0 at t = 0;
//    from the light's position;
//  - sun: the light view Penumbra documents (looking along the light with +Y up, +X when the light
//    is within 8 degrees of vertical), texel centres on the world-fixed grid (k + 0.5) texel of
//    that view (the map moves by whole texels only), along the light's direction. The header gives
//    only the texel size and the window's corner, which must itself lie on the grid.
struct TexelRay {
    glm::dvec3 origin{0.0}, direction{0.0};
};

glm::dvec3 cubeDirection(uint32_t face, double s, double t) {
    const double sc = 2 * s - 1, tc = 2 * t - 1;
    switch (face) {
    case 0: return {1, -tc, -sc};   // +X: sc = -z, tc = -y
    case 1: return {-1, -tc, sc};   // -X: sc = +z, tc = -y
    case 2: return {sc, 1, tc};     // +Y: sc = +x, tc = +z
    case 3: return {sc, -1, -tc};   // -Y: sc = +x, tc = -z
    case 4: return {sc, -tc, 1};    // +Z: sc = +x, tc = -y
    default: return {-sc, -tc, -1}; // -Z: sc = -x, tc = -y
    }
}

struct SunGrid {
    glm::dvec3 dir{0.0}, right{0.0}, up{0.0};  // light direction, the map's +u and +v
    double texel = 0;
    long long u0 = 0, v0 = 0;   // the window's corner, in texels of the fixed grid
    double start = 0;           // rays start before every caster
};

}  // namespace

// distance = the ray-cast distance to the first caster along each texel's own ray (TexelRay
// above): from the light (point) or along the light from the plane through the world origin
// (sun). Raster bias 0 so the stored depth is the surface's own; tolerance: the depth format's step
// at that distance, four times over, plus 0.1 mm. A texel whose ray meets a caster must hold a
// finite depth and one whose ray meets nothing must be empty, unless a ray 1/50 texel away
// disagrees (a silhouette tie); at most 1% of texel centres may see a different surface than the
// ray (silhouettes).
TEST_F(Dump, DistanceMatchesTheRayCastReference) {
    for (const char* sceneName : {"default", "pointroom"}) {
        for (VkFormat format : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D16_UNORM}) {
            const Scene scene = *builtinScene(sceneName);
            ShadowSettings s;
            s.resolution = 256;
            s.cascades = 1;
            s.biasSlope = 0.0f;
            s.format = format;
            auto md = tools::dumpShadowMap(test::device(), scene, sceneName, 0, 0, 320, 180, s);
            ASSERT_TRUE(md) << md.error().describe();
            auto caster = reference::RayCaster::create(scene);
            ASSERT_TRUE(caster);
            const Light& light = scene.lights[0];
            const bool ortho = light.type == LightType::Directional;
            const uint32_t res = md->parts[0].width;
            ASSERT_EQ(md->parts.size(), ortho ? 1u : 6u);
            SunGrid sun;
            if (ortho) {
                sun.dir = glm::normalize(light.direction);
                const glm::dvec3 up = std::abs(sun.dir.y) > 0.99 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
                sun.right = glm::normalize(glm::cross(sun.dir, up));
                sun.up = glm::cross(sun.right, sun.dir);
                sun.texel = double(std::get<float>(md->parts[0].attributes.at("penumbra.texelWorld")));
                // The window's lower corner in the light view, from the header's projection.
                const glm::dmat4 proj = glm::dmat4(std::get<glm::mat4>(md->parts[0].attributes.at("penumbra.lightProj")));
                const double left = -(1 + proj[3][0]) / proj[0][0], bottom = -(1 + proj[3][1]) / proj[1][1];
                sun.u0 = std::llround(left / sun.texel);
                sun.v0 = std::llround(bottom / sun.texel);
                EXPECT_NEAR(left / sun.texel, double(sun.u0), 2e-3) << "the window is not on the fixed texel grid";
                EXPECT_NEAR(bottom / sun.texel, double(sun.v0), 2e-3) << "the window is not on the fixed texel grid";
                EXPECT_NEAR(proj[0][0] * sun.texel * res, 2.0, 1e-4) << "texelWorld does not match the window";
                double lo = 1e300;
                const Bounds b = scene.worldBounds();
                for (int i = 0; i < 8; ++i)
                    lo = std::min(lo, glm::dot(glm::dvec3((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y,
                                                          (i & 4) ? b.max.z : b.min.z), sun.dir));
                sun.start = lo - 1.0;
            }
            auto rayOf = [&](uint32_t part, double x, double y) {
                if (!ortho) return TexelRay{light.position, glm::normalize(cubeDirection(part, x / res, y / res))};
                const double u = (double(sun.u0) + x) * sun.texel, v = (double(sun.v0) + y) * sun.texel;
                return TexelRay{sun.right * u + sun.up * v + sun.dir * sun.start, sun.dir};
            };
            auto expectedAt = [&](const TexelRay& r, double t) { return ortho ? glm::dot(r.origin + r.direction * t, sun.dir) : t; };
            const double step = format == VK_FORMAT_D16_UNORM ? 1.0 / 65535 : std::ldexp(1.0, -23);
            size_t checked = 0, bad = 0, empty = 0, finiteMiss = 0, emptyHit = 0, ties = 0;
            for (size_t part = 0; part < md->parts.size(); ++part) {
                const std::vector<float>& dist = md->parts[part].channels[1].pixels;
                const double nearP = std::get<float>(md->parts[part].attributes.at("penumbra.near"));
                const double farP = std::get<float>(md->parts[part].attributes.at("penumbra.far"));
                for (uint32_t y = 2; y < res; y += 4) {
                    for (uint32_t x = 2; x < res; x += 4) {
                        const TexelRay r = rayOf(uint32_t(part), x + 0.5, y + 0.5);
                        const auto hit = caster.value()->intersect(r.origin, r.direction);
                        const float d = dist[size_t(y) * res + x];
                        if (bool(hit) == std::isfinite(d)) {
                            if (!hit) {
                                ++empty;
                                continue;
                            }
                        } else {
                            // A tie if a ray 1/50 texel away agrees with the texel.
                            bool tie = false;
                            for (int k = 0; k < 4 && !tie; ++k) {
                                const TexelRay o = rayOf(uint32_t(part), x + 0.5 + (k % 2 ? 0.02 : -0.02), y + 0.5 + (k / 2 ? 0.02 : -0.02));
                                tie = bool(caster.value()->intersect(o.origin, o.direction)) == std::isfinite(d);
                            }
                            ties += tie;
                            if (!tie) (hit ? emptyHit : finiteMiss) += 1;
                            continue;
                        }
                        const double expected = expectedAt(r, hit->t);
                        // Depth-format step in distance: ortho (far - near) * step; perspective
                        // d^2 (far - near) / (far near) * step.
                        const double unit = ortho ? (farP - nearP) * step : expected * expected * (farP - nearP) / (farP * nearP) * step;
                        const double tol = 4 * unit + 1e-4;
                        ++checked;
                        if (!(std::abs(double(d) - expected) <= tol)) ++bad;
                    }
                }
            }
            std::printf("%s %s: %zu texels checked, %zu outside tolerance, %zu empty, %zu ties, %zu finite with no hit, "
                        "%zu empty with a hit\n", sceneName, formatName(format), checked, bad, empty, ties, finiteMiss, emptyHit);
            EXPECT_GT(checked, 500u);
            EXPECT_EQ(finiteMiss, 0u) << sceneName << " " << formatName(format) << ": texels with a depth whose ray meets nothing";
            EXPECT_EQ(emptyHit, 0u) << sceneName << " " << formatName(format) << ": empty texels whose ray meets a caster";
            // Texel centres on a silhouette may see a different surface than the ray: at most 1%.
            EXPECT_LE(double(bad), 0.01 * double(checked)) << sceneName << " " << formatName(format);
        }
    }
}
