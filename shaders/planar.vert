#version 460
// Planar projected shadows: a caster drawn through the flattening matrix onto its receiver.
// Clip distances keep only the part of the caster between the receiver and the light.
#extension GL_GOOGLE_include_directive : require
#include "penumbra_planar.glsl"

layout(location = PENUMBRA_LOCATION_POSITION) in vec3 osPosition;

layout(push_constant) uniform Draw {
    mat4 clipFromObject;   // camera clip x shadow matrix x model, camera-relative, formed in double
    mat4 worldFromObject;  // camera-relative model: the clip distances are in this space
} draw;

layout(location = 0) out vec4 hsShadow;  // the flattened point, homogeneous (w may reach 0)

out gl_PerVertex { vec4 gl_Position; float gl_ClipDistance[2]; };

void main() {
    vec4 ws = draw.worldFromObject * vec4(osPosition, 1.0);
    vec4 shadow = planar.shadowFromWorld * ws;
    hsShadow = shadow;  // divided per fragment: a vertex at the light's height maps to infinity
    gl_ClipDistance[0] = dot(planar.clipBeyondLight, ws);
    gl_ClipDistance[1] = dot(planar.clipLightSide, ws);
    // The lift: z (and so depth, z / w) scaled toward the camera by a few depth steps, in clip
    // space so that x and y, and with them the shadow's outline on screen, do not move.
    vec4 clip = draw.clipFromObject * vec4(osPosition, 1.0);
    clip.z *= planar.counts.y;
    gl_Position = clip;
}
