#include "dump_maps.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstring>
#include <limits>

namespace penumbra::tools {

namespace {
const char* kVersion = "penumbra-dump 0.1.0";

// OpenEXR's camera space is left-handed, looking down +z: Penumbra's light views look down -z.
glm::dmat4 exrCameraFromWorld(const glm::dmat4& view) { return glm::scale(glm::dmat4(1.0), {1.0, 1.0, -1.0}) * view; }
// OpenEXR's NDC: 0..1 over the display window, y down (row 0 of the map is clip y = -1).
glm::dmat4 exrNdcFromWorld(const glm::dmat4& clip) {
    glm::dmat4 s(1.0);
    s[0][0] = 0.5;
    s[1][1] = 0.5;
    s[3][0] = 0.5;
    s[3][1] = 0.5;
    return s * clip;
}
}  // namespace

Result<MapDump> dumpShadowMap(StandaloneDevice& dev, const Scene& scene, const std::string& sceneName, uint32_t light,
                              uint32_t camera, uint32_t width, uint32_t height, const ShadowSettings& settingsIn) {
    ShadowSettings settings = settingsIn;
    settings.cache = false;  // the map of this frame, rendered now
    settings.cullCubeFaces = false;  // a dump shows every face, seen or not
    auto frames = FrameRenderer::create(dev, scene, width, height, false, false);
    if (!frames) return penumbra::Unexpected(frames.error());
    FrameView frameView;
    frameView.camera = scene.cameras[camera];
    frameView.width = width;
    frameView.height = height;
    GraphDump dump(dev.context());
    Result<ForwardOutputs> out;
    Result<void> requested;
    auto submitted = dev.submitAndWait([&](VkCommandBuffer cmd) {
        out = (*frames)->record(cmd, frameView, scene.lights[light], settings, false, [&](RenderGraph& g, const ForwardOutputs& o) {
            if (o.lights[0].map.valid()) requested = dump.request(g, o.lights[0].map, {});
        });
    });
    if (!out) return penumbra::Unexpected(out.error());
    if (!submitted) return penumbra::Unexpected(submitted.error());
    if (!requested) return penumbra::Unexpected(requested.error());
    const ShadowPlan& plan = out->lights[0].plan;
    if (!plan.rendered)
        return makeError(Errc::InvalidArgument, "light " + std::to_string(light) + " gets no shadow map: " + plan.reason);
    auto readback = dump.read();
    if (!readback) return penumbra::Unexpected(readback.error());
    const GraphDump::Readback& rb = readback->at(0);

    MapDump md;
    md.light = light;
    md.plan = plan;
    md.settings = settings;
    const Light& l = scene.lights[light];
    const bool ortho = plan.type == LightType::Directional;
    static const char* const faces[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
    std::vector<float> splits;
    for (uint32_t i = 0; ortho && i < plan.layers; ++i) splits.push_back(float(plan.splits[i]));
    const uint32_t res = plan.resolution;
    for (uint32_t layer = 0; layer < plan.layers; ++layer) {
        ExrPart part;
        part.name = plan.layers == 1 ? "" : ortho ? "cascade" + std::to_string(layer) : faces[layer];
        part.width = part.height = res;
        const glm::dmat4 view = plan.viewFromWorld[layer], clip = plan.clipFromWorld[layer];
        const glm::dmat4 proj = clip * glm::inverse(view);
        const glm::dmat4 viewFromNdc = glm::inverse(proj);
        double nearP, farP;
        if (ortho) {
            nearP = proj[3][2] / proj[2][2];
            farP = (proj[3][2] - 1.0) / proj[2][2];
        } else {
            nearP = plan.nearPlane;
            farP = plan.farPlane;
        }
        const std::vector<float>& z = rb.layers[layer];
        md.rawZ.push_back(z);
        ExrChannel zc{"Z", z}, dc{"distance", std::vector<float>(z.size())};
        for (uint32_t y = 0; y < res; ++y)
            for (uint32_t x = 0; x < res; ++x) {
                const size_t i = size_t(y) * res + x;
                if (z[i] >= 1.0f) {
                    dc.pixels[i] = std::numeric_limits<float>::infinity();
                    continue;
                }
                const glm::dvec4 ndc((x + 0.5) / res * 2 - 1, (y + 0.5) / res * 2 - 1, double(z[i]), 1.0);
                glm::dvec4 q = viewFromNdc * ndc;
                q /= q.w;
                dc.pixels[i] = float(ortho ? -q.z : glm::length(glm::dvec3(q)));
            }
        part.channels = {std::move(zc), std::move(dc)};
        auto& a = part.attributes;
        a["worldToCamera"] = glm::mat4(exrCameraFromWorld(view));
        a["worldToNDC"] = glm::mat4(exrNdcFromWorld(clip));
        a["penumbra.lightView"] = glm::mat4(view);
        a["penumbra.lightProj"] = glm::mat4(proj);
        a["penumbra.lightIndex"] = int(light);
        a["penumbra.lightType"] = std::string(lightTypeName(l.type));
        a["penumbra.near"] = float(nearP);
        a["penumbra.far"] = float(farP);
        a["penumbra.depthFormat"] = std::string(formatName(settings.format));
        a["penumbra.depthConvention"] = std::string("forward (near 0, far 1; cleared to 1)");
        a["penumbra.projection"] = std::string(ortho ? "orthographic" : "perspective");
        a["penumbra.depthClamp"] = int(plan.depthClamp);
        a["penumbra.cullMode"] = std::string("none: both faces cast");
        a["penumbra.biasConstant"] = settings.biasConstant;
        a["penumbra.biasSlope"] = settings.biasSlope;
        a["penumbra.normalOffsetTexels"] = settings.normalOffsetTexels;
        a["penumbra.texelWorld"] = float(plan.texelWorld[layer]);
        if (ortho) a["penumbra.cascadeSplits"] = splits;
        a["penumbra.scene"] = sceneName;
        a["penumbra.version"] = std::string(kVersion);
        md.parts.push_back(std::move(part));
    }
    return md;
}

Rgba8Image previewOf(const ExrPart& part) {
    Rgba8Image img;
    img.width = part.width;
    img.height = part.height;
    img.pixels.assign(size_t(part.width) * part.height * 4, 255);
    const std::vector<float>& d = part.channels[1].pixels;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (float v : d)
        if (std::isfinite(v)) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    for (size_t i = 0; i < d.size(); ++i) {
        const float t = std::isfinite(d[i]) && hi > lo ? 1.0f - (d[i] - lo) / (hi - lo) : (std::isfinite(d[i]) ? 1.0f : 0.0f);
        const auto g = uint8_t(std::lround(std::clamp(t, 0.0f, 1.0f) * 255.0f));
        img.pixels[i * 4] = img.pixels[i * 4 + 1] = img.pixels[i * 4 + 2] = g;
    }
    return img;
}

Rgba8Image cubeCross(const std::vector<ExrPart>& faces) {
    const uint32_t n = faces.at(0).width;
    Rgba8Image out;
    out.width = 4 * n;
    out.height = 3 * n;
    out.pixels.assign(size_t(out.width) * out.height * 4, 0);
    for (size_t i = 3; i < out.pixels.size(); i += 4) out.pixels[i] = 255;
    // Face index (Vulkan order +X -X +Y -Y +Z -Z) -> cell (column, row) of the cross.
    const int cell[6][2] = {{2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};
    for (size_t f = 0; f < 6 && f < faces.size(); ++f) {
        const Rgba8Image face = previewOf(faces[f]);
        for (uint32_t y = 0; y < n; ++y)
            std::memcpy(&out.pixels[((size_t(cell[f][1]) * n + y) * out.width + size_t(cell[f][0]) * n) * 4],
                        &face.pixels[size_t(y) * n * 4], size_t(n) * 4);
    }
    return out;
}

}  // namespace penumbra::tools
