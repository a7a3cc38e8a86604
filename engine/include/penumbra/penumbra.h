// penumbra/penumbra.h: the umbrella header of the core, penumbra::penumbra. Penumbra is a Vulkan
// shadow module a game engine embeds: the host owns Vulkan (context.h), Penumbra plans its
// lights' shadows (shadows.h), adds the light passes (shadow_pass.h) to a render graph
// (graph.h) and records them into the host's command buffers; the host's shaders sample the maps
// through the installed GLSL (shader_interface.h). See docs/architecture.md.
// The other components have their own headers: penumbra/forward.h and builtin_scenes.h
// (penumbra::forward), gltf.h (penumbra::gltf), dump.h (penumbra::dump), standalone.h
// (penumbra::standalone).
#pragma once

#include <penumbra/context.h>
#include <penumbra/graph.h>
#include <penumbra/planar.h>
#include <penumbra/resources.h>
#include <penumbra/result.h>
#include <penumbra/scene.h>
#include <penumbra/shader_interface.h>
#include <penumbra/shadow_pass.h>
#include <penumbra/shadows.h>
#include <penumbra/timing.h>
#include <penumbra/virtual_shadow.h>
#include <penumbra/vulkan_functions.h>
