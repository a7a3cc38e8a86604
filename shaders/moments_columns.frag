#version 460
// ShadowPass's moment pass, second half (ShadowFilter::Moments): the row-averaged moments of
// moments_rows.frag averaged over 2r + 1 texels of each column, into one layer of the light's
// moment map, which the main pass reads with one bilinear tap.
layout(set = 0, binding = 0) uniform sampler2D rowMoments;  // read by texel
layout(constant_id = 1) const int columnsSpec = 1 | (1 << 5);  // as in moments_rows.frag
const int r = columnsSpec & 31;
layout(location = 0) in vec2 uv;  // fullscreen.vert's; texels are read by gl_FragCoord
layout(location = 0) out vec4 outMoments;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    int last = textureSize(rowMoments, 0).y - 1;
    vec4 sum = vec4(0.0);
    for (int i = -r; i <= r; ++i) sum += texelFetch(rowMoments, ivec2(p.x, clamp(p.y + i, 0, last)), 0);
    outMoments = sum / float(2 * r + 1);
}
