// The guard in front of tinygltf (docs/robustness.md). A glTF file is hostile until proven
// otherwise: this file checks what it claims, in the order the claims would otherwise be trusted:
//   1. the container: a regular file under a size cap; GLB header and chunk lengths, chunk
//      headers included;
//   2. the JSON: nesting depth bounded by a linear scan before any recursive parser runs;
//   3. the document: every index in range, every accessor inside its buffer view and every view
//      inside its buffer (so no allocation is sized by an unchecked count), every number finite
//      and inside the range the glTF 2.0 spec gives, each error named by its JSON path;
//   4. external uris: data: uris of a bounded size, or relative paths that stay inside the glTF
//      file's directory after percent-decoding and symlink resolution, naming regular files of the
//      declared length; they are read here, once, and tinygltf reads only these bytes;
//   5. the node graph: no cycles (named), and a bounded number of placements once shared
//      children are expanded.
#include "gltf_guard.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace penumbra::gltf_detail {

namespace {

using json = nlohmann::json;

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr double kPi = 3.14159265358979323846;
constexpr double kFloatMax = double(FLT_MAX);  // what a float can hold: larger values overflow on the GPU

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

std::string at(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string at(const std::string& path, size_t index) { return path + "[" + std::to_string(index) + "]"; }

const char* fileTypeName(mode_t mode) {
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

uint32_t readU32(std::span<const uint8_t> b, size_t at) {
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
}
void appendU32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

// The checked parts of a GLB container.
struct GlbParts {
    std::span<const uint8_t> json, bin;
    bool hasBin = false;
};

Result<GlbParts> splitGlb(std::span<const uint8_t> b, const std::string& name) {
    auto bad = [&](const std::string& what) { return makeError(Errc::ParseError, name + ": GLB " + what); };
    if (b.size() < 20) return bad("is truncated: " + std::to_string(b.size()) + " bytes, less than a header and one chunk");
    if (const uint32_t v = readU32(b, 4); v != 2) return bad("version " + std::to_string(v) + " is not 2");
    if (const uint32_t length = readU32(b, 8); length != b.size())
        return bad("header says " + std::to_string(length) + " bytes but the file has " + std::to_string(b.size()) +
                   (length > b.size() ? " (truncated)" : " (trailing bytes)"));
    GlbParts parts;
    size_t pos = 12;
    for (int chunk = 0; pos < b.size(); ++chunk) {
        if (b.size() - pos < 8)
            return bad("chunk " + std::to_string(chunk) + " at byte " + std::to_string(pos) + " has no room for its 8-byte header");
        const uint64_t length = readU32(b, pos), type = readU32(b, pos + 4);
        if (length > b.size() - pos - 8)
            return bad("chunk " + std::to_string(chunk) + " claims " + std::to_string(length) + " bytes but only " +
                       std::to_string(b.size() - pos - 8) + " follow its header");
        const auto data = b.subspan(pos + 8, size_t(length));
        if (chunk == 0 && type != kChunkJson) return bad("first chunk is not JSON");
        if (chunk == 0) parts.json = data;
        if (chunk == 1 && type == kChunkBin) {
            parts.bin = data;
            parts.hasBin = true;
        }
        if (chunk > 1 && type == kChunkBin) return bad("chunk " + std::to_string(chunk) + ": a BIN chunk may only be the second");
        pos += 8 + size_t(length);
    }
    if (parts.json.empty()) return bad("JSON chunk is empty");
    return parts;
}

// The GLB tinygltf gets: header, JSON chunk and BIN chunk exactly as checked; other chunks dropped.
std::vector<uint8_t> rebuildGlb(const GlbParts& p) {
    std::vector<uint8_t> out;
    const size_t total = 12 + 8 + p.json.size() + (p.hasBin ? 8 + p.bin.size() : 0);
    out.reserve(total);
    appendU32(out, kGlbMagic);
    appendU32(out, 2);
    appendU32(out, uint32_t(total));
    appendU32(out, uint32_t(p.json.size()));
    appendU32(out, kChunkJson);
    out.insert(out.end(), p.json.begin(), p.json.end());
    if (p.hasBin) {
        appendU32(out, uint32_t(p.bin.size()));
        appendU32(out, kChunkBin);
        out.insert(out.end(), p.bin.begin(), p.bin.end());
    }
    return out;
}

// Arrays and objects nested deeper than `maxDepth`, found by one linear scan (strings skipped),
// before a recursive parser could overflow the stack on them.
Result<void> checkJsonDepth(std::span<const uint8_t> text, uint32_t maxDepth, const std::string& name) {
    bool inString = false, escaped = false;
    uint32_t depth = 0;
    for (size_t i = 0; i < text.size(); ++i) {
        const uint8_t c = text[i];
        if (inString) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > maxDepth)
                return makeError(Errc::ParseError, name + ": JSON nests deeper than " + std::to_string(maxDepth) +
                                                       " levels (at byte " + std::to_string(i) + ")");
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
    return {};
}

const char* const kDataUriPrefixes[] = {
    "data:application/octet-stream;base64,", "data:application/gltf-buffer;base64,", "data:image/jpeg;base64,",
    "data:image/png;base64,", "data:image/bmp;base64,", "data:image/gif;base64,", "data:text/plain;base64,"};

// Bytes a data: uri decodes to, if it is one tinygltf decodes (strict base64, padded).
std::optional<uint64_t> dataUriBytes(const std::string& uri) {
    for (const char* prefix : kDataUriPrefixes) {
        const size_t n = std::strlen(prefix);
        if (uri.compare(0, n, prefix) != 0) continue;
        const size_t len = uri.size() - n;
        if (len == 0 || len % 4 != 0) return std::nullopt;
        size_t pad = 0;
        for (size_t i = n; i < uri.size(); ++i) {
            const char c = uri[i];
            const bool alpha = std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/';
            if (c == '=' && i + 2 >= uri.size()) ++pad;
            else if (!alpha || pad) return std::nullopt;
        }
        return uint64_t(len / 4 * 3 - pad);
    }
    return std::nullopt;
}

// What an accessor may hold for a use the spec types: its accessor type and the component types
// (with or without `normalized`) allowed.
enum class Norm : uint8_t { Plain, Normalized, Either };
struct Kind {
    uint64_t componentType;
    Norm normalized;
};
struct Use {
    const char* type;
    std::array<Kind, 5> kinds;
    size_t kindCount;
    const char* expected;  // for messages
};
constexpr uint64_t kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kFloat = 5126;
constexpr Use kTargetDelta{"VEC3", {{{kFloat, Norm::Plain}, {kByte, Norm::Either}, {kShort, Norm::Either}}}, 3,
                           "VEC3 float, byte or short (a morph target)"};
constexpr Use kJoints{"VEC4", {{{kUByte, Norm::Plain}, {kUShort, Norm::Plain}}}, 2, "VEC4 unsigned byte or short (JOINTS_n)"};
constexpr Use kWeights{"VEC4", {{{kFloat, Norm::Plain}, {kUByte, Norm::Normalized}, {kUShort, Norm::Normalized}}}, 3,
                       "VEC4 float, or normalized unsigned byte or short (WEIGHTS_n)"};
constexpr Use kInverseBind{"MAT4", {{{kFloat, Norm::Plain}}}, 1, "MAT4 float (inverse bind matrices)"};
constexpr Use kTranslation{"VEC3", {{{kFloat, Norm::Plain}}}, 1, "VEC3 float (EXT_mesh_gpu_instancing TRANSLATION)"};
constexpr Use kScale{"VEC3", {{{kFloat, Norm::Plain}}}, 1, "VEC3 float (EXT_mesh_gpu_instancing SCALE)"};
constexpr Use kInstanceRotation{"VEC4", {{{kFloat, Norm::Plain}, {kByte, Norm::Normalized}, {kShort, Norm::Normalized}}}, 3,
                                "VEC4 float, or normalized byte or short (EXT_mesh_gpu_instancing ROTATION)"};
constexpr Use kTimes{"SCALAR", {{{kFloat, Norm::Plain}}}, 1, "SCALAR float (keyframe times)"};
constexpr Use kVec3Keys{"VEC3", {{{kFloat, Norm::Plain}}}, 1, "VEC3 float (translation or scale keyframes)"};
constexpr Use kRotationKeys{"VEC4",
                            {{{kFloat, Norm::Plain}, {kByte, Norm::Normalized}, {kUByte, Norm::Normalized},
                              {kShort, Norm::Normalized}, {kUShort, Norm::Normalized}}},
                            5, "VEC4 float or a normalized integer type (rotation keyframes)"};
constexpr Use kWeightKeys{"SCALAR",
                          {{{kFloat, Norm::Plain}, {kByte, Norm::Normalized}, {kUByte, Norm::Normalized},
                            {kShort, Norm::Normalized}, {kUShort, Norm::Normalized}}},
                          5, "SCALAR float or a normalized integer type (weight keyframes)"};

// One pass over the parsed document. Every check returns the first problem, named by JSON path.
class Guard {
public:
    Guard(const json& doc, const std::string& name, const std::string& baseDir, const GltfLimits& limits,
          std::optional<uint64_t> binBytes, GuardedInput& out)
        : doc_(doc), name_(name), baseDir_(baseDir), limits_(limits), binBytes_(binBytes), out_(out) {}

    Result<void> run() {
        if (!doc_.is_object()) return fail("", "the top level is not a JSON object");
        for (const char* key : {"accessors", "bufferViews", "buffers", "nodes", "meshes", "materials", "textures", "images",
                                "samplers", "cameras", "scenes", "skins", "animations"})
            if (auto r = arrayOfObjects(doc_, key, key); !r) return r;
        if (auto r = lights(); !r) return r;
        for (auto step : {&Guard::buffers, &Guard::bufferViews, &Guard::accessors, &Guard::images, &Guard::textures,
                          &Guard::materials, &Guard::meshes, &Guard::cameras, &Guard::nodes, &Guard::scenes,
                          &Guard::skins, &Guard::animations, &Guard::nodeGraph, &Guard::decodedSize})
            if (auto r = (this->*step)(); !r) return r;
        return {};
    }

private:
    struct View {
        uint64_t offset = 0, length = 0, stride = 0;
    };

    Unexpected<Error> fail(const std::string& path, const std::string& what) const {
        return makeError(Errc::ParseError, name_ + ": " + (path.empty() ? "" : path + ": ") + what);
    }
    size_t count(const char* key) const {
        const auto it = doc_.find(key);
        return it == doc_.end() ? 0 : it->size();
    }
    const json& item(const char* key, size_t i) const { return doc_.at(key).at(i); }

    Result<void> arrayOfObjects(const json& parent, const char* key, const std::string& path) const {
        const auto it = parent.find(key);
        if (it == parent.end()) return {};
        if (!it->is_array()) return fail(path, "is not an array");
        for (size_t i = 0; i < it->size(); ++i)
            if (!(*it)[i].is_object()) return fail(at(path, i), "is not an object");
        return {};
    }

    // An integer member (integral JSON numbers only) in [min, max]; nullopt when absent.
    Result<std::optional<uint64_t>> integer(const json& o, const char* key, const std::string& path, uint64_t min,
                                            uint64_t max) const {
        const auto it = o.find(key);
        if (it == o.end()) return std::optional<uint64_t>();
        const std::string p = at(path, key);
        double v = 0;
        if (it->is_number_unsigned()) v = double(it->get<uint64_t>());
        else if (it->is_number_integer()) v = double(it->get<int64_t>());
        else if (it->is_number_float() && std::floor(it->get<double>()) == it->get<double>()) v = it->get<double>();
        else return fail(p, "is not an integer");
        if (v < double(min) || v > double(max))
            return fail(p, it->dump() + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
        return std::optional<uint64_t>(it->is_number_unsigned() ? it->get<uint64_t>() : uint64_t(v));
    }
    Result<std::optional<uint64_t>> index(const json& o, const char* key, const std::string& path, const char* array) const {
        const size_t n = count(array);
        auto v = integer(o, key, path, 0, UINT64_MAX);
        if (!v || !*v) return v;
        if (**v >= n)
            return fail(at(path, key), std::to_string(**v) + " is out of range: the file has " + std::to_string(n) + " " + array);
        return v;
    }
    Result<std::optional<double>> number(const json& o, const char* key, const std::string& path, double min,
                                         double max) const {
        const auto it = o.find(key);
        if (it == o.end()) return std::optional<double>();
        if (!it->is_number()) return fail(at(path, key), "is not a number");
        const double v = it->get<double>();
        if (!std::isfinite(v) || v < min || v > max)
            return fail(at(path, key), it->dump() + " is out of range " + (min == DBL_MIN ? "(0" : "[" + num(min)) + ", " +
                                           num(max) + "]");
        return std::optional<double>(v);
    }
    // An array of `n` numbers in [min, max] (n == 0: any length).
    Result<std::vector<double>> numbers(const json& o, const char* key, const std::string& path, size_t n, double min,
                                        double max) const {
        const auto it = o.find(key);
        if (it == o.end()) return std::vector<double>();
        const std::string p = at(path, key);
        if (!it->is_array() || (n && it->size() != n))
            return fail(p, n ? "is not an array of " + std::to_string(n) + " numbers" : "is not an array of numbers");
        std::vector<double> v;
        for (size_t i = 0; i < it->size(); ++i) {
            const json& e = (*it)[i];
            if (!e.is_number() || !std::isfinite(e.get<double>()) || e.get<double>() < min || e.get<double>() > max)
                return fail(at(p, i), e.dump() + " is not a number in [" + num(min) + ", " + num(max) + "]");
            v.push_back(e.get<double>());
        }
        return v;
    }
    Result<std::string> string(const json& o, const char* key, const std::string& path) const {
        const auto it = o.find(key);
        if (it == o.end()) return std::string();
        if (!it->is_string()) return fail(at(path, key), "is not a string");
        return it->get<std::string>();
    }
    Result<void> indexArray(const json& o, const char* key, const std::string& path, const char* array) const {
        const auto it = o.find(key);
        if (it == o.end()) return {};
        if (!it->is_array()) return fail(at(path, key), "is not an array");
        for (size_t i = 0; i < it->size(); ++i) {
            const json& e = (*it)[i];
            if (!e.is_number_unsigned() && !(e.is_number_integer() && e.get<int64_t>() >= 0))
                return fail(at(at(path, key), i), e.dump() + " is not an index");
            if (e.get<uint64_t>() >= count(array))
                return fail(at(at(path, key), i), e.dump() + " is out of range: the file has " + std::to_string(count(array)) +
                                                      " " + array);
        }
        return {};
    }

    // ---- uris -----------------------------------------------------------------------------------
    // Reads an external file named by `uri` (relative, inside baseDir) into out_.files. `required`:
    // a missing file is an error (buffers) rather than tinygltf's warning (images).
    Result<std::optional<uint64_t>> external(const std::string& uri, const std::string& path, bool required) {
        const std::string p = at(path, "uri");
        if (baseDir_.empty()) return fail(p, "refers to an external file, but the input has no directory to resolve it in");
        const std::string decoded = decodeUriLikeTinygltf(uri);
        for (const char c : decoded)
            if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return fail(p, "contains control characters");
        if (decoded.empty()) return fail(p, "is empty");
        if (decoded[0] == '/' || decoded.find('\\') != std::string::npos)
            return fail(p, "is an absolute path or uses '\\'; only paths relative to the glTF file are allowed");
        if (const size_t colon = decoded.find(':'); colon != std::string::npos && colon < decoded.find('/'))
            return fail(p, "names a scheme ('" + decoded.substr(0, colon + 1) + "'); only relative paths and data: uris are read");
        for (size_t start = 0; start <= decoded.size();) {
            const size_t end = std::min(decoded.find('/', start), decoded.size());
            if (decoded.compare(start, end - start, "..") == 0 && end - start == 2)
                return fail(p, "leaves the glTF file's directory ('..')");
            start = end + 1;
        }
        namespace fs = std::filesystem;
        const std::string key = baseDir_.back() == '/' ? baseDir_ + decoded : baseDir_ + "/" + decoded;
        std::error_code ec;
        const fs::path dir = fs::canonical(baseDir_, ec);
        if (ec) return fail(p, "the glTF file's directory cannot be resolved: " + ec.message());
        const fs::path real = fs::canonical(key, ec);
        if (ec) {
            if (!required) return std::optional<uint64_t>();  // tinygltf warns; the image stays undecoded
            return fail(p, "names a file that does not exist in the glTF file's directory");
        }
        const std::string d = dir.string(), r = real.string();
        if (r == d) return fail(p, "names the glTF file's directory itself, not a file");
        if (r.size() <= d.size() || r.compare(0, d.size(), d) != 0 || (d != "/" && r[d.size()] != '/'))
            return fail(p, "resolves outside the glTF file's directory (through a symbolic link)");
        const uint64_t left = limits_.maxTotalBytes > out_.bytesRead ? limits_.maxTotalBytes - out_.bytesRead : 0;
        auto bytes = readRegularFile(r, std::min(limits_.maxFileBytes, left), name_ + ": " + p);
        if (!bytes) return penumbra::Unexpected(bytes.error());
        const uint64_t size = bytes->size();
        out_.bytesRead += size;
        out_.files[key] = std::move(*bytes);
        return std::optional<uint64_t>(size);
    }

    // The bytes behind a uri: a data: uri's decoded size, or an external file's size.
    Result<std::optional<uint64_t>> uriBytes(const json& o, const std::string& path, bool required) {
        auto uri = string(o, "uri", path);
        if (!uri) return penumbra::Unexpected(uri.error());
        if (uri->empty()) return std::optional<uint64_t>();
        if (uri->size() > limits_.maxFileBytes / 3 * 4 + 64)
            return fail(at(path, "uri"), "is longer than GltfLimits::maxFileBytes allows");
        if (uri->compare(0, 5, "data:") == 0) {
            const auto n = dataUriBytes(*uri);
            if (!n) return fail(at(path, "uri"), "is a data: uri that is not padded base64 of a known media type");
            return n;
        }
        return external(*uri, path, required);
    }

    // ---- sections --------------------------------------------------------------------------------
    Result<void> buffers() {
        for (size_t i = 0; i < count("buffers"); ++i) {
            const json& b = item("buffers", i);
            const std::string p = at("buffers", i);
            auto length = integer(b, "byteLength", p, 1, limits_.maxFileBytes);
            if (!length) return penumbra::Unexpected(length.error());
            if (!*length) return fail(p, "has no byteLength");
            auto source = uriBytes(b, p, true);
            if (!source) return penumbra::Unexpected(source.error());
            if (b.contains("uri") && *source && **source != **length)
                return fail(p, "byteLength is " + std::to_string(**length) + " but its uri holds " + std::to_string(**source) + " bytes");
            if (!b.contains("uri")) {
                if (i != 0 || !binBytes_) return fail(p, "has no uri (only buffer 0 of a GLB may use the BIN chunk)");
                if (**length > *binBytes_)
                    return fail(p, "byteLength " + std::to_string(**length) + " exceeds the GLB's BIN chunk of " +
                                       std::to_string(*binBytes_) + " bytes");
            }
            bufferBytes_.push_back(**length);
        }
        return {};
    }

    Result<void> bufferViews() {
        for (size_t i = 0; i < count("bufferViews"); ++i) {
            const json& v = item("bufferViews", i);
            const std::string p = at("bufferViews", i);
            auto buffer = index(v, "buffer", p, "buffers");
            auto length = integer(v, "byteLength", p, 1, UINT64_MAX >> 2);
            auto offset = integer(v, "byteOffset", p, 0, UINT64_MAX >> 2);
            auto stride = integer(v, "byteStride", p, 4, 252);
            for (auto* r : {&buffer, &length, &offset, &stride})
                if (!*r) return penumbra::Unexpected(r->error());
            if (!*buffer || !*length) return fail(p, "needs buffer and byteLength");
            if (*stride && **stride % 4) return fail(at(p, "byteStride"), "is not a multiple of 4");
            const uint64_t off = offset->value_or(0), size = bufferBytes_[**buffer];
            if (off > size || **length > size - off)
                return fail(p, "bytes " + std::to_string(off) + ".." + std::to_string(off + **length) + " overrun buffer " +
                                   std::to_string(**buffer) + " of " + std::to_string(size) + " bytes");
            views_.push_back({off, **length, stride->value_or(0)});
        }
        return {};
    }

    static uint64_t componentBytes(uint64_t type) {
        switch (type) {
        case 5120: case 5121: return 1;
        case 5122: case 5123: return 2;
        case 5125: case 5126: return 4;
        default: return 0;
        }
    }
    static uint64_t componentCount(const std::string& type) {
        static const std::pair<const char*, uint64_t> kTypes[] = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                                                  {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
        for (const auto& [n, c] : kTypes)
            if (type == n) return c;
        return 0;
    }

    // `count` elements of `elementBytes`, `stride` apart, from `offset` inside view `view`.
    Result<void> inView(const std::string& p, uint64_t view, uint64_t offset, uint64_t count, uint64_t elementBytes,
                        uint64_t stride) const {
        const View& v = views_[view];
        const uint64_t step = std::max(stride, elementBytes);
        const bool fits = offset <= v.length && elementBytes <= v.length - offset &&
                          (count - 1) <= (v.length - offset - elementBytes) / step;
        if (!fits)
            return fail(p, std::to_string(count) + " elements of " + std::to_string(elementBytes) + " bytes (stride " +
                               std::to_string(step) + ", offset " + std::to_string(offset) + ") do not fit buffer view " +
                               std::to_string(view) + " of " + std::to_string(v.length) + " bytes");
        return {};
    }

    // Accessor `index`, referenced at `path`, holds what `use` allows; returns its count. Every
    // such reference is a decode by the loader, summed against GltfLimits::maxAccessorBytes.
    Result<uint64_t> accessorFor(uint64_t index, const Use& use, const std::string& path) {
        const json& a = item("accessors", index);
        const std::string type = a["type"].get<std::string>();
        const uint64_t ct = uint64_t(a["componentType"].get<double>()), n = uint64_t(a["count"].get<double>());
        const bool normalized = a.contains("normalized") && a["normalized"].get<bool>();
        bool ok = false;
        for (size_t k = 0; k < use.kindCount; ++k)
            ok |= use.kinds[k].componentType == ct &&
                  (use.kinds[k].normalized == Norm::Either || (use.kinds[k].normalized == Norm::Normalized) == normalized);
        if (type != use.type || !ok)
            return fail(path, "accessors[" + std::to_string(index) + "] holds " + type + " of componentType " +
                                  std::to_string(ct) + (normalized ? " (normalized)" : "") + ", not " + use.expected);
        decoded_ += n * componentCount(type) * sizeof(double);
        return n;
    }
    uint64_t accessorCount(uint64_t index) const { return uint64_t(item("accessors", index)["count"].get<double>()); }

    Result<void> accessors() {
        for (size_t i = 0; i < count("accessors"); ++i) {
            const json& a = item("accessors", i);
            const std::string p = at("accessors", i);
            auto ct = integer(a, "componentType", p, 5120, 5126);
            auto n = integer(a, "count", p, 1, UINT32_MAX);
            auto offset = integer(a, "byteOffset", p, 0, UINT32_MAX);
            auto view = index(a, "bufferView", p, "bufferViews");
            auto type = string(a, "type", p);
            for (auto* r : {&ct, &n, &offset, &view})
                if (!*r) return penumbra::Unexpected(r->error());
            if (!type) return penumbra::Unexpected(type.error());
            const uint64_t bytes = *ct ? componentBytes(**ct) : 0, comps = componentCount(*type);
            if (!bytes) return fail(at(p, "componentType"), "is missing or not a glTF component type");
            if (!comps) return fail(at(p, "type"), "'" + *type + "' is not a glTF accessor type");
            if (!*n) return fail(p, "has no count");
            if (a.contains("normalized") && !a["normalized"].is_boolean()) return fail(at(p, "normalized"), "is not a boolean");
            if (*view) {
                if (offset->value_or(0) % bytes) return fail(at(p, "byteOffset"), "is not a multiple of the component size");
                const uint64_t stride = views_[**view].stride;
                if (stride && stride < comps * bytes) return fail(p, "its buffer view's byteStride is below the element size");
                if (auto r = inView(p, **view, offset->value_or(0), **n, comps * bytes, stride); !r) return r;
            } else if (**n * comps * bytes > limits_.maxFileBytes) {
                return fail(p, "an accessor without a buffer view of " + std::to_string(**n) + " elements is larger than a file may be");
            }
            if (auto r = sparse(a, p, **n, comps * bytes); !r) return r;
            decodedBytes_.push_back(**n * comps * sizeof(double));
        }
        return {};
    }

    Result<void> sparse(const json& a, const std::string& path, uint64_t count, uint64_t elementBytes) const {
        const auto it = a.find("sparse");
        if (it == a.end()) return {};
        const std::string p = at(path, "sparse");
        if (!it->is_object() || !it->contains("indices") || !it->contains("values") || !(*it)["indices"].is_object() ||
            !(*it)["values"].is_object())
            return fail(p, "needs count, indices and values");
        auto n = integer(*it, "count", p, 1, count);
        if (!n) return penumbra::Unexpected(n.error());
        if (!*n) return fail(p, "has no count");
        const json& idx = (*it)["indices"];
        const json& val = (*it)["values"];
        auto iv = index(idx, "bufferView", at(p, "indices"), "bufferViews");
        auto io = integer(idx, "byteOffset", at(p, "indices"), 0, UINT32_MAX);
        auto ict = integer(idx, "componentType", at(p, "indices"), 5121, 5125);
        auto vv = index(val, "bufferView", at(p, "values"), "bufferViews");
        auto vo = integer(val, "byteOffset", at(p, "values"), 0, UINT32_MAX);
        for (auto* r : {&iv, &io, &ict, &vv, &vo})
            if (!*r) return penumbra::Unexpected(r->error());
        if (!*iv || !*vv) return fail(p, "indices and values need a bufferView");
        if (!*ict || (**ict != 5121 && **ict != 5123 && **ict != 5125))
            return fail(at(at(p, "indices"), "componentType"), "is not an unsigned integer type");
        if (auto r = inView(at(p, "indices"), **iv, io->value_or(0), **n, componentBytes(**ict), 0); !r) return r;
        return inView(at(p, "values"), **vv, vo->value_or(0), **n, elementBytes, 0);
    }

    Result<void> images() {
        for (size_t i = 0; i < count("images"); ++i) {
            const json& im = item("images", i);
            const std::string p = at("images", i);
            auto view = index(im, "bufferView", p, "bufferViews");
            if (!view) return penumbra::Unexpected(view.error());
            auto source = uriBytes(im, p, false);
            if (!source) return penumbra::Unexpected(source.error());
        }
        return {};
    }

    Result<void> textures() {
        for (size_t i = 0; i < count("textures"); ++i) {
            const std::string p = at("textures", i);
            if (auto r = index(item("textures", i), "source", p, "images"); !r) return penumbra::Unexpected(r.error());
            if (auto r = index(item("textures", i), "sampler", p, "samplers"); !r) return penumbra::Unexpected(r.error());
        }
        return {};
    }

    Result<void> textureRef(const json& o, const char* key, const std::string& path) const {
        const auto it = o.find(key);
        if (it == o.end()) return {};
        const std::string p = at(path, key);
        if (!it->is_object()) return fail(p, "is not an object");
        if (auto r = index(*it, "index", p, "textures"); !r) return penumbra::Unexpected(r.error());
        if (auto r = integer(*it, "texCoord", p, 0, 255); !r) return penumbra::Unexpected(r.error());
        for (const char* k : {"scale", "strength"})
            if (auto r = number(*it, k, p, -kFloatMax, kFloatMax); !r) return penumbra::Unexpected(r.error());
        const auto ext = it->find("extensions");
        if (ext == it->end() || !ext->is_object() || !ext->contains("KHR_texture_transform")) return {};
        const json& t = (*ext)["KHR_texture_transform"];
        const std::string pt = at(at(p, "extensions"), "KHR_texture_transform");
        if (!t.is_object()) return fail(pt, "is not an object");
        for (const char* k : {"offset", "scale"})
            if (auto r = numbers(t, k, pt, 2, -kFloatMax, kFloatMax); !r) return penumbra::Unexpected(r.error());
        if (auto r = number(t, "rotation", pt, -kFloatMax, kFloatMax); !r) return penumbra::Unexpected(r.error());
        if (auto r = integer(t, "texCoord", pt, 0, 255); !r) return penumbra::Unexpected(r.error());
        return {};
    }

    Result<void> materials() {
        for (size_t i = 0; i < count("materials"); ++i) {
            const json& m = item("materials", i);
            const std::string p = at("materials", i);
            if (const auto pbr = m.find("pbrMetallicRoughness"); pbr != m.end()) {
                const std::string pp = at(p, "pbrMetallicRoughness");
                if (!pbr->is_object()) return fail(pp, "is not an object");
                if (auto r = numbers(*pbr, "baseColorFactor", pp, 4, 0, 1); !r) return penumbra::Unexpected(r.error());
                for (const char* k : {"metallicFactor", "roughnessFactor"})
                    if (auto r = number(*pbr, k, pp, 0, 1); !r) return penumbra::Unexpected(r.error());
                for (const char* k : {"baseColorTexture", "metallicRoughnessTexture"})
                    if (auto r = textureRef(*pbr, k, pp); !r) return r;
            }
            for (const char* k : {"normalTexture", "occlusionTexture", "emissiveTexture"})
                if (auto r = textureRef(m, k, p); !r) return r;
            if (auto r = numbers(m, "emissiveFactor", p, 3, 0, 1); !r) return penumbra::Unexpected(r.error());
            if (const auto ext = m.find("extensions"); ext != m.end() && ext->is_object() &&
                                                       ext->contains("KHR_materials_emissive_strength")) {
                const json& es = (*ext)["KHR_materials_emissive_strength"];
                const std::string pe = at(at(p, "extensions"), "KHR_materials_emissive_strength");
                if (!es.is_object()) return fail(pe, "is not an object");
                if (auto r = number(es, "emissiveStrength", pe, 0, kFloatMax); !r) return penumbra::Unexpected(r.error());
            }
            if (auto r = number(m, "alphaCutoff", p, 0, kFloatMax); !r) return penumbra::Unexpected(r.error());
            auto mode = string(m, "alphaMode", p);
            if (!mode) return penumbra::Unexpected(mode.error());
            if (!mode->empty() && *mode != "OPAQUE" && *mode != "MASK" && *mode != "BLEND")
                return fail(at(p, "alphaMode"), "'" + *mode + "' is not OPAQUE, MASK or BLEND");
        }
        return {};
    }

    Result<void> meshes() {
        for (size_t i = 0; i < count("meshes"); ++i) {
            const json& m = item("meshes", i);
            const std::string p = at("meshes", i);
            if (auto r = arrayOfObjects(m, "primitives", at(p, "primitives")); !r) return r;
            if (!m.contains("primitives") || m["primitives"].empty()) return fail(p, "has no primitives");
            auto weights = numbers(m, "weights", p, 0, -kFloatMax, kFloatMax);
            if (!weights) return penumbra::Unexpected(weights.error());
            bool skinnable = true;
            for (size_t k = 0; k < m["primitives"].size(); ++k) {
                const json& prim = m["primitives"][k];
                const std::string pp = at(at(p, "primitives"), k);
                if (auto r = primitive(prim, pp); !r) return r;
                const uint64_t targets = prim.contains("targets") ? prim["targets"].size() : 0;
                if (k > 0 && targets != meshTargets_.back())
                    return fail(at(pp, "targets"), "has " + std::to_string(targets) + " morph targets but primitives[0] has " +
                                                       std::to_string(meshTargets_.back()) + " (they must agree)");
                if (k == 0) meshTargets_.push_back(targets);
                skinnable &= prim["attributes"].contains("JOINTS_0") && prim["attributes"].contains("WEIGHTS_0");
            }
            if (!weights->empty() && weights->size() != meshTargets_.back())
                return fail(at(p, "weights"), "has " + std::to_string(weights->size()) + " values for " +
                                                  std::to_string(meshTargets_.back()) + " morph targets");
            meshSkinnable_.push_back(skinnable);
            meshPrimitives_.push_back(m["primitives"].size());
        }
        return {};
    }

    Result<void> primitive(const json& prim, const std::string& pp) {
        if (!prim.contains("attributes") || !prim["attributes"].is_object()) return fail(pp, "has no attributes object");
        for (const auto& [attr, value] : prim["attributes"].items()) {
            const json wrapped = {{attr, value}};
            auto a = index(wrapped, attr.c_str(), at(pp, "attributes"), "accessors");
            if (!a) return penumbra::Unexpected(a.error());
            if (attr == "POSITION" || attr == "NORMAL" || attr == "TEXCOORD_0" || attr == "TEXCOORD_1") decoded_ += decodedBytes_[**a];
        }
        auto ind = index(prim, "indices", pp, "accessors");
        auto mat = index(prim, "material", pp, "materials");
        auto mode = integer(prim, "mode", pp, 0, UINT32_MAX);
        for (auto* r : {&ind, &mat, &mode})
            if (!*r) return penumbra::Unexpected(r->error());
        if (mode->value_or(4) > 6)
            return fail(at(pp, "mode"), std::to_string(**mode) + " is an unsupported primitive mode (glTF has 0..6)");
        if (*ind) decoded_ += decodedBytes_[**ind];
        if (auto r = arrayOfObjects(prim, "targets", at(pp, "targets")); !r) return r;
        const json& attrs = prim["attributes"];
        const std::optional<uint64_t> vertices =
            attrs.contains("POSITION") ? std::optional(accessorCount(attrs["POSITION"].get<uint64_t>())) : std::nullopt;
        if (auto r = skinAttributes(attrs, at(pp, "attributes"), vertices); !r) return r;
        for (size_t t = 0; prim.contains("targets") && t < prim["targets"].size(); ++t)
            for (const auto& [attr, value] : prim["targets"][t].items()) {
                const std::string pt = at(at(pp, "targets"), t);
                const json wrapped = {{attr, value}};
                auto a = index(wrapped, attr.c_str(), pt, "accessors");
                if (!a) return penumbra::Unexpected(a.error());
                if (attr != "POSITION" && attr != "NORMAL" && attr != "TANGENT") continue;
                auto n = accessorFor(**a, kTargetDelta, at(pt, attr));
                if (!n) return penumbra::Unexpected(n.error());
                if (vertices && *n != *vertices)
                    return fail(at(pt, attr), "has " + std::to_string(*n) + " elements but the primitive's POSITION has " +
                                                  std::to_string(*vertices));
            }
        return {};
    }

    // JOINTS_n and WEIGHTS_n: in pairs, of the types the spec allows, one per vertex.
    Result<void> skinAttributes(const json& attrs, const std::string& path, std::optional<uint64_t> vertices) {
        for (const auto& [attr, value] : attrs.items()) {
            const bool joints = attr.rfind("JOINTS_", 0) == 0;
            if (!joints && attr.rfind("WEIGHTS_", 0) != 0) continue;
            const std::string partner = joints ? "WEIGHTS_" + attr.substr(7) : "JOINTS_" + attr.substr(8);
            if (!attrs.contains(partner)) return fail(at(path, attr), "has no " + partner + " beside it");
            auto n = accessorFor(value.get<uint64_t>(), joints ? kJoints : kWeights, at(path, attr));
            if (!n) return penumbra::Unexpected(n.error());
            if (vertices && *n != *vertices)
                return fail(at(path, attr), "has " + std::to_string(*n) + " elements but POSITION has " + std::to_string(*vertices));
        }
        return {};
    }

    // What the loader decodes, summed: primitive attributes and indices, morph targets, joints and
    // weights, inverse bind matrices, instance transforms and animation keyframes.
    Result<void> decodedSize() {
        if (decoded_ > limits_.maxAccessorBytes)
            return fail("accessors", "what the loader decodes (primitives, morph targets, skins, instances, animations) "
                                     "comes to " + std::to_string(decoded_ >> 20) + " MiB, over GltfLimits::maxAccessorBytes (" +
                                     std::to_string(limits_.maxAccessorBytes >> 20) + " MiB)");
        return {};
    }

    Result<void> cameras() {
        for (size_t i = 0; i < count("cameras"); ++i) {
            const json& c = item("cameras", i);
            const std::string p = at("cameras", i);
            auto type = string(c, "type", p);
            if (!type) return penumbra::Unexpected(type.error());
            if (*type != "perspective" && *type != "orthographic")
                return fail(at(p, "type"), "'" + *type + "' is not perspective or orthographic");
            if (!c.contains(*type) || !c[*type].is_object()) return fail(p, "has no " + *type + " object");
            const json& q = c[*type];
            const std::string pq = at(p, *type);
            const bool persp = *type == "perspective";
            auto yfov = number(q, "yfov", pq, 1e-6, kPi - 1e-6);
            auto aspect = number(q, "aspectRatio", pq, 1e-6, 1e6);
            auto xmag = number(q, "xmag", pq, -kFloatMax, kFloatMax);
            auto ymag = number(q, "ymag", pq, -kFloatMax, kFloatMax);
            auto znear = number(q, "znear", pq, persp ? DBL_MIN : 0, kFloatMax);
            auto zfar = number(q, "zfar", pq, DBL_MIN, kFloatMax);
            for (auto* r : {&yfov, &aspect, &xmag, &ymag, &znear, &zfar})
                if (!*r) return penumbra::Unexpected(r->error());
            if (!*znear) return fail(pq, "has no znear");
            if (persp && !*yfov) return fail(pq, "has no yfov");
            if (!persp && (!*xmag || !*ymag || **xmag == 0 || **ymag == 0)) return fail(pq, "needs non-zero xmag and ymag");
            if (!persp && !*zfar) return fail(pq, "has no zfar");
            if (*zfar && !(**zfar > **znear)) return fail(pq, "zfar must be greater than znear");
        }
        return {};
    }

    Result<void> lights() {
        const auto ext = doc_.find("extensions");
        if (ext == doc_.end()) return {};
        if (!ext->is_object()) return fail("extensions", "is not an object");
        const auto kl = ext->find("KHR_lights_punctual");
        if (kl == ext->end()) return {};
        const std::string base = "extensions.KHR_lights_punctual";
        if (!kl->is_object()) return fail(base, "is not an object");
        if (auto r = arrayOfObjects(*kl, "lights", at(base, "lights")); !r) return r;
        lightCount_ = kl->contains("lights") ? (*kl)["lights"].size() : 0;
        for (size_t i = 0; i < lightCount_; ++i) {
            const json& l = (*kl)["lights"][i];
            const std::string p = at(at(base, "lights"), i);
            auto type = string(l, "type", p);
            if (!type) return penumbra::Unexpected(type.error());
            if (*type != "directional" && *type != "point" && *type != "spot")
                return fail(at(p, "type"), "'" + *type + "' is not directional, point or spot");
            if (auto r = numbers(l, "color", p, 3, 0, 1); !r) return penumbra::Unexpected(r.error());
            if (auto r = number(l, "intensity", p, 0, kFloatMax); !r) return penumbra::Unexpected(r.error());
            if (auto r = number(l, "range", p, DBL_MIN, kFloatMax); !r) return penumbra::Unexpected(r.error());
            if (*type != "spot") continue;
            if (!l.contains("spot") || !l["spot"].is_object()) return fail(p, "is a spot light without a spot object");
            auto inner = number(l["spot"], "innerConeAngle", at(p, "spot"), 0, kPi / 2);
            auto outer = number(l["spot"], "outerConeAngle", at(p, "spot"), DBL_MIN, kPi / 2);
            if (!inner) return penumbra::Unexpected(inner.error());
            if (!outer) return penumbra::Unexpected(outer.error());
            if (!(inner->value_or(0) < outer->value_or(kPi / 4))) return fail(at(p, "spot"), "innerConeAngle must be below outerConeAngle");
        }
        return {};
    }

    Result<void> nodes() {
        for (size_t i = 0; i < count("nodes"); ++i) {
            const json& n = item("nodes", i);
            const std::string p = at("nodes", i);
            for (const auto& [key, array] : {std::pair{"mesh", "meshes"}, {"camera", "cameras"}, {"skin", "skins"}})
                if (auto r = index(n, key, p, array); !r) return penumbra::Unexpected(r.error());
            if (auto r = indexArray(n, "children", p, "nodes"); !r) return r;
            auto matrix = numbers(n, "matrix", p, 16, -kFloatMax, kFloatMax);
            auto t = numbers(n, "translation", p, 3, -kFloatMax, kFloatMax);
            auto q = numbers(n, "rotation", p, 4, -1.01, 1.01);
            auto s = numbers(n, "scale", p, 3, -kFloatMax, kFloatMax);
            for (auto* r : {&matrix, &t, &q, &s})
                if (!*r) return penumbra::Unexpected(r->error());
            if (auto r = numbers(n, "weights", p, 0, -kFloatMax, kFloatMax); !r) return penumbra::Unexpected(r.error());
            if (auto r = meshUse(n, p, i); !r) return r;
            if (!matrix->empty()) {
                const auto& m = *matrix;  // column-major: the last row is m[3], m[7], m[11], m[15]
                if (std::abs(m[3]) > 1e-6 || std::abs(m[7]) > 1e-6 || std::abs(m[11]) > 1e-6 || std::abs(m[15] - 1) > 1e-6)
                    return fail(at(p, "matrix"), "is not affine (its last row must be 0, 0, 0, 1)");
            }
            if (!q->empty()) {
                const double len = std::sqrt((*q)[0] * (*q)[0] + (*q)[1] * (*q)[1] + (*q)[2] * (*q)[2] + (*q)[3] * (*q)[3]);
                if (std::abs(len - 1.0) > 1e-3)
                    return fail(at(p, "rotation"), "is not a unit quaternion (length " + std::to_string(len) + ")");
            }
            if (const auto ext = n.find("extensions"); ext != n.end() && ext->is_object() && ext->contains("KHR_lights_punctual")) {
                const json& kl = (*ext)["KHR_lights_punctual"];
                const std::string pl = at(at(p, "extensions"), "KHR_lights_punctual");
                if (!kl.is_object() || !kl.contains("light")) return fail(pl, "has no light index");
                auto light = integer(kl, "light", pl, 0, UINT64_MAX);
                if (!light) return penumbra::Unexpected(light.error());
                if (**light >= lightCount_)
                    return fail(at(pl, "light"), std::to_string(**light) + " is out of range: the file has " +
                                                     std::to_string(lightCount_) + " lights");
            }
        }
        return {};
    }

    // A mesh node's weights and skin against its mesh; its EXT_mesh_gpu_instancing instances.
    Result<void> meshUse(const json& n, const std::string& p, size_t i) {
        nodeInstances_.push_back(1);
        if (!n.contains("mesh")) return {};
        const size_t mesh = n["mesh"].get<size_t>();
        if (n.contains("weights") && n["weights"].size() != meshTargets_[mesh])
            return fail(at(p, "weights"), "has " + std::to_string(n["weights"].size()) + " values for the " +
                                              std::to_string(meshTargets_[mesh]) + " morph targets of meshes[" +
                                              std::to_string(mesh) + "]");
        if (n.contains("skin") && !meshSkinnable_[mesh])
            return fail(at(p, "skin"), "skins meshes[" + std::to_string(mesh) +
                                           "], but not every primitive of it has JOINTS_0 and WEIGHTS_0");
        const auto ext = n.find("extensions");
        if (ext == n.end() || !ext->is_object() || !ext->contains("EXT_mesh_gpu_instancing")) return {};
        const json& gi = (*ext)["EXT_mesh_gpu_instancing"];
        const std::string pa = at(at(at(p, "extensions"), "EXT_mesh_gpu_instancing"), "attributes");
        if (!gi.is_object() || !gi.contains("attributes") || !gi["attributes"].is_object()) return fail(pa, "is not an object");
        std::optional<uint64_t> instances;
        for (const auto& [attr, value] : gi["attributes"].items()) {
            const json wrapped = {{attr, value}};
            auto a = index(wrapped, attr.c_str(), pa, "accessors");
            if (!a) return penumbra::Unexpected(a.error());
            const Use* use = attr == "TRANSLATION" ? &kTranslation : attr == "ROTATION" ? &kInstanceRotation
                                                                    : attr == "SCALE"    ? &kScale : nullptr;
            if (!use && attr.rfind('_', 0) != 0)
                return fail(at(pa, attr), "is not TRANSLATION, ROTATION, SCALE or an application's _NAME");
            if (!use) continue;
            auto count = accessorFor(**a, *use, at(pa, attr));
            if (!count) return penumbra::Unexpected(count.error());
            if (instances && *count != *instances)
                return fail(pa, "its accessors have unequal counts (" + std::to_string(*instances) + " and " +
                                    std::to_string(*count) + ")");
            instances = *count;
        }
        if (!instances) return fail(pa, "has none of TRANSLATION, ROTATION and SCALE");
        nodeInstances_[i] = *instances;
        return {};
    }

    Result<void> scenes() {
        for (size_t i = 0; i < count("scenes"); ++i)
            if (auto r = indexArray(item("scenes", i), "nodes", at("scenes", i), "nodes"); !r) return r;
        if (auto r = index(doc_, "scene", "", "scenes"); !r) return penumbra::Unexpected(r.error());
        return {};
    }

    Result<void> skins() {
        for (size_t i = 0; i < count("skins"); ++i) {
            const json& s = item("skins", i);
            const std::string p = at("skins", i);
            if (auto r = indexArray(s, "joints", p, "nodes"); !r) return r;
            auto bind = index(s, "inverseBindMatrices", p, "accessors");
            if (!bind) return penumbra::Unexpected(bind.error());
            if (auto r = index(s, "skeleton", p, "nodes"); !r) return penumbra::Unexpected(r.error());
            const size_t joints = s.contains("joints") ? s["joints"].size() : 0;
            if (joints == 0) return fail(p, "has no joints");
            if (!*bind) continue;
            auto n = accessorFor(**bind, kInverseBind, at(p, "inverseBindMatrices"));
            if (!n) return penumbra::Unexpected(n.error());
            if (*n < joints)
                return fail(at(p, "inverseBindMatrices"), "holds " + std::to_string(*n) + " matrices for " +
                                                              std::to_string(joints) + " joints");
        }
        return {};
    }

    Result<void> animations() {
        for (size_t i = 0; i < count("animations"); ++i) {
            const json& a = item("animations", i);
            const std::string p = at("animations", i);
            if (auto r = arrayOfObjects(a, "samplers", at(p, "samplers")); !r) return r;
            if (auto r = arrayOfObjects(a, "channels", at(p, "channels")); !r) return r;
            const size_t samplers = a.contains("samplers") ? a["samplers"].size() : 0;
            std::vector<uint64_t> keys(samplers);
            for (size_t k = 0; k < samplers; ++k) {
                auto n = animationSampler(a["samplers"][k], at(at(p, "samplers"), k));
                if (!n) return penumbra::Unexpected(n.error());
                keys[k] = *n;
            }
            for (size_t k = 0; a.contains("channels") && k < a["channels"].size(); ++k)
                if (auto r = channel(a, p, k, keys); !r) return r;
        }
        return {};
    }

    // A sampler: input times (SCALAR float), an output and a known interpolation. Returns the
    // number of keyframes.
    Result<uint64_t> animationSampler(const json& s, const std::string& ps) {
        auto input = index(s, "input", ps, "accessors");
        auto output = index(s, "output", ps, "accessors");
        for (auto* r : {&input, &output})
            if (!*r) return penumbra::Unexpected(r->error());
        if (!*input || !*output) return fail(ps, "needs input and output");
        auto interpolation = string(s, "interpolation", ps);
        if (!interpolation) return penumbra::Unexpected(interpolation.error());
        if (!interpolation->empty() && *interpolation != "LINEAR" && *interpolation != "STEP" && *interpolation != "CUBICSPLINE")
            return fail(at(ps, "interpolation"), "'" + *interpolation + "' is not LINEAR, STEP or CUBICSPLINE");
        return accessorFor(**input, kTimes, at(ps, "input"));
    }

    // A channel: its sampler's output is of the type its path needs, with one value per keyframe
    // (three for CUBICSPLINE: in-tangent, value, out-tangent), times the morph targets for weights.
    Result<void> channel(const json& anim, const std::string& p, size_t which, const std::vector<uint64_t>& keys) {
        const json& c = anim["channels"][which];
        const std::string pc = at(at(p, "channels"), which);
        if (auto r = integer(c, "sampler", pc, 0, keys.empty() ? 0 : keys.size() - 1); !r || keys.empty() || !c.contains("sampler"))
            return fail(at(pc, "sampler"), "is not an index into the animation's samplers");
        if (!c.contains("target") || !c["target"].is_object()) return fail(pc, "has no target object");
        const json& t = c["target"];
        auto node = index(t, "node", at(pc, "target"), "nodes");
        auto path = string(t, "path", at(pc, "target"));
        if (!node) return penumbra::Unexpected(node.error());
        if (!path) return penumbra::Unexpected(path.error());
        const bool weights = *path == "weights";
        if (!*node || (!weights && *path != "translation" && *path != "rotation" && *path != "scale")) return {};
        const json& target = item("nodes", **node);
        const std::string pt = at(pc, "target");
        if (!weights && target.contains("matrix"))
            return fail(pt, "animates nodes[" + std::to_string(**node) + "], which has a matrix (an animated node must use TRS)");
        const uint64_t targets = !weights ? 1 : target.contains("mesh") ? meshTargets_[target["mesh"].get<size_t>()] : 0;
        if (targets == 0) return fail(pt, "animates the weights of nodes[" + std::to_string(**node) + "], which has no morph targets");
        const size_t k = c["sampler"].get<size_t>();
        const json& s = anim["samplers"][k];
        const std::string ps = at(at(at(p, "samplers"), k), "output");
        const Use& use = weights ? kWeightKeys : *path == "rotation" ? kRotationKeys : kVec3Keys;
        auto n = accessorFor(s["output"].get<uint64_t>(), use, ps);
        if (!n) return penumbra::Unexpected(n.error());
        const bool cubic = s.value("interpolation", std::string()) == "CUBICSPLINE";
        const uint64_t expected = keys[k] * targets * (cubic ? 3 : 1);
        if (*n != expected)
            return fail(ps, "has " + std::to_string(*n) + " elements; " + std::to_string(keys[k]) + " keyframes" +
                                (cubic ? " of CUBICSPLINE (in-tangent, value, out-tangent)" : "") +
                                (weights ? " of " + std::to_string(targets) + " weights" : "") + " need " +
                                std::to_string(expected));
        return {};
    }

    // Cycles (named by their nodes) and the number of placements once shared children are
    // expanded, both in time linear in nodes + edges: an iterative depth-first search.
    Result<void> nodeGraph() {
        const size_t n = count("nodes");
        std::vector<std::vector<size_t>> children(n);
        for (size_t i = 0; i < n; ++i)
            if (item("nodes", i).contains("children"))
                for (const json& c : item("nodes", i)["children"]) children[i].push_back(c.get<size_t>());
        enum : uint8_t { White, Grey, Black };
        std::vector<uint8_t> colour(n, White);
        const uint64_t cap = limits_.maxNodePlacements;
        std::vector<uint64_t> placements(n, 0);  // the node and everything under it, saturated at cap + 1
        const uint64_t capI = limits_.maxInstances;
        std::vector<uint64_t> instances(n, 0);   // the mesh instances they make, saturated at capI + 1
        for (size_t start = 0; start < n; ++start) {
            if (colour[start] != White) continue;
            std::vector<std::pair<size_t, size_t>> stack{{start, 0}};  // node, next child
            colour[start] = Grey;
            while (!stack.empty()) {
                auto& [node, next] = stack.back();
                if (next < children[node].size()) {
                    const size_t child = children[node][next++];
                    if (colour[child] == Grey) return fail("nodes", "form a cycle: " + cycleText(stack, child));
                    if (colour[child] == White) {
                        colour[child] = Grey;
                        stack.push_back({child, 0});
                    }
                    continue;
                }
                uint64_t total = 1, made = ownInstances(node, capI + 1);
                for (size_t c : children[node]) {
                    total = std::min(cap + 1, total + placements[c]);
                    made = std::min(capI + 1, made + instances[c]);
                }
                placements[node] = total;
                instances[node] = made;
                colour[node] = Black;
                stack.pop_back();
            }
        }
        uint64_t total = 0, made = 0;
        for (size_t root : roots(children)) {
            total = std::min(cap + 1, total + placements[root]);
            made = std::min(capI + 1, made + instances[root]);
        }
        if (total > cap)
            return fail("nodes", "the scene places more than " + std::to_string(cap) +
                                     " nodes once shared children are expanded (GltfLimits::maxNodePlacements)");
        if (made > capI)
            return fail("nodes", "the scene makes more than " + std::to_string(capI) + " mesh instances once shared children "
                                 "and EXT_mesh_gpu_instancing are expanded (GltfLimits::maxInstances)");
        return {};
    }

    // The mesh instances one placement of `node` makes: its primitives times its instances.
    uint64_t ownInstances(size_t node, uint64_t saturate) const {
        const json& n = item("nodes", node);
        if (!n.contains("mesh")) return 0;
        const uint64_t prims = meshPrimitives_[n["mesh"].get<size_t>()], each = nodeInstances_[node];
        return each != 0 && prims > saturate / each ? saturate : std::min(saturate, prims * each);
    }

    std::string cycleText(const std::vector<std::pair<size_t, size_t>>& stack, size_t back) const {
        std::string text;
        bool on = false;
        for (const auto& [node, next] : stack) {
            on = on || node == back;
            if (on) text += std::to_string(node) + " -> ";
        }
        return text + std::to_string(back);
    }

    // The roots the loader walks: the default scene's nodes, or every node without a parent.
    std::vector<size_t> roots(const std::vector<std::vector<size_t>>& children) const {
        std::vector<size_t> r;
        if (count("scenes")) {
            const size_t s = doc_.contains("scene") ? doc_["scene"].get<size_t>() : 0;
            if (item("scenes", s).contains("nodes"))
                for (const json& v : item("scenes", s)["nodes"]) r.push_back(v.get<size_t>());
            return r;
        }
        std::vector<bool> child(children.size(), false);
        for (const auto& list : children)
            for (size_t c : list) child[c] = true;
        for (size_t i = 0; i < children.size(); ++i)
            if (!child[i]) r.push_back(i);
        return r;
    }

    const json& doc_;
    const std::string& name_;
    const std::string& baseDir_;
    const GltfLimits& limits_;
    std::optional<uint64_t> binBytes_;
    GuardedInput& out_;
    std::vector<uint64_t> bufferBytes_, decodedBytes_;
    std::vector<View> views_;
    size_t lightCount_ = 0;
    uint64_t decoded_ = 0;                        // what the loader decodes, as doubles
    std::vector<uint64_t> meshTargets_, meshPrimitives_;  // per mesh
    std::vector<bool> meshSkinnable_;             // per mesh: every primitive has JOINTS_0 and WEIGHTS_0
    std::vector<uint64_t> nodeInstances_;         // per node: EXT_mesh_gpu_instancing count, else 1
};

}  // namespace

std::string decodeUriLikeTinygltf(const std::string& uri) {
    auto hex = [](unsigned char c) -> unsigned char {
        if (c >= '0' && c <= '9') return static_cast<unsigned char>(c - '0');
        if (c >= 'a' && c <= 'f') return static_cast<unsigned char>(c - 'a' + 10);
        if (c >= 'A' && c <= 'F') return static_cast<unsigned char>(c - 'A' + 10);
        return 0;  // as tinygltf: a stray '%' with non-hex digits decodes to 0 (rejected as a control character)
    };
    std::string out;
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '+') {
            out += ' ';
        } else if (uri[i] == '%' && uri.size() > i + 2) {
            out += static_cast<char>(hex(static_cast<unsigned char>(uri[i + 1])) << 4 | hex(static_cast<unsigned char>(uri[i + 2])));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}

Result<std::vector<uint8_t>> readRegularFile(const std::string& path, uint64_t cap, const std::string& label) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
        const int e = errno;
        return makeError(Errc::Io, label + ": " + (e == ENOENT ? std::string("no such file") : "cannot be opened: " + std::string(std::strerror(e))));
    }
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0) return makeError(Errc::Io, label + ": cannot be read: " + std::strerror(errno));
    if (!S_ISREG(st.st_mode)) return makeError(Errc::Io, label + ": is " + fileTypeName(st.st_mode) + ", not a regular file");
    const uint64_t size = uint64_t(st.st_size);
    if (size > cap)
        return makeError(Errc::ParseError, label + ": is " + std::to_string(size) + " bytes, over the limit of " +
                                               std::to_string(cap) + " (GltfLimits::maxFileBytes, maxTotalBytes)");
    std::vector<uint8_t> bytes(size);
    for (size_t done = 0; done < size;) {
        const ssize_t got = ::read(fd, bytes.data() + done, size - done);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) return makeError(Errc::Io, label + ": read error: " + std::strerror(errno));
        if (got == 0) return makeError(Errc::Io, label + ": shrank while being read");
        done += size_t(got);
    }
    return bytes;
}

