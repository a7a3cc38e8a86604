// penumbra-bench [--scenes a,b,...] [--out DIR] [--quick] [--frames N] [--fresh]
// The speed/accuracy matrix (docs/tradeoffs.md): every technique and knob over the built-in
// scenes, the extremes and the shared models, each cell timed on the GPU (median of N frames,
// timestamp queries) and on the CPU, its shadow memory counted, and its error measured against the
// Embree ray-cast reference with the metrics of contracts/aov.md. Writes DIR/results.csv,
// DIR/results.json, a Pareto plot per scene (DIR/pareto_<scene>.svg) and DIR/presets.md; with a
// results.csv already in DIR it resumes, skipping the cells it holds (--fresh starts over).
// Exit status: 0 ok, 2 bad arguments, 1 failure.
#include <penumbra/builtin_scenes.h>
#include "args.h"
#include "cli.h"
#include "extreme_scenes.h"
#include "floors.h"
#include "image_io.h"
#include "offscreen.h"
#include "reference.h"
#include "scene_input.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unistd.h>

#include <optional>

using namespace penumbra;

namespace {

struct Config {
    std::string id;           // unique within a scene
    std::string technique;    // hard, pcf, box, poisson, pcss, moments, planar
    ShadowSettings shadows;
    PlanarSettings planar;
    std::string family;       // resolution, filter, moments, format, bias, cascades, peer, planar, virtual
    std::optional<VirtualShadowInfo> virtualShadows;  // a sun's virtual shadow map (other lights: `shadows`)
};

const char* kColumns =
    "scene,config,family,technique,resolution,format,filter,taps,cascades,bias_constant,bias_slope,normal_offset,"
    "light_ms,main_ms,frame_ms,cpu_ms,shadow_bytes,floor_depth_ms,light_ratio,filter_ms,floor_compare_ms,filter_ratio,"
    "mismatch,acne,leak,mae,error,judged";

Config make(const std::string& id, const std::string& family, ShadowFilter f, uint32_t res = 2048,
            VkFormat fmt = VK_FORMAT_D32_SFLOAT) {
    Config c;
    c.id = id;
    c.family = family;
    c.technique = shadowFilterName(f);
    c.shadows.filter = f;
    c.shadows.resolution = res;
    c.shadows.format = fmt;
    c.shadows.cache = false;  // every frame renders its map: the cost is the light pass's
    return c;
}

std::vector<Config> configs(bool quick) {
    std::vector<Config> out;
    for (uint32_t r : quick ? std::vector<uint32_t>{256, 1024} : std::vector<uint32_t>{256, 512, 1024, 2048, 4096})
        out.push_back(make("pcf_" + std::to_string(r), "resolution", ShadowFilter::Bilinear, r));
    // Virtual shadow maps for the sun (other lights keep the 2048^2 2x2 PCF map): 16 clipmap levels
    // from a pixel's footprint at the near plane, a pool of 1024 pages of 128^2 D32 (64 MiB, four
    // 2048^2 cascades' memory), 1, 2 or 4 texels across a pixel's footprint. The cache is off like
    // every cell's: each frame draws every page it asks for again.
    for (uint32_t t : quick ? std::vector<uint32_t>{2} : std::vector<uint32_t>{1, 2, 4}) {
        Config c = make("virtual_t" + std::to_string(t), "virtual", ShadowFilter::Bilinear);
        c.technique = "virtual";
        VirtualShadowInfo info;
        info.levels = 16;
        info.level0Extent = 0.0;
        info.texelsPerPixel = double(t);
        c.virtualShadows = info;
        out.push_back(c);
    }
    if (quick) return out;
    out.push_back(make("hard_2048", "filter", ShadowFilter::Hard));
    Config shader = make("pcf_shader_2048", "filter", ShadowFilter::Bilinear);
    shader.shadows.shaderBilinear = true;
    out.push_back(shader);
    for (uint32_t n : {3u, 5u, 7u}) {
        Config c = make("box" + std::to_string(n) + "_2048", "filter", ShadowFilter::Box);
        c.shadows.pcfSize = n;
        out.push_back(c);
    }
    for (uint32_t t : {8u, 16u, 32u}) {
        Config c = make("poisson" + std::to_string(t) + "_2048", "filter", ShadowFilter::Poisson);
        c.shadows.poissonTaps = t;
        out.push_back(c);
    }
    for (uint32_t t : {8u, 16u}) {
        Config c = make("pcss" + std::to_string(t) + "_2048", "filter", ShadowFilter::Pcss);
        c.shadows.pcssBlockerTaps = t;
        c.shadows.pcssFilterTaps = 2 * t;
        out.push_back(c);
    }
    // Moment shadow maps: the blur's radius sets the penumbra (2r + 1 texels), one tap in the main
    // pass. At 1024^2 their 20 bytes a texel (depth and four floats) are the memory of a 2048^2 D32
    // map's 4: the comparison is at equal memory.
    for (uint32_t r : {1u, 2u, 4u, 8u}) {
        Config c = make("moments_r" + std::to_string(r) + "_1024", "moments", ShadowFilter::Moments, 1024);
        c.shadows.momentBlurTexels = r;
        out.push_back(c);
    }
    // Half-resolution moments beside a 2048^2 map: a moment texel per 2x2 depths (8 bytes a map
    // texel in all), the blur in moment texels.
    for (uint32_t r : {1u, 2u}) {
        Config c = make("moments_half_r" + std::to_string(r) + "_2048", "moments", ShadowFilter::Moments);
        c.shadows.momentBlurTexels = r;
        c.shadows.momentDownsample = 2;
        out.push_back(c);
    }
    for (uint32_t r : {1024u, 2048u}) out.push_back(make("pcf_d16_" + std::to_string(r), "format", ShadowFilter::Bilinear, r, VK_FORMAT_D16_UNORM));
    for (float off : {0.0f, 1.5f}) {
        Config c = make("pcf_offset" + std::to_string(int(off * 10)), "bias", ShadowFilter::Bilinear);
        c.shadows.normalOffsetTexels = off;
        out.push_back(c);
    }
    for (uint32_t k : {1u, 2u, 4u}) {
        Config c = make("pcf_cascades" + std::to_string(k), "cascades", ShadowFilter::Bilinear);
        c.shadows.cascades = k;
        out.push_back(c);
    }
    // Peers' defaults, as points for comparison.
    Config willems = make("willems", "peer", ShadowFilter::Box, 2048, VK_FORMAT_D16_UNORM);
    willems.shadows.pcfSize = 3;
    willems.shadows.biasConstant = 1.25f;
    willems.shadows.biasSlope = 1.75f;
    willems.shadows.normalOffsetTexels = 0.0f;
    out.push_back(willems);
    // Filament: 1024^2, hardware 2x2 PCF, constant bias 0.001 m (converted per map below), normal bias 1.
    Config filament = make("filament", "peer", ShadowFilter::Bilinear, 1024);
    filament.shadows.biasSlope = 0.0f;
    filament.shadows.normalOffsetTexels = 1.0f;
    out.push_back(filament);
    Config planar;
    planar.id = "planar";
    planar.family = "planar";
    planar.technique = "planar";
    planar.shadows.enabled = false;
    planar.planar.enabled = true;
    out.push_back(planar);
    return out;
}

Result<Scene> sceneByName(const std::string& name) {
    if (name == "grazing_poles") return test::grazingPoles();
    if (name == "hovering_slab") return test::hoveringSlab();
    if (name == "thin_wall") return test::thinWall();
    if (name == "tiny") return test::scaled(*builtinScene("default"), 0.001, "tiny");
    if (name == "huge") return test::scaled(*builtinScene("default"), 1000.0, "huge");
    if (name == "deep_view") return test::deepView();
    if (name == "dense") {
        Scene s = test::casterField(1000000, LightType::Directional);
        s.name = "dense";
        return s;
    }
    std::vector<std::string> warnings;
    tools::SceneInput input;
    input.ground = tools::isScenePath(name);
    return tools::loadSceneInput(name, input, warnings);
}

std::vector<std::string> defaultScenes(bool quick) {
    if (quick) return {"default", "hovering_slab"};
    std::vector<std::string> s = {"default", "spotsoft", "pointroom", "planar", "far", "grazing_poles", "hovering_slab",
                                  "thin_wall", "tiny", "huge", "deep_view", "dense"};
    for (const char* m : {"Duck/Duck.glb", "SheenChair/SheenChair.gltf", "ToyCar/ToyCar.gltf"}) {
        const std::string p = std::string(PENUMBRA_ASSETS_DIR) + "/" + m;
        if (std::filesystem::exists(p)) s.push_back(p);
    }
    return s;
}

std::string sceneLabel(const std::string& name) {
    return tools::isScenePath(name) ? std::filesystem::path(name).stem().string() : name;
}

struct Row {
    std::map<std::string, std::string> v;
    double num(const std::string& k) const { return std::atof(v.at(k).c_str()); }
};

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, sep);) out.push_back(item);
    return out;
}

