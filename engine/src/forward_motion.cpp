// Moving dynamic instances between frames (ForwardRenderer::moveInstances) and the casters version
// per light that keeps every other light's map: a light's version changes only when a casting
// dynamic instance within its reach moves, enters or leaves it.
#include "forward_internal.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace penumbra {

namespace {

struct Hash {
    uint64_t h = 1469598103934665603ull;  // FNV-1a
    template <class T>
    void add(const T& v) {
        const auto* p = reinterpret_cast<const unsigned char*>(&v);
        for (size_t i = 0; i < sizeof v; ++i) h = (h ^ p[i]) * 1099511628211ull;
    }
};

Bounds worldBounds(const Bounds& object, const glm::dmat4& worldFromObject) {
    Bounds b;
    if (object.empty()) return b;
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 c((i & 1) ? object.max.x : object.min.x, (i & 2) ? object.max.y : object.min.y,
                           (i & 4) ? object.max.z : object.min.z);
        b.add(glm::dvec3(worldFromObject * glm::dvec4(c, 1.0)));
    }
    return b;
}

}  // namespace

bool forward::reaches(const Light& light, const Bounds& b) {
    if (b.empty()) return false;
    if (light.type == LightType::Directional) return true;
    const glm::dvec3 nearest = glm::clamp(light.position, b.min, b.max);
    if (light.range > 0 && glm::length(nearest - light.position) > double(light.range)) return false;
    if (light.type == LightType::Point) return true;
    const glm::dvec3 centre = b.center(), d = centre - light.position;
    const double dist = glm::length(d), radius = b.radius();
    if (dist <= radius) return true;
    const double angle = std::acos(std::clamp(glm::dot(glm::normalize(light.direction), d / dist), -1.0, 1.0));
    return angle - std::asin(std::min(radius / dist, 1.0)) <= double(light.outerConeAngle) * 1.01 + 0.01;
}

void ForwardRenderer::Impl::recordInstances(const Scene& scene) {
    std::vector<Bounds> meshBounds(scene.meshes.size());  // once per mesh: instances share them
    for (size_t m = 0; m < scene.meshes.size(); ++m)
        for (const glm::vec3& p : scene.meshes[m].positions) meshBounds[m].add(glm::dvec3(p));
    instances_.assign(scene.instances.size(), InstanceState{});
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const MeshInstance& inst = scene.instances[i];
        InstanceState& s = instances_[i];
        s.object = meshBounds[inst.mesh];
        s.worldFromObject = inst.worldFromObject;
        s.world = worldBounds(s.object, s.worldFromObject);
        s.dynamic = inst.dynamic;
        s.receiver = inst.receiver;
    }
    for (size_t d = 0; d < draws_.size(); ++d) instances_[draws_[d].instance].draw = int32_t(d);
}

void ForwardRenderer::Impl::recomputeShadowBounds() {
    shadowScene_ = {};
    dynamicShadowScene_ = {};
    for (const InstanceState& s : instances_) {
        shadowScene_.receivers.add(s.world);
        if (!s.casts) continue;
        shadowScene_.casters.add(s.world);
        if (s.dynamic) dynamicShadowScene_.casters.add(s.world);
    }
    dynamicShadowScene_.receivers = shadowScene_.receivers;
    bounds_ = shadowScene_.receivers;
}

Result<void> ForwardRenderer::Impl::moveInstances(std::span<const ForwardRenderer::InstanceMove> moves) {
    for (const ForwardRenderer::InstanceMove& m : moves) {
        const std::string which = "ForwardRenderer::moveInstances: instance " + std::to_string(m.instance);
        if (m.instance >= instances_.size())
            return makeError(Errc::InvalidArgument, which + " is out of range: the scene has " + std::to_string(instances_.size()));
        const InstanceState& s = instances_[m.instance];
        if (!s.dynamic) return makeError(Errc::InvalidArgument, which + " is not dynamic (MeshInstance::dynamic)");
        if (s.receiver) return makeError(Errc::InvalidArgument, which + " is a planar receiver, which stays where it was uploaded");
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                if (!std::isfinite(m.worldFromObject[c][r])) return makeError(Errc::InvalidArgument, which + ": a non-finite transform");
    }
    for (const ForwardRenderer::InstanceMove& m : moves) {
        InstanceState& s = instances_[m.instance];
        s.worldFromObject = m.worldFromObject;
        s.world = worldBounds(s.object, s.worldFromObject);
        if (s.draw >= 0) {
            DrawItem& d = draws_[size_t(s.draw)];
            d.worldFromObject = m.worldFromObject;
            d.mirrored = glm::determinant(glm::dmat3(m.worldFromObject)) < 0;
        }
        if (s.caster >= 0) casters_[size_t(s.caster)].worldFromObject = m.worldFromObject;
        if (s.dynamicCaster >= 0) dynamicCasters_[size_t(s.dynamicCaster)].worldFromObject = m.worldFromObject;
    }
    recomputeShadowBounds();
    return {};
}

uint64_t ForwardRenderer::Impl::castersVersionFor(const Light& light, bool dynamicOnly) const {
    Hash h;
    h.add(uploadGeneration_);
    h.add(dynamicOnly);
    for (size_t i = 0; i < instances_.size(); ++i) {
        const InstanceState& s = instances_[i];
        if (!s.dynamic || !s.casts) continue;
        if (!forward::reaches(light, s.world)) continue;
        h.add(i);
        h.add(s.worldFromObject);
    }
    return h.h;
}

}  // namespace penumbra
