// The flattened shadow's colour: the receiver's own shading with the direct light replaced by the
// shadow colour, written opaque. Writing the same value twice changes nothing, so overlapping
// projected triangles (two casters, or a caster's front and back) never darken twice, without a
// stencil buffer. Fragments outside the receiver's outline are discarded.
#extension GL_GOOGLE_include_directive : require
#include "penumbra_planar.glsl"

layout(location = 0) in vec4 hsShadow;
layout(location = 0) out vec4 outColor;
#ifdef PENUMBRA_AOV
layout(location = 1) out vec4 outPosition;
layout(location = 2) out vec4 outNormalV;
#endif

void main() {
    vec3 wsShadow = hsShadow.xyz / hsShadow.w;
    vec2 uv = vec2(dot(wsShadow, planar.axisU.xyz) - planar.axisU.w, dot(wsShadow, planar.axisV.xyz) - planar.axisV.w);
    for (int i = 0; i < int(planar.counts.x); ++i)
        if (dot(planar.edges[i].xy, uv) > planar.edges[i].z) discard;
    // The receiver's own shading (as lit.frag.glsl computes it) with the direct light shaded.
    vec3 n = planar.plane.xyz;
    vec3 l = penumbraToLight(wsShadow);
    vec3 direct = frame.lightColor.rgb * penumbraAttenuation(wsShadow) * max(dot(n, l), 0.0) * planar.shade.rgb;
    outColor = vec4(planar.albedo.rgb * (frame.ambient.rgb + direct), 1.0);
#ifdef PENUMBRA_AOV
    vec3 nc = dot(n, -wsShadow) < 0.0 ? -n : n;
    outPosition = vec4(wsShadow, 1.0);
    outNormalV = vec4(nc, planar.shade.w);
#endif
}