Result<GuardedInput> guardGltf(std::span<const uint8_t> bytes, const std::string& name, const std::string& baseDir,
                               const GltfLimits& limits) {
    if (bytes.empty()) return makeError(Errc::ParseError, name + ": the file is empty");
    if (bytes.size() > limits.maxFileBytes || bytes.size() > 0x7fffffffu)
        return makeError(Errc::ParseError, name + ": is " + std::to_string(bytes.size()) + " bytes, over GltfLimits::maxFileBytes");
    GuardedInput out;
    out.bytesRead = bytes.size();
    std::span<const uint8_t> text = bytes;
    std::optional<uint64_t> binBytes;
    out.binary = bytes.size() >= 4 && readU32(bytes, 0) == kGlbMagic;
    if (out.binary) {
        auto parts = splitGlb(bytes, name);
        if (!parts) return penumbra::Unexpected(parts.error());
        text = parts->json;
        if (parts->hasBin) binBytes = parts->bin.size();
        out.bytes = rebuildGlb(*parts);
    } else {
        out.bytes.assign(bytes.begin(), bytes.end());
    }
    if (auto r = checkJsonDepth(text, limits.maxJsonDepth, name); !r) return penumbra::Unexpected(r.error());
    while (!text.empty() && (text.back() == ' ' || text.back() == 0)) text = text.first(text.size() - 1);
    json doc;
    try {
        doc = json::parse(text.begin(), text.end());
    } catch (const json::exception& e) {
        return makeError(Errc::ParseError, name + ": not valid JSON: " + e.what());
    }
    Guard guard(doc, name, baseDir, limits, binBytes, out);
    if (auto r = guard.run(); !r) return penumbra::Unexpected(r.error());
    return out;
}

}  // namespace penumbra::gltf_detail
