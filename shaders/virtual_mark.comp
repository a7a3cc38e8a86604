#version 460
// ShadowPass's page marking (virtual shadow maps): every pixel of the host's depth buffer asks
// for the page its point reads at its level, and for the pages its 2x2 lookup and its normal
// offset may reach, plus its page at the coarsest level (the fallback). One bit a window page,
// set with atomicOr into this frame's slot of a host-visible buffer that the CPU reads once the
// frame has completed (VirtualShadowMap::update).
#extension GL_GOOGLE_include_directive : require
#include "penumbra_virtual.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform sampler2D sceneDepth;  // nearest, no compare
layout(set = 0, binding = 1, std140) uniform VirtualBlock { PenumbraVirtual data; } vsm;
layout(set = 0, binding = 2, std430) buffer Marks { uint bits[]; } marks;
layout(push_constant) uniform Push {
    mat4 relFromClip;  // the view's clip space -> camera-relative world
    vec4 params;       // x width, y height, z the depth buffer's clear value, w margin (texels)
} push;

#define PENUMBRA_VIRTUAL_DATA vsm.data
#define PENUMBRA_VIRTUAL_TABLE marks.bits  // never read: marking calls no lookup
#include "penumbra_virtual.glsl"

// Each invocation marks a block of 4 x 4 pixels and skips a page it has just marked: most of a
// block reads one page, and lavapipe runs each atomicOr lane by lane.
uint lastMarked = 0xffffffffu;
void markPage(uint l, ivec2 page) {
    int index = penumbraVirtualEntry(page, l);
    if (index < 0 || uint(index) == lastMarked) return;
    lastMarked = uint(index);
    atomicOr(marks.bits[uint(index) >> 5], 1u << (uint(index) & 31u));
}

void markPixel(ivec2 px, float d) {
    if (d == push.params.z || px.x >= int(push.params.x) || px.y >= int(push.params.y)) return;  // nothing drawn here
    vec2 ndc = (vec2(px) + 0.5) / push.params.xy * 2.0 - 1.0;
    vec4 h = push.relFromClip * vec4(ndc, d, 1.0);
    vec3 p = h.xyz / h.w;
    uint l = penumbraVirtualLevel(p);
    vec2 lxy = (vsm.data.lightFromWorld * vec4(p, 0.0)).xy;
    vec2 t = penumbraVirtualTexel(lxy, l);
    float pt = float(vsm.data.dims.y), m = push.params.w;
    ivec2 lo = ivec2(floor((t - m) / pt)), hi = ivec2(floor((t + m) / pt));
    markPage(l, lo);
    if (hi.x != lo.x) markPage(l, ivec2(hi.x, lo.y));
    if (hi.y != lo.y) markPage(l, ivec2(lo.x, hi.y));
    if (hi.x != lo.x && hi.y != lo.y) markPage(l, hi);
    uint last = vsm.data.dims.w - 1u;
    if (l != last) markPage(last, ivec2(floor(penumbraVirtualTexel(lxy, last) / pt)));
}

void main() {
    // Four gathers of 2 x 2 depths (lavapipe fetches a gather about as fast as one texel).
    ivec2 first = ivec2(gl_GlobalInvocationID.xy) * 4;
    for (int y = 0; y < 4; y += 2)
        for (int x = 0; x < 4; x += 2) {
            ivec2 q = first + ivec2(x, y);
            vec4 d = textureGather(sceneDepth, (vec2(q) + 1.0) / push.params.xy, 0);
            markPixel(q + ivec2(0, 1), d.x);
            markPixel(q + ivec2(1, 1), d.y);
            markPixel(q + ivec2(1, 0), d.z);
            markPixel(q, d.w);
        }
}
