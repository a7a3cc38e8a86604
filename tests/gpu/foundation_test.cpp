// Foundation on lavapipe: the validation guard, capability checks, resources and timestamps.
#include "gpu_fixture.h"

#include <penumbra/resources.h>
#include <penumbra/timing.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

using namespace penumbra;
using penumbra::test::device;

class Foundation : public penumbra::test::GpuTest {};

TEST_F(Foundation, ProvokedValidationErrorIsCaught) {
    // A buffer of size 0 breaks VUID-VkBufferCreateInfo-size-00912: the guard must see it.
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = 0;
    info.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    VkBuffer buffer = VK_NULL_HANDLE;
    ctx().vk().vkCreateBuffer(ctx().device(), &info, nullptr, &buffer);
    if (buffer) ctx().vk().vkDestroyBuffer(ctx().device(), buffer, nullptr);
    const auto messages = device().validationMessages();
    ASSERT_FALSE(messages.empty()) << "the validation guard missed a provoked error";
    EXPECT_NE(messages[0].find("VUID-VkBufferCreateInfo-size-00912"), std::string::npos) << messages[0];
    device().clearValidationMessages();  // expected: do not fail in TearDown
}

TEST_F(Foundation, CapabilitiesDescribeTheDepthFormats) {
    const Capabilities& caps = ctx().caps();
    EXPECT_FALSE(caps.deviceName.empty());
    EXPECT_TRUE(caps.d32.attachment);
    EXPECT_TRUE(caps.d32.sampled);
    EXPECT_TRUE(caps.pushDescriptors);
    EXPECT_GT(caps.timestampPeriodNs, 0.0f);
    // What this device says about linear filtering of depth (lavapipe: no), recorded for the log.
    std::printf("D32_SFLOAT linear filter: %d, D16_UNORM linear filter: %d, depth clamp: %d\n",
                caps.d32.linearFilter, caps.d16.linearFilter, caps.depthClamp);
}

TEST_F(Foundation, ContextRejectsAHostDeviceWithoutRequiredFeatures) {
    ContextCreateInfo info;
    info.instance = ctx().instance();
    info.physicalDevice = ctx().physicalDevice();
    info.device = ctx().device();
    info.queue = ctx().queue();
    info.queueFamily = ctx().queueFamily();
    info.getInstanceProcAddr = ctx().vk().vkGetInstanceProcAddr;
    VkPhysicalDeviceFeatures2 none{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    info.enabledFeatures = &none;  // the host claims it enabled nothing
    auto r = Context::create(info);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::MissingFeature);
    const std::string& m = r.error().message;
    EXPECT_NE(m.find("dynamicRendering"), std::string::npos) << m;
    EXPECT_NE(m.find("synchronization2"), std::string::npos) << m;
    EXPECT_NE(m.find("VK_KHR_push_descriptor"), std::string::npos) << m;
}

TEST_F(Foundation, ContextRejectsNullHandles) {
    auto r = Context::create(ContextCreateInfo{});
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::InvalidArgument);
}

TEST_F(Foundation, UploadThenReadBackABuffer) {
    std::vector<uint32_t> data(1000);
    for (uint32_t i = 0; i < data.size(); ++i) data[i] = i * 2654435761u;
    Buffer staging, gpu;
    auto readback = createBuffer(ctx(), data.size() * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback, "rb");
    ASSERT_TRUE(readback);
    ASSERT_TRUE(device().submitAndWait([&](VkCommandBuffer cmd) {
        auto b = createBufferWithData(ctx(), cmd, std::as_bytes(std::span(data)),
                                      VK_BUFFER_USAGE_TRANSFER_SRC_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                                      VK_ACCESS_2_TRANSFER_READ_BIT, "data", staging);
        ASSERT_TRUE(b);
        gpu = *b;
        VkBufferCopy region{0, 0, data.size() * 4};
        ctx().vk().vkCmdCopyBuffer(cmd, gpu.buffer, readback->buffer, 1, &region);
        VkMemoryBarrier2 toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2, nullptr, VK_PIPELINE_STAGE_2_COPY_BIT,
                                VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT};
        VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dep.memoryBarrierCount = 1;
        dep.pMemoryBarriers = &toHost;
        ctx().vk().vkCmdPipelineBarrier2(cmd, &dep);
    }));
    ASSERT_TRUE(invalidateBuffer(ctx(), *readback));
    EXPECT_EQ(std::memcmp(readback->mapped, data.data(), data.size() * 4), 0);
    destroyBuffer(ctx(), staging);
    destroyBuffer(ctx(), gpu);
    destroyBuffer(ctx(), *readback);
}

