// GraphDump: read images of a graph frame back through the graph, then write them as EXR.
#include <penumbra/dump.h>

#include <cstring>

namespace penumbra {

namespace {
float halfToFloat(uint16_t h) {
    const uint32_t sign = uint32_t(h >> 15) << 31, exp = (h >> 10) & 0x1f, mant = h & 0x3ff;
    uint32_t bits;
    if (exp == 0) {
        if (mant == 0) bits = sign;
        else {  // subnormal
            uint32_t e = 127 - 15 + 1, m = mant;
            while (!(m & 0x400)) { m <<= 1; --e; }
            bits = sign | (e << 23) | ((m & 0x3ff) << 13);
        }
    } else if (exp == 31) {
        bits = sign | 0x7f800000u | (mant << 13);
    } else {
        bits = sign | ((exp - 15 + 127) << 23) | (mant << 13);
    }
    float f;
    std::memcpy(&f, &bits, 4);
    return f;
}

// Channels per texel and whether the format is one dumps know.
uint32_t channelsOf(VkFormat f) {
    switch (f) {
    case VK_FORMAT_D32_SFLOAT:
    case VK_FORMAT_D16_UNORM:
    case VK_FORMAT_R32_SFLOAT: return 1;
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_B8G8R8A8_UNORM:
    case VK_FORMAT_R16G16B16A16_SFLOAT:
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 4;
    default: return 0;
    }
}
}  // namespace

GraphDump::~GraphDump() {
    for (Pending& p : pending_) destroyBuffer(ctx_, p.buffer);
}

Result<void> GraphDump::request(RenderGraph& graph, ImageHandle image, Request req) {
    const RenderGraph::ImageInfo info = graph.imageInfo(image);
    if (channelsOf(info.format) == 0)
        return makeError(Errc::InvalidArgument, "GraphDump: image '" + info.name + "' has format " + formatName(info.format) +
                                                    ", which dumps do not know");
    Pending p;
    p.request = std::move(req);
    p.format = info.format;
    p.width = info.width;
    p.height = info.height;
    p.layers = info.layers;
    const VkDeviceSize layerBytes = VkDeviceSize(info.width) * info.height * bytesPerTexel(info.format);
    auto buffer = createBuffer(ctx_, layerBytes * info.layers, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback,
                               "penumbra.dump." + info.name);
    if (!buffer) return penumbra::Unexpected(buffer.error());
    p.buffer = *buffer;
    struct Data { ImageHandle image; };
    graph.addPass<Data>(
        "dump." + info.name,
        [&](PassBuilder& b, Data& d) {
            d.image = b.read(image, ImageRead::TransferSrc);
            b.sideEffect();
        },
        [buffer = p.buffer.buffer, format = info.format, w = info.width, h = info.height, layers = info.layers,
         layerBytes](PassContext& ctx, const Data& d) {
            std::vector<VkBufferImageCopy> regions;
            for (uint32_t l = 0; l < layers; ++l) {
                VkBufferImageCopy r{};
                r.bufferOffset = layerBytes * l;
                r.imageSubresource = {aspectOf(format) & (VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_COLOR_BIT), 0, l, 1};
                r.imageExtent = {w, h, 1};
                regions.push_back(r);
            }
            ctx.context().vk().vkCmdCopyImageToBuffer(ctx.cmd(), ctx.image(d.image), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                                      buffer, uint32_t(regions.size()), regions.data());
        });
    pending_.push_back(std::move(p));
    return {};
}

Result<std::vector<GraphDump::Readback>> GraphDump::read() {
    std::vector<Readback> out;
    for (Pending& p : pending_) {
        if (auto inv = invalidateBuffer(ctx_, p.buffer); !inv) return penumbra::Unexpected(inv.error());
        Readback r;
        r.request = p.request;
        r.width = p.width;
        r.height = p.height;
        r.channels = channelsOf(p.format);
        r.depth = isDepthFormat(p.format);
        const size_t texels = size_t(p.width) * p.height;
        const auto* bytes = static_cast<const uint8_t*>(p.buffer.mapped);
        const size_t layerBytes = texels * bytesPerTexel(p.format);
        for (uint32_t l = 0; l < p.layers; ++l) {
            std::vector<float> v(texels * r.channels);
            const uint8_t* src = bytes + layerBytes * l;
            for (size_t i = 0; i < v.size(); ++i) {
                switch (p.format) {
                case VK_FORMAT_D16_UNORM: {
                    uint16_t u;
                    std::memcpy(&u, src + i * 2, 2);
                    v[i] = float(u) / 65535.0f;
                    break;
                }
                case VK_FORMAT_R16G16B16A16_SFLOAT: {
                    uint16_t u;
                    std::memcpy(&u, src + i * 2, 2);
                    v[i] = halfToFloat(u);
                    break;
                }
                case VK_FORMAT_R8G8B8A8_UNORM:
                case VK_FORMAT_R8G8B8A8_SRGB: v[i] = float(src[i]) / 255.0f; break;
                case VK_FORMAT_B8G8R8A8_UNORM: v[i] = float(src[(i & ~size_t(3)) + size_t((i % 4) < 3 ? 2 - i % 4 : 3)]) / 255.0f; break;
                default: std::memcpy(&v[i], src + i * 4, 4); break;  // 32-bit float formats
                }
            }
            r.layers.push_back(std::move(v));
        }
        out.push_back(std::move(r));
        destroyBuffer(ctx_, p.buffer);
    }
    pending_.clear();
    return out;
}

Result<std::vector<std::string>> GraphDump::write() {
    auto readbacks = read();
    if (!readbacks) return penumbra::Unexpected(readbacks.error());
    std::vector<PendingFile> files;
    std::vector<std::string> paths;
    for (const Readback& r : *readbacks) {
        std::vector<ExrPart> parts;
        for (size_t l = 0; l < r.layers.size(); ++l) {
            ExrPart part;
            part.name = l < r.request.partNames.size() ? r.request.partNames[l] : "layer" + std::to_string(l);
            part.width = r.width;
            part.height = r.height;
            part.attributes = r.request.attributes;
            const size_t texels = size_t(r.width) * r.height;
            static const char* const rgba[4] = {"R", "G", "B", "A"};
            for (uint32_t c = 0; c < r.channels; ++c) {
                ExrChannel ch{r.depth ? "Z" : (r.channels == 1 ? "Y" : rgba[c]), std::vector<float>(texels)};
                for (size_t i = 0; i < texels; ++i) ch.pixels[i] = r.layers[l][i * r.channels + c];
                part.channels.push_back(std::move(ch));
            }
            parts.push_back(std::move(part));
        }
        auto bytes = encodeExr(parts);
        if (!bytes) return penumbra::Unexpected(bytes.error());
        files.push_back({r.request.path, std::move(*bytes)});
        paths.push_back(r.request.path);
    }
    if (auto ok = writeFilesAtomic(files); !ok) return penumbra::Unexpected(ok.error());
    return paths;
}

}  // namespace penumbra
