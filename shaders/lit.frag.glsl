// Attached shadows only: albedo x (ambient + light x max(N.L, 0)). With PENUMBRA_SHADOWED the
// direct term is also multiplied by cast-shadow visibility from the shadow map.
#extension GL_GOOGLE_include_directive : require
#include "penumbra_common.glsl"

layout(push_constant) uniform Draw {
    mat4 worldFromObject;
    vec4 baseColor;
} draw;

#ifdef PENUMBRA_SHADOWED
layout(set = PENUMBRA_SET_FRAME, binding = PENUMBRA_BINDING_SHADOW_MAP) uniform sampler2DShadow shadowMap;
#endif

layout(location = 0) in vec3 wsPosition;
layout(location = 1) in vec3 wsNormal;
layout(location = 0) out vec4 outColor;

void main() {
    vec3 n = normalize(wsNormal);
    if (!gl_FrontFacing) n = -n;  // double-sided surfaces light their back faces too
    vec3 l = -frame.wsLightDir.xyz;
    float ndotl = max(dot(n, l), 0.0);
    float visibility = 1.0;
#ifdef PENUMBRA_SHADOWED
    if (ndotl > 0.0) visibility = penumbraShadowVisibility(shadowMap, wsPosition, n);
    visibility = mix(1.0, visibility, frame.shadowParams.x);
#endif
    vec3 direct = frame.lightColor.rgb * ndotl * visibility;
    vec3 color = draw.baseColor.rgb * (frame.ambient.rgb + direct);
    outColor = vec4(color, draw.baseColor.a);
}
