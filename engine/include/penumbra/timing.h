// penumbra/timing.h: GPU timestamps around recorded regions, scaled by timestampPeriod.
//
// Usage per frame: reset(cmd) outside any rendering, then begin(cmd, "name") / end(cmd, id)
// pairs, then, once the caller knows the command buffer completed, results().
//
// Ownership: GpuTimer owns its VkQueryPool and destroys it in its destructor (only once the
// device no longer uses it).
// Threads: one thread at a time.
// Failure: create() returns Errc::MissingFeature when the queue has no timestamps
// (timestampPeriod 0 or timestampValidBits 0), Errc::VulkanCall if the pool cannot be made.
// Opening more regions than `capacity` is a contract violation.
#pragma once

#include <penumbra/context.h>

#include <memory>
#include <string>
#include <vector>

namespace penumbra {

struct TimedRegion {
    std::string name;
    double ms = 0;
};

class GpuTimer {
public:
    static Result<std::unique_ptr<GpuTimer>> create(const Context& ctx, uint32_t capacity);
    ~GpuTimer();
    GpuTimer(const GpuTimer&) = delete;
    GpuTimer& operator=(const GpuTimer&) = delete;

    void reset(VkCommandBuffer cmd);
    uint32_t begin(VkCommandBuffer cmd, std::string name,
                   VkPipelineStageFlags2 stage = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT);
    void end(VkCommandBuffer cmd, uint32_t region,
             VkPipelineStageFlags2 stage = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT);

    // Durations of the regions recorded since the last reset. Errc::VulkanCall with
    // VK_NOT_READY when the GPU has not finished them yet.
    Result<std::vector<TimedRegion>> results() const;

private:
    explicit GpuTimer(const Context& ctx) : ctx_(ctx) {}
    const Context& ctx_;
    VkQueryPool pool_ = VK_NULL_HANDLE;
    uint32_t capacity_ = 0;
    std::vector<std::string> names_;
};

}  // namespace penumbra
