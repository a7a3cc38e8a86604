// The hostile-file guard of penumbra::gltf (docs/robustness.md): everything a glTF file claims is
// checked by Penumbra's own code before tinygltf sees a byte. Internal to penumbra_gltf.
#pragma once

#include <penumbra/gltf.h>

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace penumbra::gltf_detail {

// What tinygltf is given once the guard has passed a file.
struct GuardedInput {
    std::vector<uint8_t> bytes;  // the JSON text, or a GLB rebuilt from its checked chunks
    bool binary = false;
    // External files, already read and checked, keyed by the path tinygltf asks for
    // (JoinPath(baseDir, decoded uri)). tinygltf's file callbacks read only from here.
    std::map<std::string, std::vector<uint8_t>> files;
    uint64_t bytesRead = 0;  // the input plus every external file
};

// Checks the container, the JSON nesting depth, then the document: every index in range, every
// accessor inside its buffer view and every view inside its buffer before anything is allocated,
// every number finite and in the range the spec gives (named by its JSON path, e.g.
// "nodes[3].rotation"), every uri inside `baseDir`. `name` names the input in messages.
Result<GuardedInput> guardGltf(std::span<const uint8_t> bytes, const std::string& name, const std::string& baseDir,
                               const GltfLimits& limits);

// Reads `path` if it is a regular file of at most `cap` bytes, never blocking on a FIFO or device.
// Errors (Errc::Io) start with `label`.
Result<std::vector<uint8_t>> readRegularFile(const std::string& path, uint64_t cap, const std::string& label);

// tinygltf's percent-decoding of uris ('+' becomes a space), reproduced so that the path the guard
// checks is the path tinygltf asks for.
std::string decodeUriLikeTinygltf(const std::string& uri);

}  // namespace penumbra::gltf_detail
