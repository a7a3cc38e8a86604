// Internal: the SPIR-V compiled at build time from shaders/ and embedded here.
#pragma once

#include <penumbra/context.h>

#include <span>

namespace penumbra::shaders {

enum class Id {
    LitVert, LitFrag, LitShadow2dFrag, LitShadowCubeFrag, LitAovFrag, LitShadow2dAovFrag, LitShadowCubeAovFrag,
    DepthVert, DepthMaskedVert, DepthMaskedFrag, PlanarVert, PlanarMaskFrag
};

std::span<const uint32_t> spirv(Id id);
Result<VkShaderModule> createModule(const Context& ctx, Id id, const char* name);

}  // namespace penumbra::shaders