// Non-dominated rows (lower frame_ms and lower error), sorted by time.
std::vector<const Row*> paretoFront(const std::vector<const Row*>& rows) {
    std::vector<const Row*> front;
    for (const Row* a : rows) {
        bool dominated = false;
        for (const Row* b : rows)
            dominated |= b != a && b->num("frame_ms") <= a->num("frame_ms") && b->num("error") <= a->num("error") &&
                         (b->num("frame_ms") < a->num("frame_ms") || b->num("error") < a->num("error"));
        if (!dominated) front.push_back(a);
    }
    std::sort(front.begin(), front.end(), [](const Row* a, const Row* b) { return a->num("frame_ms") < b->num("frame_ms"); });
    return front;
}

// Linear time on x, log error on y. A quick look only: the readable plots (PNG, with axes, units,
// labels and a legend) are drawn from results.csv by docs/plot_tradeoffs.py (docs/tradeoffs.md).
struct PlotScale {
    double W, H, L, R, T, B, tMax = 1e-9, lo = 0, hi = 1;
    PlotScale(const std::vector<const Row*>& rows, double w, double h, double l, double r, double t, double b)
        : W(w), H(h), L(l), R(r), T(t), B(b) {
        double eMax = 1e-12, eMin = 1e30;
        for (const Row* row : rows) {
            tMax = std::max(tMax, row->num("frame_ms"));
            eMax = std::max(eMax, row->num("error"));
            if (row->num("error") > 0) eMin = std::min(eMin, row->num("error"));
        }
        if (eMin > eMax) eMin = eMax / 10;
        lo = std::log10(std::max(eMin * 0.5, 1e-7));
        hi = std::log10(eMax * 2);
    }
    double x(double t) const { return L + (W - L - R) * t / (tMax * 1.05); }
    double y(double e) const { return T + (H - T - B) * (1 - (std::log10(std::max(e, std::pow(10.0, lo))) - lo) / (hi - lo)); }
};

