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
    auto renderer = ForwardRenderer::create(ctx, {colorFormat, VK_FORMAT_D32_SFLOAT, 2});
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
        Image& image;
        Buffer& buffer;
        ~Cleanup() {
            destroyImage(ctx, image);
            destroyBuffer(ctx, buffer);
        }
    } cleanup{ctx, *target, *readback};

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
    RenderResult result;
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
        const ForwardOutputs out = (*renderer)->addPasses(graph, color, view, scene.lights[req.light], req.shadows);
        result.clipFromWorld = out.clipFromWorld;
        if (auto c = graph.compile(); !c) return std::unexpected(c.error());
        Result<void> recorded;
        auto submitted = dev.submitAndWait([&](VkCommandBuffer cmd) {
            recorded = graph.execute(cmd);
            if (recorded && f + 1 == std::max(req.frames, 1u))
                recordImageReadback(ctx, cmd, target->image, colorFormat, req.width, req.height, 0, *readback);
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
