#include <penumbra/planar.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace penumbra {

namespace {
bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

Result<Plane> makePlane(const glm::dvec3& normal, const glm::dvec3& point) {
    const double len = glm::length(normal);
    if (!finite(normal) || !finite(point) || !(len > 0))
        return makeError(Errc::InvalidArgument, "planar: the plane needs a finite, non-zero normal and a finite point");
    Plane p;
    p.normal = normal / len;
    p.d = -glm::dot(p.normal, point);
    return p;
}

Result<glm::dmat4> planarShadowDirectionalZ0(const glm::dvec3& l) {
    if (!finite(l) || glm::length(l) == 0) return makeError(Errc::InvalidArgument, "planar: the light direction is zero or not finite");
    if (l.z == 0) return makeError(Errc::InvalidArgument, "planar: a light parallel to z = 0 casts no shadow on it");
    glm::dmat4 m(1.0);  // columns: x' = x - z lx/lz, y' = y - z ly/lz, z' = 0
    m[2][0] = -l.x / l.z;
    m[2][1] = -l.y / l.z;
    m[2][2] = 0.0;
    return m;
}

Result<glm::dmat4> planarShadowPointZ0(const glm::dvec3& l) {
    if (!finite(l)) return makeError(Errc::InvalidArgument, "planar: the light position is not finite");
    if (l.z == 0) return makeError(Errc::InvalidArgument, "planar: the light lies in the plane z = 0");
    // Blinn 1988: rows (lz 0 -lx 0), (0 lz -ly 0), (0 0 0 0), (0 0 -1 lz).
    glm::dmat4 m(0.0);
    m[0][0] = l.z;
    m[1][1] = l.z;
    m[2][0] = -l.x;
    m[2][1] = -l.y;
    m[2][3] = -1.0;
    m[3][3] = l.z;
    return m;
}

Result<glm::dmat4> planarShadowMatrix(const Plane& plane, const glm::dvec4& l) {
    if (!finite(glm::dvec3(l)) || !std::isfinite(l.w) || (l.w == 0 && glm::length(glm::dvec3(l)) == 0))
        return makeError(Errc::InvalidArgument, "planar: the light is zero or not finite");
    if (!finite(plane.normal) || !std::isfinite(plane.d) || std::abs(glm::length(plane.normal) - 1.0) > 1e-9)
        return makeError(Errc::InvalidArgument, "planar: the plane's normal is not unit or not finite");
    const glm::dvec4 p(plane.normal, plane.d);
    const double dot = glm::dot(p, l);
    if (dot == 0) return makeError(Errc::InvalidArgument, "planar: the light lies in the receiver plane (or is parallel to it)");
    // M = (p.l) I - l p^T, column-major: M[c][r] = dot * delta(r, c) - l[r] * p[c].
    glm::dmat4 m(0.0);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = (r == c ? dot : 0.0) - l[r] * p[c];
    return m;
}

glm::dmat4 planeToZ0(const Plane& plane) {
    const glm::dvec3 n = plane.normal;
    const glm::dvec3 helper = std::abs(n.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(helper, n)), v = glm::cross(n, u);
    glm::dmat4 r(1.0);  // rows u, v, n
    for (int c = 0; c < 3; ++c) {
        r[c][0] = u[c];
        r[c][1] = v[c];
        r[c][2] = n[c];
    }
    // The plane's point closest to the origin, -d n, goes to the origin.
    return r * glm::translate(glm::dmat4(1.0), n * plane.d);
}

glm::dmat4 cameraRelative(const glm::dmat4& m, const glm::dvec3& origin) {
    return glm::translate(glm::dmat4(1.0), -origin) * m * glm::translate(glm::dmat4(1.0), origin);
}

PlanarClip clipDistances(const Plane& plane, const glm::dvec4& l) {
    const glm::dvec4 p(plane.normal, plane.d);
    const double dot = glm::dot(p, l);
    const double s = dot > 0 ? 1.0 : -1.0;
    PlanarClip c;
    // The projected w' = dot * w - l.w (p.P): for a point light w' > 0 exactly when the point is
    // nearer the plane than the light is, measured along n. Scaled by sign(dot) to keep >= 0.
    c.beyondLight = s * (glm::dvec4(0, 0, 0, dot) - l.w * p);
    if (l.w == 0) c.beyondLight = glm::dvec4(0, 0, 0, 1);  // nothing is beyond a light at infinity
    // On the light's side of the plane: sign(p.P) == sign(p.l).
    c.lightSide = s * p;
    return c;
}

}  // namespace penumbra
