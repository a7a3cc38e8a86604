#include "image_io.h"

#include <stb_image_write.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

namespace penumbra::tools {

namespace {
void appendBytes(void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
}
}  // namespace

Result<void> writeFileAtomic(const std::string& path, const std::string& bytes) {
    const std::string tmp = path + ".tmp." + std::to_string(getpid());
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) return makeError(Errc::Io, "cannot write '" + path + "': " + std::strerror(errno));
    const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), f);
    const bool flushed = std::fflush(f) == 0;
    const int savedErrno = errno;
    const bool closed = std::fclose(f) == 0;
    if (written != bytes.size() || !flushed || !closed) {
        std::remove(tmp.c_str());
        return makeError(Errc::Io, "cannot write '" + path + "': " + std::strerror(savedErrno ? savedErrno : EIO));
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const int e = errno;
        std::remove(tmp.c_str());
        return makeError(Errc::Io, "cannot write '" + path + "': " + std::strerror(e));
    }
    return {};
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
