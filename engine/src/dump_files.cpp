// Atomic output (penumbra/dump.h). Each file is written to a short temporary made by mkstemp in
// its destination's directory, then renamed into place once every file of the set is complete.
// Live temporaries are listed in a fixed table so that a tool's signal handler can remove them
// (removeLiveTemporaries() is async-signal-safe); SIGXFSZ must be ignored by the process for a
// file-size limit to become an error here instead of killing it mid-write (tools do that).
#include <penumbra/dump.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace penumbra {

namespace {

// ---- the table of live temporaries ----------------------------------------------------------
constexpr size_t kMaxLive = 64;
constexpr size_t kMaxPath = 4096;
enum : int { kFree, kClaimed, kReady };  // a handler reads a slot's path only when it is kReady
struct LiveSlot {
    std::atomic<int> state{kFree};
    char path[kMaxPath];
};
LiveSlot g_live[kMaxLive];
static_assert(std::atomic<int>::is_always_lock_free, "signal handlers need lock-free atomics");

int registerLive(const std::string& path) {
    if (path.size() >= kMaxPath) return -1;
    for (size_t i = 0; i < kMaxLive; ++i) {
        int expected = kFree;
        if (!g_live[i].state.compare_exchange_strong(expected, kClaimed)) continue;
        std::memcpy(g_live[i].path, path.c_str(), path.size() + 1);
        g_live[i].state.store(kReady);
        return int(i);
    }
    return -1;  // untracked: still removed on every error path, just not by a signal handler
}
void unregisterLive(int slot) {
    if (slot >= 0) g_live[slot].state.store(kFree);
}

// ---- file kinds -------------------------------------------------------------------------------
enum class Kind { Missing, Regular, Directory, CharDevice, Other };
Kind kindOf(const std::string& path, mode_t* mode = nullptr) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return Kind::Missing;
    if (mode) *mode = st.st_mode;
    if (S_ISREG(st.st_mode)) return Kind::Regular;
    if (S_ISDIR(st.st_mode)) return Kind::Directory;
    if (S_ISCHR(st.st_mode)) return Kind::CharDevice;
    return Kind::Other;  // FIFO, socket, block device: opening one could block or has no use
}

Unexpected<Error> ioError(const std::string& path, const std::string& what) {
    return makeError(Errc::Io, "cannot write '" + path + "': " + what);
}

std::string directoryOf(const std::string& path) {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    return dir.empty() ? "." : dir;
}

// The permission bits a newly created file gets (0666 less the umask); read once.
mode_t newFileMode() {
    static const mode_t mode = [] {
        const mode_t mask = ::umask(022);
        ::umask(mask);
        return mode_t(0666 & ~mask);
    }();
    return mode;
}

bool writeAll(int fd, const std::string& bytes) {
    for (size_t done = 0; done < bytes.size();) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        done += size_t(n);
    }
    return true;
}

// A device (/dev/null, /dev/full) is written in place: renaming over it would replace the node.
Result<void> writeDevice(const std::string& path, const std::string& bytes) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) return ioError(path, std::strerror(errno));
    const bool ok = writeAll(fd, bytes);
    const int e = errno;
    if (::close(fd) != 0 || !ok) return ioError(path, std::strerror(ok ? errno : (e ? e : EIO)));
    return {};
}

struct Temporary {
    std::string path;  // empty: not created
    int slot = -1;
};

void discard(Temporary& t) {
    if (!t.path.empty()) ::unlink(t.path.c_str());
    unregisterLive(t.slot);
    t = {};
}

// Writes `bytes` to a new temporary beside `dest`; on any error nothing is left behind.
Result<Temporary> writeTemporary(const std::string& dest, const std::string& bytes) {
    std::string name = directoryOf(dest) + "/.penumbra-XXXXXX";
    const int fd = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd < 0) return ioError(dest, std::strerror(errno));
    Temporary t{name, registerLive(name)};
    mode_t existing = 0;
    const mode_t mode = kindOf(dest, &existing) == Kind::Regular ? mode_t(existing & 07777) : newFileMode();
    bool ok = ::fchmod(fd, mode) == 0 && writeAll(fd, bytes);
    int e = errno;
    if (::close(fd) != 0 && ok) {
        ok = false;
        e = errno;
    }
    if (!ok) {
        discard(t);
        return ioError(dest, std::strerror(e ? e : EIO));
    }
    return t;
}

}  // namespace

void removeLiveTemporaries() noexcept {
    for (LiveSlot& s : g_live)
        if (s.state.load() == kReady) ::unlink(s.path);
}

Result<void> checkWritable(const std::string& path) {
    if (path.empty()) return makeError(Errc::Io, "empty output path");
    switch (kindOf(path)) {
    case Kind::Directory: return ioError(path, "it is a directory");
    case Kind::Other: return ioError(path, "it is a FIFO, socket or block device; outputs are regular files or character devices");
    case Kind::CharDevice:
        if (::access(path.c_str(), W_OK) != 0) return ioError(path, std::strerror(errno));
        return {};
    case Kind::Regular:
    case Kind::Missing: break;
    }
    // Creating (and removing) a temporary proves the directory takes new files.
    std::string name = directoryOf(path) + "/.penumbra-XXXXXX";
    const int fd = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd < 0) return ioError(path, std::strerror(errno));
    ::close(fd);
    ::unlink(name.c_str());
    if (kindOf(path) == Kind::Regular && ::access(path.c_str(), W_OK) != 0) return ioError(path, std::strerror(errno));
    return {};
}

Result<void> writeFilesAtomic(const std::vector<PendingFile>& files) {
    for (const PendingFile& f : files)
        if (auto ok = checkWritable(f.path); !ok) return ok;
    std::vector<Temporary> temps;
    auto discardAll = [&] {
        for (Temporary& t : temps) discard(t);
    };
    for (const PendingFile& f : files) {
        if (kindOf(f.path) == Kind::CharDevice) {
            temps.push_back({});
            continue;
        }
        auto t = writeTemporary(f.path, f.bytes);
        if (!t) {
            discardAll();
            return penumbra::Unexpected(t.error());
        }
        temps.push_back(*t);
    }
    // Devices last: only once every regular file is complete on disk.
    for (size_t i = 0; i < files.size(); ++i) {
        if (!temps[i].path.empty()) continue;
        if (auto ok = writeDevice(files[i].path, files[i].bytes); !ok) {
            discardAll();
            return ok;
        }
    }
    for (size_t i = 0; i < files.size(); ++i) {
        if (temps[i].path.empty()) continue;
        if (std::rename(temps[i].path.c_str(), files[i].path.c_str()) != 0) {
            const int e = errno;
            discardAll();
            return ioError(files[i].path, std::strerror(e));
        }
        unregisterLive(temps[i].slot);
        temps[i] = {};
    }
    return {};
}

Result<void> writeFileAtomic(const std::string& path, const std::string& bytes) { return writeFilesAtomic({{path, bytes}}); }

}  // namespace penumbra
