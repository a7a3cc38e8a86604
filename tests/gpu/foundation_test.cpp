// Foundation on lavapipe: the validation guard, capability checks, resources and timestamps.
#include "gpu_fixture.h"

#include <penumbra/resources.h>
#include <penumbra/timing.h>

#include <cstring>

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

TEST_F(Foundation, TimestampsMeasureRecordedRegions) {
    auto timer = GpuTimer::create(ctx(), 4);
    ASSERT_TRUE(timer);
    auto image = createImage(ctx(), {VK_FORMAT_R8G8B8A8_UNORM, 512, 512, 1, 1, false, VK_IMAGE_USAGE_TRANSFER_DST_BIT}, "t");
    ASSERT_TRUE(image);
    ASSERT_TRUE(device().submitAndWait([&](VkCommandBuffer cmd) {
        (*timer)->reset(cmd);
        VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
        b.dstStageMask = VK_PIPELINE_STAGE_2_CLEAR_BIT;
        b.dstAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        b.image = image->image;
        b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dep.imageMemoryBarrierCount = 1;
        dep.pImageMemoryBarriers = &b;
        ctx().vk().vkCmdPipelineBarrier2(cmd, &dep);
        const uint32_t region = (*timer)->begin(cmd, "clear");
        VkClearColorValue c{{1, 0, 0, 1}};
        ctx().vk().vkCmdClearColorImage(cmd, image->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &c, 1, &b.subresourceRange);
        (*timer)->end(cmd, region);
    }));
    auto results = (*timer)->results();
    ASSERT_TRUE(results);
    ASSERT_EQ(results->size(), 1u);
    EXPECT_EQ((*results)[0].name, "clear");
    EXPECT_GE((*results)[0].ms, 0.0);
    EXPECT_LT((*results)[0].ms, 10000.0);
    destroyImage(ctx(), *image);
}