std::string svgPlot(const std::string& title, const std::vector<const Row*>& rows, const std::vector<const Row*>& front) {
    const double W = 720, H = 440, L = 70, R = 20, T = 40, B = 50;
    const PlotScale sc(rows, W, H, L, R, T, B);
    const double lo = sc.lo, hi = sc.hi, tMax = sc.tMax;
    auto X = [&](double t) { return sc.x(t); };
    auto Y = [&](double e) { return sc.y(e); };
    std::ostringstream s;
    s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' font-family='sans-serif' font-size='11'>\n"
      << "<rect width='100%' height='100%' fill='white'/>\n<text x='" << L << "' y='22' font-size='14'>" << title << "</text>\n"
      << "<line x1='" << L << "' y1='" << H - B << "' x2='" << W - R << "' y2='" << H - B << "' stroke='black'/>\n"
      << "<line x1='" << L << "' y1='" << T << "' x2='" << L << "' y2='" << H - B << "' stroke='black'/>\n"
      << "<text x='" << (W / 2) << "' y='" << H - 12 << "'>frame GPU ms (light + main)</text>\n"
      << "<text x='14' y='" << H / 2 << "' transform='rotate(-90 14 " << H / 2 << ")'>error (log)</text>\n";
    for (int d = int(std::ceil(lo)); d <= int(std::floor(hi)); ++d)
        s << "<text x='" << L - 44 << "' y='" << Y(std::pow(10.0, d)) + 4 << "'>1e" << d << "</text>\n";
    for (int k = 0; k <= 4; ++k)
        s << "<text x='" << X(tMax * k / 4) - 8 << "' y='" << H - B + 16 << "'>" << std::lround(tMax * k / 4) << "</text>\n";
    s << "<polyline fill='none' stroke='#d33' stroke-width='2' points='";
    for (const Row* r : front) s << X(r->num("frame_ms")) << "," << Y(r->num("error")) << " ";
    s << "'/>\n";
    for (const Row* r : rows) {
        const bool peer = r->v.at("family") == "peer";
        s << "<circle cx='" << X(r->num("frame_ms")) << "' cy='" << Y(r->num("error")) << "' r='4' fill='"
          << (peer ? "#2a2" : "#36c") << "'/><text x='" << X(r->num("frame_ms")) + 6 << "' y='" << Y(r->num("error")) - 4
          << "' fill='#555'>" << r->v.at("config") << "</text>\n";
    }
    s << "</svg>\n";
    return s.str();
}

