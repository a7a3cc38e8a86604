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
    bool aov = false;       // also read back the AOV targets (contracts/aov.md)
    float exposure = 0.0f;  // 0: automatic (the selected light gives about 1 at the scene's centre)
};

// The per-pixel AOVs as the main pass wrote them, row 0 at the top, RGBA32F each.
struct AovImages {
    uint32_t width = 0, height = 0;
    std::vector<float> position;          // xyz world (origin added back, in double), w coverage A
    std::vector<float> normalVisibility;  // xyz geometric normal facing the camera, w V
};

struct RenderResult {
    Rgba8Image linear;                        // the colour target as rendered (linear RGB)
    std::map<std::string, double> medianMs;   // per pass, over the frames rendered
    double frameMs = 0;                       // median of the per-frame sum
    std::string graphDot, graphText;
    GraphStats stats{};
    AovImages aov;                            // filled when RenderRequest::aov
    glm::dmat4 view{1.0}, proj{1.0};          // camera matrices used, world space
    glm::dvec3 origin{0.0};                   // camera-relative space origin
    std::string shadowReason;
    float exposure = 1.0f;
};

// The exposure renderOffscreen() picks when none is asked for: 0.8 over the illuminance the light
// gives at the scene's centre (lux for the sun, candela / d^2 for point and spot lights).
float autoExposure(const Scene& scene, const Light& light);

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
