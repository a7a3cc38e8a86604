// The forward renderer's resources: the scene's base colour and emissive textures with their mip
// chains (box-filtered in linear light), the light map, and the uniform rings that grow.
#include "forward_internal.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace penumbra {

using namespace forward;

namespace {

// sRGB <-> linear, for mip generation in linear light.
float srgbToLinear(uint8_t c) {
    const float s = c / 255.0f;
    return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
}
uint8_t linearToSrgb(float l) {
    const float s = l <= 0.0031308f ? 12.92f * l : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
    return static_cast<uint8_t>(std::lround(std::clamp(s, 0.0f, 1.0f) * 255.0f));
}

// The full mip chain of an RGBA8 texture, box-filtered (colour in linear light), packed.
std::vector<uint8_t> buildMips(const Texture& t, uint32_t& levels) {
    std::vector<uint8_t> out(t.rgba);
    std::array<float, 256> decode{};
    for (int i = 0; i < 256; ++i) decode[size_t(i)] = t.srgb ? srgbToLinear(uint8_t(i)) : float(i) / 255.0f;
    uint32_t w = t.width, h = t.height;
    size_t prev = 0;
    levels = 1;
    while (w > 1 || h > 1) {
        const uint32_t nw = std::max(w / 2, 1u), nh = std::max(h / 2, 1u);
        const size_t base = out.size();
        out.resize(base + size_t(nw) * nh * 4);
        for (uint32_t y = 0; y < nh; ++y)
            for (uint32_t x = 0; x < nw; ++x)
                for (int c = 0; c < 4; ++c) {
                    float sum = 0;
                    for (uint32_t k = 0; k < 4; ++k) {
                        const uint32_t sx = std::min(2 * x + (k & 1), w - 1), sy = std::min(2 * y + (k >> 1), h - 1);
                        const uint8_t v = out[prev + (size_t(sy) * w + sx) * 4 + size_t(c)];
                        sum += c == 3 ? v / 255.0f : decode[v];
                    }
                    const float avg = sum / 4;
                    out[base + (size_t(y) * nw + x) * 4 + size_t(c)] =
                        c == 3 || !t.srgb ? uint8_t(std::lround(std::clamp(avg, 0.0f, 1.0f) * 255.0f)) : linearToSrgb(avg);
                }
        prev = base;
        w = nw;
        h = nh;
        ++levels;
    }
    return out;
}

}  // namespace

Result<void> ForwardRenderer::Impl::uploadTextures(VkCommandBuffer cmd, const Scene& scene) {
    for (Image& t : textures_) destroyImage(ctx_, t);
    textures_.clear();
    textureBytes_ = 0;
    if (!white_.image) {
        const uint8_t white[4] = {255, 255, 255, 255};
        Buffer stage;
        auto img = createImageWithData(ctx_, cmd, {VK_FORMAT_R8G8B8A8_UNORM, 1, 1}, std::as_bytes(std::span(white)),
                                       "penumbra.texture.white", stage);
        if (!img) return penumbra::Unexpected(img.error());
        white_ = *img;
        staging_.push_back(stage);
    }
    for (const Texture& t : scene.textures) {
        uint32_t levels = 1;
        const std::vector<uint8_t> mips = buildMips(t, levels);
        Buffer stage;
        const ImageDesc desc{t.srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM, t.width, t.height, 1, levels};
        auto img = createImageWithData(ctx_, cmd, desc, std::as_bytes(std::span(mips)), "penumbra.texture." + t.name, stage);
        if (!img) return penumbra::Unexpected(img.error());
        textures_.push_back(*img);
        staging_.push_back(stage);
        textureBytes_ += mips.size();
    }
    return {};
}

Result<void> ForwardRenderer::Impl::uploadLightMap(VkCommandBuffer cmd, uint32_t width, uint32_t height, std::span<const float> rgba) {
    if (width == 0 || height == 0 || rgba.size() != size_t(width) * height * 4)
        return makeError(Errc::InvalidArgument, "uploadLightMap: " + std::to_string(rgba.size()) + " floats for " +
                                                    std::to_string(width) + "x" + std::to_string(height) + " RGBA texels");
    destroyImage(ctx_, lightMap_);
    Buffer stage;
    auto img = createImageWithData(ctx_, cmd, {VK_FORMAT_R32G32B32A32_SFLOAT, width, height}, std::as_bytes(rgba),
                                   "penumbra.lightmap", stage);
    if (!img) return penumbra::Unexpected(img.error());
    lightMap_ = *img;
    staging_.push_back(stage);
    for (int linear = 0; linear < 2; ++linear) {
        if (lightMapSamplers_[linear]) continue;
        VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
        info.magFilter = info.minFilter = linear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
        info.addressModeU = info.addressModeV = info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
        if (VkResult r = ctx_.vk().vkCreateSampler(ctx_.device(), &info, nullptr, &lightMapSamplers_[linear]); r != VK_SUCCESS)
            return vulkanError(r, "vkCreateSampler(penumbra.lightmap.sampler)");
    }
    return {};
}

Result<void> ForwardRenderer::Impl::reserve(UniformRing& ring, size_t perSlot, const char* name, VkBufferUsageFlags usage) {
    if (ring.buffer.buffer && ring.perSlot >= perSlot) return {};
    // Grows by doubling, so a frame with one light more does not make a buffer each time.
    const size_t slots = std::max(perSlot, ring.perSlot * 2);
    auto ubo = createBuffer(ctx_, VkDeviceSize(ring.stride) * info_.framesInFlight * slots, usage, MemoryUsage::Upload, name);
    if (!ubo) return penumbra::Unexpected(ubo.error());
    if (ring.buffer.buffer) retired_.push_back({frame_, ring.buffer});
    ring.buffer = *ubo;
    ring.perSlot = slots;
    return {};
}

void ForwardRenderer::Impl::freeRetired() {
    // A buffer retired while frame F was recorded (or after it, by prepare()) was last read by
    // frame F at the latest; the host has finished frame G - framesInFlight by the time it
    // records frame G.
    std::erase_if(retired_, [&](Retired& r) {
        if (frame_ < r.frame + info_.framesInFlight + 1) return false;
        destroyBuffer(ctx_, r.buffer);
        return true;
    });
}

}  // namespace penumbra
