// penumbra/shader_interface.h: the slots, codes and limits shared by C++ and GLSL, defined once.
// Included by the library, by Penumbra's shaders and by a host's own shaders (installed with the
// headers; penumbra_add_glsl() puts it on the include path). Only #define constants live here, so
// both languages read it. Plain data; no ownership, no threads, no failure.
//
// A host's shaders may override any slot below by defining it first (penumbra_add_glsl(DEFINES)
// or -D): every one is guarded by #ifndef. Penumbra's own pipelines are built with the defaults;
// an override changes only the host's shaders, whose descriptor layouts the host builds itself.
// docs/embedding.md has the table of bindings, types, layouts and states, checked against the
// compiled SPIR-V by the test glsl.contract.reflection.
#ifndef PENUMBRA_SHADER_INTERFACE_H
#define PENUMBRA_SHADER_INTERFACE_H

// Set 0 of Penumbra's forward pass (pushed with VK_KHR_push_descriptor).
#ifndef PENUMBRA_SET_FRAME
#define PENUMBRA_SET_FRAME 0
#endif
#ifndef PENUMBRA_BINDING_FRAME_UBO
#define PENUMBRA_BINDING_FRAME_UBO 0      // FrameUniforms
#endif
#ifndef PENUMBRA_BINDING_SHADOW_MAP
#define PENUMBRA_BINDING_SHADOW_MAP 1     // sampler2DArrayShadow / samplerCubeShadow: the map, compare sampler
#endif
#ifndef PENUMBRA_BINDING_BASE_COLOR
#define PENUMBRA_BINDING_BASE_COLOR 2     // sampler2D, pushed per draw
#endif
#ifndef PENUMBRA_BINDING_SHADOW_DEPTH
#define PENUMBRA_BINDING_SHADOW_DEPTH 3   // the shadow map again, plain nearest sampler (PCSS, receiver plane)
#endif
#ifndef PENUMBRA_BINDING_PLANAR_UBO
#define PENUMBRA_BINDING_PLANAR_UBO 4     // the planar-shadow pass's receiver block
#endif
#ifndef PENUMBRA_BINDING_LIGHT_MAP
#define PENUMBRA_BINDING_LIGHT_MAP 5      // sampler2D: rgb irradiance (lux), a baked visibility
#endif
#ifndef PENUMBRA_BINDING_PLANAR_MASK
#define PENUMBRA_BINDING_PLANAR_MASK 6    // sampler2D: per light (r g b a), 1 where a planar shadow lies
#endif
#ifndef PENUMBRA_BINDING_EMISSIVE
#define PENUMBRA_BINDING_EMISSIVE 11      // sampler2D, pushed per draw: the emissive texture (sRGB)
#endif
#ifndef PENUMBRA_BINDING_SHADOW_MOMENTS
#define PENUMBRA_BINDING_SHADOW_MOMENTS 12  // sampler2DArray: the map's blurred moments, linear sampler (ShadowFilter::Moments)
#endif
// A sun's virtual shadow map (ForwardFrame::virtualShadows, penumbra_virtual.glsl), in its own variant of the main pass.
#ifndef PENUMBRA_BINDING_VIRTUAL_POOL
#define PENUMBRA_BINDING_VIRTUAL_POOL 13   // sampler2D: the pool of physical pages, nearest sampler, no compare
#endif
#ifndef PENUMBRA_BINDING_VIRTUAL_UBO
#define PENUMBRA_BINDING_VIRTUAL_UBO 14    // PenumbraVirtual (std140)
#endif
#ifndef PENUMBRA_BINDING_VIRTUAL_TABLE
#define PENUMBRA_BINDING_VIRTUAL_TABLE 15  // std430 uint[]: the page table
#endif
// The light list pass (lit_clustered.frag): every added spot and point light in one draw.
#ifndef PENUMBRA_BINDING_SHADOW_ATLAS
#define PENUMBRA_BINDING_SHADOW_ATLAS 7   // sampler2DArrayShadow: the shadow atlas, compare sampler
#endif
#ifndef PENUMBRA_BINDING_ATLAS_TILES
#define PENUMBRA_BINDING_ATLAS_TILES 8    // std430 PenumbraAtlasTile[]: each tile's clip matrix and rectangle
#endif
#ifndef PENUMBRA_BINDING_LIGHT_LIST
#define PENUMBRA_BINDING_LIGHT_LIST 9     // std430: the frame's listed lights
#endif
#ifndef PENUMBRA_BINDING_LIGHT_TILES
#define PENUMBRA_BINDING_LIGHT_TILES 10   // std430: per screen tile, its lights' indices
#endif

