// Internal to the forward renderer: its limits, its shaders and the planar mask format. The
// Vulkan helpers it shares with the light pass are in pipelines.h, one layer below.
#pragma once

#include "pipelines.h"

#include <string>

namespace penumbra::forward {

using namespace penumbra::detail;

// The forward renderer's shaders (shaders/lit*, shaders/planar*), embedded in penumbra_forward.
enum class Shader {
    LitVert, LitFrag, LitShadow2dFrag, LitShadowCubeFrag, LitAovFrag, LitShadow2dAovFrag, LitShadowCubeAovFrag,
    PlanarVert, PlanarMaskFrag
};
std::span<const uint32_t> spirv(Shader id);
inline Result<VkShaderModule> createModule(const Context& ctx, Shader id, const char* name) {
    return detail::createModule(ctx, spirv(id), name);
}

// Lights per frame (one main-pass draw and one planar mask channel each) and the planar mask's
// format for a count.
constexpr size_t kMaxLights = 4;
// Main-pass draw sets a frame: one per light, and with light maps one more for the static draws.
constexpr size_t kMaxDrawSets = kMaxLights + 1;
VkFormat planarMaskFormat(size_t lights);

}  // namespace penumbra::forward
