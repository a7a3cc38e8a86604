// The forward renderer's sun in a virtual shadow map (ForwardFrame::virtualShadows): the request
// ShadowPass::planVirtual takes each frame, from the uploaded scene's casters and the dynamic
// instances that moved since the last frame (docs/shadow-maps.md, "Virtual shadow maps").
#include "forward_internal.h"

namespace penumbra {

Result<const VirtualShadowOutputs*> ForwardRenderer::Impl::planVirtualSun(const VirtualShadowInfo& info, bool poolInAtlas, const Light& sun, uint64_t id,
                                                                         const ShadowView& view, const ShadowSettings& settings) {
    // Every caster with its own bounds, so that each page draws only those over it.
    std::vector<ShadowCaster> casters;
    std::vector<Bounds> bounds, moved;
    for (const auto& [instance, c] : everyCaster_) {
        casters.push_back(c);
        casters.back().worldFromObject = instances_[instance].worldFromObject;
        bounds.push_back(instances_[instance].world);
    }
    // Only the pages a moved caster's old or new place reaches are drawn again.
    virtualBounds_.resize(instances_.size());
    for (size_t k = 0; k < instances_.size(); ++k)
        if (instances_[k].casts && instances_[k].dynamic && !(virtualBounds_[k] == instances_[k].world)) {
            if (!virtualBounds_[k].empty()) moved.push_back(virtualBounds_[k]);
            moved.push_back(instances_[k].world);
            virtualBounds_[k] = instances_[k].world;
        }
    VirtualShadowRequest request;
    request.id = id;
    request.light = sun;
    request.settings = settings;
    request.info = info;
    request.scene = shadowScene_.casters;
    request.scene.add(shadowScene_.receivers);
    request.casters = casters;
    request.casterBounds = bounds;
    request.castersVersion = uploadGeneration_;  // a new scene draws every page
    request.moved = moved;
    request.poolInAtlas = poolInAtlas;
    return shadowPass_->planVirtual(view, request);
}

}  // namespace penumbra
