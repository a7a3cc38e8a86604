// The viewer's AOV.exr and STATS.json, exactly as ../shared/contracts/aov.md specifies, so that
// any tool can check the frame's shadows against the scene independently of the renderer.
#pragma once

#include "offscreen.h"

#include <penumbra/scene.h>

#include <map>
#include <string>
#include <variant>

namespace penumbra::tools {

// Channels P.X P.Y P.Z N.X N.Y N.Z V A (FLOAT), ZIP, pixel (0,0) top-left; P, N, V are 0 where
// A = 0.
Result<std::string> encodeAovExr(const AovImages& aov);

using StatsParam = std::variant<double, int64_t, bool, std::string>;

struct StatsInput {
    std::string scene;
    const Scene* sceneData = nullptr;
    const RenderResult* frame = nullptr;
    uint32_t width = 0, height = 0, frames = 0;
    std::string technique;
    std::map<std::string, StatsParam> params;  // every knob that shaped the frame
    // size: the map's side, or an atlas light's tile side (atlas: its shadow is tiles of the shadow atlas).
    struct ShadowMap { uint32_t light; bool rendered; uint32_t size; std::string format, reason; bool atlas = false; };
    std::vector<ShadowMap> shadowMaps;
    // Planar shadows' receivers: where they came from ("scene": marked by the scene or --ground;
    // "found": penumbra::findPlanarReceivers; "none"), and every planar mesh the search judged.
    struct PlanarCandidate { uint32_t instance; bool chosen; double coverage; std::string reason; };
    std::string planarReceiversFrom;  // empty: planar shadows were off
    std::vector<uint32_t> planarReceivers;
    std::vector<PlanarCandidate> planarCandidates;
    // What the scene file uses that Penumbra does not implement (GltfScene::unsupported).
    std::vector<std::string> unsupported;
};

std::string encodeStatsJson(const StatsInput& in);

}  // namespace penumbra::tools
