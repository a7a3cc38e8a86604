// penumbra-dump SCENE [--light I|all] [--camera I] [--out DIR] [--shadow-res N] [--cascades K]
//               [--format d32|d16] [--png] [--ground] [--bias-constant C] [--bias-slope S]
// Writes each light's shadow map as DIR/light<I>.exr (docs/debugging.md). Exit status
// (docs/robustness.md): 0 ok, 2 bad input (missing scene, light out of range, no shadow-casting
// light, an output name that cannot be written, full disk; nothing is written), 1 other failure.
#include "args.h"
#include "cli.h"
#include "dump_maps.h"
#include "image_io.h"
#include "scene_input.h"

#include <cstdio>
#include <filesystem>

using namespace penumbra;

namespace {
constexpr const char* kUsage =
    "usage: penumbra-dump SCENE [options]\n"
    "  SCENE               a .gltf/.glb file or a built-in scene name\n"
    "  --light I|all       which light (default all)\n"
    "  --camera I          the view the maps are fitted to (default 0)\n"
    "  --out DIR           output directory (default .)\n"
    "  --shadow-res N      map resolution (default 2048)\n"
    "  --cascades K        directional cascades 1..4 (default: from the depth range)\n"
    "  --format d32|d16    depth format (default d32)\n"
    "  --bias-constant C --bias-slope S   raster depth bias (defaults 0 and 1.5)\n"
    "  --png               also write previews (near white, far black; a cube also as a cross)\n"
    "  --ground            add a ground plane under the scene\n";

constexpr const char* kTool = "penumbra-dump";
int fail(int code, const std::string& m) { return tools::fail(kTool, code, m); }
int fail(const Error& e) { return tools::fail(kTool, e); }

// Every file a light's dump may write, whatever its plan turns out to be (one map, up to four
// cascades, six cube faces), so that all of them are checked before any rendering.
std::vector<std::string> outputsOf(const std::string& base, LightType type, bool png) {
    std::vector<std::string> names = {base + ".exr"};
    if (!png) return names;
    names.push_back(base + ".png");
    if (type == LightType::Directional)
        for (int c = 0; c < 4; ++c) names.push_back(base + "_cascade" + std::to_string(c) + ".png");
    if (type == LightType::Point) {
        for (const char* face : {"+X", "-X", "+Y", "-Y", "+Z", "-Z"}) names.push_back(base + "_" + face + ".png");
        names.push_back(base + "_cube.png");
    }
    return names;
}

int run(int argc, char** argv) {
    auto args = tools::Args::parse(argc, argv, {"png", "ground", "help", "validate"},
                                   {"light", "camera", "out", "shadow-res", "cascades", "format", "bias-constant", "bias-slope"});
    if (!args) return fail(2, args.error().message);
    if (args->flag("help")) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    auto positional = tools::onePositional(args->positional(), "SCENE");
    if (!positional) return fail(positional.error());
    const std::string sceneName = *positional;
    tools::currentInput() = sceneName;
    auto res = args->integer("shadow-res", 2048, 16, 16384);
    auto cascades = args->integer("cascades", 0, 1, 4);
    auto camera = args->integer("camera", 0, 0, 1 << 20);
    ShadowSettings settings;
    auto biasC = args->number("bias-constant", settings.biasConstant, -1e6, 1e6);
    auto biasS = args->number("bias-slope", settings.biasSlope, -1e3, 1e3);
    for (const Result<long>* r : {&res, &cascades, &camera})
        if (!*r) return fail(2, r->error().message);
    for (const Result<double>* r : {&biasC, &biasS})
        if (!*r) return fail(2, r->error().message);
    settings.resolution = uint32_t(*res);
    settings.cascades = args->has("cascades") ? uint32_t(*cascades) : 0;
    settings.biasConstant = float(*biasC);
    settings.biasSlope = float(*biasS);
    const std::string format = args->string("format", "d32");
    if (format == "d16") settings.format = VK_FORMAT_D16_UNORM;
    else if (format != "d32") return fail(2, "--format '" + format + "' is not one of d32, d16");
    const std::string dir = args->string("out", ".");
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) return fail(2, "--out '" + dir + "' is not a directory");

    std::vector<std::string> warnings;
    tools::SceneInput input;
    input.ground = args->flag("ground");
    auto scene = tools::loadSceneInput(sceneName, input, warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "penumbra-dump: warning: %s\n", w.c_str());
    if (!scene) return fail(scene.error());
    if (*camera >= long(scene->cameras.size()))
        return fail(2, "--camera " + std::to_string(*camera) + " is out of range: " + sceneName + " has " +
                           std::to_string(scene->cameras.size()) + " camera(s)");
    std::vector<uint32_t> lights;
    const std::string which = args->string("light", "all");
    if (which == "all") {
        for (uint32_t i = 0; i < scene->lights.size(); ++i)
            if (scene->lights[i].castsShadow) lights.push_back(i);
        if (lights.empty()) return fail(2, sceneName + " has no shadow-casting light");
    } else {
        auto index = args->integer("light", 0, 0, long(scene->lights.size()) - 1);
        if (!index) return fail(2, index.error().message + " (" + sceneName + " has " + std::to_string(scene->lights.size()) + " light(s))");
        if (!scene->lights[size_t(*index)].castsShadow) return fail(2, "light " + which + " of " + sceneName + " casts no shadow");
        lights.push_back(uint32_t(*index));
    }
    std::vector<std::pair<std::string, std::string>> outputs;
    for (uint32_t l : lights)
        for (const std::string& f : outputsOf(dir + "/light" + std::to_string(l), scene->lights[l].type, args->flag("png")))
            outputs.push_back({"--out", f});
    if (auto ok = tools::checkOutputs(outputs); !ok) return fail(ok.error());

    StandaloneOptions options;
    options.validate = args->flag("validate");
    auto device = StandaloneDevice::create(options);
    if (!device) return fail(device.error());
    std::vector<tools::PendingFile> files;
    for (uint32_t l : lights) {
        auto md = tools::dumpShadowMap(**device, *scene, sceneName, l, uint32_t(*camera), 960, 540, settings);
        if (!md) return fail(md.error());
        auto bytes = encodeExr(md->parts);
        if (!bytes) return fail(1, bytes.error().message);
        const std::string base = dir + "/light" + std::to_string(l);
        files.push_back({base + ".exr", std::move(*bytes)});
        for (const ExrPart& p : args->flag("png") ? md->parts : std::vector<ExrPart>{}) {
            auto png = tools::encodePng(tools::previewOf(p));
            if (!png) return fail(1, png.error().message);
            files.push_back({base + (p.name.empty() ? "" : "_" + p.name) + ".png", std::move(*png)});
        }
        if (args->flag("png") && md->plan.type == LightType::Point) {
            auto png = tools::encodePng(tools::cubeCross(md->parts));
            if (!png) return fail(1, png.error().message);
            files.push_back({base + "_cube.png", std::move(*png)});
        }
        std::printf("light %u (%s): %s, %u layer(s) of %u^2 -> %s.exr\n", l, lightTypeName(scene->lights[l].type),
                    md->plan.reason.c_str(), md->plan.layers, md->plan.resolution, base.c_str());
    }
    if (auto w = tools::writeFilesAtomic(files); !w) return fail(w.error());
    if ((*device)->validationMessageCount() > 0)
        return fail(1, std::to_string((*device)->validationMessageCount()) + " validation message(s)");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return tools::runTool(kTool, [&] { return run(argc, argv); });
}
