#include "offscreen.h"

#include <penumbra/resources.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace penumbra::tools {

Result<std::unique_ptr<Offscreen>> Offscreen::create(const StandaloneOptions& options) {
    auto device = StandaloneDevice::create(options);
    if (!device) return std::unexpected(device.error());
    std::unique_ptr<Offscreen> o(new Offscreen());
    o->device_ = std::move(*device);
    return o;
}

Offscreen::~Offscreen() = default;

namespace {
double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}
}  // namespace

Result<RenderResult> Offscreen::render(const Scene& scene, const RenderRequest& req) {
    return renderOffscreen(*device_, scene, req);
}

float autoExposure(const Scene& scene, const Light& light) {
    double lux = double(light.intensity);
    if (light.type != LightType::Directional) {
        const Bounds b = scene.worldBounds();
        const double d = std::max(glm::length(b.center() - light.position), 0.1);
        lux = double(light.intensity) / (d * d);
    }
    return lux > 0 ? float(0.8 / lux) : 1.0f;
}

Result<RenderResult> renderOffscreen(StandaloneDevice& dev, const Scene& scene, const RenderRequest& req) {
    if (req.width == 0 || req.height == 0 || req.width > 16384 || req.height > 16384)
        return makeError(Errc::InvalidArgument, "image size " + std::to_string(req.width) + "x" +
                                                    std::to_string(req.height) + " is outside 1..16384");
    if (req.light >= scene.lights.size())
        return makeError(Errc::InvalidArgument, "light index " + std::to_string(req.light) + " is out of range (scene '" +
                                                    scene.name + "' has " + std::to_string(scene.lights.size()) + ")");
    if (req.camera >= scene.cameras.size())
        return makeError(Errc::InvalidArgument, "camera index " + std::to_string(req.camera) + " is out of range (scene '" +
                                                    scene.name + "' has " + std::to_string(scene.cameras.size()) + ")");
    const Context& ctx = dev.context();
    const VkFormat colorFormat = VK_FORMAT_R8G8B8A8_UNORM;
    auto renderer = ForwardRenderer::create(ctx, {colorFormat, VK_FORMAT_D32_SFLOAT, 2, req.aov});
    if (!renderer) return std::unexpected(renderer.error());
    auto target = createImage(ctx, {colorFormat, req.width, req.height, 1, 1, false,
                                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT},
                              "offscreen.color");
    if (!target) return std::unexpected(target.error());
    auto readback = createBuffer(ctx, VkDeviceSize(req.width) * req.height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                 MemoryUsage::Readback, "offscreen.readback");
    if (!readback) {
        destroyImage(ctx, *target);
        return std::unexpected(readback.error());
    }
    struct Cleanup {
        const Context& ctx;
        std::vector<Image> images;
        std::vector<Buffer> buffers;
        ~Cleanup() {
            for (Image& i : images) destroyImage(ctx, i);
            for (Buffer& b : buffers) destroyBuffer(ctx, b);
        }
    } cleanup{ctx, {*target}, {*readback}};
    // AOV targets and their readbacks, only when asked for.
    Image aovImages[2]{};
    Buffer aovReadback[2]{};
    if (req.aov) {
        for (int i = 0; i < 2; ++i) {
            auto img = createImage(ctx, {VK_FORMAT_R32G32B32A32_SFLOAT, req.width, req.height, 1, 1, false,
                                         VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT},
                                   i == 0 ? "offscreen.aov.position" : "offscreen.aov.normal_v");
            if (!img) return std::unexpected(img.error());
            cleanup.images.push_back(*img);
            aovImages[i] = *img;
            auto buf = createBuffer(ctx, VkDeviceSize(req.width) * req.height * 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                    MemoryUsage::Readback, "offscreen.aov.readback");
            if (!buf) return std::unexpected(buf.error());
            cleanup.buffers.push_back(*buf);
            aovReadback[i] = *buf;
        }
    }

    Result<void> uploaded;
    if (auto up = dev.submitAndWait([&](VkCommandBuffer cmd) { uploaded = (*renderer)->upload(cmd, scene); }); !up)
        return std::unexpected(up.error());
    if (!uploaded) return std::unexpected(uploaded.error());
    (*renderer)->releaseUploads();

    GraphOptions graphOptions;
    graphOptions.timing = req.timing;
    RenderGraph graph(&ctx, graphOptions);
    FrameView view;
    view.camera = scene.cameras[req.camera];
    view.width = req.width;
    view.height = req.height;
    view.exposure = req.exposure > 0 ? req.exposure : autoExposure(scene, scene.lights[req.light]);
    RenderResult result;
    result.exposure = view.exposure;
    std::map<std::string, std::vector<double>> samples;
    std::vector<double> frameTotals;
    for (uint32_t f = 0; f < std::max(req.frames, 1u); ++f) {
        graph.reset();
        ImportedImageDesc imported;
        imported.image = target->image;
        imported.view = target->view;
        imported.format = colorFormat;
        imported.width = req.width;
        imported.height = req.height;
        imported.usage = target->desc.usage;
        imported.initial = {VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE};
        imported.final = {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
        const ImageHandle color = graph.importImage("target", imported);
        AovTargets aov;
        if (req.aov) {
            imported.format = VK_FORMAT_R32G32B32A32_SFLOAT;
            imported.image = aovImages[0].image;
            imported.view = aovImages[0].view;
            imported.usage = aovImages[0].desc.usage;
            aov.position = graph.importImage("aov.position", imported);
            imported.image = aovImages[1].image;
            imported.view = aovImages[1].view;
            aov.normalVisibility = graph.importImage("aov.normal_v", imported);
        }
        const ForwardOutputs out =
            (*renderer)->addPasses(graph, color, view, scene.lights[req.light], req.shadows, req.aov ? &aov : nullptr);
        result.view = out.view;
        result.proj = out.proj;
        result.origin = out.origin;
        result.shadowReason = out.shadowReason;
        if (auto c = graph.compile(); !c) return std::unexpected(c.error());
        Result<void> recorded;
        auto submitted = dev.submitAndWait([&](VkCommandBuffer cmd) {
            recorded = graph.execute(cmd);
            if (recorded && f + 1 == std::max(req.frames, 1u)) {
                recordImageReadback(ctx, cmd, target->image, colorFormat, req.width, req.height, 0, *readback);
                for (int i = 0; req.aov && i < 2; ++i)
                    recordImageReadback(ctx, cmd, aovImages[i].image, VK_FORMAT_R32G32B32A32_SFLOAT, req.width,
                                        req.height, 0, aovReadback[i]);
            }
        });
        if (!recorded) return std::unexpected(recorded.error());
        if (!submitted) return std::unexpected(submitted.error());
        double total = 0;
        for (const PassTiming& t : graph.readTimings()) {
            samples[t.pass].push_back(t.ms);
            total += t.ms;
        }
        frameTotals.push_back(total);
    }
    if (auto inv = invalidateBuffer(ctx, *readback); !inv) return std::unexpected(inv.error());
    result.linear.width = req.width;
    result.linear.height = req.height;
    result.linear.pixels.resize(size_t(req.width) * req.height * 4);
    std::memcpy(result.linear.pixels.data(), readback->mapped, result.linear.pixels.size());
    if (req.aov) {
        result.aov.width = req.width;
        result.aov.height = req.height;
        for (int i = 0; i < 2; ++i) {
            if (auto inv = invalidateBuffer(ctx, aovReadback[i]); !inv) return std::unexpected(inv.error());
            std::vector<float>& dst = i == 0 ? result.aov.position : result.aov.normalVisibility;
            dst.resize(size_t(req.width) * req.height * 4);
            std::memcpy(dst.data(), aovReadback[i].mapped, dst.size() * sizeof(float));
        }
        // Back to world space in double: camera-relative P plus the origin, where covered.
        for (size_t p = 0; p < result.aov.position.size(); p += 4) {
            if (result.aov.position[p + 3] == 0.0f) continue;
            for (int c = 0; c < 3; ++c)
                result.aov.position[p + size_t(c)] = float(double(result.aov.position[p + size_t(c)]) + result.origin[c]);
        }
    }
    for (auto& [pass, v] : samples) result.medianMs[pass] = median(v);
    result.frameMs = median(frameTotals);
    result.graphDot = graph.dumpDot();
    result.graphText = graph.dumpText();
    result.stats = graph.stats();
    return result;
}

Rgba8Image encodeSrgb(const Rgba8Image& linear) {
    Rgba8Image out = linear;
    uint8_t table[256];
    for (int i = 0; i < 256; ++i) {
        const double c = i / 255.0;
        const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
        table[i] = static_cast<uint8_t>(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
    }
    for (size_t i = 0; i < out.pixels.size(); ++i)
        if (i % 4 != 3) out.pixels[i] = table[out.pixels[i]];
    return out;
}

}  // namespace penumbra::tools
