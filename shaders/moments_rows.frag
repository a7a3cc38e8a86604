#version 460
// ShadowPass's moment pass, first half (ShadowFilter::Moments): each texel's four moments of
// linear depth (penumbra_moments.glsl), averaged over 2r + 1 texels of its row in one layer of
// the map. moments_columns.frag averages the columns of the result: a separable box blur.
#extension GL_GOOGLE_include_directive : require
#include "penumbra_moments.glsl"

layout(set = 0, binding = 0) uniform sampler2DArray depthMap;  // nearest, read by texel
// The radius r, a pipeline constant (PipelineDesc::featuresSpec): lavapipe runs an unrolled loop
// of known length about 1.4 times as fast as one bounded at run time.
layout(constant_id = 1) const int r = 1;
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
    for (int i = -r; i <= r; ++i) {
        float z = texelFetch(depthMap, ivec3(clamp(p.x + i, 0, last), p.y, layer), 0).r;
        if (push.params.w > 0.0) z = penumbraMomentLinear(z, push.params.z, push.params.w);
        sum += penumbraMomentsOf(z);
    }
    outMoments = sum / float(2 * r + 1);
}
