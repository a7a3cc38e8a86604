#include "renderdoc.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#if __has_include(<renderdoc_app.h>)
#include <renderdoc_app.h>
#define PENUMBRA_HAVE_RENDERDOC_APP 1
#endif

namespace penumbra::tools {

namespace {

constexpr const char* kLayerVariable = "ENABLE_VULKAN_RENDERDOC_CAPTURE";

std::string howToRun() {
    return "run the tool under RenderDoc (renderdoccmd capture -w EXECUTABLE ARGS..., Debian: renderdoccmd; or "
           "launch it from qrenderdoc), or set " +
           std::string(kLayerVariable) + "=1 to enable RenderDoc's Vulkan layer (Debian: librenderdoc)";
}

// RenderDoc's library when it is already in the process; never loads it.
void* loadedLibrary() { return ::dlopen("librenderdoc.so", RTLD_NOW | RTLD_NOLOAD); }

bool layerEnabled() {
    const char* v = std::getenv(kLayerVariable);
    return v && std::strcmp(v, "1") == 0;
}

}  // namespace

#ifdef PENUMBRA_HAVE_RENDERDOC_APP
struct RenderDocCapture::Api {
    RENDERDOC_API_1_4_0* rd = nullptr;
};
#else
struct RenderDocCapture::Api {};
#endif

Result<void> RenderDocCapture::check(const std::string& destination) {
#ifndef PENUMBRA_HAVE_RENDERDOC_APP
    (void)destination;
    return makeError(Errc::InvalidArgument,
                     "--renderdoc-capture: this tool was built without renderdoc_app.h (Debian: librenderdoc-dev)");
#else
    // The capture is renamed into place: never over a device node.
    std::error_code ec;
    if (std::filesystem::exists(destination, ec) && !std::filesystem::is_regular_file(destination, ec))
        return makeError(Errc::Io, "--renderdoc-capture: cannot write '" + destination + "': it is not a regular file");
    if (!loadedLibrary() && !layerEnabled())
        return makeError(Errc::InvalidArgument,
                         "--renderdoc-capture: RenderDoc is not loaded in this process: " + howToRun());
    return {};
#endif
}

Result<std::unique_ptr<RenderDocCapture>> RenderDocCapture::attach(StandaloneDevice& device,
                                                                    const std::string& destination) {
#ifndef PENUMBRA_HAVE_RENDERDOC_APP
    (void)device;
    return penumbra::Unexpected(check(destination).error());
#else
    void* library = loadedLibrary();
    if (!library)
        return makeError(Errc::InvalidArgument,
                         "--renderdoc-capture: RenderDoc is not loaded in this process" +
                             std::string(layerEnabled() ? " although " + std::string(kLayerVariable) +
                                                              "=1 (is RenderDoc's layer installed?)"
                                                        : "") +
                             ": " + howToRun());
    auto getApi = reinterpret_cast<pRENDERDOC_GetAPI>(::dlsym(library, "RENDERDOC_GetAPI"));
    static Api api;
    void* pointers = nullptr;
    if (!getApi || !getApi(eRENDERDOC_API_Version_1_4_0, &pointers) || !pointers)
        return makeError(Errc::InvalidArgument,
                         "--renderdoc-capture: the RenderDoc in this process has no in-application API 1.4 "
                         "(RENDERDOC_GetAPI); RenderDoc 1.24 or newer has it");
    api.rd = static_cast<RENDERDOC_API_1_4_0*>(pointers);

    std::unique_ptr<RenderDocCapture> capture(new RenderDocCapture(device, &api));
    capture->destination_ = destination;
    std::filesystem::path dir = std::filesystem::path(destination).parent_path();
    if (dir.empty()) dir = ".";
    std::string temporary = (dir / ".penumbra-renderdoc-XXXXXX").string();
    if (!::mkdtemp(temporary.data()))
        return makeError(Errc::Io, "--renderdoc-capture: cannot create a directory in '" + dir.string() +
                                       "': " + std::strerror(errno));
    capture->temporaryDir_ = temporary;
    api.rd->SetCaptureFilePathTemplate((temporary + "/frame").c_str());
    // RENDERDOC_DEVICEPOINTER_FROM_VKINSTANCE, without the header macro's C-style cast: the
    // dispatch table pointer that sits first in the memory a VkInstance points to.
    capture->devicePointer_ = *reinterpret_cast<void**>(device.context().instance());
    device.setSubmitObserver([self = capture.get()](StandaloneDevice::SubmitEvent e) { self->onSubmit(e); });
    return capture;
#endif
}

RenderDocCapture::~RenderDocCapture() {
    device_.setSubmitObserver({});
#ifdef PENUMBRA_HAVE_RENDERDOC_APP
    if (open_) api_->rd->EndFrameCapture(devicePointer_, nullptr);
#endif
    removeTemporaries();
}

void RenderDocCapture::removeTemporaries() {
    if (temporaryDir_.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(temporaryDir_, ec);  // the captures RenderDoc wrote there, and it
    temporaryDir_.clear();
}

void RenderDocCapture::onSubmit(StandaloneDevice::SubmitEvent event) {
#ifdef PENUMBRA_HAVE_RENDERDOC_APP
    if (event == StandaloneDevice::SubmitEvent::Begin) {
        // A new submission supersedes the last one's capture.
        if (!lastCapture_.empty()) ::unlink(lastCapture_.c_str());
        lastCapture_.clear();
        api_->rd->StartFrameCapture(devicePointer_, nullptr);
        open_ = true;
        return;
    }
    if (!open_) return;
    open_ = false;
    const uint32_t index = api_->rd->GetNumCaptures();
    if (!api_->rd->EndFrameCapture(devicePointer_, nullptr) || api_->rd->GetNumCaptures() == index) {
        failed_ = true;
        return;
    }
    uint32_t length = 0;
    api_->rd->GetCapture(index, nullptr, &length, nullptr);
    std::string path(length, '\0');
    api_->rd->GetCapture(index, path.data(), &length, nullptr);
    path.resize(std::strlen(path.c_str()));
    lastCapture_ = path;
#else
    (void)event;
#endif
}

Result<std::string> RenderDocCapture::finish() {
    device_.setSubmitObserver({});
    if (failed_)
        return makeError(Errc::VulkanCall, "--renderdoc-capture: RenderDoc's EndFrameCapture reported a failure "
                                           "(RenderDoc's log under /tmp/RenderDoc/ says why)");
    if (lastCapture_.empty())
        return makeError(Errc::VulkanCall, "--renderdoc-capture: RenderDoc captured nothing (did it hook this "
                                           "Vulkan instance? RenderDoc's log under /tmp/RenderDoc/ says)");
    std::error_code ec;
    std::filesystem::rename(lastCapture_, destination_, ec);
    if (ec) return makeError(Errc::Io, "--renderdoc-capture: cannot write '" + destination_ + "': " + ec.message());
    lastCapture_.clear();
    removeTemporaries();
    return destination_;
}

}  // namespace penumbra::tools
