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
    vec4 reach;        // x a pixel's angle (radians)
} push;

#define PENUMBRA_VIRTUAL_DATA vsm.data
#define PENUMBRA_VIRTUAL_TABLE marks.bits  // never read: marking calls no lookup
#include "penumbra_virtual.glsl"

// Each invocation marks for a block of 4 x 4 pixels (four gathers of 2 x 2 depths): the
// nearest and the farthest of its depths, each at the block's centre and with the block's reach,
// two pixel footprints, added to the margin; a page already marked is skipped without an atomic.
// Lavapipe runs the marking math lane by lane, so this does it twice a block instead of sixteen
// times (docs/shadow-maps.md, "Virtual shadow maps").
uint lastFine = 0xffffffffu, lastCoarse = 0xffffffffu;
void markPage(uint l, ivec2 page, bool coarse) {
    int index = penumbraVirtualEntry(page, l);
    if (index < 0 || uint(index) == (coarse ? lastCoarse : lastFine)) return;
    if (coarse) lastCoarse = uint(index);
    else lastFine = uint(index);
    uint word = uint(index) >> 5, bit = 1u << (uint(index) & 31u);
    if ((marks.bits[word] & bit) == 0u) atomicOr(marks.bits[word], bit);
}

void markPoint(vec2 pixel, float d) {
    vec2 ndc = pixel / push.params.xy * 2.0 - 1.0;
    vec4 h = push.relFromClip * vec4(ndc, d, 1.0);
    vec3 p = h.xyz / h.w;
    uint l = penumbraVirtualLevel(p);
    vec2 lxy = (vsm.data.lightFromWorld * vec4(p, 0.0)).xy;
    vec2 t = penumbraVirtualTexel(lxy, l);
    // The margin: the lookup's 2x2 and normal offset (params.w texels) and the block's reach.
    float pt = float(vsm.data.dims.y), m = push.params.w + 2.0 * length(p) * push.reach.x * vsm.data.levels[l].z;
    ivec2 lo = ivec2(floor((t - m) / pt)), hi = ivec2(floor((t + m) / pt));
    for (int y = lo.y; y <= hi.y; ++y)
        for (int x = lo.x; x <= hi.x; ++x) markPage(l, ivec2(x, y), false);
    uint last = vsm.data.dims.w - 1u;
    if (l != last) markPage(last, ivec2(floor(penumbraVirtualTexel(lxy, last) / pt)), true);
}

void main() {
    ivec2 first = ivec2(gl_GlobalInvocationID.xy) * 4;
    if (any(greaterThanEqual(first, ivec2(push.params.xy)))) return;
    float clearDepth = push.params.z, near = clearDepth, far = clearDepth;
    bool any = false;
    for (int y = 0; y < 4; y += 2)
        for (int x = 0; x < 4; x += 2) {
            ivec2 q = first + ivec2(x, y);
            vec4 d = textureGather(sceneDepth, (vec2(q) + 1.0) / push.params.xy, 0);
            // Texels past the image's edge repeat its last row or column (clamped): no harm.
            for (int k = 0; k < 4; ++k) {
                if (d[k] == clearDepth) continue;  // nothing drawn here
                near = any ? (clearDepth > 0.5 ? min(near, d[k]) : max(near, d[k])) : d[k];
                far = any ? (clearDepth > 0.5 ? max(far, d[k]) : min(far, d[k])) : d[k];
                any = true;
            }
        }
    if (!any) return;
    vec2 centre = vec2(min(first + 2, ivec2(push.params.xy)));
    markPoint(centre, near);
    if (far != near) markPoint(centre, far);
}
