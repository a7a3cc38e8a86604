#!/usr/bin/env python3
"""Checks a RenderDoc capture of one penumbra-view frame (tests/cli/renderdoc_capture.cmake).

  renderdoc_check.py --capture FILE.rdc --dot FILE.dot [--expect-api 1.2|1.3] [--require-labels]

Opens the capture with RenderDoc's Python module (Debian: python3-renderdoc, built for Debian's
/usr/bin/python3), replays it locally (lavapipe replays headless) and checks:
  * the device was created with the extension list of the expected Vulkan path
    (penumbra::requiredDeviceExtensions: under RenderDoc 1.24 lavapipe reports 1.2);
  * the frame has draws inside dynamic-rendering passes, and Penumbra's object names came through;
  * every pass the viewer executed (the --graph-dot file of the same run, culled passes left out)
    appears in the action tree as a debug-label region (vkCmdBeginDebugUtilsLabelEXT) of its name.
A capture with no debug-label region at all means the render graph does not label its passes:
that is reported and, without --require-labels, the script exits 77 (ctest: skipped) once every
other check passed. Exit 0: all passed; 1: a check failed; 77: labels absent.
"""
import argparse
import re
import sys

import renderdoc as rd

# penumbra::requiredDeviceExtensions(apiVersion), engine/src/context.cpp.
EXTENSIONS = {
    "1.3": ["VK_KHR_push_descriptor"],
    "1.2": ["VK_KHR_push_descriptor", "VK_KHR_dynamic_rendering", "VK_KHR_synchronization2",
            "VK_EXT_extended_dynamic_state", "VK_EXT_extended_dynamic_state2", "VK_KHR_format_feature_flags2"],
}
SKIP = 77


def executed_passes(dot_path):
    """Pass names from penumbra-view --graph-dot: box nodes, without the culled ones."""
    passes = []
    with open(dot_path, encoding="utf-8") as f:
        for line in f:
            m = re.match(r'\s*p\d+ \[shape=box,.*label="((?:[^"\\]|\\.)*)"\];', line)
            if not m:
                continue
            label = m.group(1)
            if label.endswith("\\n(culled)"):
                continue
            passes.append(re.sub(r'\\(.)', r'\1', label))
    return passes


def device_extensions(structured):
    for chunk in structured.chunks:
        if chunk.name == "vkCreateDevice":
            names = chunk.FindChild("CreateInfo").FindChild("ppEnabledExtensionNames")
            return [names.GetChild(i).AsString() for i in range(names.NumChildren())]
    return None


def walk(actions, depth=0):
    for a in actions:
        yield a, depth
        yield from walk(a.children, depth + 1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--capture", required=True)
    ap.add_argument("--dot", required=True)
    ap.add_argument("--expect-api", choices=sorted(EXTENSIONS))
    ap.add_argument("--require-labels", action="store_true")
    args = ap.parse_args()
    failures = []

    passes = executed_passes(args.dot)
    if not passes:
        print(f"no passes in {args.dot}")
        return 1
    print(f"passes the viewer executed ({len(passes)}): {', '.join(passes)}")

    rd.InitialiseReplay(rd.GlobalEnvironment(), [])
    cap = rd.OpenCaptureFile()
    result = cap.OpenFile(args.capture, "", None)
    if result != rd.ResultCode.Succeeded:
        print(f"cannot open {args.capture}: {result}")
        return 1
    print(f"capture: {cap.DriverName()}, local replay: {cap.LocalReplaySupport()}")

    extensions = device_extensions(cap.GetStructuredData())
    print(f"device extensions: {extensions}")
    if args.expect_api and extensions != EXTENSIONS[args.expect_api]:
        failures.append(f"the device was not created for the Vulkan {args.expect_api} path: {extensions}")

    result, controller = cap.OpenCapture(rd.ReplayOptions(), None)
    if result != rd.ResultCode.Succeeded:
        print(f"cannot replay {args.capture}: {result}")
        return 1
    structured = controller.GetStructuredFile()
    actions = list(walk(controller.GetRootActions()))
    for a, depth in actions:
        print("  " * (depth + 1) + a.GetName(structured))
    draws = sum(1 for a, _ in actions if a.flags & rd.ActionFlags.Drawcall)
    rendering = sum(1 for a, _ in actions if a.flags & rd.ActionFlags.BeginPass)
    if draws == 0 or rendering == 0:
        failures.append(f"{draws} draws in {rendering} rendering passes: this is not a frame")
    names = {r.name for r in controller.GetResources()}
    if "offscreen.color" not in names:
        failures.append("no resource named 'offscreen.color': object names did not reach the capture")
    controller.SetFrameEvent(actions[-1][0].eventId, True)  # replays the whole frame

    labels = [a.GetName(structured) for a, _ in actions if a.flags & rd.ActionFlags.PushMarker]
    print(f"debug-label regions ({len(labels)}): {', '.join(labels)}")
    labelled = bool(labels)
    for p in passes if labelled else []:
        if p not in labels:
            failures.append(f"pass '{p}' has no debug-label region in the capture")

    controller.Shutdown()
    cap.Shutdown()
    rd.ShutdownReplay()
    for f in failures:
        print(f"FAIL: {f}")
    if failures:
        return 1
    if not labelled:
        print("the capture has no debug-label regions: the render graph does not label its passes "
              "(vkCmdBeginDebugUtilsLabelEXT per pass in engine/src/graph_execute.cpp)")
        return 1 if args.require_labels else SKIP
    print(f"every one of the {len(passes)} passes appears by its label; {draws} draws replayed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
