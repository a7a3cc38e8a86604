#include "cli.h"

#include <penumbra/dump.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <sys/stat.h>

namespace penumbra::tools {

int exitCodeFor(const Error& error) {
    switch (error.code) {
    case Errc::Io:
    case Errc::ParseError:
    case Errc::InvalidArgument: return kExitBadInput;
    default: return kExitFailure;
    }
}

std::string printable(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (const char ch : text) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == '\n') out += "\\n";
        else if (c == '\t') out += "\\t";
        else if (c == '\r') out += "\\r";
        else if (c < 0x20 || c == 0x7f) {
            char b[8];
            std::snprintf(b, sizeof b, "\\x%02x", c);
            out += b;
        } else out += ch;
    }
    return out;
}

int fail(const char* tool, int code, const std::string& message) {
    std::fprintf(stderr, "%s: %s\n", tool, printable(message).c_str());
    return code;
}

int fail(const char* tool, const Error& error) {
    const bool driver = error.code == Errc::VulkanCall || error.vk != VK_SUCCESS;
    return fail(tool, exitCodeFor(error), driver ? error.describe() : error.message);
}

namespace {
void onFatalSignal(int sig) {
    removeLiveTemporaries();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}
}  // namespace

void installSignalSafety() {
    std::signal(SIGXFSZ, SIG_IGN);
    std::signal(SIGPIPE, SIG_IGN);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, &onFatalSignal);
}

Result<void> checkOutputs(const std::vector<std::pair<std::string, std::string>>& outputs) {
    namespace fs = std::filesystem;
    std::vector<std::pair<std::string, fs::path>> seen;
    for (const auto& [option, path] : outputs) {
        if (auto ok = checkWritable(path); !ok) return makeError(Errc::Io, option + ": " + ok.error().message);
        struct stat st {};
        if (::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode)) continue;  // /dev/null twice is fine
        std::error_code ec;
        const fs::path canonical = fs::weakly_canonical(fs::absolute(path, ec), ec);
        for (const auto& [other, otherPath] : seen)
            if (canonical == otherPath)
                return makeError(Errc::InvalidArgument, option + " and " + other + " name the same file '" + path + "'");
        seen.push_back({option, canonical});
    }
    return {};
}

Result<std::string> onePositional(const std::vector<std::string>& positional, const char* what) {
    if (positional.empty()) return makeError(Errc::InvalidArgument, std::string("missing ") + what + " (see --help)");
    if (positional.size() > 1)
        return makeError(Errc::InvalidArgument, "unexpected argument '" + positional[1] + "': only one " + what +
                                                    " is taken (the first was '" + positional[0] + "'; see --help)");
    return positional[0];
}

std::string& currentInput() {
    static std::string input;
    return input;
}

}  // namespace penumbra::tools
