// penumbra/shader_interface.h: binding slots and limits shared by C++ and GLSL. Included by the
// library, by Penumbra's shaders and by a host's own shaders (installed with the headers).
// Only #define constants live here, so both languages read it. Plain data; no ownership.
#ifndef PENUMBRA_SHADER_INTERFACE_H
#define PENUMBRA_SHADER_INTERFACE_H

// Set 0 of Penumbra's forward pass (pushed with VK_KHR_push_descriptor).
#define PENUMBRA_SET_FRAME 0
#define PENUMBRA_BINDING_FRAME_UBO 0      // FrameUniforms
#define PENUMBRA_BINDING_SHADOW_MAP 1     // sampler2DShadow / samplerCubeShadow

// Vertex inputs of every Penumbra mesh pipeline.
#define PENUMBRA_LOCATION_POSITION 0      // vec3, world or object space
#define PENUMBRA_LOCATION_NORMAL 1        // vec3

// Push constant block of mesh draws: mat4 model + vec4 colour = 80 bytes (< the 128 bytes
// Vulkan guarantees).
#define PENUMBRA_PUSH_CONSTANT_BYTES 80

#define PENUMBRA_MAX_CASCADES 4

#endif