TEST_F(Foundation, ImpossibleImageSizeIsAnError) {
    auto r = createImage(ctx(), {VK_FORMAT_D32_SFLOAT, 100000, 16, 1, 1, false, VK_IMAGE_USAGE_SAMPLED_BIT}, "huge");
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::InvalidArgument);
    EXPECT_NE(r.error().message.find("'huge' is 100000x16, over the device limit"), std::string::npos) << r.error().message;
}

// Timestamps around two known workloads in one command buffer: clearing a 64x64 image once and a
// 2048x2048 image eight times (8192 times the texels). The larger must measure longer, in the
// median of five submissions; no absolute duration is asserted (speed is never a timed assert).
TEST_F(Foundation, TimestampsOrderKnownWorkloadsBySize) {
    auto timer = GpuTimer::create(ctx(), 4);
    ASSERT_TRUE(timer);
    auto small = createImage(ctx(), {VK_FORMAT_R8G8B8A8_UNORM, 64, 64, 1, 1, false, VK_IMAGE_USAGE_TRANSFER_DST_BIT}, "t.small");
    auto large = createImage(ctx(), {VK_FORMAT_R8G8B8A8_UNORM, 2048, 2048, 1, 1, false, VK_IMAGE_USAGE_TRANSFER_DST_BIT}, "t.large");
    ASSERT_TRUE(small && large);
    std::vector<double> smallMs, largeMs;
    for (int run = 0; run < 5; ++run) {
        ASSERT_TRUE(device().submitAndWait([&](VkCommandBuffer cmd) {
            (*timer)->reset(cmd);
            VkImageMemoryBarrier2 b[2]{{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2}, {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2}};
            for (int i = 0; i < 2; ++i) {
                b[i].dstStageMask = VK_PIPELINE_STAGE_2_CLEAR_BIT;
                b[i].dstAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
                b[i].newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
                b[i].image = i == 0 ? small->image : large->image;
                b[i].subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
            }
            VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
            dep.imageMemoryBarrierCount = 2;
            dep.pImageMemoryBarriers = b;
            ctx().vk().vkCmdPipelineBarrier2(cmd, &dep);
            VkClearColorValue c{{1, 0, 0, 1}};
            const uint32_t r0 = (*timer)->begin(cmd, "small");
            ctx().vk().vkCmdClearColorImage(cmd, small->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &c, 1, &b[0].subresourceRange);
            (*timer)->end(cmd, r0);
            const uint32_t r1 = (*timer)->begin(cmd, "large");
            for (int k = 0; k < 8; ++k) {
                if (k > 0) {  // each clear after the one before (write after write)
                    VkImageMemoryBarrier2 waw = b[1];
                    waw.srcStageMask = VK_PIPELINE_STAGE_2_CLEAR_BIT;
                    waw.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
                    waw.oldLayout = waw.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
                    VkDependencyInfo d{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
                    d.imageMemoryBarrierCount = 1;
                    d.pImageMemoryBarriers = &waw;
                    ctx().vk().vkCmdPipelineBarrier2(cmd, &d);
                }
                c.float32[1] = float(k) / 8;
                ctx().vk().vkCmdClearColorImage(cmd, large->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &c, 1, &b[1].subresourceRange);
            }
            (*timer)->end(cmd, r1);
        }));
        auto results = (*timer)->results();
        ASSERT_TRUE(results);
        ASSERT_EQ(results->size(), 2u);
        EXPECT_EQ((*results)[0].name, "small");
        EXPECT_EQ((*results)[1].name, "large");
        smallMs.push_back((*results)[0].ms);
        largeMs.push_back((*results)[1].ms);
    }
    std::sort(smallMs.begin(), smallMs.end());
    std::sort(largeMs.begin(), largeMs.end());
    std::printf("median clear: 64x64 once %.4f ms, 2048x2048 eight times %.4f ms\n", smallMs[2], largeMs[2]);
    EXPECT_GE(smallMs[2], 0.0);
    EXPECT_GT(largeMs[2], smallMs[2]) << "8192 times the texels must take longer";
    destroyImage(ctx(), *small);
    destroyImage(ctx(), *large);
}
