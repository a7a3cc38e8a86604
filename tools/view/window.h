// penumbra-view --window: the interactive viewer (GLFW). Renders through the same FrameRenderer
// as the headless path and blits the frame to the swapchain.
//   mouse drag: orbit   scroll: dolly   1/2/3: technique none/hard/pcf   [ ]: shadow resolution
//   - =: slope bias   , .: normal offset   L: next light   C: next camera   Space: pause   Esc: quit
// The window title carries the median GPU time of each pass over the last 30 frames, and for an
// animated scene its time and each light's map this frame (R rendered, C cached, - none).
#pragma once

#include <penumbra/scene.h>
#include <penumbra/forward.h>
#include <penumbra/standalone.h>

#include <functional>
#include <string>

namespace penumbra::tools {

struct WindowOptions {
    uint32_t width = 960, height = 540;
    uint32_t light = 0, camera = 0;
    ShadowSettings shadows{};
    PlanarSettings planar{};
    bool singleLight = false;  // shade the selected light alone (else every light)
    float exposure = 0.0f;
    ToneMapper toneMapper = ToneMapper::PbrNeutral;
    uint32_t frames = 0;     // 0: until closed; else exit after N frames (tests)
    std::string screenshot;  // after the last frame, capture the window from the X server to PNG
    bool validate = false;
    // An animated scene (penumbra::builtinSceneAt) plays: the scene at startTime plus the seconds
    // since the window opened, or, with `frames`, startTime + frame * frameSeconds (so that the
    // last frame matches a headless run of as many frames). Empty: the scene stands still.
    std::function<Result<Scene>(double)> poseAt;
    double startTime = 0.0, frameSeconds = 1.0 / 60.0;
};

// Returns the process exit status (0 ok, 1 failure), after printing what went wrong.
int runWindow(const Scene& scene, const WindowOptions& options);

}  // namespace penumbra::tools
