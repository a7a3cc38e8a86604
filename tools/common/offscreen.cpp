#include "offscreen.h"

#include <optional>

#include <tuple>

#include <penumbra/resources.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace penumbra::tools {

Result<std::unique_ptr<Offscreen>> Offscreen::create(const StandaloneOptions& options) {
    auto device = StandaloneDevice::create(options);
    if (!device) return penumbra::Unexpected(device.error());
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
constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kAovFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
}  // namespace

Result<RenderResult> Offscreen::render(const Scene& scene, const RenderRequest& req) {
    return renderOffscreen(*device_, scene, req);
}

std::vector<Light> lightsBeside(const Scene& scene, uint32_t selected, size_t max) {
    std::vector<Light> out;
    for (size_t i = 0; i < scene.lights.size() && out.size() < max; ++i)
        if (i != selected) out.push_back(scene.lights[i]);
    return out;
}

float autoExposure(const Scene& scene, const Light& light, const std::vector<Light>& more) {
    const glm::dvec3 centre = scene.worldBounds().center();
    auto illuminance = [&](const Light& l) {
        if (l.type == LightType::Directional) return double(l.intensity);
        const double d = std::max(glm::length(centre - l.position), 0.1);
        return double(l.intensity) / (d * d);
    };
    double lux = illuminance(light);
    for (const Light& l : more) lux += illuminance(l);
    return lux > 0 ? float(0.8 / lux) : 1.0f;
}