void progress(size_t done, size_t total, double elapsed) {
    if (!isatty(2)) return;
    const int width = 30;
    const int filled = total ? int(width * done / total) : width;
    const double eta = done ? elapsed / double(done) * double(total - done) : 0;
    std::fprintf(stderr, "\r[%s%s] %zu/%zu  elapsed %.0fs  ETA %.0fs ", std::string(size_t(filled), '#').c_str(),
                 std::string(size_t(width - filled), '.').c_str(), done, total, elapsed, eta);
    if (done == total) std::fputc('\n', stderr);
}

// The averages over the scenes, one line per configuration in matrix order (docs/tradeoffs.md):
// means of time, ratios, bytes, mismatch and error; the worst single scene's acne and leaks.
std::string summaryTable(const std::vector<Row>& rows) {
    std::vector<std::string> order;
    std::map<std::string, std::vector<const Row*>> byConfig;
    for (const Row& r : rows) {
        const std::string& c = r.v.at("config");
        if (!byConfig.count(c)) order.push_back(c);
        byConfig[c].push_back(&r);
    }
    std::string out =
        "| config | scenes | mean frame ms | mean light ms | mean main ms | light / bare depth | filter / bare compare | CPU ms | "
        "shadow MB | mean mismatch | worst acne | worst leak | mean error |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const std::string& c : order) {
        const auto& list = byConfig[c];
        auto mean = [&](const char* key) {
            double sum = 0;
            for (const Row* r : list) sum += r->num(key);
            return sum / double(list.size());
        };
        auto worst = [&](const char* key) {
            double w = 0;
            for (const Row* r : list) w = std::max(w, r->num(key));
            return w;
        };
        char b[512];
        std::snprintf(b, sizeof b, "| %s | %zu | %.1f | %.1f | %.1f | %.2f | %.2f | %.3f | %.1f | %.3f%% | %.3f%% | %.3f%% | %.5f |\n",
                      c.c_str(), list.size(), mean("frame_ms"), mean("light_ms"), mean("main_ms"), mean("light_ratio"),
                      mean("filter_ratio"), mean("cpu_ms"), mean("shadow_bytes") / (1024.0 * 1024.0), 100.0 * mean("mismatch"),
                      100.0 * worst("acne"), 100.0 * worst("leak"), mean("error"));
        out += b;
    }
    return out;
}

