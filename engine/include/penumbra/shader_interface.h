// penumbra/shader_interface.h: binding slots and limits shared by C++ and GLSL. Included by the
// library, by Penumbra's shaders and by a host's own shaders (installed with the headers).
// Only #define constants live here, so both languages read it. Plain data; no ownership.
#ifndef PENUMBRA_SHADER_INTERFACE_H
#define PENUMBRA_SHADER_INTERFACE_H

// Set 0 of Penumbra's forward pass (pushed with VK_KHR_push_descriptor).
#define PENUMBRA_SET_FRAME 0
#define PENUMBRA_BINDING_FRAME_UBO 0      // FrameUniforms
#define PENUMBRA_BINDING_SHADOW_MAP 1     // sampler2DShadow / samplerCubeShadow
#define PENUMBRA_BINDING_BASE_COLOR 2     // sampler2D, pushed per draw
#define PENUMBRA_BINDING_SHADOW_DEPTH 3   // the shadow map again, plain nearest sampler (PCSS)
#define PENUMBRA_BINDING_PLANAR_UBO 4     // the planar-shadow pass's receiver block
#define PENUMBRA_BINDING_LIGHT_MAP 5      // sampler2D: rgb irradiance (lux), a baked visibility
#define PENUMBRA_BINDING_PLANAR_MASK 6    // sampler2D: per light (r g b a), 1 where a planar shadow lies

// Vertex streams of every Penumbra mesh pipeline: binding 0 holds positions only (all the light
// pass reads), binding 1 the shading attributes.
#define PENUMBRA_LOCATION_POSITION 0      // vec3, object space (binding 0)
#define PENUMBRA_LOCATION_NORMAL 1        // vec3 (binding 1)
#define PENUMBRA_LOCATION_UV0 2           // vec2 (binding 1)
#define PENUMBRA_LOCATION_UV1 3           // vec2 (binding 1)

// Push constant block of main-pass draws: mat4 model + vec4 colour + vec4 material = 96 bytes;
// light-pass draws: mat4 + vec4 = 80 bytes (both under the 128 bytes Vulkan guarantees).
#define PENUMBRA_PUSH_CONSTANT_BYTES 96
#define PENUMBRA_DEPTH_PUSH_CONSTANT_BYTES 80

// Light types in FrameUniforms.lightPosition.w.
#define PENUMBRA_LIGHT_DIRECTIONAL 0
#define PENUMBRA_LIGHT_POINT 1
#define PENUMBRA_LIGHT_SPOT 2

// Alpha modes in the material push constant.
#define PENUMBRA_ALPHA_OPAQUE 0
#define PENUMBRA_ALPHA_MASK 1
#define PENUMBRA_ALPHA_BLEND 2

#define PENUMBRA_MAX_CASCADES 4

#endif
