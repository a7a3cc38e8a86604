// penumbra/result.h: how every Penumbra call reports failure. Decided once, for the whole library:
//
//  * Failures the caller cannot rule out in advance (a driver call that fails, a missing
//    feature, a file that cannot be read or written, a render graph that does not validate)
//    come back as a Result<T>: std::expected<T, Error>. The Error carries a code, the VkResult
//    where a Vulkan call failed, and a message that names the object and the problem.
//  * Caller mistakes that break a documented precondition (a null device, a handle from another
//    graph, a pass context used outside its pass) are checked always, in every build type, by
//    PENUMBRA_CHECK: it prints the message to stderr and aborts. They never become undefined
//    behaviour and are never compiled out.
//
// Thread safety: Error and Result are plain values.
#pragma once

#include <vulkan/vulkan_core.h>

#include <expected>
#include <string>
#include <utility>

namespace penumbra {

enum class Errc {
    VulkanCall,        // a Vulkan call returned an error; Error::vk holds it
    NoDevice,          // no physical device matched
    MissingFeature,    // a device feature, extension, layer or format feature is absent
    InvalidArgument,   // an argument is out of range or malformed (sizes, NaN, indices)
    InvalidGraph,      // render graph validation failed; the message names passes and resources
    Io,                // a file could not be read or written
    ParseError,        // a file's contents are malformed
    Validation,        // the validation layer reported a message (tests and tools)
};

const char* errcName(Errc code);

struct Error {
    Errc code = Errc::InvalidArgument;
    VkResult vk = VK_SUCCESS;
    std::string message;

    // "InvalidGraph: pass 'main' reads 'shadow.depth' ..." with the VkResult when there is one.
    std::string describe() const;
};

template <class T>
using Result = std::expected<T, Error>;

inline std::unexpected<Error> makeError(Errc code, std::string message, VkResult vk = VK_SUCCESS) {
    return std::unexpected<Error>(Error{code, vk, std::move(message)});
}

// Aborts with `message` and the call site. Used by PENUMBRA_CHECK; never returns.
[[noreturn]] void contractViolation(const char* condition, const std::string& message,
                                    const char* file, int line);

}  // namespace penumbra

// Always-on precondition check (not an assert: it stays in release builds).
#define PENUMBRA_CHECK(cond, message)                                                  \
    do {                                                                               \
        if (!(cond)) ::penumbra::contractViolation(#cond, (message), __FILE__, __LINE__); \
    } while (false)
