#version 460
// ShadowPass's moment pass, first half (ShadowFilter::Moments): each texel's four moments of
// linear depth (penumbra_moments.glsl), averaged over 2r + 1 texels of its row in one layer of
// the map. moments_columns.frag averages the columns of the result: a separable box blur.
#extension GL_GOOGLE_include_directive : require
#include "penumbra_moments.glsl"

layout(set = 0, binding = 0) uniform sampler2DArray depthMap;  // nearest: read by texel, or gathered 2x2
// The radius r and the downsample d (1, or 2: each moment texel takes the mean moments of the 2x2
// depths it covers), one pipeline constant (PipelineDesc::featuresSpec: r | d << 5): lavapipe runs
// an unrolled loop of known length about 1.4 times as fast as one bounded at run time.
layout(constant_id = 1) const int rowsSpec = 1 | (1 << 5);
const int r = rowsSpec & 31, d = rowsSpec >> 5;
layout(push_constant) uniform Push {
    vec4 params;  // y layer, z near, w far (perspective maps; 0: orthographic)
} push;
layout(location = 0) in vec2 uv;  // fullscreen.vert's; texels are read by gl_FragCoord
layout(location = 0) out vec4 outMoments;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    int layer = int(push.params.y);
    int last = textureSize(depthMap, 0).x - 1;
    vec4 sum = vec4(0.0);
    if (d == 1) {
        for (int i = -r; i <= r; ++i) {
            float z = texelFetch(depthMap, ivec3(clamp(p.x + i, 0, last), p.y, layer), 0).r;
            if (push.params.w > 0.0) z = penumbraMomentLinear(z, push.params.z, push.params.w);
            sum += penumbraMomentsOf(z);
        }
    } else {
        // Each tap's 2x2 depths in one gather at their shared corner (blocks past the edge repeat
        // the edge's block).
        int lastBlock = (last + 1) / 2 - 1;
        vec2 texel = 1.0 / vec2(last + 1);
        for (int i = -r; i <= r; ++i) {
            vec2 corner = vec2(2 * clamp(p.x + i, 0, lastBlock) + 1, 2 * p.y + 1) * texel;
            vec4 z4 = textureGather(depthMap, vec3(corner, float(layer)), 0);
            for (int k = 0; k < 4; ++k) {
                float z = z4[k];
                if (push.params.w > 0.0) z = penumbraMomentLinear(z, push.params.z, push.params.w);
                sum += penumbraMomentsOf(z);
            }
        }
    }
    outMoments = sum / float((2 * r + 1) * d * d);
}
