#include <penumbra/result.h>
#include <penumbra/vulkan_functions.h>

#include <cstdio>
#include <cstdlib>

namespace penumbra {

const char* errcName(Errc code) {
    switch (code) {
        case Errc::VulkanCall: return "VulkanCall";
        case Errc::NoDevice: return "NoDevice";
        case Errc::MissingFeature: return "MissingFeature";
        case Errc::InvalidArgument: return "InvalidArgument";
        case Errc::InvalidGraph: return "InvalidGraph";
        case Errc::Io: return "Io";
        case Errc::ParseError: return "ParseError";
        case Errc::Validation: return "Validation";
    }
    return "Unknown";
}

std::string Error::describe() const {
    std::string text = std::string(errcName(code)) + ": " + message;
    if (vk != VK_SUCCESS) text += std::string(" (") + vkResultName(vk) + ")";
    return text;
}

void contractViolation(const char* condition, const std::string& message, const char* file,
                       int line) {
    std::fprintf(stderr, "penumbra: precondition failed: %s\n  %s\n  at %s:%d\n", message.c_str(),
                 condition, file, line);
    std::fflush(stderr);
    std::abort();
}

}  // namespace penumbra
