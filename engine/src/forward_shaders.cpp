// The forward renderer's SPIR-V, compiled at build time from shaders/ and embedded here.
#include "forward_internal.h"

#include "spv/lit_aov_frag.h"
#include "spv/lit_clustered_aov_frag.h"
#include "spv/lit_clustered_frag.h"
#include "spv/lit_frag.h"
#include "spv/lit_shadow2d_aov_frag.h"
#include "spv/lit_shadow2d_frag.h"
#include "spv/lit_shadowcube_aov_frag.h"
#include "spv/lit_shadowcube_frag.h"
#include "spv/lit_shadowvirtual_aov_frag.h"
#include "spv/lit_shadowvirtual_frag.h"
#include "spv/lit_shadow2d_vert.h"
#include "spv/lit_vert.h"
#include "spv/planar_mask_frag.h"
#include "spv/planar_vert.h"
#include "spv/tonemap_frag.h"

namespace penumbra::forward {

std::span<const uint32_t> spirv(Shader id) {
    switch (id) {
        case Shader::LitVert: return lit_vert_spv;
        case Shader::LitShadow2dVert: return lit_shadow2d_vert_spv;
        case Shader::LitFrag: return lit_frag_spv;
        case Shader::LitShadow2dFrag: return lit_shadow2d_frag_spv;
        case Shader::LitShadowCubeFrag: return lit_shadowcube_frag_spv;
        case Shader::LitAovFrag: return lit_aov_frag_spv;
        case Shader::LitShadow2dAovFrag: return lit_shadow2d_aov_frag_spv;
        case Shader::LitShadowCubeAovFrag: return lit_shadowcube_aov_frag_spv;
        case Shader::PlanarVert: return planar_vert_spv;
        case Shader::PlanarMaskFrag: return planar_mask_frag_spv;
        case Shader::ToneMapFrag: return tonemap_frag_spv;
        case Shader::LitClusteredFrag: return lit_clustered_frag_spv;
        case Shader::LitClusteredAovFrag: return lit_clustered_aov_frag_spv;
        case Shader::LitShadowVirtualFrag: return lit_shadowvirtual_frag_spv;
        case Shader::LitShadowVirtualAovFrag: return lit_shadowvirtual_aov_frag_spv;
    }
    return {};
}

}  // namespace penumbra::forward