// The specialization constant penumbra_shadow.glsl reads its filter from (-1 in the constant's
// default means: read PenumbraShadow.params.z at run time). A host that uses constant 0 itself
// moves it; one that wants no specialization constant defines PENUMBRA_SHADOW_FILTER instead.
#ifndef PENUMBRA_SPEC_ID_FILTER
#define PENUMBRA_SPEC_ID_FILTER 0
#endif

// Penumbra's own main pass (shaders/lit.frag.glsl) is specialised per draw: a bit set of what the
// draw uses, so a pipeline carries no per-pixel work for features its draws lack (C++:
// forward.cpp, mainFeatures(); PENUMBRA_FEATURE_ONE_LAYER is the light's). The alpha mode (PENUMBRA_ALPHA_*) sits in the bits above
// PENUMBRA_FEATURE_ALPHA_SHIFT.
#ifndef PENUMBRA_SPEC_ID_FEATURES
#define PENUMBRA_SPEC_ID_FEATURES 1
#endif
#define PENUMBRA_FEATURE_TEXTURED 1       // samples the base colour texture
#define PENUMBRA_FEATURE_PLANAR 2         // a planar receiver reading the planar mask
#define PENUMBRA_FEATURE_LIGHT_MAPPED 4   // takes its light from the light map
#define PENUMBRA_FEATURE_ONE_LAYER 8      // the light's 2D map has one layer: no cascade selection
#define PENUMBRA_FEATURE_ALPHA_SHIFT 4
#define PENUMBRA_FEATURE_EMISSIVE 64      // adds its emission (first light's pass only)
#define PENUMBRA_FEATURE_EMISSIVE_TEXTURED 128  // the emission is multiplied by the emissive texture
#define PENUMBRA_FEATURE_CASCADE_DITHER 256  // the cascade blend band dithered: one lookup (ShadowSettings::cascadeDither; the light's)

// Vertex streams of every Penumbra mesh pipeline: binding 0 holds positions only (all the light
// pass reads), binding 1 the shading attributes.
#define PENUMBRA_LOCATION_POSITION 0      // vec3, object space (binding 0)
#define PENUMBRA_LOCATION_NORMAL 1        // vec3 (binding 1)
#define PENUMBRA_LOCATION_UV0 2           // vec2 (binding 1)
#define PENUMBRA_LOCATION_UV1 3           // vec2 (binding 1)
// Main pass: mat4 camera-relative world-from-object per instance (binding 2, instance rate):
// locations 4 to 7, one column each. Copies of one mesh and material are one instanced draw.
#define PENUMBRA_LOCATION_INSTANCE 4

// Push constant block of main-pass draws: vec4 colour + vec4 material + vec4 emission = 48
// bytes (the transform is per instance, above);
// light-pass draws: mat4 + vec4 = 80 bytes (both under the 128 bytes Vulkan guarantees).
#define PENUMBRA_PUSH_CONSTANT_BYTES 48
#define PENUMBRA_DEPTH_PUSH_CONSTANT_BYTES 80

// Light types (FrameUniforms.lightPosition.w, penumbra_lights.glsl).
#define PENUMBRA_LIGHT_DIRECTIONAL 0
#define PENUMBRA_LIGHT_POINT 1
#define PENUMBRA_LIGHT_SPOT 2

// Alpha modes in the material push constant.
#define PENUMBRA_ALPHA_OPAQUE 0
#define PENUMBRA_ALPHA_MASK 1
#define PENUMBRA_ALPHA_BLEND 2

// Shadow filters as the shader runs them (PenumbraShadow.params.z, the filter specialization
// constant; C++: penumbra::shaderFilterCode()).
#define PENUMBRA_FILTER_HARD 0
#define PENUMBRA_FILTER_BILINEAR 1            // the comparison sampler's 2x2 filter
#define PENUMBRA_FILTER_BOX 2
#define PENUMBRA_FILTER_POISSON 3
#define PENUMBRA_FILTER_PCSS 4
#define PENUMBRA_FILTER_BILINEAR_SHADER 5     // 2x2 in the shader: four nearest compares
#define PENUMBRA_FILTER_MOMENTS 6             // moment shadow maps (cube maps: the comparison sampler's 2x2)

// Limits. PenumbraShadow holds 6 projections (a cube's faces; at most PENUMBRA_MAX_CASCADES of
// them used by a directional light).
#define PENUMBRA_MAX_CASCADES 4
#define PENUMBRA_MAX_SHADOW_LAYERS 6

#endif
