#version 460
// The host's own main pass: its own vertex layout (interleaved position + normal, 24 bytes) and
// uniform block, which embeds Penumbra's PenumbraShadow struct.
#extension GL_GOOGLE_include_directive : require
#include "penumbra_shadow_types.glsl"

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;

layout(set = 0, binding = 0, std140) uniform Host {
    mat4 clipFromWorld;     // camera-relative, like Penumbra's uniforms
    vec4 cameraPosition;
    vec4 toLight;           // xyz: unit direction toward the sun
    PenumbraShadow shadow;  // filled from penumbra::ShadowUniforms
} host;
#define PENUMBRA_SHADOW_DATA host.shadow
#include "penumbra_shadow.glsl"

layout(push_constant) uniform Draw { mat4 worldFromObject; vec4 color; } draw;

layout(location = 0) out vec3 wsPosition;
layout(location = 1) out vec3 wsNormal;

void main() {
    vec4 world = draw.worldFromObject * vec4(position, 1.0);
    wsPosition = world.xyz - host.cameraPosition.xyz;  // camera-relative for Penumbra's lookups
    wsNormal = mat3(draw.worldFromObject) * normal;
    gl_Position = host.clipFromWorld * vec4(wsPosition, 1.0);
}
