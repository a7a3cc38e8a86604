// penumbra_shadow_types.glsl: the PenumbraShadow block a main pass samples shadow maps with.
// C++ mirror: penumbra::ShadowUniforms (penumbra/shadows.h), whose std140 offsets are
// static_asserted there and checked against this struct's SPIR-V by glsl.contract.reflection.
// Include this, declare the block inside any uniform buffer of yours (any set, any binding), then
// #define PENUMBRA_SHADOW_DATA to name it and include penumbra_shadow.glsl.
#ifndef PENUMBRA_SHADOW_TYPES_GLSL
#define PENUMBRA_SHADOW_TYPES_GLSL

#include "penumbra/shader_interface.h"

struct PenumbraShadow {
    mat4 clipFromWorld[PENUMBRA_MAX_SHADOW_LAYERS];  // camera-relative world -> light clip, per cascade / spot / cube face
    vec4 splits;            // directional: view depth at the far end of each cascade
    vec4 texelWorld[2];     // per layer: ortho texel size (m); perspective: at distance 1
    vec4 depthRange[2];     // per layer: ortho far - near (m)
    vec4 params;            // x strength, y normal offset (texels), z filter, w resolution
    vec4 kernel;            // x box size / disk taps, y disk radius (texels), z pcss blocker taps, w pcss filter taps;
                            // moments: x moment bias, y bleed reduction, z blur radius (texels), w downsample
    vec4 layout_;           // x layers, y cascade blend fraction, z near, w far (perspective)
    vec4 light;             // xyz camera-relative light position, w light size: radius (m) or tan(angular radius)
    vec4 color;             // rgb: colour of full shadow; w: pcss max radius (texels)
    vec4 viewForward;       // xyz: camera forward (view depth = dot(P, forward)); w: 1 ortho, 0 perspective
};

// One tile of the shadow atlas (penumbra::AtlasTileUniforms, std430): the layer's light clip
// matrix, camera-relative, and its rectangle in atlas uv (x0, y0, width, height; width 0: none).
struct PenumbraAtlasTile {
    mat4 clipFromWorld;
    vec4 rect;
};

#endif
