#include "aov_io.h"

#include <penumbra/dump.h>

#include <nlohmann/json.hpp>

#include <cmath>

namespace penumbra::tools {

Result<std::string> encodeAovExr(const AovImages& aov) {
    const size_t n = size_t(aov.width) * aov.height;
    if (n == 0 || aov.position.size() != n * 4 || aov.normalVisibility.size() != n * 4)
        return makeError(Errc::InvalidArgument, "encodeAovExr: AOV images are empty or inconsistent");
    ExrPart part;
    part.width = aov.width;
    part.height = aov.height;
    const char* names[8] = {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "V", "A"};
    for (const char* name : names) part.channels.push_back({name, std::vector<float>(n, 0.0f)});
    for (size_t i = 0; i < n; ++i) {
        const bool covered = aov.position[i * 4 + 3] > 0.5f;
        part.channels[7].pixels[i] = covered ? 1.0f : 0.0f;
        if (!covered) continue;
        for (int c = 0; c < 3; ++c) {
            part.channels[size_t(c)].pixels[i] = aov.position[i * 4 + size_t(c)];
            part.channels[size_t(3 + c)].pixels[i] = aov.normalVisibility[i * 4 + size_t(c)];
        }
        part.channels[6].pixels[i] = std::clamp(aov.normalVisibility[i * 4 + 3], 0.0f, 1.0f);
    }
    return encodeExr({part});
}

namespace {
using nlohmann::json;
json vec3(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }
json mat4(const glm::dmat4& m) {
    json a = json::array();
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) a.push_back(double(float(m[c][r])));
    return a;
}
double finite(double v) { return std::isfinite(v) ? v : 0.0; }
}  // namespace

std::string encodeStatsJson(const StatsInput& in) {
    json j;
    j["scene"] = in.scene;
    const RenderResult& f = *in.frame;
    const Scene& s = *in.sceneData;
    j["camera"] = {{"position", vec3(f.origin)}, {"view", mat4(f.view)}, {"proj", mat4(f.proj)},
                   {"width", in.width}, {"height", in.height}};
    json lights = json::array();
    for (const Light& l : s.lights) {
        lights.push_back({{"type", lightTypeName(l.type)},
                          {"position", vec3(l.position)},
                          {"direction", vec3(glm::normalize(l.direction))},
                          {"radius", l.radius},
                          {"angular_radius", l.angularRadius},
                          {"range", l.range},
                          {"inner_cone_angle", l.type == LightType::Spot ? l.innerConeAngle : 0.0f},
                          {"outer_cone_angle", l.type == LightType::Spot ? l.outerConeAngle : 0.0f},
                          {"intensity", l.intensity},
                          {"color", json::array({l.color.r, l.color.g, l.color.b})},
                          {"casts_shadow", l.castsShadow}});
    }
    j["lights"] = lights;
    json extra = json::array();
    if (!s.extraTriangles.empty()) {
        json positions = json::array();
        for (const glm::dvec3& p : s.extraTriangles) positions.push_back(vec3(p));
        extra.push_back({{"kind", "triangles"}, {"positions", positions}});
    }
    j["extra_geometry"] = extra;
    j["technique"] = in.technique;
    json params = json::object();
    for (const auto& [k, v] : in.params) {
        std::visit([&](const auto& x) {
            if constexpr (std::is_same_v<std::decay_t<decltype(x)>, double>) params[k] = finite(x);
            else params[k] = x;
        }, v);
    }
    j["params"] = params;
    json timings = json::object();
    for (const auto& [pass, ms] : f.medianMs) timings[pass] = finite(ms);
    j["timings_ms"] = timings;
    j["frame_ms"] = finite(f.frameMs);
    j["frames"] = in.frames;
    json maps = json::array();
    for (const auto& m : in.shadowMaps)
        maps.push_back({{"light", m.light}, {"rendered", m.rendered}, {"size", m.size}, {"format", m.format}, {"reason", m.reason},
                        {"atlas", m.atlas}});
    j["shadow_maps"] = maps;
    // The last frame's shadow atlas work (ForwardOutputs::AtlasWork).
    if (!f.frameLog.empty()) {
        const auto& a = f.frameLog.back().atlas;
        j["shadow_atlas"] = {{"tiles_drawn", a.tilesDrawn}, {"static_tiles_drawn", a.staticTilesDrawn}, {"tiles_copied", a.tilesCopied}};
    }
    if (!in.planarReceiversFrom.empty()) {
        json candidates = json::array();
        for (const auto& c : in.planarCandidates)
            candidates.push_back({{"instance", c.instance}, {"chosen", c.chosen}, {"coverage", finite(c.coverage)}, {"reason", c.reason}});
        j["planar_receivers"] = {{"from", in.planarReceiversFrom}, {"instances", in.planarReceivers}, {"candidates", candidates}};
    }
    j["unsupported"] = in.unsupported;
    j["graph"] = {{"passes", f.stats.passes}, {"culled_passes", f.stats.culledPasses},
                  {"transient_bytes", f.stats.transientBytesAliased}, {"barriers", f.stats.barriers}};
    return j.dump(2) + "\n";
}

}  // namespace penumbra::tools
