// Image output for tools and tests: PNG (8-bit RGBA) written atomically (temporary file, then
// rename), so a failed write never leaves a half-written file.
#pragma once

#include <penumbra/result.h>

#include <cstdint>
#include <string>
#include <vector>

namespace penumbra::tools {

struct Rgba8Image {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> pixels;  // row 0 at the top, 4 bytes per pixel
};

Result<void> writePng(const std::string& path, const Rgba8Image& image);

// Writes `bytes` to `path` through `path.tmp.<pid>` and rename(); Errc::Io names the path.
Result<void> writeFileAtomic(const std::string& path, const std::string& bytes);

}  // namespace penumbra::tools
