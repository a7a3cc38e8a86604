// RenderDoc's in-application API (renderdoc_app.h, Debian: librenderdoc-dev) for capturing a
// headless frame of a tool: penumbra-view --renderdoc-capture (docs/debugging.md, "RenderDoc").
//
// RenderDoc's library is never loaded from here: it is used only when it is already in the
// process, that is when the tool runs under `renderdoccmd capture` or qrenderdoc (which preload
// it), or with RenderDoc's Vulkan layer enabled (ENABLE_VULKAN_RENDERDOC_CAPTURE=1, which makes
// the loader open it with the instance). Headless frames have no vkQueuePresentKHR to delimit
// them, so each StandaloneDevice::submitAndWait is bracketed by StartFrameCapture and
// EndFrameCapture, and only the last submission's capture is kept (the frame, for
// renderOffscreen): RenderDoc writes them into a temporary directory beside the destination
// (".penumbra-renderdoc-XXXXXX"), each superseded one is removed, and finish() renames the last to
// the destination path. (DiscardFrameCapture would spare the writes, but RenderDoc 1.24 crashes in
// it on Vulkan.)
//
// Ownership: RenderDocCapture observes the device's submissions until it is destroyed, which
// removes its temporaries; the device must outlive it. A process killed by a signal may leave the
// temporary directory behind.
// Threads: the thread that submits.
// Failure: Errc::InvalidArgument, saying what to run, when RenderDoc is not in the process (or the
// tool was built without renderdoc_app.h); Errc::Io when the capture cannot be put in place;
// Errc::VulkanCall when RenderDoc reports that a capture failed.
#pragma once

#include <penumbra/standalone.h>

#include <memory>
#include <string>

namespace penumbra::tools {

class RenderDocCapture {
public:
    // Before any work (with the tool's other outputs, which check that `destination` can be
    // created): `destination` is not an existing non-regular file (the capture is renamed into
    // place), and RenderDoc is in the process or will be once the instance exists (its layer
    // enabled by the environment).
    static Result<void> check(const std::string& destination);

    // After the device exists: finds RenderDoc's API, makes the temporary directory beside
    // `destination` and starts capturing `device`'s submissions.
    static Result<std::unique_ptr<RenderDocCapture>> attach(StandaloneDevice& device, const std::string& destination);
    ~RenderDocCapture();
    RenderDocCapture(const RenderDocCapture&) = delete;
    RenderDocCapture& operator=(const RenderDocCapture&) = delete;

    // Stops capturing and moves the last submission's capture to the destination, whose path it
    // returns.
    Result<std::string> finish();

private:
    struct Api;
    RenderDocCapture(StandaloneDevice& device, const Api* api) : device_(device), api_(api) {}
    void onSubmit(StandaloneDevice::SubmitEvent event);
    void removeTemporaries();
    StandaloneDevice& device_;
    const Api* api_ = nullptr;
    void* devicePointer_ = nullptr;  // RENDERDOC_DEVICEPOINTER_FROM_VKINSTANCE(instance)
    std::string destination_, temporaryDir_;
    std::string lastCapture_;        // the last capture RenderDoc wrote, in temporaryDir_
    bool open_ = false;              // between StartFrameCapture and EndFrameCapture
    bool failed_ = false;            // an EndFrameCapture reported a failure
};

}  // namespace penumbra::tools
