// penumbra-view SCENE [options]: renders a scene with Penumbra, headless into a PNG (and the AOV
// and stats files of contracts/aov.md), or in a window.
// Exit status (docs/robustness.md): 0 success, 2 bad input (a file, option or environment
// variable; the message names it and nothing is written), 1 other failure (the device, a Vulkan
// error, validation messages).
#include "aov_io.h"
#include "args.h"
#include "cli.h"
#include "image_io.h"
#include "metering.h"
#include "offscreen.h"
#include "renderdoc.h"
#include "bake.h"
#include "reference.h"
#include "scene_input.h"
#include <penumbra/builtin_scenes.h>
#include <penumbra/gltf.h>
#include <penumbra/planar_receivers.h>
#ifdef PENUMBRA_HAVE_WINDOW
#include "window.h"
#endif

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

using namespace penumbra;

namespace {

constexpr const char* kTool = "penumbra-view";

constexpr const char* kUsageHead =
    "usage: penumbra-view SCENE [options]\n"
    "  SCENE                 a .gltf/.glb file, or a built-in scene: default, cube_on_plane, planar,\n"
    "                        planar_lights, pointroom, spotsoft, lightmapped, far, animated (moves)\n"
    "  --out FILE.png        write the frame (headless)\n"
    "  --aov FILE.exr        write per-pixel P, N, V, A (contracts/aov.md)\n"
    "  --stats FILE.json     write camera, lights, knobs and timings (contracts/aov.md)\n"
    "  --width N --height N  image size, 1..16384 (default 960x540)\n"
    "  --technique T         none | hard | pcf | box | poisson | pcss | moments | virtual | planar (default pcf: 2x2 PCF)\n"
    "  --planar-offset P     planar: bias (depth bias, default) | order (receiver, shadow without\n"
    "                        depth test, then the rest); --planar-opacity O 0..1 (default 1)\n"
    "  --planar-bias-constant C --planar-bias-slope S   bias path (defaults -4, -1)\n"
    "  --planar-no-lift      bias path without lifting the projection plane\n"
    "  --lightmap-filter F   lightmap: linear (default) | nearest; --texel-size M (default 0.05 m)\n"
    "  --lightmap-view V     lightmap: both (default) | lightmap (the map alone) | texture\n"
    "  --pcf-taps N          box filter size N x N: 3, 5, 7 (default 3)\n"
    "  --poisson-taps N      Vogel-disk taps, 4..64 (default 16); --poisson-radius R texels (2)\n"
    "  --pcss-blocker-taps N --pcss-filter-taps N   PCSS taps, 4..64 (16, 32)\n"
    "  --cascades K          directional cascades 1..4 (default: from the depth range)\n"
    "  --cascade-lambda L    practical split weight 0..1 (default 0.75)\n"
    "  --cascade-blend B     fraction of each cascade blended into the next, 0..0.5 (default 0.1);\n"
    "                        --cascade-dither dithers the band (one lookup a pixel, noise in the band)\n"
    "  --shadow-distance D   directional shadow distance, metres (default: the far plane)\n"
    "  --shadow-strength S   0..1 (default 1); --shadow-color R,G,B (default 0,0,0)\n"
    "  --shader-bilinear     2x2 PCF in the shader instead of the comparison sampler\n"
    "  --texels-per-pixel T  bound map resolution by screen coverage (default 0: off)\n"
    "  --no-cache            render every shadow map every frame\n"
    "  --check               compare V with a CPU ray-cast reference (Embree) and print the\n"
    "                        contracts/aov.md metrics (also into --stats)\n"
    "  --shadow-res N        shadow map resolution, 16..16384 (default 2048)\n"
    "  --shadow-format F     d32 | d16 (default d32)\n";
constexpr const char* kUsageTail =
    "  --light I --camera I  which light and camera (default 0); the selected light is the AOV's V.\n"
    "                        Every light is shaded, each with its own shadows\n"
    "  --single-light        shade the selected light alone\n"
    "  --light-radius R      radius of the selected point or spot light, metres\n"
    "  --sun-angle A         angular radius of the selected directional light, radians\n"
    "  --ground              add a receiver plane under the scene\n"
    "  --time T              a glTF file posed at T seconds of its animation (default: the static\n"
    "                        pose); --animation I picks the animation (default 0; alone: T = 0);\n"
    "                        the animated built-in scene posed at T (default 0)\n"
    "  --fps F               an animated scene (the animated built-in scene, or a glTF file with\n"
    "                        animations, which then plays --animation from --time): --frames and\n"
    "                        --window step its time by 1/F s a frame (default 60) and print each\n"
    "                        light's map per frame\n"
    "  --exposure E          light intensity scale (default: metered, the median direct\n"
    "                        illuminance of the lit surfaces the camera sees at 1)\n"
    "  --tone-map T          neutral (Khronos PBR Neutral, default) | none (linear, clamped at 1)\n"
    "  --frames N            render N frames and print median GPU ms per pass\n"
    "  --graph-dot FILE      write the frame's render graph as Graphviz DOT\n"
    "  --validate            enable VK_LAYER_KHRONOS_validation (also PENUMBRA_VALIDATE=1)\n"
    "  --renderdoc-capture FILE.rdc  headless, under RenderDoc: capture the frame into FILE.rdc\n"
    "                        (docs/debugging.md)\n"
    "  --window              open an interactive window (GLFW): drag to orbit, scroll to dolly,\n"
    "                        1/2/3 technique, [ ] resolution, - = slope bias, , . normal offset,\n"
    "                        L light, C camera, Space pause (animated), Esc quit; per-pass GPU\n"
    "                        times in the title\n"
    "  --screenshot FILE.png with --window: capture the window from the X server after --frames\n";

// A small float knob as --help prints it (%g), not as the float's binary expansion (3e-07, not
// 3.000000106112566e-07), so the stats say what was asked for.
double asPrinted(float v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", double(v));
    return std::strtod(b, nullptr);
}

std::string usage() {
    const ShadowSettings d;
    char defaults[2048];
    std::snprintf(defaults, sizeof defaults,
                  "  --bias-constant C     raster depth bias constant factor (default %g)\n"
                  "  --bias-slope S        raster depth bias slope factor (default %g)\n"
                  "  --normal-offset T     receiver normal offset in shadow texels (default %g)\n"
                  "  --moment-blur R       moments: box blur radius 0..16 texels (default %u)\n"
                  "  --moment-bias B       moments: moment bias 0..0.1 (default %g)\n"
                  "  --moment-bleed C      moments: light bleeding reduction 0..0.9 (default %g)\n"
                  "  --moment-downsample D moments: 1, or 2 for half the map's resolution (default %u)\n"
                  "  --virtual-texels T    virtual (a sun's virtual shadow map): texels across a pixel, 0.25..16 (default 2);\n"
                  "                        it renders at least 5 frames, as its first pages come two frames later\n"
                  "  --virtual-pages N     virtual: pages of 128^2 texels in the pool, a square number 1..65536\n"
                  "                        (default 1024: 64 MiB in D32; 256 with --virtual-pool atlas)\n"
                  "  --virtual-pool P      virtual: own (an image of its own, default) | atlas (a block of the\n"
                  "                        4096^2 shadow atlas the spot and point lights' tiles share, at most 2048^2:\n"
                  "                        256 pages)\n",
                  double(d.biasConstant), double(d.biasSlope), double(d.normalOffsetTexels), d.momentBlurTexels,
                  double(d.momentBias), double(d.momentBleedReduction), d.momentDownsample);
    return std::string(kUsageHead) + defaults + kUsageTail;
}

// --time T, --animation I: the glTF file posed by penumbra::GltfLoadOptions, completed as
// tools::loadSceneInput completes scenes (which takes no pose).
// The animated built-in scene takes --time alone; a static built-in scene takes neither.
Result<Scene> loadPosedScene(const std::string& path, const tools::SceneInput& input, const GltfLoadOptions& pose,
                             bool animationGiven, std::vector<std::string>& warnings) {
    if (!tools::isScenePath(path) && builtinSceneAnimated(path)) {
        if (animationGiven)
            return makeError(Errc::InvalidArgument, "--animation picks a glTF file's animation; '" + path +
                                                        "' is a built-in scene with one motion (pose it with --time)");
        return tools::loadBuiltinSceneAt(path, input, pose.time.value_or(0.0));
    }
    if (!tools::isScenePath(path))
        return makeError(Errc::InvalidArgument, "--time and --animation pose a glTF file or the animated built-in scene; '" +
                                                    path + "' is a built-in scene that does not move");
    auto loaded = loadGltf(path, {}, pose);
    if (!loaded && loaded.error().code == Errc::InvalidArgument)  // the pose was refused, not the file
        return makeError(Errc::InvalidArgument, "--animation " + std::to_string(pose.animation) + ": " + loaded.error().message);
    if (!loaded) return penumbra::Unexpected(loaded.error());
    warnings.insert(warnings.end(), loaded->warnings.begin(), loaded->warnings.end());
    if (input.unsupported) *input.unsupported = loaded->unsupported;
    return tools::completeScene(std::move(loaded->scene), input);
}

// Per frame of an animated run, each shaded light's map: rendered (with its light passes), kept
// from an earlier frame (cached), or none; then the totals per light.
void printShadowLog(const Scene& scene, const tools::RenderRequest& req, const std::vector<tools::FrameShadowLog>& log) {
    std::vector<uint32_t> order{req.light};  // the shading order: the selected light, then the others
    for (uint32_t i = 0; i < scene.lights.size() && order.size() < 1 + req.moreLights.size(); ++i)
        if (i != req.light) order.push_back(i);
    std::vector<uint32_t> renders(order.size(), 0), passes(order.size(), 0);
    for (size_t f = 0; f < log.size(); ++f) {
        std::printf("frame %zu t=%.4f s%s:", f, log[f].time, log[f].uploaded ? " (uploaded)" : log[f].moved ? " (moved)" : "");
        for (size_t k = 0; k < order.size() && k < log[f].mapped.size(); ++k) {
            const bool rendered = log[f].mapped[k] && !log[f].cached[k];
            renders[k] += rendered;
            passes[k] += log[f].lightPasses[k];
            std::printf("  light %u %s", order[k], !log[f].mapped[k] ? "no map" : rendered ? "rendered" : "cached");
        }
        std::printf("\n");
    }
    std::printf("shadow maps over %zu frames:\n", log.size());
    for (size_t k = 0; k < order.size(); ++k)
        std::printf("  light %u '%s': rendered %u times (%u light passes), cached %zu times\n", order[k],
                    scene.lights[order[k]].name.c_str(), renders[k], passes[k], log.size() - renders[k]);
}

// A sun's virtual shadow map (--technique virtual): each frame's pages, and where the pool is.
void printVirtualLog(const tools::RenderRequest& req, const std::vector<tools::FrameShadowLog>& log) {
    for (size_t f = 0; f < log.size(); ++f) {
        const VirtualShadowMap::Stats& st = log[f].virtualStats;
        std::printf("frame %zu virtual pages: %u asked, %u cached, %u drawn, %u unserved\n", f, st.requested, st.cached, st.drawn,
                    st.unserved);
    }
    const AtlasRect b = log.empty() ? AtlasRect{} : log.back().virtualPoolBlock;
    if (b.size) std::printf("virtual pool: %u pages in the shadow atlas's %u^2 block at (%u, %u)\n", req.virtualShadows->physicalPages, b.size, b.x, b.y);
    else std::printf("virtual pool: %u pages in an image of its own\n", req.virtualShadows->physicalPages);
}

int fail(int code, const std::string& message) { return tools::fail(kTool, code, message); }
int fail(const Error& error) { return tools::fail(kTool, error); }

int run(int argc, char** argv) {
    auto args = tools::Args::parse(argc, argv, {"validate", "help", "ground", "window", "shader-bilinear", "no-cache", "check", "planar-no-lift",
                                    "single-light", "cascade-dither"},
                                   {"out", "aov", "stats", "width", "height", "technique", "shadow-res", "shadow-format",
                                    "bias-constant", "bias-slope", "normal-offset", "light", "camera", "light-radius",
                                    "sun-angle", "exposure", "frames", "graph-dot", "screenshot", "pcf-taps",
                                    "poisson-taps", "poisson-radius", "pcss-blocker-taps", "pcss-filter-taps", "cascades",
                                    "cascade-lambda", "cascade-blend", "shadow-distance", "shadow-strength", "shadow-color",
                                    "texels-per-pixel", "planar-offset", "planar-opacity", "planar-bias-constant",
                                    "planar-bias-slope", "lightmap-filter", "texel-size", "lightmap-view",
                                    "renderdoc-capture", "tone-map", "time", "animation", "fps", "moment-blur", "moment-bias",
                                    "moment-bleed", "moment-downsample", "virtual-texels", "virtual-pages", "virtual-pool"});
    if (!args) return fail(2, args.error().message);
    if (args->flag("help")) {
        std::fputs(usage().c_str(), stdout);
        return 0;
    }
    auto positional = tools::onePositional(args->positional(), "SCENE");
    if (!positional) return fail(positional.error());
    const std::string sceneName = *positional;
    tools::currentInput() = sceneName;

    tools::RenderRequest req;
    auto width = args->integer("width", 960, 1, 16384);
    auto height = args->integer("height", 540, 1, 16384);
    auto frames = args->integer("frames", 1, 1, 10000);
    auto res = args->integer("shadow-res", 2048, 16, 16384);
    auto light = args->integer("light", 0, 0, 1 << 20);
    auto camera = args->integer("camera", 0, 0, 1 << 20);
    auto biasC = args->number("bias-constant", req.shadows.biasConstant, -1e6, 1e6);
    auto biasS = args->number("bias-slope", req.shadows.biasSlope, -1e3, 1e3);
    auto offset = args->number("normal-offset", req.shadows.normalOffsetTexels, 0, 100);
    auto radius = args->number("light-radius", -1, 0, 1e6);
    auto sunAngle = args->number("sun-angle", -1, 0, 0.5);
    auto exposure = args->number("exposure", 0, 1e-9, 1e9);
    const ShadowSettings defaults;
    auto pcfTaps = args->integer("pcf-taps", 3, 3, 7);
    auto poissonTaps = args->integer("poisson-taps", 16, 4, 64);
    auto blockerTaps = args->integer("pcss-blocker-taps", 16, 4, 64);
    auto filterTaps = args->integer("pcss-filter-taps", 32, 4, 64);
    auto cascades = args->integer("cascades", 0, 1, 4);
    auto poissonRadius = args->number("poisson-radius", defaults.poissonRadiusTexels, 0.1, 64);
    auto lambda = args->number("cascade-lambda", defaults.cascadeLambda, 0, 1);
    auto cascadeBlend = args->number("cascade-blend", defaults.cascadeBlend, 0, 0.5);
    auto distance = args->number("shadow-distance", 0, 1e-6, 1e9);
    auto strength = args->number("shadow-strength", 1, 0, 1);
    auto tpp = args->number("texels-per-pixel", 0, 0, 64);
    auto momentBlur = args->integer("moment-blur", defaults.momentBlurTexels, 0, 16);
    auto momentDownsample = args->integer("moment-downsample", defaults.momentDownsample, 1, 2);
    auto momentBias = args->number("moment-bias", defaults.momentBias, 0, 0.1);
    auto momentBleed = args->number("moment-bleed", defaults.momentBleedReduction, 0, 0.9);
    auto virtualTexels = args->number("virtual-texels", 2, 0.25, 16);
    const std::string virtualPool = args->string("virtual-pool", "own");
    auto virtualPages = args->integer("virtual-pages", virtualPool == "atlas" ? 256 : 1024, 1, 65536);
    for (const Result<long>* r : {&width, &height, &frames, &res, &light, &camera, &pcfTaps, &poissonTaps, &blockerTaps,
                                  &filterTaps, &cascades, &momentBlur, &momentDownsample, &virtualPages})
        if (!*r) return fail(2, r->error().message);
    for (const Result<double>* r : {&biasC, &biasS, &offset, &radius, &sunAngle, &exposure, &poissonRadius, &lambda, &cascadeBlend,
                                    &distance, &strength, &tpp, &momentBias, &momentBleed, &virtualTexels})
        if (!*r) return fail(2, r->error().message);
    if (*pcfTaps % 2 == 0) return fail(2, "--pcf-taps " + std::to_string(*pcfTaps) + " must be 3, 5 or 7");
    req.width = uint32_t(*width);
    req.height = uint32_t(*height);
    req.frames = uint32_t(*frames);
    req.light = uint32_t(*light);
    req.camera = uint32_t(*camera);
    req.timing = req.frames > 1 || args->has("stats");
    req.aov = args->has("aov") || args->flag("check");
    req.exposure = args->has("exposure") ? float(*exposure) : 0.0f;
    req.shadows.resolution = uint32_t(*res);
    req.shadows.biasConstant = float(*biasC);
    req.shadows.biasSlope = float(*biasS);
    req.shadows.normalOffsetTexels = float(*offset);
    const std::string shadowFormat = args->string("shadow-format", "d32");
    if (shadowFormat == "d16") req.shadows.format = VK_FORMAT_D16_UNORM;
    else if (shadowFormat != "d32") return fail(2, "--shadow-format '" + shadowFormat + "' is not one of d32, d16");
    req.shadows.pcfSize = uint32_t(*pcfTaps);
    req.shadows.poissonTaps = uint32_t(*poissonTaps);
    req.shadows.poissonRadiusTexels = float(*poissonRadius);
    req.shadows.pcssBlockerTaps = uint32_t(*blockerTaps);
    req.shadows.pcssFilterTaps = uint32_t(*filterTaps);
    req.shadows.cascades = args->has("cascades") ? uint32_t(*cascades) : 0;
    req.shadows.cascadeLambda = float(*lambda);
    req.shadows.cascadeBlend = float(*cascadeBlend);
    req.shadows.cascadeDither = args->flag("cascade-dither");
    req.shadows.maxDistance = float(*distance);
    req.shadows.strength = float(*strength);
    req.shadows.texelsPerPixel = float(*tpp);
    req.shadows.momentBlurTexels = uint32_t(*momentBlur);
    req.shadows.momentDownsample = uint32_t(*momentDownsample);
    req.shadows.momentBias = float(*momentBias);
    req.shadows.momentBleedReduction = float(*momentBleed);
    req.shadows.shaderBilinear = args->flag("shader-bilinear");
    req.shadows.cache = !args->flag("no-cache");
    auto shadowColor = args->triple("shadow-color", {0, 0, 0}, 0, 1);
    if (!shadowColor) return fail(shadowColor.error());
    req.shadows.color = glm::vec3(float((*shadowColor)[0]), float((*shadowColor)[1]), float((*shadowColor)[2]));
    const std::string technique = args->string("technique", "pcf");
    for (const char* o : {"virtual-texels", "virtual-pages", "virtual-pool"})
        if (args->has(o) && technique != "virtual") return fail(2, std::string("--") + o + " is for --technique virtual");
    if (technique == "none") req.shadows.enabled = false;
    else if (technique == "hard") req.shadows.filter = ShadowFilter::Hard;
    else if (technique == "pcf") req.shadows.filter = ShadowFilter::Bilinear;
    else if (technique == "box") req.shadows.filter = ShadowFilter::Box;
    else if (technique == "poisson") req.shadows.filter = ShadowFilter::Poisson;
    else if (technique == "pcss") req.shadows.filter = ShadowFilter::Pcss;
    else if (technique == "moments") req.shadows.filter = ShadowFilter::Moments;
    else if (technique == "virtual") {
        // 16 clipmap levels from a pixel's footprint at the near plane, 1024 pages of 128^2 (64 MiB).
        VirtualShadowInfo info;
        info.levels = 16;
        info.level0Extent = 0.0;
        info.texelsPerPixel = *virtualTexels;
        const auto poolSide = uint32_t(std::lround(std::sqrt(double(*virtualPages))));
        if (uint64_t(poolSide) * poolSide != uint64_t(*virtualPages))
            return fail(2, "--virtual-pages " + std::to_string(*virtualPages) + " is not a square number (the pool is a square of pages)");
        info.physicalPages = uint32_t(*virtualPages);
        if (virtualPool != "own" && virtualPool != "atlas") return fail(2, "--virtual-pool '" + virtualPool + "' is not one of own, atlas");
        const uint32_t atlasSide = ShadowAtlasInfo{}.size;
        if (virtualPool == "atlas" && nextPowerOfTwo(poolSide * info.pageTexels) > atlasSide / 2)
            return fail(2, "--virtual-pages " + std::to_string(*virtualPages) + " with --virtual-pool atlas needs a block of " +
                               std::to_string(nextPowerOfTwo(poolSide * info.pageTexels)) + "^2, more than half the " +
                               std::to_string(atlasSide) + "^2 atlas's side (at most " +
                               std::to_string((atlasSide / 2 / info.pageTexels) * (atlasSide / 2 / info.pageTexels)) + " pages)");
        req.virtualShadows = info;
        req.virtualPoolInAtlas = virtualPool == "atlas";
        if (!args->has("frames")) req.frames = 5;  // the first frame's pages are drawn in its third
        req.timing = req.timing || req.frames > 1;
    } else if (technique == "lightmap") {
        req.lightMap.enabled = true;
    } else if (technique == "planar") {
        req.shadows.enabled = false;
        req.planar.enabled = true;
    } else return fail(2, "--technique '" + technique + "' is not available (none, hard, pcf, box, poisson, pcss, moments, virtual, planar, lightmap)");
    const std::string lmFilter = args->string("lightmap-filter", "linear");
    if (lmFilter != "linear" && lmFilter != "nearest") return fail(2, "--lightmap-filter '" + lmFilter + "' is not one of linear, nearest");
    req.lightMap.linear = lmFilter == "linear";
    const std::string lmView = args->string("lightmap-view", "both");
    if (lmView == "lightmap") req.lightMap.view = LightMapSettings::View::LightMapOnly;
    else if (lmView == "texture") req.lightMap.view = LightMapSettings::View::BaseColourOnly;
    else if (lmView != "both") return fail(2, "--lightmap-view '" + lmView + "' is not one of both, lightmap, texture");
    auto texelSize = args->number("texel-size", 0.05, 1e-4, 1e3);
    if (!texelSize) return fail(2, texelSize.error().message);
    const std::string planarOffset = args->string("planar-offset", "bias");
    if (planarOffset == "order") req.planar.offset = PlanarOffset::Ordering;
    else if (planarOffset != "bias") return fail(2, "--planar-offset '" + planarOffset + "' is not one of bias, order");
    auto opacity = args->number("planar-opacity", 1.0, 0.0, 1.0);
    if (!opacity) return fail(2, opacity.error().message);
    req.planar.opacity = float(*opacity);
    auto pbc = args->number("planar-bias-constant", req.planar.biasConstant, -1e6, 1e6);
    auto pbs = args->number("planar-bias-slope", req.planar.biasSlope, -1e3, 1e3);
    if (!pbc) return fail(2, pbc.error().message);
    if (!pbs) return fail(2, pbs.error().message);
    req.planar.biasConstant = float(*pbc);
    req.planar.biasSlope = float(*pbs);
    req.planar.lift = !args->flag("planar-no-lift");
    req.planar.color = req.shadows.color;

    // Outputs are checked before any work, and written together at the end.
    if (args->has("screenshot") && !args->flag("window")) return fail(2, "--screenshot needs --window");
    std::vector<std::pair<std::string, std::string>> outputs;
    for (const char* o : {"out", "aov", "stats", "graph-dot", "screenshot", "renderdoc-capture"})
        if (args->has(o)) outputs.push_back({std::string("--") + o, args->string(o)});
    if (auto ok = tools::checkOutputs(outputs); !ok) return fail(ok.error());
    const std::string renderDocPath = args->string("renderdoc-capture", "");
    if (args->has("renderdoc-capture")) {
        if (args->flag("window"))
            return fail(2, "--renderdoc-capture is for headless frames; capture --window frames with RenderDoc's "
                           "own keys (docs/debugging.md)");
        if (auto ok = tools::RenderDocCapture::check(renderDocPath); !ok) return fail(ok.error());
    }

    std::vector<std::string> warnings;
    tools::SceneInput input;
    input.ground = args->flag("ground");
    std::vector<std::string> unsupported;
    input.unsupported = &unsupported;
    auto poseTime = args->number("time", 0, 0, 1e9);
    auto poseAnimation = args->integer("animation", 0, 0, 1 << 20);
    if (!poseTime) return fail(2, poseTime.error().message);
    if (!poseAnimation) return fail(2, poseAnimation.error().message);
    GltfLoadOptions pose;
    pose.time = *poseTime;
    pose.animation = int32_t(*poseAnimation);
    bool animated = !tools::isScenePath(sceneName) && builtinSceneAnimated(sceneName);
    // A glTF file with animations plays one (--animation, from --time) over --frames and in
    // --window: read once (GltfPlayer), posed each frame.
    std::shared_ptr<GltfPlayer> player;
    const bool plays = args->flag("window") || req.frames > 1 || args->has("fps");
    if (tools::isScenePath(sceneName) && plays) {
        auto opened = GltfPlayer::open(sceneName);
        if (!opened) return fail(opened.error());
        if (!(*opened)->animations().empty()) {
            player = std::move(*opened);
            animated = true;
            if (size_t(*poseAnimation) >= player->animations().size())
                return fail(2, "--animation " + std::to_string(*poseAnimation) + " is out of range: " + sceneName + " has " +
                                   std::to_string(player->animations().size()) + " animation(s)");
        }
    }
    auto fps = args->number("fps", 60, 1e-3, 1e6);
    if (!fps) return fail(2, fps.error().message);
    if (args->has("fps") && !animated)
        return fail(2, "--fps steps the time of an animated scene (the animated built-in scene, a glTF file with animations); '" +
                           sceneName + "' does not move");
    if (animated && req.lightMap.enabled && req.frames > 1)
        return fail(2, "--technique lightmap bakes one pose; '" + sceneName + "' moves (render it with --frames 1)");
    Result<Scene> scene = makeError(Errc::InvalidArgument, "no scene");
    if (player) {
        auto posed = player->at(*poseTime, int32_t(*poseAnimation));
        if (posed) {
            warnings.insert(warnings.end(), posed->warnings.begin(), posed->warnings.end());
            unsupported = posed->unsupported;
            scene = tools::completeScene(std::move(posed->scene), input);
        } else {
            scene = penumbra::Unexpected(posed.error());
        }
    } else {
        scene = args->has("time") || args->has("animation") ? loadPosedScene(sceneName, input, pose, args->has("animation"), warnings)
                                                            : tools::loadSceneInput(sceneName, input, warnings);
    }

    for (const std::string& w : warnings) std::fprintf(stderr, "penumbra-view: warning: %s\n", w.c_str());
    if (!scene) return fail(scene.error());
    if (req.light >= scene->lights.size())
        return fail(2, "--light " + std::to_string(req.light) + " is out of range: " + sceneName + " has " +
                           std::to_string(scene->lights.size()) + " light(s)");
    if (req.camera >= scene->cameras.size())
        return fail(2, "--camera " + std::to_string(req.camera) + " is out of range: " + sceneName + " has " +
                           std::to_string(scene->cameras.size()) + " camera(s)");
    // A virtual shadow map is the first light's, for a sun only (ForwardFrame::virtualShadows).
    if (req.virtualShadows && scene->lights[req.light].type != LightType::Directional)
        return fail(2, "--technique virtual shadows a directional light, and light " + std::to_string(req.light) + " of " + sceneName +
                           " is a " + lightTypeName(scene->lights[req.light].type) + " light (pick a sun with --light)");
    // Planar shadows need receivers. When the scene marks none (no penumbra_receiver extra, no
    // --ground), the planar meshes its casters stand on (penumbra/planar_receivers.h); when there
    // are none either, a warning: the frame would show no planar shadow.
    std::string receiversFrom;
    PlanarReceiverSearch receiverSearch;
    if (req.planar.enabled) {
        receiversFrom = "scene";
        receiverSearch = markPlanarReceivers(*scene);
        if (!receiverSearch.chosen.empty()) receiversFrom = "found";
        const bool any = std::any_of(scene->instances.begin(), scene->instances.end(), [](const MeshInstance& i) { return i.receiver; });
        if (!any) {
            receiversFrom = "none";
            std::fprintf(stderr,
                         "penumbra-view: warning: --technique planar: %s marks no receiver and has no planar mesh under its "
                         "casters (%zu planar mesh(es) judged); no planar shadow is drawn (try --ground)\n",
                         sceneName.c_str(), receiverSearch.planar.size());
        }
        for (const PlanarReceiverCandidate& c : receiverSearch.planar)
            if (c.chosen)
                std::fprintf(stderr, "penumbra-view: planar receiver: instance %u (%s)\n", c.instance, c.reason.c_str());
    }
    Light& selected = scene->lights[req.light];
    if (args->has("light-radius")) {
        if (selected.type == LightType::Directional) return fail(2, "--light-radius applies to point and spot lights; light " + std::to_string(req.light) + " is directional");
        selected.radius = float(*radius);
    }
    if (args->has("sun-angle")) {
        if (selected.type != LightType::Directional) return fail(2, "--sun-angle applies to directional lights; light " + std::to_string(req.light) + " is not");
        selected.angularRadius = float(*sunAngle);
    }
    // The animated scene: frame f at --time + f / --fps (re-uploaded on frames where it moved),
    // each pose with the selected light's size as given.
    if (animated) {
        const Light sized = selected;
        req.poseAt = [sceneName, input, sized, index = req.light, player, first = *scene,
                      animation = int32_t(*poseAnimation)](double t) -> Result<Scene> {
            Result<Scene> posed = makeError(Errc::InvalidArgument, "no pose");
            if (player) {
                auto g = player->at(t, animation);
                posed = g ? tools::completePose(std::move(g->scene), first, input) : Result<Scene>(penumbra::Unexpected(g.error()));
                // The planar receivers found in the first pose stay the receivers.
                if (posed && posed->instances.size() == first.instances.size())
                    for (size_t i = 0; i < first.instances.size(); ++i) posed->instances[i].receiver = first.instances[i].receiver;
            } else {
                posed = tools::loadBuiltinSceneAt(sceneName, input, t);
            }
            if (posed && index < posed->lights.size()) {
                posed->lights[index].radius = sized.radius;
                posed->lights[index].angularRadius = sized.angularRadius;
            }
            return posed;
        };
        req.startTime = *poseTime;
        req.frameSeconds = 1.0 / *fps;
    }

    // Every light is shaded, each with its own shadows: the selected one first (its visibility is
    // the AOV's V). --single-light shades the selected one alone.
    if (!args->flag("single-light")) req.moreLights = tools::lightsBeside(*scene, req.light);

    const std::string toneMap = args->string("tone-map", "neutral");
    if (toneMap != "neutral" && toneMap != "none") return fail(2, "--tone-map '" + toneMap + "' is not one of neutral, none");
    req.toneMapper = toneMap == "neutral" ? ToneMapper::PbrNeutral : ToneMapper::None;
    // Exposure from what the camera sees (tools/reference/metering.h), unless --exposure is given.
    reference::MeterResult metered;
    if (!args->has("exposure")) {
        auto occluders = reference::RayCaster::create(*scene, true);
        auto everything = reference::RayCaster::create(*scene, false);
        if (!occluders || !everything) return fail(occluders ? everything.error() : occluders.error());
        std::vector<Light> shaded{scene->lights[req.light]};
        shaded.insert(shaded.end(), req.moreLights.begin(), req.moreLights.end());
        const Camera& cam = scene->cameras[req.camera];
        metered = reference::meterExposure(**occluders, **everything, shaded, viewMatrix(cam),
                                           projectionMatrix(cam, double(req.width) / req.height), req.width, req.height);
        req.exposure = metered.exposure;
    }

    if (args->flag("window")) {
#ifdef PENUMBRA_HAVE_WINDOW
        tools::WindowOptions w;
        w.width = req.width;
        w.height = req.height;
        w.light = req.light;
        w.camera = req.camera;
        w.shadows = req.shadows;
        w.planar = req.planar;
        w.singleLight = args->flag("single-light");
        if (req.lightMap.enabled) return fail(2, "--window: --technique lightmap is headless only for now");
        w.exposure = req.exposure;
        w.toneMapper = req.toneMapper;
        w.frames = args->has("frames") ? req.frames : 0;
        w.screenshot = args->string("screenshot");
        w.validate = args->flag("validate");
        w.poseAt = req.poseAt;
        w.startTime = req.startTime;
        w.frameSeconds = req.frameSeconds;
        return tools::runWindow(*scene, w);
#else
        return fail(2, "--window: this penumbra-view was built without GLFW (Debian: libglfw3-dev)");
#endif
    }

    // Light maps: bake the static lights now (Embree), then render the baked scene.
    std::vector<float> lightMapTexels;
    if (req.lightMap.enabled) {
        bake::BakeSettings bs;
        bs.texelSize = *texelSize;
        auto baked = bake::bakeLightMap(*scene, bs);
        if (!baked) return fail(baked.error());
        *scene = std::move(baked->scene);
        const bake::LightMap& m = baked->map;
        lightMapTexels = bake::runtimeTexels(m);
        req.lightMapWidth = m.width;
        req.lightMapHeight = m.height;
        req.lightMapTexels = &lightMapTexels;
        std::fprintf(stderr, "penumbra-view: baked a %ux%u light map (%zu charts, %zu collapsed) in %.2fs\n", m.width, m.height,
                     m.charts, m.chartsClustered, m.bakeSeconds);
    }

    StandaloneOptions options;
    options.validate = args->flag("validate");
    auto offscreen = tools::Offscreen::create(options);
    if (!offscreen) return fail(offscreen.error());
    std::unique_ptr<tools::RenderDocCapture> capture;
    if (args->has("renderdoc-capture")) {
        auto attached = tools::RenderDocCapture::attach((*offscreen)->device(), renderDocPath);
        if (!attached) return fail(attached.error());
        capture = std::move(*attached);
    }
    auto frame = (*offscreen)->render(*scene, req);
    if (!frame) return fail(frame.error());
    if (animated && req.frames > 1) {
        // What the last frame showed, for --check and --stats.
        auto last = req.poseAt(req.startTime + double(req.frames - 1) * req.frameSeconds);
        if (!last) return fail(last.error());
        *scene = std::move(*last);
        printShadowLog(*scene, req, frame->frameLog);
    }
    if (req.virtualShadows) printVirtualLog(req, frame->frameLog);
    if (capture) {
        auto path = capture->finish();
        if (!path) return fail(path.error());
        std::printf("RenderDoc capture: %s\n", path->c_str());
    }

    std::optional<reference::ShadowMetrics> metrics;
    if (args->flag("check")) {
        auto caster = reference::RayCaster::create(*scene);
        if (!caster) return fail(caster.error());
        metrics = reference::compareVisibility(frame->aov, **caster, scene->lights[req.light]);
        std::printf("check against the ray-cast reference: %s\n", metrics->describe().c_str());
    }

    std::vector<tools::PendingFile> files;
    if (args->has("out")) {
        auto png = tools::encodePng(tools::encodeSrgb(frame->linear));
        if (!png) return fail(1, png.error().message);
        files.push_back({args->string("out"), std::move(*png)});
    }
    if (args->has("aov")) {
        auto exr = tools::encodeAovExr(frame->aov);
        if (!exr) return fail(1, exr.error().message);
        files.push_back({args->string("aov"), std::move(*exr)});
    }
    if (args->has("stats")) {
        tools::StatsInput stats;
        stats.scene = sceneName;
        stats.sceneData = &*scene;
        stats.frame = &*frame;
        stats.width = req.width;
        stats.height = req.height;
        stats.frames = req.frames;
        stats.technique = technique;
        stats.params = {{"shadow_res", int64_t(req.shadows.resolution)},
                        {"shadow_format", shadowFormat},
                        {"bias_constant", double(req.shadows.biasConstant)},
                        {"bias_slope", double(req.shadows.biasSlope)},
                        {"normal_offset_texels", double(req.shadows.normalOffsetTexels)},
                        {"filter", std::string(req.shadows.enabled ? shadowFilterName(req.shadows.filter) : "none")},
                        {"pcf_taps", int64_t(req.shadows.pcfSize)},
                        {"poisson_taps", int64_t(req.shadows.poissonTaps)},
                        {"poisson_radius_texels", double(req.shadows.poissonRadiusTexels)},
                        {"pcss_blocker_taps", int64_t(req.shadows.pcssBlockerTaps)},
                        {"pcss_filter_taps", int64_t(req.shadows.pcssFilterTaps)},
                        {"moment_blur_texels", int64_t(req.shadows.momentBlurTexels)},
                        {"moment_downsample", int64_t(req.shadows.momentDownsample)},
                        {"moment_bias", asPrinted(req.shadows.momentBias)},
                        {"moment_bleed_reduction", double(req.shadows.momentBleedReduction)},
                        {"cascades", int64_t(frame->shadow.type == LightType::Directional ? frame->shadow.layers : 0)},
                        {"cascade_lambda", double(req.shadows.cascadeLambda)},
                        {"cascade_blend", double(req.shadows.cascadeBlend)},
                        {"cascade_dither", req.shadows.cascadeDither},
                        {"shader_bilinear", req.shadows.shaderBilinear},
                        {"cache", req.shadows.cache},
                        {"strength", double(req.shadows.strength)},
                        {"exposure", double(frame->exposure)},
                        {"exposure_metered_lux", metered.percentileLux},
                        {"tone_mapper", toneMap},
                        {"ground", input.ground},
                        {"light", int64_t(req.light)},
                        {"camera", int64_t(req.camera)}};
        stats.unsupported = unsupported;
        stats.planarReceiversFrom = receiversFrom;
        for (uint32_t i = 0; i < scene->instances.size(); ++i)
            if (req.planar.enabled && scene->instances[i].receiver) stats.planarReceivers.push_back(i);
        for (const PlanarReceiverCandidate& c : receiverSearch.planar)
            stats.planarCandidates.push_back({c.instance, c.chosen, c.coverage, c.reason});
        // Each light's map as planned, in the order they were shaded (the selected one first).
        // Planar masks hold four lights each (mask 0 channel 0 is the selected light).
        auto entry = [&](uint32_t index, const ShadowPlan& p, size_t shaded) {
            const std::string planarReason = "planar shadows (no map), mask " + std::to_string(shaded / 4) + " channel " +
                                             std::to_string(shaded % 4);
            const bool inAtlas = !frame->frameLog.empty() && shaded < frame->frameLog.back().inAtlas.size() &&
                                 frame->frameLog.back().inAtlas[shaded];
            stats.shadowMaps.push_back({index, p.rendered, p.rendered ? p.resolution : 0, p.rendered ? shadowFormat : "",
                                        req.planar.enabled ? planarReason : p.reason, inAtlas});
        };
        entry(req.light, frame->shadow, 0);
        for (uint32_t i = 0, shaded = 0; i < scene->lights.size(); ++i) {
            if (i == req.light) continue;
            if (shaded < frame->moreShadows.size()) {
                entry(i, frame->moreShadows[shaded], shaded + 1);
                ++shaded;
            } else {
                stats.shadowMaps.push_back({i, false, 0, "", "not shaded (--single-light)", false});
            }
        }
        if (metrics) {
            stats.params["reference_mismatch"] = metrics->mismatch;
            stats.params["reference_acne"] = metrics->acneFraction;
            stats.params["reference_leak"] = metrics->leakFraction;
            stats.params["reference_mae"] = metrics->meanAbsError;
        }
        files.push_back({args->string("stats"), tools::encodeStatsJson(stats)});
    }
    if (args->has("graph-dot")) files.push_back({args->string("graph-dot"), frame->graphDot});
    if (auto w = tools::writeFilesAtomic(files); !w) return fail(w.error());

    if (req.frames > 1) {
        std::printf("%u frames at %ux%u on %s\n", req.frames, req.width, req.height,
                    (*offscreen)->device().context().caps().deviceName.c_str());
        for (const auto& [pass, ms] : frame->medianMs) std::printf("  %-24s %8.3f ms (median)\n", pass.c_str(), ms);
        std::printf("  %-24s %8.3f ms (median)\n", "frame", frame->frameMs);
    }
    const size_t messages = (*offscreen)->device().validationMessageCount();
    if (messages > 0) return fail(1, std::to_string(messages) + " validation message(s)");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return tools::runTool(kTool, [&] { return run(argc, argv); });
}
