// Reads back what a tool wrote and checks it, so that a CLI test asserts more than exit 0.
//   penumbra_check_outputs png IMAGE.png W H
//       decodes; W x H; not one flat colour (at least 16 distinct colours).
//   penumbra_check_outputs dot GRAPH.dot PASS...
//       a Graphviz digraph naming every PASS.
//   penumbra_check_outputs view IMAGE.png AOV.exr STATS.json W H [--ground]
//       the PNG as above; AOV.exr as contracts/aov.md: channels P.X P.Y P.Z N.X N.Y N.Z V A, W x H,
//       A 0 or 1, N unit where covered, V in [0, 1], P N V zero where not; STATS.json with the
//       camera (view, proj: 16 finite numbers; W, H), lights (each with the contract's fields,
//       unit direction), technique, frames, and (--ground) the ground plane's triangles; and the
//       two agree: every covered pixel's P, projected with the stats' proj x view, lands inside
//       its own pixel (0.5 pixel, plus 0.01 for float rounding). That last check ties the AOV to
//       the camera the stats report, independently of the renderer.
// Exit 0 when everything holds, 1 with one line per failure otherwise, 2 on bad usage.
#include <penumbra/dump.h>

#include <nlohmann/json.hpp>
#include <stb_image.h>

#include <glm/glm.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

int g_failures = 0;

void fail(const std::string& what) {
    std::fprintf(stderr, "check_outputs: %s\n", what.c_str());
    ++g_failures;
}

void checkPng(const std::string& path, int w, int h) {
    int pw = 0, ph = 0, n = 0;
    unsigned char* px = stbi_load(path.c_str(), &pw, &ph, &n, 4);
    if (!px) return fail(path + ": not a readable PNG (" + stbi_failure_reason() + ")");
    if (pw != w || ph != h) fail(path + ": " + std::to_string(pw) + "x" + std::to_string(ph) + ", expected " + std::to_string(w) + "x" + std::to_string(h));
    std::set<uint32_t> colours;
    for (int i = 0; i < pw * ph && colours.size() < 16; ++i)
        colours.insert(uint32_t(px[i * 4]) | uint32_t(px[i * 4 + 1]) << 8 | uint32_t(px[i * 4 + 2]) << 16);
    if (colours.size() < 16) fail(path + ": only " + std::to_string(colours.size()) + " distinct colours: a flat image");
    stbi_image_free(px);
    std::printf("%s: %dx%d PNG, at least %zu colours\n", path.c_str(), pw, ph, colours.size());
}

void checkDot(const std::string& path, const std::vector<std::string>& passes) {
    std::ifstream in(path);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    if (text.find("digraph") == std::string::npos) return fail(path + ": not a Graphviz digraph");
    for (const std::string& p : passes)
        if (text.find("label=\"" + p) == std::string::npos) fail(path + ": no pass '" + p + "'");
    std::printf("%s: digraph with %zu named passes\n", path.c_str(), passes.size());
}

bool finiteNumbers(const nlohmann::json& a, size_t n) {
    if (!a.is_array() || a.size() != n) return false;
    for (const auto& v : a)
        if (!v.is_number() || !std::isfinite(v.get<double>())) return false;
    return true;
}

glm::dmat4 matrixOf(const nlohmann::json& a) {
    glm::dmat4 m(1.0);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = a[size_t(c * 4 + r)].get<double>();
    return m;
}

const std::vector<float>* channel(const penumbra::ExrPart& part, const std::string& name) {
    for (const auto& c : part.channels)
        if (c.name == name) return &c.pixels;
    return nullptr;
}

