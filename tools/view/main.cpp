// penumbra-view SCENE [options]: renders a scene headless with Penumbra and writes a PNG.
// Exit status: 0 success, 2 bad input (message names the input and the problem), 1 other failure.
#include "args.h"
#include "image_io.h"
#include "offscreen.h"

#include <cstdio>

using namespace penumbra;

namespace {

constexpr const char* kUsage =
    "usage: penumbra-view SCENE [options]\n"
    "  SCENE                 built-in scene name (default, cube_on_plane)\n"
    "  --out FILE.png        write the frame (headless)\n"
    "  --width N --height N  image size (default 960x540)\n"
    "  --technique T         none | hard | pcf (default pcf: hardware 2x2 PCF)\n"
    "  --shadow-res N        shadow map resolution (default 2048)\n"
    "  --bias-constant C     raster depth bias constant factor\n"
    "  --bias-slope S        raster depth bias slope factor\n"
    "  --normal-offset T     receiver normal offset in shadow texels\n"
    "  --light I --camera I  which light and camera\n"
    "  --frames N            render N frames and print median GPU ms per pass\n"
    "  --graph-dot FILE      write the frame's render graph as Graphviz DOT\n"
    "  --validate            enable VK_LAYER_KHRONOS_validation (also PENUMBRA_VALIDATE=1)\n";

int fail(int code, const std::string& message) {
    std::fprintf(stderr, "penumbra-view: %s\n", message.c_str());
    return code;
}

}  // namespace

int main(int argc, char** argv) {
    auto args = tools::Args::parse(argc, argv, {"validate", "help"},
                                   {"out", "width", "height", "technique", "shadow-res", "bias-constant",
                                    "bias-slope", "normal-offset", "light", "camera", "frames", "graph-dot"});
    if (!args) return fail(2, args.error().message);
    if (args->flag("help")) {
        std::fputs(kUsage, stdout);
        return 0;
    }
    if (args->positional().size() != 1) return fail(2, std::string("expected one SCENE\n") + kUsage);
    const std::string sceneName = args->positional()[0];
    auto scene = builtinScene(sceneName);
    if (!scene) return fail(2, scene.error().message);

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
    for (const Result<long>* r : {&width, &height, &frames, &res, &light, &camera})
        if (!*r) return fail(2, r->error().message);
    for (const Result<double>* r : {&biasC, &biasS, &offset})
        if (!*r) return fail(2, r->error().message);
    req.width = uint32_t(*width);
    req.height = uint32_t(*height);
    req.frames = uint32_t(*frames);
    req.light = uint32_t(*light);
    req.camera = uint32_t(*camera);
    req.timing = req.frames > 1;
    req.shadows.resolution = uint32_t(*res);
    req.shadows.biasConstant = float(*biasC);
    req.shadows.biasSlope = float(*biasS);
    req.shadows.normalOffsetTexels = float(*offset);
    const std::string technique = args->string("technique", "pcf");
    if (technique == "none") req.shadows.enabled = false;
    else if (technique == "hard") req.shadows.filterLinear = false;
    else if (technique != "pcf")
        return fail(2, "--technique '" + technique + "' is not available (none, hard, pcf)");

    StandaloneOptions options;
    options.validate = args->flag("validate");
    auto offscreen = tools::Offscreen::create(options);
    if (!offscreen) return fail(1, offscreen.error().describe());
    auto frame = (*offscreen)->render(*scene, req);
    if (!frame) return fail(frame.error().code == Errc::InvalidArgument ? 2 : 1, frame.error().describe());

    if (args->has("out")) {
        if (auto w = tools::writePng(args->string("out"), tools::encodeSrgb(frame->linear)); !w)
            return fail(2, w.error().message);
    }
    if (args->has("graph-dot")) {
        if (auto w = tools::writeFileAtomic(args->string("graph-dot"), frame->graphDot); !w)
            return fail(2, w.error().message);
    }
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