constexpr const char* kTool = "penumbra-bench";

int run(int argc, char** argv) {
    auto args = tools::Args::parse(argc, argv, {"quick", "fresh", "help"}, {"scenes", "out", "frames"});
    if (!args) return tools::fail(kTool, args.error());
    if (args->flag("help")) {
        std::fputs("usage: penumbra-bench [--scenes a,b,...] [--out DIR] [--quick] [--frames N] [--fresh]\n", stdout);
        return 0;
    }
    if (!args->positional().empty())
        return tools::fail(kTool, tools::kExitBadInput, "unexpected argument '" + args->positional()[0] + "' (see --help)");
    const bool quick = args->flag("quick");
    auto framesArg = args->integer("frames", quick ? 3 : 21, 3, 1000);
    if (!framesArg) return tools::fail(kTool, framesArg.error());
    const uint32_t frames = uint32_t(*framesArg);
    const std::string dir = args->string("out", "bench-out");
    const std::vector<std::string> scenes = args->has("scenes") ? split(args->string("scenes"), ',') : defaultScenes(quick);
    const std::vector<Config> cfgs = configs(quick);
    // Every argument is checked, every scene loaded, before anything is created.
    if (scenes.empty()) return tools::fail(kTool, tools::kExitBadInput, "--scenes names no scene");
    std::vector<Scene> loaded;
    for (const std::string& name : scenes) {
        tools::currentInput() = name;
        auto scene = sceneByName(name);
        if (!scene) return tools::fail(kTool, scene.error());
        loaded.push_back(std::move(*scene));
    }
    tools::currentInput().clear();
    std::error_code ec;
    if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
        return tools::fail(kTool, tools::kExitBadInput, "--out '" + dir + "' exists and is not a directory");
    if (!std::filesystem::is_directory(dir, ec) && !std::filesystem::create_directories(dir, ec))
        return tools::fail(kTool, tools::kExitBadInput, "--out '" + dir + "' cannot be created: " + ec.message());
    for (const char* f : {"results.csv", "results.json", "presets.md", "summary.md"})
        if (auto ok = tools::checkWritable(dir + "/" + f); !ok) return tools::fail(kTool, tools::kExitBadInput, "--out: " + ok.error().message);

    // Resume: keep the rows already measured.
    std::vector<Row> rows;
    std::set<std::string> done;
    const std::string csvPath = dir + "/results.csv";
    if (!args->flag("fresh")) {
        std::ifstream in(csvPath);
        std::string header, line;
        if (std::getline(in, header) && header == kColumns) {
            const auto cols = split(header, ',');
            while (std::getline(in, line)) {
                const auto vals = split(line, ',');
                if (vals.size() != cols.size()) continue;
                Row r;
                for (size_t i = 0; i < cols.size(); ++i) r.v[cols[i]] = vals[i];
                done.insert(r.v["scene"] + "/" + r.v["config"]);
                rows.push_back(r);
            }
        }
    }
    auto device = StandaloneDevice::create({});
    if (!device) return tools::fail(kTool, device.error());
    tools::Floors floors(**device);
    const uint32_t W = quick ? 320 : 640, H = quick ? 180 : 360;
    size_t total = scenes.size() * cfgs.size(), count = 0;
    std::map<std::string, double> depthFloors;
    std::map<uint32_t, double> compareFloors;
    const auto start = std::chrono::steady_clock::now();
    auto flush = [&] {
        std::string csv = std::string(kColumns) + "\n";
        const auto cols = split(kColumns, ',');
        for (const Row& r : rows) {
            for (size_t i = 0; i < cols.size(); ++i) csv += (i ? "," : "") + r.v.at(cols[i]);
            csv += "\n";
        }
        return tools::writeFileAtomic(csvPath, csv);
    };
    for (size_t sceneIndex = 0; sceneIndex < scenes.size(); ++sceneIndex) {
        const std::string& name = scenes[sceneIndex];
        const Scene* scene = &loaded[sceneIndex];
        auto occluders = reference::RayCaster::create(*scene, true);
        auto everything = reference::RayCaster::create(*scene, false);
        if (!occluders || !everything) return 1;
        const Light& light = scene->lights[0];
        const bool soft = (light.type == LightType::Directional ? light.angularRadius : light.radius) > 0;
        const std::string label = sceneLabel(name);
        double baseMainMs = -1;
        for (const Config& c : cfgs) {
            progress(count++, total, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
            if (done.count(label + "/" + c.id)) continue;
            bool hasReceiver = false;
            for (const MeshInstance& i : scene->instances) hasReceiver |= i.receiver;
            if (c.planar.enabled && (!hasReceiver || light.type == LightType::Spot)) continue;  // planar needs a receiver
            tools::RenderRequest req;
            req.width = W;
            req.height = H;
            req.frames = frames;
            req.timing = true;
            req.aov = true;
            req.shadows = c.shadows;
            req.planar = c.planar;
            req.virtualShadows = c.virtualShadows;
            const bool virtualSun = c.virtualShadows && light.type == LightType::Directional;
            if (virtualSun) req.frames = frames + 4;  // the first marks come back two frames on, and the bias settles
            if (c.id == "filament") {
                // 0.001 m of constant bias in raster units of the fitted map: a D32 step near depth 1 is
                // 2^-24 of the depth range.
                const ShadowPlan plan = planShadow(light, {scene->worldBounds(), scene->worldBounds()}, scene->cameras[0], W, H,
                                                   c.shadows, true);
                const double range = plan.type == LightType::Directional ? plan.depthRange[0] : plan.farPlane - plan.nearPlane;
                req.shadows.biasConstant = float(0.001 / std::max(range, 1e-9) * std::ldexp(1.0, 24));
            }
            auto r = tools::renderOffscreen(**device, *scene, req);
            if (!r) {
                std::fprintf(stderr, "penumbra-bench: %s/%s: %s\n", label.c_str(), c.id.c_str(), r.error().describe().c_str());
                return 1;
            }
            std::vector<uint8_t> mask;
            if (c.planar.enabled) {
                const auto picked = reference::pickInstances(**everything, r->view, r->proj, W, H);
                mask.resize(picked.size());
                for (size_t i = 0; i < picked.size(); ++i) mask[i] = picked[i] != UINT32_MAX && scene->instances[picked[i]].receiver;
            }
            const auto m = reference::compareVisibility(r->aov, **occluders, light, 64, 2, nullptr, mask.empty() ? nullptr : &mask);
            double lightMs = 0;
            for (const auto& [pass, ms] : r->medianMs)
                if (pass.rfind("shadow.", 0) == 0) lightMs += ms;
            // Floors, measured once per distinct map (scene, size, layers) and per tap count.
            double floorMs = 0;
            if (r->shadow.rendered) {
                const std::string key = label + "/" + std::to_string(r->shadow.resolution) + "x" + std::to_string(r->shadow.layers);
                if (!depthFloors.count(key)) depthFloors[key] = floors.depthPass(*scene, r->shadow, std::min(frames, 7u));
                floorMs = depthFloors[key];
            }
            // Moments keep four floats a texel beside the depth.
            const size_t texelBytes =
                (c.shadows.format == VK_FORMAT_D16_UNORM ? 2 : 4) +
                (c.shadows.filter == ShadowFilter::Moments && r->shadow.type != LightType::Point
                     ? 16 / (c.shadows.momentDownsample * c.shadows.momentDownsample)
                     : 0);
            size_t bytes = r->shadow.rendered ? size_t(r->shadow.resolution) * r->shadow.resolution * r->shadow.layers * texelBytes : 0;
            if (virtualSun)
                bytes = size_t(c.virtualShadows->physicalPages) * c.virtualShadows->pageTexels * c.virtualShadows->pageTexels * 4;
            const double error = soft ? m.meanAbsError : m.mismatch + 10.0 * (m.acneFraction + m.leakFraction);
            // The filter's cost over an unshadowed main pass, against the bare compare floor.
            if (baseMainMs < 0) {
                tools::RenderRequest none = req;
                none.shadows.enabled = false;
                none.planar.enabled = false;
                none.aov = true;
                auto b = tools::renderOffscreen(**device, *scene, none);
                baseMainMs = b ? b->medianMs["main"] : 0.0;
            }
            const uint32_t taps = c.shadows.filter == ShadowFilter::Box ? c.shadows.pcfSize * c.shadows.pcfSize
                                  : c.shadows.filter == ShadowFilter::Poisson ? c.shadows.poissonTaps
                                  : c.shadows.filter == ShadowFilter::Pcss ? c.shadows.pcssBlockerTaps + c.shadows.pcssFilterTaps
                                  : c.shadows.shaderBilinear ? 4u : 1u;
            const double filterMs = std::max(r->medianMs["main"] - baseMainMs, 0.0);
            if (r->shadow.rendered && !compareFloors.count(taps)) compareFloors[taps] = floors.comparePass(taps, W, H, std::min(frames, 7u));
            const double compareMs = r->shadow.rendered ? compareFloors[taps] : 0.0;
            Row row;
            auto num = [](double v) {
                char b[32];
                std::snprintf(b, sizeof b, "%.6g", std::isfinite(v) ? v : 0.0);
                return std::string(b);
            };
            row.v = {{"scene", label}, {"config", c.id}, {"family", c.family}, {"technique", c.technique},
                     {"resolution", std::to_string(c.planar.enabled ? 0 : c.shadows.resolution)},
                     {"format", c.planar.enabled ? "-" : formatName(c.shadows.format)}, {"filter", c.technique},
                     {"taps", std::to_string(c.shadows.filter == ShadowFilter::Box ? c.shadows.pcfSize * c.shadows.pcfSize
                                             : c.shadows.filter == ShadowFilter::Poisson ? c.shadows.poissonTaps
                                             : c.shadows.filter == ShadowFilter::Pcss ? c.shadows.pcssBlockerTaps + c.shadows.pcssFilterTaps
                                                                                      : 1u)},
                     {"cascades", std::to_string(r->shadow.type == LightType::Directional ? r->shadow.layers : 0)},
                     {"bias_constant", num(req.shadows.biasConstant)}, {"bias_slope", num(c.shadows.biasSlope)},
                     {"normal_offset", num(c.shadows.normalOffsetTexels)}, {"light_ms", num(lightMs)},
                     {"main_ms", num(r->medianMs["main"])}, {"frame_ms", num(r->frameMs)}, {"cpu_ms", num(r->cpuMs)},
                     {"shadow_bytes", std::to_string(bytes)}, {"floor_depth_ms", num(floorMs)},
                     {"light_ratio", num(floorMs > 0 ? lightMs / floorMs : 0.0)}, {"filter_ms", num(filterMs)},
                     {"floor_compare_ms", num(compareMs)}, {"filter_ratio", num(compareMs > 0 ? filterMs / compareMs : 0.0)},
                     {"mismatch", num(m.mismatch)},
                     {"acne", num(m.acneFraction)}, {"leak", num(m.leakFraction)}, {"mae", num(m.meanAbsError)},
                     {"error", num(error)}, {"judged", std::to_string(m.judged)}};
            rows.push_back(row);
            if (auto ok = flush(); !ok) return tools::fail(kTool, ok.error());  // after every cell: an interrupted run resumes
        }
    }
    progress(total, total, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());

    // JSON, plots, and presets from the data.
    nlohmann::json j = nlohmann::json::array();
    for (const Row& r : rows) j.push_back(r.v);
    std::vector<tools::PendingFile> files = {{dir + "/results.json", j.dump(1) + "\n"}};
    std::map<std::string, std::vector<const Row*>> byScene;
    for (const Row& r : rows) byScene[r.v.at("scene")].push_back(&r);
    for (const auto& [scene, list] : byScene) {
        const auto front = paretoFront(list);
        files.push_back({dir + "/pareto_" + scene + ".svg", svgPlot(scene + ": error against GPU time", list, front)});
    }
    // Presets: average time and error of each shadow-map config over the scenes that ran them all.
    std::map<std::string, std::pair<double, double>> sums;
    std::map<std::string, int> n;
    for (const Row& r : rows) {
        if (r.v.at("technique") == "planar" || r.v.at("family") == "peer") continue;
        sums[r.v.at("config")].first += r.num("frame_ms");
        sums[r.v.at("config")].second += r.num("error");
        ++n[r.v.at("config")];
    }
    std::vector<Row> avg;
    for (const auto& [cfg, s] : sums) {
        Row r;
        r.v = {{"config", cfg}, {"family", "avg"}, {"frame_ms", std::to_string(s.first / n[cfg])}, {"error", std::to_string(s.second / n[cfg])}};
        avg.push_back(r);
    }
    std::vector<const Row*> avgPtr;
    for (const Row& r : avg) avgPtr.push_back(&r);
    const auto front = paretoFront(avgPtr);
    // low: the fastest point of the front; ultra: its most accurate; high: the front point nearest
    // the middle in log error; medium: the library's defaults (2048^2 D32, 2x2 PCF), with how far
    // it is from the front (the front's error at its time, interpolated).
    std::string presets = "| preset | config | mean frame ms | mean error | on the front |\n|---|---|---:|---:|---|\n";
    auto onFront = [&](const Row* p) {
        for (const Row* f : front) if (f == p) return std::string("yes");
        // The front's error at p's time: the best error among front points no slower than p.
        double best = 1e300;
        for (const Row* f : front) if (f->num("frame_ms") <= p->num("frame_ms")) best = std::min(best, f->num("error"));
        char b[96];
        std::snprintf(b, sizeof b, "no: %.2fx the front's error at its cost", best < 1e300 && best > 0 ? p->num("error") / best : 0.0);
        return std::string(b);
    };
    auto line = [&](const char* name, const Row* p) {
        char b[256];
        std::snprintf(b, sizeof b, "| %s | %s | %.2f | %.5f | %s |\n", name, p->v.at("config").c_str(), p->num("frame_ms"),
                      p->num("error"), onFront(p).c_str());
        presets += b;
    };
    if (!front.empty()) {
        const Row* defaults = nullptr;
        for (const Row& r : avg) if (r.v.at("config") == "pcf_2048") defaults = &r;
        const Row* mid = front[front.size() / 2];
        line("low", front.front());
        if (defaults) line("medium (defaults)", defaults);
        line("high", front.size() > 2 ? front[front.size() - 2] : mid);
        line("ultra", front.back());
    }
    presets += "\nPareto front over the scene-averaged configs:";
    for (const Row* r : front) presets += " " + r->v.at("config");
    presets += "\n";
    files.push_back({dir + "/presets.md", presets});
    files.push_back({dir + "/summary.md", summaryTable(rows)});
    if (auto ok = tools::writeFilesAtomic(files); !ok) return tools::fail(kTool, ok.error());
    std::printf("%zu cells in %s/results.csv\n%s", rows.size(), dir.c_str(), presets.c_str());
    // With validation on (PENUMBRA_VALIDATE=1: ctest's quick run), any message fails the run.
    if (const size_t messages = (*device)->validationMessageCount(); messages > 0) {
        std::fprintf(stderr, "%s: %zu validation message(s), the first: %s\n", kTool, messages,
                     (*device)->validationMessages().front().c_str());
        return 1;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return tools::runTool(kTool, [&] { return run(argc, argv); });
}
