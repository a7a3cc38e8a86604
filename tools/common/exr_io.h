// OpenEXR output and input for tools and tests: FLOAT channels, scanline, ZIP by default, one or
// several parts, with typed header attributes. Encoding happens in memory; the bytes then go
// through writeFileAtomic(), so a failed write (a full disk, an unwritable directory) leaves no
// partial file.
#pragma once

#include <penumbra/result.h>

#include <glm/glm.hpp>

#include <map>
#include <string>
#include <variant>
#include <vector>

namespace penumbra::tools {

// Header attribute values: string, int, float, m44f (glm column-major memory order is kept as
// written: OpenEXR's M44f is row-major, so m44f[i][j] = glm[i][j], i.e. the transpose of the
// mathematical matrix, exactly as other OpenEXR writers store GL matrices), v3f, float vector.
using ExrAttribute = std::variant<std::string, int, float, glm::mat4, glm::vec3, std::vector<float>>;

struct ExrChannel {
    std::string name;
    std::vector<float> pixels;  // width * height, row 0 at the top
};

struct ExrPart {
    std::string name;  // part name (multi-part files); may be empty for a single part
    uint32_t width = 0, height = 0;
    std::vector<ExrChannel> channels;
    std::map<std::string, ExrAttribute> attributes;
};

enum class ExrCompression { None, Zip };

// Encodes one part (a plain scanline file) or several (a multi-part file) into bytes.
Result<std::string> encodeExr(const std::vector<ExrPart>& parts, ExrCompression compression = ExrCompression::Zip);

// Reads every part of an EXR file with all FLOAT channels (tests and tools). Attributes of the
// types above are returned; others are skipped.
Result<std::vector<ExrPart>> readExr(const std::string& path);

}  // namespace penumbra::tools