Result<std::unique_ptr<FrameRenderer>> FrameRenderer::create(StandaloneDevice& dev, const Scene& scene, uint32_t width,
                                                             uint32_t height, bool aov, bool timing, VkFormat mainDepth,
                                                             const RenderRequest* request, bool reversedDepth) {
    if (width == 0 || height == 0 || width > 16384 || height > 16384)
        return makeError(Errc::InvalidArgument, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                                                    " is outside 1..16384");
    const Context& ctx = dev.context();
    std::unique_ptr<FrameRenderer> f(new FrameRenderer(dev));
    f->width_ = width;
    f->height_ = height;
    f->aov_ = aov;
    ForwardRendererInfo info;
    info.colorFormat = kColorFormat;
    info.depthFormat = mainDepth;
    info.aov = aov;
    info.reversedDepth = reversedDepth;
    info.mergeStaticCasters = !request || request->mergeStaticCasters;
    f->lightList_ = !request || request->lightList;
    f->listAovLight_ = request && request->listSelectedLight;
    if (request) info.shadowAtlas.format = request->shadows.format;  // the atlas in the maps' format
    info.shadowAtlas.staticCache = !request || request->staticShadowCache;
    info.toneMapper = request ? request->toneMapper : ToneMapper::None;
    auto renderer = ForwardRenderer::create(ctx, info);
    if (!renderer) return penumbra::Unexpected(renderer.error());
    f->renderer_ = std::move(*renderer);
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    auto target = createImage(ctx, {kColorFormat, width, height, 1, 1, false, usage}, "offscreen.color");
    if (!target) return penumbra::Unexpected(target.error());
    f->target_ = *target;
    auto readback = createBuffer(ctx, VkDeviceSize(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                 MemoryUsage::Readback, "offscreen.readback");
    if (!readback) return penumbra::Unexpected(readback.error());
    f->readback_ = *readback;
    for (int i = 0; aov && i < 2; ++i) {
        // Sampled too: the virtual shadow map's mask reads them (ForwardFrame::virtualShadows).
        auto img = createImage(ctx, {kAovFormat, width, height, 1, 1, false, usage | VK_IMAGE_USAGE_SAMPLED_BIT},
                               i == 0 ? "offscreen.aov.position" : "offscreen.aov.normal_v");
        if (!img) return penumbra::Unexpected(img.error());
        f->aovImages_[i] = *img;
        auto buf = createBuffer(ctx, VkDeviceSize(width) * height * 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                MemoryUsage::Readback, "offscreen.aov.readback");
        if (!buf) return penumbra::Unexpected(buf.error());
        f->aovReadback_[i] = *buf;
    }
    if (request) f->virtualShadows_ = request->virtualShadows;
    f->virtualMask_ = f->virtualShadows_ && aov && request->virtualMask;
    f->virtualPoolInAtlas_ = f->virtualShadows_ && request->virtualPoolInAtlas;
    if (f->virtualMask_) {
        auto buf = createBuffer(ctx, VkDeviceSize(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback,
                                "offscreen.virtual_mask.readback");
        if (!buf) return penumbra::Unexpected(buf.error());
        f->virtualReadback_ = *buf;
    }
    if (auto up = f->uploadScene(scene, request); !up) return penumbra::Unexpected(up.error());
    GraphOptions graphOptions;
    graphOptions.timing = timing;
    f->graph_ = std::make_unique<RenderGraph>(&ctx, graphOptions);
    return f;
}

namespace {
// The moves that take `from` to `to` when they differ only in dynamic instances' transforms;
// nullopt when anything else differs (then the scene must be uploaded).
std::optional<std::vector<ForwardRenderer::InstanceMove>> dynamicMoves(const Scene& from, const Scene& to) {
    if (from.instances.size() != to.instances.size() || from.meshes.size() != to.meshes.size() ||
        from.materials.size() != to.materials.size())
        return std::nullopt;
    std::vector<ForwardRenderer::InstanceMove> moves;
    for (size_t i = 0; i < to.instances.size(); ++i) {
        const MeshInstance &a = from.instances[i], &b = to.instances[i];
        if (a.mesh != b.mesh || a.material != b.material || a.dynamic != b.dynamic || a.castsShadow != b.castsShadow ||
            a.receiver != b.receiver || a.lightmapped != b.lightmapped)
            return std::nullopt;
        if (a.worldFromObject == b.worldFromObject) continue;
        if (!b.dynamic || b.receiver) return std::nullopt;
        moves.push_back({uint32_t(i), b.worldFromObject});
    }
    for (size_t m = 0; m < to.meshes.size(); ++m)
        if (from.meshes[m].positions != to.meshes[m].positions || from.meshes[m].indices != to.meshes[m].indices) return std::nullopt;
    return moves;
}
}  // namespace

Result<void> FrameRenderer::uploadScene(const Scene& scene, const RenderRequest* request) {
    lastMoved_ = false;
    if (auto moves = dynamicMoves(uploaded_, scene); moves && !(request && request->lightMapTexels)) {
        if (auto moved = renderer_->moveInstances(*moves); !moved) return moved;
        uploaded_ = scene;
        lastMoved_ = true;
        return {};
    }
    Result<void> uploaded;
    if (auto up = device_.submitAndWait([&](VkCommandBuffer cmd) {
            uploaded = renderer_->upload(cmd, scene);
            if (uploaded && request && request->lightMapTexels)
                uploaded = renderer_->uploadLightMap(cmd, request->lightMapWidth, request->lightMapHeight, *request->lightMapTexels);
        });
        !up)
        return up;
    renderer_->releaseUploads();
    if (uploaded) uploaded_ = scene;
    return uploaded;
}

bool poseChanged(const Scene& a, const Scene& b) {
    if (a.instances.size() != b.instances.size() || a.meshes.size() != b.meshes.size()) return true;
    for (size_t i = 0; i < a.instances.size(); ++i)
        if (a.instances[i].worldFromObject != b.instances[i].worldFromObject) return true;
    // Skinned and morphed meshes change their vertices, not their transforms.
    for (size_t m = 0; m < a.meshes.size(); ++m)
        if (a.meshes[m].positions != b.meshes[m].positions || a.meshes[m].normals != b.meshes[m].normals ||
            a.meshes[m].indices != b.meshes[m].indices)
            return true;
    return false;
}

FrameShadowLog shadowLogOf(const ForwardOutputs& out, const RenderGraph& graph) {
    FrameShadowLog log;
    log.atlas = out.atlas;
    for (size_t k = 0; k < out.lights.size(); ++k) {
        log.mapped.push_back(out.lights[k].plan.rendered);
        log.cached.push_back(out.lights[k].cached);
        log.inAtlas.push_back(out.lights[k].inAtlas);
        log.tiles.push_back(out.lights[k].tiles);
        const std::string prefix = k == 0 ? std::string("shadow.") : "shadow" + std::to_string(k) + ".";
        uint32_t passes = 0;
        if (out.lights[k].inAtlas) {  // its tiles, drawn in the one atlas pass
            passes = out.lights[k].cached || !out.lights[k].plan.rendered ? 0 : out.lights[k].atlasTiles;
        } else {
            for (uint32_t p : graph.order())
                passes += graph.passName(p).rfind(prefix, 0) == 0 && graph.passName(p).rfind("shadow.atlas", 0) != 0;
        }
        log.lightPasses.push_back(passes);
    }
    return log;
}

FrameRenderer::~FrameRenderer() {
    const Context& ctx = device_.context();
    graph_.reset();
    renderer_.reset();
    destroyImage(ctx, target_);
    destroyBuffer(ctx, readback_);
    for (int i = 0; i < 2; ++i) {
        destroyImage(ctx, aovImages_[i]);
        destroyBuffer(ctx, aovReadback_[i]);
    }
    destroyBuffer(ctx, virtualReadback_);
}

Result<ForwardOutputs> FrameRenderer::record(VkCommandBuffer cmd, const FrameView& view, const Light& light,
                                             const ShadowSettings& shadows, bool readback,
                                             const std::function<void(RenderGraph&, const ForwardOutputs&)>& beforeCompile,
                                             const PlanarSettings& planar, const LightMapSettings& lightMap,
                                             std::span<const Light> moreLights) {
    const Context& ctx = device_.context();
    RenderGraph& graph = *graph_;
    graph.reset();
    ImportedImageDesc imported;
    imported.image = target_.image;
    imported.view = target_.view;
    imported.format = kColorFormat;
    imported.width = width_;
    imported.height = height_;
    imported.usage = target_.desc.usage;
    imported.initial = {VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE};
    imported.final = {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
    const ImageHandle color = graph.importImage("target", imported);
    AovTargets aov;
    if (aov_) {
        imported.format = kAovFormat;
        imported.usage = aovImages_[0].desc.usage;
        imported.image = aovImages_[0].image;
        imported.view = aovImages_[0].view;
        aov.position = graph.importImage("aov.position", imported);
        imported.image = aovImages_[1].image;
        imported.view = aovImages_[1].view;
        aov.normalVisibility = graph.importImage("aov.normal_v", imported);
    }
    std::vector<Light> lights{light};
    lights.insert(lights.end(), moreLights.begin(), moreLights.end());
    // The pipelines this frame's settings need, made before its recording (once per change of
    // settings: the window changes filters between frames).
    const std::tuple<int, bool, bool, size_t> wanted{shaderFilterCode(shadows.filter, shadows.shaderBilinear, true),
                                                      shadows.cascadeDither, planar.enabled, lights.size()};
    if (wanted != prepared_) {
        ForwardPrepareInfo prepare;
        prepare.shadows = {shadows};
        prepare.lights = std::max<size_t>(lights.size(), listAovLight_ ? 2 : 1);  // a listed AOV light needs the list's pipelines
        prepare.planar = planar.enabled;
        prepare.virtualShadows = virtualShadows_.has_value();
        if (auto ok = renderer_->prepare(prepare); !ok) return penumbra::Unexpected(ok.error());
        prepared_ = wanted;
    }
    ForwardFrame frame;
    frame.color = color;
    if (aov_) frame.aov = aov;
    frame.view = view;
    frame.lights = lights;
    frame.shadows = shadows;
    frame.planar = planar;
    frame.lightMap = lightMap;
    frame.lightList = lightList_;
    frame.listAovLight = listAovLight_;
    frame.virtualShadows = virtualShadows_;
    frame.virtualMask = virtualMask_;
    frame.virtualPoolInAtlas = virtualPoolInAtlas_;
    auto added = renderer_->addPasses(graph, frame);
    if (!added) return penumbra::Unexpected(added.error());
    const ForwardOutputs& out = *added;
    if (beforeCompile) beforeCompile(graph, out);
    if (readback && out.virtualMask.valid()) {
        graph.addPass(
            "readback.virtual_mask",
            [&](PassBuilder& b) {
                b.read(out.virtualMask, ImageRead::TransferSrc);
                b.sideEffect();
            },
            [this, mask = out.virtualMask](PassContext& pc) {
                recordImageReadback(pc.context(), pc.cmd(), pc.image(mask), VK_FORMAT_R32_SFLOAT, width_, height_, 0, virtualReadback_);
            });
    }
    if (auto c = graph.compile(); !c) {
        renderer_->discardFrame();
        return penumbra::Unexpected(c.error());
    }
    if (auto e = graph.execute(cmd); !e) {
        renderer_->discardFrame();
        return penumbra::Unexpected(e.error());
    }
    if (readback) {
        recordImageReadback(ctx, cmd, target_.image, kColorFormat, width_, height_, 0, readback_);
        for (int i = 0; aov_ && i < 2; ++i)
            recordImageReadback(ctx, cmd, aovImages_[i].image, kAovFormat, width_, height_, 0, aovReadback_[i]);
    }
    return out;
}

Result<void> FrameRenderer::readPixels(RenderResult& result, const glm::dvec3& origin) {
    const Context& ctx = device_.context();
    if (auto inv = invalidateBuffer(ctx, readback_); !inv) return inv;
    result.linear.width = width_;
    result.linear.height = height_;
    result.linear.pixels.resize(size_t(width_) * height_ * 4);
    std::memcpy(result.linear.pixels.data(), readback_.mapped, result.linear.pixels.size());
    if (!aov_) return {};
    if (virtualMask_) {
        if (auto inv = invalidateBuffer(ctx, virtualReadback_); !inv) return inv;
        result.virtualMask.resize(size_t(width_) * height_);
        std::memcpy(result.virtualMask.data(), virtualReadback_.mapped, result.virtualMask.size() * sizeof(float));
    }
    result.aov.width = width_;
    result.aov.height = height_;
    for (int i = 0; i < 2; ++i) {
        if (auto inv = invalidateBuffer(ctx, aovReadback_[i]); !inv) return inv;
        std::vector<float>& dst = i == 0 ? result.aov.position : result.aov.normalVisibility;
        dst.resize(size_t(width_) * height_ * 4);
        std::memcpy(dst.data(), aovReadback_[i].mapped, dst.size() * sizeof(float));
    }
    // Back to world space in double: camera-relative P plus the origin, where covered.
    result.aov.relative = result.aov.position;
    result.aov.origin = origin;
    for (size_t p = 0; p < result.aov.position.size(); p += 4) {
        if (result.aov.position[p + 3] == 0.0f) continue;
        for (int c = 0; c < 3; ++c)
            result.aov.position[p + size_t(c)] = float(double(result.aov.position[p + size_t(c)]) + origin[c]);
    }
    return {};
}

Result<RenderResult> renderOffscreen(StandaloneDevice& dev, const Scene& scene, const RenderRequest& req) {
    if (req.light >= scene.lights.size())
        return makeError(Errc::InvalidArgument, "light index " + std::to_string(req.light) + " is out of range (scene '" +
                                                    scene.name + "' has " + std::to_string(scene.lights.size()) + ")");
    if (req.camera >= scene.cameras.size())
        return makeError(Errc::InvalidArgument, "camera index " + std::to_string(req.camera) + " is out of range (scene '" +
                                                    scene.name + "' has " + std::to_string(scene.cameras.size()) + ")");
    auto frames = FrameRenderer::create(dev, scene, req.width, req.height, req.aov, req.timing, req.mainDepth, &req, req.reversedDepth);
    if (!frames) return penumbra::Unexpected(frames.error());
    FrameView view;
    view.camera = scene.cameras[req.camera];
    view.matrices = req.matrices;
    view.width = req.width;
    view.height = req.height;
    view.exposure = req.exposure > 0 ? req.exposure : autoExposure(scene, scene.lights[req.light], req.moreLights);
    RenderResult result;
    result.exposure = view.exposure;
    std::map<std::string, std::vector<double>> samples;
    std::vector<double> frameTotals, cpuTimes;
    const uint32_t count = std::max(req.frames, 1u);
    Scene posed;  // the animated scene's pose of this frame (frame 0: `scene` itself)
    const Scene* current = &scene;
    std::vector<Light> moreLights = req.moreLights;
    for (uint32_t f = 0; f < count; ++f) {
        bool uploaded = f == 0, moved = false;
        if (req.poseAt && f > 0) {
            auto next = req.poseAt(req.startTime + double(f) * req.frameSeconds);
            if (!next) return penumbra::Unexpected(next.error());
            if (poseChanged(*current, *next)) {
                if (auto up = (*frames)->uploadScene(*next, &req); !up) return penumbra::Unexpected(up.error());
                moved = (*frames)->lastUploadMoved();
                uploaded = !moved;
            }
            posed = std::move(*next);
            current = &posed;
            // The same lights as asked for, in their new poses.
            if (!req.moreLights.empty()) moreLights = lightsBeside(posed, req.light, req.moreLights.size());
        }
        Result<ForwardOutputs> out;
        auto submitted = dev.submitAndWait(
            [&](VkCommandBuffer cmd) {
                const auto t0 = std::chrono::steady_clock::now();
                out = (*frames)->record(cmd, view, current->lights[req.light], req.shadows, f + 1 == count, {}, req.planar,
                                        req.lightMap, moreLights);
                cpuTimes.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            });
        if (!out) return penumbra::Unexpected(out.error());
        if (!submitted) return penumbra::Unexpected(submitted.error());
        result.view = out->view;
        result.proj = out->proj;
        result.origin = out->origin;
        result.shadow = out->lights[0].plan;
        result.moreShadows.clear();
        for (size_t l = 1; l < out->lights.size(); ++l) result.moreShadows.push_back(out->lights[l].plan);
        result.shadowCached = out->lights[0].cached;
        result.shadowBytes = (*frames)->renderer().cachedShadowBytes();
        FrameShadowLog log = shadowLogOf(*out, (*frames)->graph());
        log.time = req.poseAt ? req.startTime + double(f) * req.frameSeconds : 0.0;
        log.uploaded = uploaded;
        log.moved = moved;
        log.mainDrawCalls = (*frames)->renderer().mainPassDrawCalls();
        log.lightDrawCalls = (*frames)->renderer().lightPassDrawCalls();
        log.virtualStats = out->virtualStats;
        log.virtualResolutionBias = out->virtualResolutionBias;
        log.virtualPoolBlock = out->virtualPoolBlock;
        result.frameLog.push_back(std::move(log));
        double total = 0;
        for (const PassTiming& t : (*frames)->timings()) {
            samples[t.pass].push_back(t.ms);
            total += t.ms;
            if (t.pass.rfind("shadow", 0) == 0) result.frameLog.back().lightMs += t.ms;
        }
        frameTotals.push_back(total);
    }
    if (auto r = (*frames)->readPixels(result, result.origin); !r) return penumbra::Unexpected(r.error());
    for (auto& [pass, v] : samples) result.medianMs[pass] = median(v);
    result.frameMs = median(frameTotals);
    result.cpuMs = median(cpuTimes);
    RenderGraph& graph = (*frames)->graph();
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
