// penumbra-dump's files: read back with the OpenEXR library and compared bit for bit with the GPU
// readback, and their distance channel checked against ray-cast distances (Embree) for a
// directional light (from the near plane) and every face of a point light's cube (from the light).
#include <penumbra/builtin_scenes.h>
#include "gpu_fixture.h"

#include "dump_maps.h"
#include "reference.h"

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

// distance = the ray-cast distance to the first caster, from the near plane (directional) or the
// light (point). Raster bias 0 so the stored depth is the surface's own; tolerance: the depth
// format's step at that distance, four times over, plus 0.1 mm.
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
            const uint32_t res = md->plan.resolution;
            const double step = format == VK_FORMAT_D16_UNORM ? 1.0 / 65535 : std::ldexp(1.0, -23);
            size_t checked = 0, bad = 0, empty = 0;
            for (size_t part = 0; part < md->parts.size(); ++part) {
                const std::vector<float>& dist = md->parts[part].channels[1].pixels;
                const glm::dmat4 clip = md->plan.clipFromWorld[part];
                const glm::dmat4 worldFromClip = glm::inverse(clip);
                const double nearP = std::get<float>(md->parts[part].attributes.at("penumbra.near"));
                const double farP = std::get<float>(md->parts[part].attributes.at("penumbra.far"));
                for (uint32_t y = 2; y < res; y += 4) {
                    for (uint32_t x = 2; x < res; x += 4) {
                        const double nx = (x + 0.5) / res * 2 - 1, ny = (y + 0.5) / res * 2 - 1;
                        glm::dvec4 a = worldFromClip * glm::dvec4(nx, ny, 0.0, 1.0), b = worldFromClip * glm::dvec4(nx, ny, 1.0, 1.0);
                        const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
                        const bool ortho = light.type == LightType::Directional;
                        const glm::dvec3 origin = ortho ? pa : light.position;
                        const glm::dvec3 dir = glm::normalize(pb - pa);
                        const auto hit = caster.value()->intersect(origin, dir);
                        const float d = dist[size_t(y) * res + x];
                        if (!hit || (ortho && hit->t > farP - nearP)) {
                            empty += std::isinf(d);
                            continue;
                        }
                        const double expected = ortho ? nearP + hit->t : hit->t;
                        // Depth-format step in distance: ortho (far - near) * step; perspective
                        // d^2 (far - near) / (far near) * step.
                        const double unit = ortho ? (farP - nearP) * step : expected * expected * (farP - nearP) / (farP * nearP) * step;
                        const double tol = 4 * unit + 1e-4;
                        ++checked;
                        if (!(std::abs(double(d) - expected) <= tol)) ++bad;
                    }
                }
            }
            std::printf("%s %s: %zu texels checked, %zu outside tolerance, %zu empty\n", sceneName, formatName(format), checked, bad, empty);
            EXPECT_GT(checked, 500u);
            // Texel centres on a silhouette may see a different surface than the ray: at most 1%.
            EXPECT_LE(double(bad), 0.01 * double(checked)) << sceneName << " " << formatName(format);
        }
    }
}
