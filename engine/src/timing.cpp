#include <penumbra/timing.h>

namespace penumbra {

Result<std::unique_ptr<GpuTimer>> GpuTimer::create(const Context& ctx, uint32_t capacity) {
    if (ctx.caps().timestampPeriodNs <= 0)
        return makeError(Errc::MissingFeature, "the queue family has no timestamp support");
    PENUMBRA_CHECK(capacity > 0, "GpuTimer capacity must be positive");
    std::unique_ptr<GpuTimer> timer(new GpuTimer(ctx));
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = capacity * 2;
    if (VkResult r = ctx.vk().vkCreateQueryPool(ctx.device(), &info, nullptr, &timer->pool_); r != VK_SUCCESS)
        return vulkanError(r, "vkCreateQueryPool(timestamps)");
    ctx.setName(timer->pool_, VK_OBJECT_TYPE_QUERY_POOL, "penumbra.timestamps");
    timer->capacity_ = capacity;
    return timer;
}

GpuTimer::~GpuTimer() {
    if (pool_) ctx_.vk().vkDestroyQueryPool(ctx_.device(), pool_, nullptr);
}

void GpuTimer::reset(VkCommandBuffer cmd) {
    ctx_.vk().vkCmdResetQueryPool(cmd, pool_, 0, capacity_ * 2);
    names_.clear();
}

uint32_t GpuTimer::begin(VkCommandBuffer cmd, std::string name, VkPipelineStageFlags2 stage) {
    PENUMBRA_CHECK(names_.size() < capacity_,
                   "GpuTimer: more than " + std::to_string(capacity_) + " regions ('" + name + "')");
    const auto region = static_cast<uint32_t>(names_.size());
    names_.push_back(std::move(name));
    ctx_.vk().vkCmdWriteTimestamp2(cmd, stage, pool_, region * 2);
    return region;
}

void GpuTimer::end(VkCommandBuffer cmd, uint32_t region, VkPipelineStageFlags2 stage) {
    PENUMBRA_CHECK(region < names_.size(), "GpuTimer::end: region was never begun");
    ctx_.vk().vkCmdWriteTimestamp2(cmd, stage, pool_, region * 2 + 1);
}

Result<std::vector<TimedRegion>> GpuTimer::results() const {
    std::vector<TimedRegion> out;
    if (names_.empty()) return out;
    std::vector<uint64_t> ticks(names_.size() * 2);
    VkResult r = ctx_.vk().vkGetQueryPoolResults(
        ctx_.device(), pool_, 0, static_cast<uint32_t>(ticks.size()), ticks.size() * sizeof(uint64_t),
        ticks.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT);
    if (r != VK_SUCCESS) return vulkanError(r, "vkGetQueryPoolResults(timestamps)");
    const double nsPerTick = double(ctx_.caps().timestampPeriodNs);
    for (size_t i = 0; i < names_.size(); ++i) {
        const uint64_t begin = ticks[2 * i], end = ticks[2 * i + 1];
        out.push_back({names_[i], end >= begin ? double(end - begin) * nsPerTick * 1e-6 : 0.0});
    }
    return out;
}

}  // namespace penumbra
