// penumbra/shadows.h: shadow-map planning (Williams 1978): which lights get a map, at what size,
// through which projections, and the uniform block the main pass samples them with.
// planShadow() is pure CPU work in double precision: tests and hosts can call it directly.
//
// Lights: directional (orthographic, fitted to what the view can see, texel-snapped, optional
// cascades with the practical split scheme and blended transitions, depth clamp for casters in
// front), spot (perspective from the cone), point (a cube map: six 90-degree faces in Vulkan's
// cube-face order +X -X +Y -Y +Z -Z, the lecture's "shadow environment z-buffer").
// Bias, all stated per map: raster constant (units of the format's minimum depth step) and slope
// (vkCmdSetDepthBias), plus a receiver normal offset in texels of the map's world size there.
//
// Ownership: plain values. Threads: any; no shared state.
// Failure: planShadow() never fails: a light that gets no map says why in ShadowPlan::reason.
// Out-of-range knobs are precondition failures (PENUMBRA_CHECK) listed with each field.
#pragma once

#include <penumbra/scene.h>

#include <vulkan/vulkan_core.h>

#include <array>
#include <cstddef>
#include <string>

namespace penumbra {

enum class ShadowFilter {
    Hard,      // one compare, nearest
    Bilinear,  // 2x2 PCF: the comparison sampler's linear filter, or 4 compares in the shader
    Box,       // N x N nearest compares, N = pcfSize (3, 5, 7)
    Poisson,   // a Vogel disk of poissonTaps bilinear compares, rotated per pixel
    Pcss,      // percentage-closer soft shadows from the light's radius or angular radius
    // Moment shadow maps (Peters and Klein 2015, Hamburger 4MSM): after the light pass, the map's
    // depths become four moments (u, u^2, u^3, u^4 of centred linear depth u = 2z - 1, 32-bit
    // float), blurred by a separable box of 2 * momentBlurTexels + 1 moment texels; the main pass
    // reads them with one bilinear tap and bounds the occluded fraction from them. Maps of their
    // own (directional, spot) only: a point light's cube and an atlas tile are read with the 2x2
    // compare instead. It needs ShadowPass::supportsMoments(); the moment image costs 16 bytes a
    // texel beside the map (4 a map texel at half resolution, momentDownsample 2).
    Moments,
};
const char* shadowFilterName(ShadowFilter filter);  // "hard", "pcf", "box", "poisson", "pcss", "moments"

struct ShadowSettings {
    bool enabled = true;
    uint32_t resolution = 2048;       // texels per side of each face or cascade, 16..16384
    VkFormat format = VK_FORMAT_D32_SFLOAT;  // or VK_FORMAT_D16_UNORM
    float biasConstant = 0.0f;        // raster depth bias, minimum depth steps of the format
    float biasSlope = 1.5f;           // raster slope bias factor
    float normalOffsetTexels = 0.5f;  // receiver offset along N, in texels of world size there
    float strength = 1.0f;            // 0: no darkening, 1: full
    glm::vec3 color{0.0f};            // the colour full shadow tints the direct light to
    ShadowFilter filter = ShadowFilter::Bilinear;
    bool shaderBilinear = false;      // Bilinear in the shader even where the sampler could do it
    uint32_t pcfSize = 3;             // Box: 3, 5 or 7
    uint32_t poissonTaps = 16;        // Poisson: 4..64
    float poissonRadiusTexels = 2.0f;
    uint32_t pcssBlockerTaps = 16;    // Pcss: blocker search taps, 4..64
    uint32_t pcssFilterTaps = 32;     // Pcss: filter taps, 4..64
    float pcssMaxRadiusTexels = 32.0f;
    uint32_t momentBlurTexels = 2;    // Moments: the box blur's radius, 0..16 moment texels (0: bilinear only)
    uint32_t momentDownsample = 1;    // Moments: 1, or 2 for moments at half the map's resolution (each the 2x2 depths' mean)
    float momentBias = 3e-7f;         // Moments: pull toward a safe moment vector, 0..0.1 (more: steadier, leaks more light)
    float momentBleedReduction = 0.0f;  // Moments: visibility below it is cut to 0 (light bleeding), 0..0.9
    uint32_t cascades = 0;            // directional: 0 chooses 1..4 from the view's depth range
    float cascadeLambda = 0.75f;      // practical split: 0 uniform, 1 logarithmic (0..1)
    float cascadeBlend = 0.1f;        // fraction of each cascade blended into the next, 0..0.5
    // The blend band dithered: each pixel in it reads one cascade, the next with probability the
    // blend weight (interleaved gradient noise on the pixel), so one lookup instead of two, at the
    // price of noise in the band (docs/shadow-maps.md, "Cascades").
    bool cascadeDither = false;
    float maxDistance = 0.0f;         // directional: shadow distance from the camera, 0 = far plane
    float texelsPerPixel = 0.0f;      // > 0: bound the resolution by the light's screen coverage
    bool cache = true;                // keep maps whose light, casters and frustum are unchanged
    // How often a map whose contents changed is drawn again (ShadowPass): 1, whenever it changes;
    // N > 1, at most every N frames, the frames between sampling the last map drawn with the plan
    // it was drawn with (shadows lag moving casters and lights by up to N - 1 frames); 0, only on
    // ShadowLightRequest::refresh (on demand). A new or resized map, or a cube face that comes
    // into view, is drawn at once whatever this says.
    uint32_t updateEveryFrames = 1;
    // Point lights: a cube face whose frustum (widened by the filter's reach) holds no receiver in
    // view gets no light pass; its texels are left as they were and never read. Off: all six.
    bool cullCubeFaces = true;
    // TEST ONLY, never set it in a product: slides every 2D-map lookup (directional cascades,
    // spot) by this many texels in the map's u and v, as a wrong texel-centre convention would.
    // The accuracy tests inject it to prove they see a half-texel error (docs/testing.md). It
    // changes only the main pass's ShadowUniforms::clipFromWorld; cube maps ignore it.
    glm::vec2 testLookupShiftTexels{0.0f};
    friend bool operator==(const ShadowSettings&, const ShadowSettings&) = default;
};

// The view the shadows are planned for: the host's own camera matrices, exactly as it renders with
// them. Any projection works: perspective or orthographic, reversed-Z, an infinite far plane,
// sub-pixel jitter, an asymmetric (off-axis) frustum. Cascades are fitted to this frustum.
struct ShadowView {
    glm::dmat4 viewFromWorld{1.0};  // right-handed: the camera looks down its -z
    glm::dmat4 clipFromView{1.0};   // Vulkan clip space (depth 0..1 in either direction, y down)
    uint32_t width = 0, height = 0; // the viewport the view is drawn into, pixels
    // Where shadows end when the projection's far plane is infinite (or farther): 0 takes the
    // farthest receiver. ShadowSettings::maxDistance bounds it further.
    double maxShadowDistance = 0.0;
    friend bool operator==(const ShadowView&, const ShadowView&) = default;
};

// A Camera as a ShadowView (projectionMatrix() and viewMatrix()).
ShadowView shadowView(const Camera& camera, uint32_t width, uint32_t height);

// What the planner derives from a ShadowView, in world space and metres (double).
struct ViewFrustum {
    glm::dvec3 position{0.0};   // the eye (perspective), or the view origin (orthographic)
    glm::dvec3 forward{0.0, 0.0, -1.0};
    double nearDistance = 0.0;  // view depths (along forward) of the near and far planes;
    double farDistance = 0.0;   // farDistance is +infinity for an infinite projection
    bool orthographic = false;
    // World corners of the frustum between view depths d0 and d1 (finite): 0-3 at d0, 4-7 at d1.
    std::array<glm::dvec3, 8> slice(double d0, double d1) const;
    glm::dmat4 worldFromView{1.0}, viewFromClip{1.0};
};
ViewFrustum viewFrustum(const ShadowView& view);

// What the planner sees of the scene: bounds of the shadow casters and of everything drawn.
struct ShadowScene {
    Bounds casters;
    Bounds receivers;
    friend bool operator==(const ShadowScene&, const ShadowScene&) = default;
};

struct ShadowPlan {
    bool rendered = false;   // false: no pass and no memory for this light
    std::string reason;      // why it got, or did not get, a map
    LightType type = LightType::Directional;
    uint32_t resolution = 0;
    uint32_t layers = 0;     // cascades (directional), 1 (spot), 6 (point)
    std::array<glm::dmat4, 6> clipFromWorld{};  // per layer, world space, Vulkan clip (depth 0..1)
    std::array<glm::dmat4, 6> viewFromWorld{};  // light view per layer (right-handed, looks down -z)
    std::array<double, 4> splits{};             // directional: far view distance of each cascade
    std::array<double, 6> texelWorld{};         // ortho: world size of a texel; perspective: at distance 1
    std::array<double, 6> depthRange{};         // ortho: far - near of each layer (world units)
    double nearPlane = 0, farPlane = 0;         // perspective (spot, point)
    // The light pass clamps depth (casters in front of the near plane are drawn at it): only a
    // spot or point light some of whose casters' bounds (ShadowScene::casters) lie nearer than
    // the near plane, and only where the device clamps; a directional map's depth range holds
    // every caster. Casters outside ShadowScene::casters are not provided for.
    bool depthClamp = false;
    // Point: bit f set when cube face f (+X, -X, +Y, -Y, +Z, -Z) gets its light pass
    // (ShadowSettings::cullCubeFaces); the other layers are never sampled. Others: every layer.
    uint32_t faceMask = 0x3f;
};

// std140 mirror of `PenumbraShadow` in shaders/include/penumbra_shadow.glsl: what a main pass
// needs to sample a planned map. Camera-relative: positions are world minus `origin`.
struct ShadowUniforms {
    glm::mat4 clipFromWorld[6];
    glm::vec4 splits;
    glm::vec4 texelWorld[2];
    glm::vec4 depthRange[2];
    glm::vec4 params;       // strength, normal offset (texels), filter, resolution
    glm::vec4 kernel;       // box size / disk taps, disk radius, pcss blocker taps, pcss filter taps
                            // (Moments: moment bias, bleed reduction, blur radius, downsample)
    glm::vec4 layout;       // layers, cascade blend, near, far
    glm::vec4 light;        // camera-relative position, light size
    glm::vec4 color;        // shadow colour, pcss max radius
    glm::vec4 viewForward;  // camera forward, 1 ortho / 0 perspective
};
// The std140 offsets of PenumbraShadow (penumbra_shadow_types.glsl), by the std140 rules: a mat4
// array at 0, then 16-byte vec4s. glsl.contract.reflection checks them against the SPIR-V.
static_assert(offsetof(ShadowUniforms, clipFromWorld) == 0);
static_assert(offsetof(ShadowUniforms, splits) == 384);
static_assert(offsetof(ShadowUniforms, texelWorld) == 400);
static_assert(offsetof(ShadowUniforms, depthRange) == 432);
static_assert(offsetof(ShadowUniforms, params) == 464);
static_assert(offsetof(ShadowUniforms, kernel) == 480);
static_assert(offsetof(ShadowUniforms, layout) == 496);
static_assert(offsetof(ShadowUniforms, light) == 512);
static_assert(offsetof(ShadowUniforms, color) == 528);
static_assert(offsetof(ShadowUniforms, viewForward) == 544);
static_assert(sizeof(ShadowUniforms) == 560);

// Fills the uniforms for `plan` (strength 0 when the plan has no map). `hardwareBilinear`: the
// comparison sampler filters linearly, so ShadowFilter::Bilinear needs no shader taps. Positions
// are relative to the view's position (ViewFrustum::position), as the main pass renders them.
ShadowUniforms makeShadowUniforms(const ShadowPlan& plan, const ShadowSettings& settings, const Light& light,
                                  const ShadowView& view, bool hardwareBilinear);
ShadowUniforms makeShadowUniforms(const ShadowPlan& plan, const ShadowSettings& settings, const Light& light,
                                  const Camera& camera, bool hardwareBilinear);

// The filter code the shader runs (PENUMBRA_FILTER_* in penumbra_shadow.glsl).
int shaderFilterCode(ShadowFilter filter, bool shaderBilinear, bool hardwareBilinear);

// Plans the map of `light` for a view. `depthClamp` says whether the light pass may clamp depth.
ShadowPlan planShadow(const Light& light, const ShadowScene& scene, const ShadowView& view,
                      const ShadowSettings& settings, bool depthClamp);
// The same for a penumbra::Camera (shadowView(camera, viewWidth, viewHeight)).
ShadowPlan planShadow(const Light& light, const ShadowScene& scene, const Camera& camera, uint32_t viewWidth,
                      uint32_t viewHeight, const ShadowSettings& settings, bool depthClamp);

// Vulkan cube-face order: +X -X +Y -Y +Z -Z. The view of face `face` of a cube map at `position`
// as a cube sampler reads it (forward and up per the Vulkan spec's cube-map face selection).
glm::dmat4 cubeFaceView(const glm::dvec3& position, uint32_t face);

// The number of cascades a depth range needs when ShadowSettings::cascades is 0: one per factor
// of 8 in far/near beyond the first, 1..4.
uint32_t chooseCascadeCount(double nearPlane, double farPlane);

// The practical split scheme (Zhang et al. 2006): lambda * logarithmic + (1 - lambda) * uniform.
std::array<double, 4> practicalSplits(double nearPlane, double farPlane, uint32_t count, double lambda);

}  // namespace penumbra
