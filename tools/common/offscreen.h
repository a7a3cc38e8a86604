// Offscreen rendering for tools and tests: a standalone device, Penumbra's forward renderer, an
// imported colour target and a readback, driven through one RenderGraph for N frames.
#pragma once

#include "image_io.h"

#include <penumbra/forward.h>
#include <penumbra/graph.h>
#include <penumbra/standalone.h>

#include <map>
#include <memory>
#include <string>

namespace penumbra::tools {

struct RenderRequest {
    uint32_t width = 960, height = 540;
    uint32_t frames = 1;
    uint32_t light = 0;
    uint32_t camera = 0;
    ShadowSettings shadows{};
    bool timing = false;
};

struct RenderResult {
    Rgba8Image linear;                        // the colour target as rendered (linear RGB)
    std::map<std::string, double> medianMs;   // per pass, over the frames rendered
    double frameMs = 0;                       // median of the per-frame sum
    std::string graphDot, graphText;
    GraphStats stats{};
    glm::mat4 clipFromWorld{1.0f};
};

class Offscreen {
public:
    static Result<std::unique_ptr<Offscreen>> create(const StandaloneOptions& options);
    ~Offscreen();

    StandaloneDevice& device() { return *device_; }
    Result<RenderResult> render(const Scene& scene, const RenderRequest& request);

private:
    Offscreen() = default;
    std::unique_ptr<StandaloneDevice> device_;
};

// Renders `scene` on `device` (tests pass their own validated device).
Result<RenderResult> renderOffscreen(StandaloneDevice& device, const Scene& scene, const RenderRequest& request);

// Linear RGB -> sRGB-encoded 8-bit, for PNG previews.
Rgba8Image encodeSrgb(const Rgba8Image& linear);

}  // namespace penumbra::tools
