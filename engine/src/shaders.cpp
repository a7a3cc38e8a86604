#include "shaders.h"

#include "spv/depth_masked_frag.h"
#include "spv/depth_masked_vert.h"
#include "spv/depth_vert.h"
#include "spv/lit_aov_frag.h"
#include "spv/lit_shadow2d_aov_frag.h"
#include "spv/lit_shadowcube_aov_frag.h"
#include "spv/lit_frag.h"
#include "spv/lit_shadow2d_frag.h"
#include "spv/lit_shadowcube_frag.h"
#include "spv/lit_vert.h"
#include "spv/planar_mask_frag.h"
#include "spv/planar_vert.h"

namespace penumbra::shaders {

std::span<const uint32_t> spirv(Id id) {
    switch (id) {
        case Id::LitVert: return lit_vert_spv;
        case Id::LitFrag: return lit_frag_spv;
        case Id::LitShadow2dFrag: return lit_shadow2d_frag_spv;
        case Id::LitShadowCubeFrag: return lit_shadowcube_frag_spv;
        case Id::LitAovFrag: return lit_aov_frag_spv;
        case Id::LitShadow2dAovFrag: return lit_shadow2d_aov_frag_spv;
        case Id::LitShadowCubeAovFrag: return lit_shadowcube_aov_frag_spv;
        case Id::DepthVert: return depth_vert_spv;
        case Id::DepthMaskedVert: return depth_masked_vert_spv;
        case Id::DepthMaskedFrag: return depth_masked_frag_spv;
        case Id::PlanarVert: return planar_vert_spv;
        case Id::PlanarMaskFrag: return planar_mask_frag_spv;
    }
    return {};
}

Result<VkShaderModule> createModule(const Context& ctx, Id id, const char* name) {
    const std::span<const uint32_t> words = spirv(id);
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = words.size_bytes();
    info.pCode = words.data();
    VkShaderModule module = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreateShaderModule(ctx.device(), &info, nullptr, &module); r != VK_SUCCESS)
        return vulkanError(r, std::string("vkCreateShaderModule(") + name + ")");
    ctx.setName(module, VK_OBJECT_TYPE_SHADER_MODULE, name);
    return module;
}

}  // namespace penumbra::shaders
