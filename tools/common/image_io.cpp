#include "image_io.h"

#include <stb_image_write.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

namespace penumbra::tools {

namespace {
void appendBytes(void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
}
}  // namespace

Result<std::string> encodePng(const Rgba8Image& image) {
    if (image.width == 0 || image.height == 0 || image.pixels.size() != size_t(image.width) * image.height * 4)
        return makeError(Errc::InvalidArgument, "encodePng: image size and pixel count disagree");
    std::string bytes;
    const int ok = stbi_write_png_to_func(appendBytes, &bytes, int(image.width), int(image.height), 4,
                                          image.pixels.data(), int(image.width * 4));
    if (!ok) return makeError(Errc::Io, "cannot encode PNG");
    return bytes;
}

Result<void> writePng(const std::string& path, const Rgba8Image& image) {
    if (image.width == 0 || image.height == 0 || image.pixels.size() != size_t(image.width) * image.height * 4)
        return makeError(Errc::InvalidArgument, "writePng('" + path + "'): image size and pixel count disagree");
    std::string bytes;
    const int ok = stbi_write_png_to_func(appendBytes, &bytes, int(image.width), int(image.height), 4,
                                          image.pixels.data(), int(image.width * 4));
    if (!ok) return makeError(Errc::Io, "cannot encode PNG for '" + path + "'");
    return writeFileAtomic(path, bytes);
}

}  // namespace penumbra::tools
