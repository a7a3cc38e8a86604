// penumbra/penumbra.h: the umbrella header. Penumbra is a Vulkan shadow module a game engine
// embeds: the host owns Vulkan (context.h), Penumbra adds passes to a render graph (graph.h) and
// records them into the host's command buffers. See docs/architecture.md.
#pragma once

#include <penumbra/context.h>
#include <penumbra/forward.h>
#include <penumbra/graph.h>
#include <penumbra/resources.h>
#include <penumbra/result.h>
#include <penumbra/scene.h>
#include <penumbra/shader_interface.h>
#include <penumbra/timing.h>
#include <penumbra/vulkan_functions.h>
