// penumbra/dump.h: debugging output, a separate library (penumbra::dump, links OpenEXR) so the core
// never depends on it.
//  - OpenEXR encoding and reading: FLOAT channels, scanline, ZIP by default, one or several parts,
//    typed header attributes. Encoding happens in memory.
//  - Atomic file output: every file goes to a temporary name first and is renamed into place only
//    when complete, so a failed write (a full disk, an unwritable directory) leaves no partial file.
//  - GraphDump: dump any depth or colour image of a render-graph frame to EXR once the frame has
//    completed, read back through the graph (a live engine can be debugged this way).
//
// Ownership: GraphDump owns its readback buffers until write(). Threads: one thread at a time per
// GraphDump; the free functions are thread-safe. Failure: Errc::Io naming the path (and errno's
// text), Errc::InvalidArgument for an image format dumps do not know.
#pragma once

#include <penumbra/context.h>
#include <penumbra/graph.h>
#include <penumbra/resources.h>
#include <penumbra/result.h>

#include <glm/glm.hpp>

#include <cstdint>

#include <map>
#include <string>
#include <variant>
#include <vector>

namespace penumbra {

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

struct PendingFile {
    std::string path;
    std::string bytes;
};

// Writes several files as one step: each to a temporary made by mkstemp in its destination's
// directory (".penumbra-XXXXXX", so any legal destination name works); only when every one of
// them is complete are they renamed into place, keeping an existing file's permissions. On failure
// the temporaries are removed and no destination is touched. A destination that is a character
// device (/dev/null, /dev/full) is written in place, after the regular files are complete, never
// renamed over; FIFOs, sockets and block devices are refused (a FIFO without a reader would block).
// A process that sets RLIMIT_FSIZE must ignore SIGXFSZ for an over-size write to become an error.
Result<void> writeFilesAtomic(const std::vector<PendingFile>& files);
Result<void> writeFileAtomic(const std::string& path, const std::string& bytes);

// Fails early (before expensive work) when `path` cannot be created: its directory is missing or
// unwritable, or the path is a directory, FIFO, socket or block device. Creates and removes a
// temporary file next to it.
Result<void> checkWritable(const std::string& path);

// Removes every temporary that writeFilesAtomic() has created and not yet renamed or removed.
// Async-signal-safe (only unlink): for a tool's SIGINT/SIGTERM handler. Any thread.
void removeLiveTemporaries() noexcept;

// Dumps images of a graph frame to EXR. request() adds a pass reading the image as a transfer
// source (so it survives culling and sees the frame's final contents at that point of the
// frame); write() encodes and writes every requested file once the frame's command buffer has
// completed. Depth images give channel Z (D16 as normalised float), colour images R G B A;
// several layers give one part per layer, named by `partNames` (default "layer0", ...).
class GraphDump {
public:
    explicit GraphDump(const Context& ctx) : ctx_(ctx) {}
    ~GraphDump();
    GraphDump(const GraphDump&) = delete;
    GraphDump& operator=(const GraphDump&) = delete;

    struct Request {
        std::string path;
        std::vector<std::string> partNames;
        std::map<std::string, ExrAttribute> attributes;  // added to every part's header
    };
    Result<void> request(RenderGraph& graph, ImageHandle image, Request request);

    // The read-back texels of each request, by layer (depth: one float per texel; colour: RGBA).
    struct Readback {
        Request request;
        uint32_t width = 0, height = 0, channels = 1;
        bool depth = false;
        std::vector<std::vector<float>> layers;
    };
    // After the frame completed: the texels of every request, in request order (and forgets them).
    Result<std::vector<Readback>> read();
    // read(), then one EXR per request, all written together (writeFilesAtomic).
    Result<std::vector<std::string>> write();

private:
    struct Pending {
        Request request;
        VkFormat format = VK_FORMAT_UNDEFINED;
        uint32_t width = 0, height = 0, layers = 1;
        Buffer buffer{};
    };
    const Context& ctx_;
    std::vector<Pending> pending_;
};

}  // namespace penumbra
