#include <penumbra/dump.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

namespace penumbra {

namespace {
std::string tmpName(const std::string& path) { return path + ".tmp." + std::to_string(getpid()); }

// A destination that exists and is not a regular file (a device such as /dev/full or
// /dev/stdout, a FIFO) is written in place: renaming over it would replace the device node.
bool isSpecialFile(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

Result<void> writeInPlace(const std::string& path, const std::string& bytes) {
    errno = 0;
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return makeError(Errc::Io, "cannot write '" + path + "': " + std::strerror(errno));
    const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), f);
    const bool flushed = std::fflush(f) == 0;
    const int savedErrno = errno;
    const bool closed = std::fclose(f) == 0;
    if (written != bytes.size() || !flushed || !closed)
        return makeError(Errc::Io, "cannot write '" + path + "': " + std::strerror(savedErrno ? savedErrno : EIO));
    return {};
}

// Writes the temporary file of `path`; removes it again on any error.
Result<void> writeTemporary(const std::string& path, const std::string& bytes) {
    const std::string tmp = tmpName(path);
    errno = 0;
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
    return {};
}
Result<void> writeRegularFiles(const std::vector<PendingFile>& files);
}  // namespace

Result<void> writeFilesAtomic(const std::vector<PendingFile>& files) {
    std::vector<PendingFile> regular;
    for (const PendingFile& f : files) {
        if (!isSpecialFile(f.path)) {
            regular.push_back(f);
            continue;
        }
        if (auto ok = writeInPlace(f.path, f.bytes); !ok) return ok;
    }
    return writeRegularFiles(regular);
}

namespace {
Result<void> writeRegularFiles(const std::vector<PendingFile>& files) {
    for (size_t i = 0; i < files.size(); ++i) {
        if (auto ok = writeTemporary(files[i].path, files[i].bytes); !ok) {
            for (size_t k = 0; k < i; ++k) std::remove(tmpName(files[k].path).c_str());
            return ok;
        }
    }
    for (size_t i = 0; i < files.size(); ++i) {
        if (std::rename(tmpName(files[i].path).c_str(), files[i].path.c_str()) != 0) {
            const int e = errno;
            for (size_t k = i; k < files.size(); ++k) std::remove(tmpName(files[k].path).c_str());
            return makeError(Errc::Io, "cannot write '" + files[i].path + "': " + std::strerror(e));
        }
    }
    return {};
}
}  // namespace

Result<void> writeFileAtomic(const std::string& path, const std::string& bytes) {
    return writeFilesAtomic({{path, bytes}});
}

Result<void> checkWritable(const std::string& path) {
    if (path.empty()) return makeError(Errc::Io, "empty output path");
    if (isSpecialFile(path)) {
        if (::access(path.c_str(), W_OK) != 0) return makeError(Errc::Io, "cannot write '" + path + "': " + std::strerror(errno));
        return {};
    }
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return makeError(Errc::Io, "cannot write '" + path + "': it is a directory");
    const std::string tmp = tmpName(path);
    errno = 0;
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) return makeError(Errc::Io, "cannot write '" + path + "': " + std::strerror(errno));
    std::fclose(f);
    std::remove(tmp.c_str());
    return {};
}

}  // namespace penumbra
