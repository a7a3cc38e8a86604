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
Result<std::string> encodePng(const Rgba8Image& image);

// Writes `bytes` to `path` through `path.tmp.<pid>` and rename(); Errc::Io names the path.
Result<void> writeFileAtomic(const std::string& path, const std::string& bytes);

struct PendingFile {
    std::string path;
    std::string bytes;
};

// Writes several files as one step: each to its temporary name first; only when every one of them
// is complete are they renamed into place. On failure the temporaries are removed and no
// destination is touched. A destination that exists and is not a regular file (/dev/full,
// /dev/stdout, a FIFO) is written in place instead, never renamed over.
Result<void> writeFilesAtomic(const std::vector<PendingFile>& files);

// Fails early (before expensive work) when `path` cannot be created: its directory is missing or
// unwritable, or the path is a directory. Creates and removes a temporary file next to it.
Result<void> checkWritable(const std::string& path);

}  // namespace penumbra::tools
