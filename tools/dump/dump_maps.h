// Shadow-map dumps as penumbra-dump writes them (issue #7, docs/debugging.md): one EXR per light,
// channels Z (stored depth, raster bias included) and distance (world units), with every header
// fact needed to place and read the map. Shared by the tool and its tests.
#pragma once

#include "offscreen.h"

#include <penumbra/dump.h>

#include <string>
#include <vector>

namespace penumbra::tools {

struct MapDump {
    uint32_t light = 0;
    ShadowPlan plan;
    ShadowSettings settings;
    std::vector<ExrPart> parts;      // one per cascade or cube face, or one
    std::vector<std::vector<float>> rawZ;  // the GPU readback per part, as read (bit-exact reference)
};

// Renders the frame penumbra-view would for `light` and reads its shadow map back.
// Errc::InvalidArgument when the light gets no map (the message says why).
Result<MapDump> dumpShadowMap(StandaloneDevice& device, const Scene& scene, const std::string& sceneName, uint32_t light,
                              uint32_t camera, uint32_t width, uint32_t height, const ShadowSettings& settings);

// The PNG preview: distance tone-mapped, near white, far black, unwritten texels black.
Rgba8Image previewOf(const ExrPart& part);
// A cube's six previews in the horizontal cross (+Y above, then -X +Z +X -Z, -Y below), each
// face as stored: as a cube sampler reads it.
Rgba8Image cubeCross(const std::vector<ExrPart>& faces);

}  // namespace penumbra::tools
