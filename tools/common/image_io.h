// Image output for tools and tests: PNG (8-bit RGBA) written atomically (temporary file, then
// rename), so a failed write never leaves a half-written file.
#pragma once

#include <penumbra/dump.h>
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
Result<std::string> encodePng(const Rgba8Image& image);

// Atomic output lives in penumbra/dump.h; the tools use it under these names.
using penumbra::checkWritable;
using penumbra::PendingFile;
using penumbra::writeFileAtomic;
using penumbra::writeFilesAtomic;

}  // namespace penumbra::tools
