// penumbra/planar.h: planar projected shadows (Blinn 1988, "Me and my (fake) shadow"): each caster
// is drawn a second time through a matrix that flattens it onto a receiver plane, in a shadow
// colour. The matrices are double precision; the shaders receive them camera-relative.
//
//   Directional light onto z = 0 (the lecture): S = P - a L with a = z_p / z_l, L pointing toward
//   the light, i.e. x' = x - z lx/lz, y' = y - z ly/lz, z' = 0.
//   Point light at (lx, ly, lz) onto z = 0 (Blinn): x' = (lz x - lx z) / (lz - z), likewise y.
//   Any plane p = (n, d) (n.x + d = 0) and a homogeneous light l = (x, y, z, w) (w = 0: a
//   direction toward a light at infinity; w = 1: a position): M = (p.l) I - l p^T. For p = (0,0,1,0)
//   it is both of the above up to a homogeneous scale.
//   A point at or beyond the light (the projected w' = p.l - (l p^T P).w <= 0 relative to the
//   plane's side) would give an "anti-shadow": clipDistances() clips it away exactly.
//
// Ownership: plain values. Threads: any. Failure: Result with Errc::InvalidArgument for a zero or
// non-finite direction, normal or position, or a light in the receiver plane.
#pragma once

#include <penumbra/result.h>

#include <glm/glm.hpp>

#include <vector>

namespace penumbra {

// How the flattened shadow is kept off its receiver without a stencil buffer.
enum class PlanarOffset {
    DepthBias,  // depth test on, pushed toward the camera by vkCmdSetDepthBias plus a plane lift
    Ordering,   // receiver first, then the shadow with the depth test off, then the rest
};

struct PlanarSettings {
    bool enabled = false;
    PlanarOffset offset = PlanarOffset::DepthBias;
    glm::vec3 color{0.0f};   // the colour full shadow tints the direct light to
    float opacity = 1.0f;    // 1: the direct light is fully replaced by `color`
    float biasConstant = -4.0f, biasSlope = -1.0f;  // DepthBias: toward the camera
    bool lift = true;  // DepthBias: also lift the projection plane by a few depth steps (D32F needs it)
};

struct Plane {
    glm::dvec3 normal{0.0, 1.0, 0.0};  // unit
    double d = 0.0;                    // n.x + d = 0
    double distance(const glm::dvec3& p) const { return glm::dot(normal, p) + d; }
};

Result<Plane> makePlane(const glm::dvec3& normal, const glm::dvec3& point);

// The lecture's matrices onto z = 0. `towardLight` need not be unit; its z must not be 0.
Result<glm::dmat4> planarShadowDirectionalZ0(const glm::dvec3& towardLight);
Result<glm::dmat4> planarShadowPointZ0(const glm::dvec3& lightPosition);

// The general form onto any plane; light = (x, y, z, 0) toward a light at infinity or (x, y, z, 1).
Result<glm::dmat4> planarShadowMatrix(const Plane& plane, const glm::dvec4& light);

// A rigid transform that takes `plane` to z = 0 (its normal to +z).
glm::dmat4 planeToZ0(const Plane& plane);

// The same matrix for camera-relative coordinates (x_rel = x - origin): exact in double, so a
// plane 100 km away keeps its precision once rounded to float.
glm::dmat4 cameraRelative(const glm::dmat4& worldMatrix, const glm::dvec3& origin);

// The two clip distances that keep only the part of a caster that can shadow the plane's lit
// side: (a) strictly between the light and the plane (w' > 0: nothing at or beyond the light),
// (b) on the light's side of the plane. Both are linear in the caster's position, returned as
// row vectors to dot with (x, y, z, 1) in the same space as `plane` and `light`.
struct PlanarClip {
    glm::dvec4 beyondLight;  // >= 0 keeps
    glm::dvec4 lightSide;    // >= 0 keeps
};
PlanarClip clipDistances(const Plane& plane, const glm::dvec4& light);

}  // namespace penumbra
