// The SPIR-V of the light pass, the moment pass and the virtual shadow map's compute passes, compiled at build time from shaders/ and embedded here, and the
// shader-module helper every module uses.
#include "pipelines.h"

#include "spv/depth_instanced_vert.h"
#include "spv/depth_masked_frag.h"
#include "spv/depth_masked_instanced_vert.h"
#include "spv/depth_masked_vert.h"
#include "spv/depth_vert.h"
#include "spv/fullscreen_vert.h"
#include "spv/moments_columns_frag.h"
#include "spv/moments_rows_frag.h"
#include "spv/virtual_mark_comp.h"
#include "spv/virtual_mask_comp.h"

namespace penumbra::detail {

std::span<const uint32_t> spirv(CoreShader id) {
    switch (id) {
        case CoreShader::DepthVert: return depth_vert_spv;
        case CoreShader::DepthMaskedVert: return depth_masked_vert_spv;
        case CoreShader::DepthMaskedFrag: return depth_masked_frag_spv;
        case CoreShader::DepthInstancedVert: return depth_instanced_vert_spv;
        case CoreShader::DepthMaskedInstancedVert: return depth_masked_instanced_vert_spv;
        case CoreShader::FullscreenVert: return fullscreen_vert_spv;
        case CoreShader::MomentsRowsFrag: return moments_rows_frag_spv;
        case CoreShader::MomentsColumnsFrag: return moments_columns_frag_spv;
        case CoreShader::VirtualMarkComp: return virtual_mark_comp_spv;
        case CoreShader::VirtualMaskComp: return virtual_mask_comp_spv;
    }
    return {};
}

Result<VkShaderModule> createModule(const Context& ctx, std::span<const uint32_t> words, const char* name) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = words.size_bytes();
    info.pCode = words.data();
    VkShaderModule module = VK_NULL_HANDLE;
    if (VkResult r = ctx.vk().vkCreateShaderModule(ctx.device(), &info, nullptr, &module); r != VK_SUCCESS)
        return vulkanError(r, std::string("vkCreateShaderModule(") + name + ")");
    ctx.setName(module, VK_OBJECT_TYPE_SHADER_MODULE, name);
    return module;
}

}  // namespace penumbra::detail
