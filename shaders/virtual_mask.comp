#version 460
// ShadowPass's shadow mask from a virtual shadow map: the light's visibility at each pixel of a
// G-buffer (camera-relative positions, w coverage, and normals: the forward renderer's AOV
// targets), into an R32_SFLOAT image (1 where nothing is covered, 0 where the surface faces away
// from the light).
#extension GL_GOOGLE_include_directive : require
#include "penumbra_virtual.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform sampler2D pool;  // nearest, no compare
layout(set = 0, binding = 1, std140) uniform VirtualBlock { PenumbraVirtual data; } vsm;
layout(set = 0, binding = 2, std430) readonly buffer Table { uint entries[]; } table;
layout(set = 0, binding = 3) uniform sampler2D positions;  // xyz camera-relative, w coverage
layout(set = 0, binding = 4) uniform sampler2D normals;    // xyz unit normal
layout(set = 0, binding = 5, r32f) uniform writeonly image2D mask;

#define PENUMBRA_VIRTUAL_DATA vsm.data
#define PENUMBRA_VIRTUAL_TABLE table.entries
#include "penumbra_virtual.glsl"

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, imageSize(mask)))) return;
    vec4 p = texelFetch(positions, px, 0);
    float v = 1.0;
    if (p.w >= 0.5) {
        // As the main pass writes the AOV's V (contracts/aov.md): 0 where the surface faces away
        // from the light, up to edge-on (0.002, lit.frag.glsl's PENUMBRA_AOV_EDGE_ON).
        vec3 n = normalize(texelFetch(normals, px, 0).xyz);
        v = dot(n, penumbraVirtualToLight()) > 0.002 ? penumbraVirtualShadow(pool, p.xyz, n) : 0.0;
    }
    imageStore(mask, px, vec4(v));
}
