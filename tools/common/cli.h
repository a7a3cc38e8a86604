// What every tool's main() shares (docs/robustness.md): the exit codes, one-line messages with
// control characters escaped, output paths checked before any work, signals that never leave a
// temporary behind, and out-of-memory turned into a message naming the input.
#pragma once

#include <penumbra/result.h>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace penumbra::tools {

// The exit codes of every tool.
enum ExitCode : int {
    kExitOk = 0,
    kExitFailure = 1,   // the device or driver failed, validation reported messages, an internal error
    kExitBadInput = 2,  // a file, option or environment variable is wrong; nothing was written
};

// kExitBadInput for what the user can fix in their input (Io, ParseError, InvalidArgument),
// kExitFailure for the device, the driver and Penumbra itself.
int exitCodeFor(const Error& error);

// `text` with every control character escaped (\n, \t, \xNN), so a message stays on one line
// whatever the paths in it hold.
std::string printable(std::string_view text);

// Prints "TOOL: MESSAGE" (escaped) on stderr and returns `code`.
int fail(const char* tool, int code, const std::string& message);
int fail(const char* tool, const Error& error);  // with exitCodeFor(error) and its message

// Ignores SIGXFSZ and SIGPIPE (a file-size limit or a closed pipe becomes a write error), and
// makes SIGINT, SIGTERM and SIGHUP remove the live temporaries before the process dies.
void installSignalSafety();

// Each output (option name, path) can be written, and no two name the same file. Call before any
// work.
Result<void> checkOutputs(const std::vector<std::pair<std::string, std::string>>& outputs);

// The one positional argument a tool takes (`what`, e.g. "SCENE"): a clear error naming a missing
// or extra argument, never the whole usage.
Result<std::string> onePositional(const std::vector<std::string>& positional, const char* what);

// Runs a tool's main body; std::bad_alloc and other escaping exceptions become a message naming
// `input()` (set by the tool once it knows its input) and an exit code.
std::string& currentInput();
template <class F>
int runTool(const char* tool, F&& body) {
    installSignalSafety();
    try {
        return body();
    } catch (const std::bad_alloc&) {
        return fail(tool, kExitBadInput, (currentInput().empty() ? std::string() : currentInput() + ": ") +
                                             "out of memory (the input needs more memory than this machine has)");
    } catch (const std::exception& e) {
        return fail(tool, kExitFailure, (currentInput().empty() ? std::string() : currentInput() + ": ") +
                                            "internal error: " + e.what());
    }
}

}  // namespace penumbra::tools