void checkView(const std::string& png, const std::string& exr, const std::string& stats, int w, int h, bool ground) {
    checkPng(png, w, h);
    std::ifstream in(stats);
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        return fail(stats + ": not JSON: " + e.what());
    }
    const auto& cam = j["camera"];
    if (!finiteNumbers(cam["view"], 16) || !finiteNumbers(cam["proj"], 16) || !finiteNumbers(cam["position"], 3))
        return fail(stats + ": camera.view, camera.proj or camera.position are not 16, 16 and 3 finite numbers");
    if (cam["width"] != w || cam["height"] != h) fail(stats + ": camera width/height differ from the image's");
    if (!j["scene"].is_string() || !j["technique"].is_string() || !j["frames"].is_number_integer())
        fail(stats + ": scene, technique or frames missing");
    if (!j["lights"].is_array() || j["lights"].empty()) fail(stats + ": no lights");
    for (const auto& l : j["lights"]) {
        for (const char* key : {"type", "position", "direction", "radius", "angular_radius", "range", "inner_cone_angle", "outer_cone_angle"})
            if (!l.contains(key)) fail(stats + ": a light without '" + key + "'");
        if (finiteNumbers(l["direction"], 3)) {
            const glm::dvec3 d(l["direction"][0].get<double>(), l["direction"][1].get<double>(), l["direction"][2].get<double>());
            if (std::abs(glm::length(d) - 1.0) > 1e-4) fail(stats + ": a light direction is not unit length");
        }
    }
    if (ground) {
        const auto& extra = j["extra_geometry"];
        if (!extra.is_array() || extra.empty() || !extra[0]["positions"].is_array() || extra[0]["positions"].empty() ||
            extra[0]["positions"].size() % 3 != 0)
            fail(stats + ": --ground but no extra_geometry triangles");
    }
    auto parts = penumbra::readExr(exr);
    if (!parts) return fail(exr + ": " + parts.error().message);
    if (parts->size() != 1) return fail(exr + ": " + std::to_string(parts->size()) + " parts, expected 1");
    const penumbra::ExrPart& part = (*parts)[0];
    if (int(part.width) != w || int(part.height) != h) return fail(exr + ": not " + std::to_string(w) + "x" + std::to_string(h));
    const char* names[8] = {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "V", "A"};
    const std::vector<float>* ch[8];
    for (int c = 0; c < 8; ++c) {
        ch[c] = channel(part, names[c]);
        if (!ch[c] || ch[c]->size() != size_t(w) * h) return fail(exr + ": no channel " + names[c] + " of W x H values");
    }
    const glm::dmat4 clipFromWorld = matrixOf(cam["proj"]) * matrixOf(cam["view"]);
    size_t covered = 0, badA = 0, badN = 0, badV = 0, badEmpty = 0, badProjection = 0;
    double worstPx = 0;
    for (size_t i = 0; i < size_t(w) * h; ++i) {
        const float a = (*ch[7])[i];
        if (a != 0.0f && a != 1.0f) ++badA;
        if (a == 0.0f) {
            for (int c = 0; c < 7; ++c) badEmpty += (*ch[c])[i] != 0.0f;
            continue;
        }
        ++covered;
        const glm::dvec3 n((*ch[3])[i], (*ch[4])[i], (*ch[5])[i]);
        badN += std::abs(glm::length(n) - 1.0) > 1e-3;
        badV += !((*ch[6])[i] >= 0.0f && (*ch[6])[i] <= 1.0f);
        const glm::dvec4 clip = clipFromWorld * glm::dvec4((*ch[0])[i], (*ch[1])[i], (*ch[2])[i], 1.0);
        const double x = (clip.x / clip.w + 1) * 0.5 * w, y = (clip.y / clip.w + 1) * 0.5 * h;  // Vulkan: y down
        const double px = double(i % size_t(w)) + 0.5, py = double(i / size_t(w)) + 0.5;
        const double off = std::max(std::abs(x - px), std::abs(y - py));
        worstPx = std::max(worstPx, off);
        badProjection += !(off <= 0.51);
    }
    if (covered < size_t(w) * h / 10) fail(exr + ": only " + std::to_string(covered) + " covered pixels");
    if (badA) fail(exr + ": " + std::to_string(badA) + " pixels with A neither 0 nor 1");
    if (badEmpty) fail(exr + ": " + std::to_string(badEmpty) + " non-zero P, N or V values where A = 0");
    if (badN) fail(exr + ": " + std::to_string(badN) + " covered pixels whose N is not unit length");
    if (badV) fail(exr + ": " + std::to_string(badV) + " covered pixels with V outside [0, 1]");
    if (badProjection) fail(exr + ": " + std::to_string(badProjection) + " covered pixels whose P projects outside their pixel");
    std::printf("%s: %zu covered pixels, P projects within %.4f px of each pixel centre with the stats' camera\n", exr.c_str(),
                covered, worstPx);
}

}  // namespace

int main(int argc, char** argv) {
    const std::vector<std::string> a(argv + 1, argv + argc);
    if (a.size() == 4 && a[0] == "png") checkPng(a[1], std::atoi(a[2].c_str()), std::atoi(a[3].c_str()));
    else if (a.size() >= 2 && a[0] == "dot") checkDot(a[1], std::vector<std::string>(a.begin() + 2, a.end()));
    else if ((a.size() == 6 || a.size() == 7) && a[0] == "view")
        checkView(a[1], a[2], a[3], std::atoi(a[4].c_str()), std::atoi(a[5].c_str()), a.size() == 7 && a[6] == "--ground");
    else {
        std::fprintf(stderr, "usage: penumbra_check_outputs png|dot|view ... (see tests/cli/check_outputs.cpp)\n");
        return 2;
    }
    return g_failures ? 1 : 0;
}
