// Shadow-map planning: projections per light type, fitted in double precision.
#include <penumbra/shader_interface.h>
#include <penumbra/shadows.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <vector>

namespace penumbra {

const char* shadowFilterName(ShadowFilter f) {
    switch (f) {
    case ShadowFilter::Hard: return "hard";
    case ShadowFilter::Bilinear: return "pcf";
    case ShadowFilter::Box: return "box";
    case ShadowFilter::Poisson: return "poisson";
    case ShadowFilter::Pcss: return "pcss";
    case ShadowFilter::Moments: return "moments";
    }
    return "unknown";
}

namespace {

std::array<glm::dvec3, 8> corners(const Bounds& b) {
    std::array<glm::dvec3, 8> c;
    for (int i = 0; i < 8; ++i)
        c[size_t(i)] = {(i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z};
    return c;
}

Bounds intersect(const Bounds& a, const Bounds& b) {
    Bounds r;
    r.min = glm::max(a.min, b.min);
    r.max = glm::min(a.max, b.max);
    if (r.min.x > r.max.x || r.min.y > r.max.y || r.min.z > r.max.z) return Bounds{};
    return r;
}

glm::dvec3 stableUp(const glm::dvec3& dir) {
    return std::abs(dir.y) > 0.99 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
}

double distanceToBox(const glm::dvec3& p, const Bounds& b) {
    const glm::dvec3 q = glm::clamp(p, b.min, b.max);
    return glm::length(p - q);
}

double farthestCorner(const glm::dvec3& p, const Bounds& b) {
    double d = 0;
    for (const glm::dvec3& c : corners(b)) d = std::max(d, glm::length(c - p));
    return d;
}

// A convex region as half-spaces dot(n, x) + d <= 0, n unit.
struct HalfSpace {
    glm::dvec3 n{0.0};
    double d = 0;
};

HalfSpace halfSpace(const glm::dvec3& normal, const glm::dvec3& point) {
    const glm::dvec3 n = glm::normalize(normal);
    return {n, -glm::dot(n, point)};
}

// Calls onVertex(x) for each point where three of the half-spaces' planes meet inside all of them
// (within `eps`, a distance), until it returns true; whether it did.
template <class F>
bool forEachVertex(const std::vector<HalfSpace>& h, double eps, F&& onVertex) {
    const size_t n = h.size();
    for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j)
            for (size_t k = j + 1; k < n; ++k) {
                const glm::dvec3 jk = glm::cross(h[j].n, h[k].n), ki = glm::cross(h[k].n, h[i].n), ij = glm::cross(h[i].n, h[j].n);
                const double det = glm::dot(h[i].n, jk);
                if (std::abs(det) < 1e-12) continue;
                const glm::dvec3 x = -(h[i].d * jk + h[j].d * ki + h[k].d * ij) / det;
                bool inside = true;
                for (const HalfSpace& q : h) inside = inside && glm::dot(q.n, x) + q.d <= eps;
                if (inside && onVertex(x)) return true;
            }
    return false;
}

// Whether bounded half-spaces meet (within `eps`, a distance): a non-empty bounded intersection
// has a vertex, where three of the planes meet, inside all of them.
bool intersects(const std::vector<HalfSpace>& h, double eps) {
    return forEachVertex(h, eps, [](const glm::dvec3&) { return true; });
}

// The view's frustum between view depths d0 and d1 as six half-spaces.
std::vector<HalfSpace> frustumHalfSpaces(const ViewFrustum& f, double d0, double d1) {
    const auto c = f.slice(d0, d1);
    glm::dvec3 centre(0.0);
    for (const glm::dvec3& p : c) centre += p / 8.0;
    // Faces by corner index (bit 0: x, bit 1: y, bit 2: far): near, far, -x, +x, -y, +y.
    static const int faces[6][3] = {{0, 1, 3}, {4, 5, 7}, {0, 2, 6}, {1, 3, 7}, {0, 1, 5}, {2, 3, 7}};
    std::vector<HalfSpace> out;
    for (const auto& face : faces) {
        const glm::dvec3 a = c[size_t(face[0])], b = c[size_t(face[1])], e = c[size_t(face[2])];
        glm::dvec3 n = glm::cross(b - a, e - a);
        if (glm::length(n) == 0) continue;
        if (glm::dot(n, centre - a) > 0) n = -n;  // outward
        out.push_back(halfSpace(n, a));
    }
    return out;
}

// Cube faces whose pyramid, widened to the slope `t` (1 + the filter's reach in tangent units),
// meets the region: the receivers in view, within the light's reach.
// The region's vertices (where three of its planes meet inside all of them), found once a light:
// they settle most faces without the full search below, which costs the cube of the planes.
std::vector<glm::dvec3> vertices(const std::vector<HalfSpace>& h, double eps) {
    std::vector<glm::dvec3> out;
    forEachVertex(h, eps, [&](const glm::dvec3& x) {
        out.push_back(x);
        return false;
    });
    return out;
}

uint32_t cubeFacesMeeting(const glm::dvec3& light, const std::vector<HalfSpace>& region, double t, double eps) {
    static const glm::dvec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const std::vector<glm::dvec3> corners = vertices(region, eps);
    if (corners.empty()) return 0;  // the region is empty (a bounded one has vertices)
    uint32_t mask = 0;
    for (uint32_t face = 0; face < 6; ++face) {
        const glm::dvec3 a = axes[face / 2] * ((face & 1) ? -1.0 : 1.0);
        const glm::dvec3 u = axes[(face / 2 + 1) % 3], v = axes[(face / 2 + 2) % 3];
        std::vector<HalfSpace> pyramid{halfSpace(-a, light)};  // in front of the light along the face's axis
        for (const glm::dvec3& side : {u, -u, v, -v}) pyramid.push_back(halfSpace(side - t * a, light));
        // Exact shortcuts: every region vertex outside one of the pyramid's planes separates
        // them; a region vertex inside the pyramid is a common point.
        auto outside = [&](const HalfSpace& q) {
            return std::all_of(corners.begin(), corners.end(), [&](const glm::dvec3& x) { return glm::dot(q.n, x) + q.d > eps; });
        };
        if (std::any_of(pyramid.begin(), pyramid.end(), outside)) continue;
        const bool cornerInside = std::any_of(corners.begin(), corners.end(), [&](const glm::dvec3& x) {
            return std::all_of(pyramid.begin(), pyramid.end(), [&](const HalfSpace& q) { return glm::dot(q.n, x) + q.d <= eps; });
        });
        std::vector<HalfSpace> h = region;
        h.insert(h.end(), pyramid.begin(), pyramid.end());
        if (cornerInside || intersects(h, eps)) mask |= 1u << face;
    }
    return mask;
}

// How far, in texels, a lookup reaches from its own texel: the filter's radius, the normal
// offset and a texel of rounding.
double filterReachTexels(const ShadowSettings& s) {
    double r = 1;
    switch (s.filter) {
    case ShadowFilter::Hard:
    case ShadowFilter::Bilinear: r = 1; break;
    case ShadowFilter::Box: r = std::ceil(double(s.pcfSize) / 2); break;
    case ShadowFilter::Poisson: r = double(s.poissonRadiusTexels) + 1; break;
    case ShadowFilter::Pcss: r = double(s.pcssMaxRadiusTexels) + 1; break;
    case ShadowFilter::Moments: r = double(s.momentBlurTexels * s.momentDownsample + s.momentDownsample); break;
    }
    return r + double(s.normalOffsetTexels) + 2;
}

uint32_t boundByScreen(uint32_t resolution, double coveredPixels, float texelsPerPixel) {
    if (texelsPerPixel <= 0) return resolution;
    const double want = std::max(coveredPixels * double(texelsPerPixel), 64.0);
    uint32_t r = 64;
    while (r < want && r < resolution) r *= 2;
    return std::min(r, resolution);
}

// Pixels the box covers on screen (its projected bounding rectangle's larger side).
double screenCoverage(const Bounds& box, const ShadowView& view) {
    const uint32_t w = view.width, h = view.height;
    const glm::dmat4 clip = view.clipFromView * view.viewFromWorld;
    glm::dvec2 lo(1e300), hi(-1e300);
    for (const glm::dvec3& c : corners(box)) {
        const glm::dvec4 p = clip * glm::dvec4(c, 1.0);
        if (p.w <= 1e-9) return double(std::max(w, h));  // the box reaches behind the camera
        const glm::dvec2 ndc = glm::clamp(glm::dvec2(p) / p.w, -1.0, 1.0);
        lo = glm::min(lo, ndc);
        hi = glm::max(hi, ndc);
    }
    return std::max((hi.x - lo.x) * 0.5 * w, (hi.y - lo.y) * 0.5 * h);
}

// The view depth where shadows end: the projection's far plane, bounded by the view's and the
// settings' maximum distances, and (for an infinite projection) by the farthest receiver.
double shadowFar(const ViewFrustum& f, const ShadowView& view, const ShadowScene& scene, const ShadowSettings& s) {
    double far = f.farDistance;
    if (view.maxShadowDistance > 0) far = std::min(far, view.maxShadowDistance);
    if (s.maxDistance > 0) far = std::min(far, double(s.maxDistance));
    if (!std::isfinite(far)) {
        double reach = f.nearDistance;
        for (const glm::dvec3& c : corners(scene.receivers)) reach = std::max(reach, glm::dot(c - f.position, f.forward));
        far = reach * 1.001;
    }
    return std::max(far, f.nearDistance * 1.001);
}

// The bounds of what the view can see of `scene`'s receivers up to view depth `far`.
Bounds visibleReceivers(const ViewFrustum& f, double far, const ShadowScene& scene) {
    Bounds frustum;
    for (const glm::dvec3& c : f.slice(f.nearDistance, far)) frustum.add(c);
    return intersect(frustum, scene.receivers);
}

void planDirectional(ShadowPlan& plan, const Light& light, const ShadowScene& scene, const ShadowView& view,
                     const ShadowSettings& s) {
    const ViewFrustum f = viewFrustum(view);
    const double far = shadowFar(f, view, scene, s);
    const Bounds visible = visibleReceivers(f, far, scene);
    if (visible.empty() || scene.casters.empty()) {
        plan.reason = visible.empty() ? "no receiver in view" : "no shadow casters";
        return;
    }
    // The depth range the view needs: from the nearest to the farthest visible receiver corner.
    double dMin = 1e300, dMax = -1e300;
    for (const glm::dvec3& c : corners(visible)) {
        const double d = glm::dot(c - f.position, f.forward);
        dMin = std::min(dMin, d);
        dMax = std::max(dMax, d);
    }
    const double nearD = std::max(f.nearDistance, dMin), farD = std::clamp(dMax, nearD * 1.001, far);
    const uint32_t count = s.cascades ? s.cascades : chooseCascadeCount(nearD, farD);
    const std::array<double, 4> splits = practicalSplits(nearD, farD, count, double(s.cascadeLambda));

    const glm::dvec3 dir = glm::normalize(light.direction);
    const glm::dmat4 lightView = glm::lookAtRH(glm::dvec3(0.0), dir, stableUp(dir));  // rotation only: a fixed texel grid
    // Depth: the whole scene along the light (static, so a texel-snapped map does not change
    // while the camera moves): near at the nearest caster, far at the farthest receiver.
    double zNear = -1e300, zFar = 1e300;
    for (const glm::dvec3& c : corners(scene.casters)) zNear = std::max(zNear, (lightView * glm::dvec4(c, 1.0)).z);
    for (const glm::dvec3& c : corners(scene.receivers)) zFar = std::min(zFar, (lightView * glm::dvec4(c, 1.0)).z);
    const double depth = std::max(zNear - zFar, 1e-9);
    zNear += depth * 1e-3;  // a margin so the nearest caster is not at exactly depth 0
    plan.depthClamp = false;  // every caster of the scene's bounds lies behind the near plane
    zFar -= depth * 1e-3;

    glm::dvec2 boxLo(1e300), boxHi(-1e300);  // the receivers' light-space rectangle (static)
    for (const glm::dvec3& c : corners(scene.receivers)) {
        const glm::dvec3 l(lightView * glm::dvec4(c, 1.0));
        boxLo = glm::min(boxLo, glm::dvec2(l));
        boxHi = glm::max(boxHi, glm::dvec2(l));
    }
    uint32_t res = s.resolution;
    res = boundByScreen(res, screenCoverage(visible, view) / std::sqrt(double(count)), s.texelsPerPixel);
    plan.resolution = res;
    plan.layers = count;
    double prev = nearD;
    for (uint32_t i = 0; i < count; ++i) {
        // The main pass blends the last cascadeBlend of cascade i - 1 (measured from the previous
        // split, or from the eye for cascade 0, as penumbraShadow2D() does) with cascade i, so
        // cascade i starts where that blend starts: fitted from the split, the blend zone's far
        // corners fell outside it and read as lit there (a leak along each split).
        double begin = prev;
        if (i > 0) {
            const double before = i >= 2 ? splits[i - 2] : 0.0;
            begin = std::max(nearD, splits[i - 1] - (splits[i - 1] - before) * double(s.cascadeBlend));
        }
        const auto slice = f.slice(begin, std::min(splits[i], farD));
        glm::dvec3 center(0.0);
        for (const glm::dvec3& c : slice) center += c / 8.0;
        double radius = 0;
        for (const glm::dvec3& c : slice) radius = std::max(radius, glm::length(c - center));
        // Quantise the radius so that float noise cannot change the map's size between frames.
        const double quantum = std::exp2(std::floor(std::log2(radius)) - 4);
        radius = std::ceil(radius / quantum) * quantum;
        const glm::dvec2 lc(lightView * glm::dvec4(center, 1.0));
        glm::dvec2 lo = lc - radius, hi = lc + radius;
        // The static receiver rectangle instead, when it is smaller: also stable.
        if ((boxHi.x - boxLo.x) * (boxHi.y - boxLo.y) < 4 * radius * radius) {
            const double side = std::max(boxHi.x - boxLo.x, boxHi.y - boxLo.y);
            const glm::dvec2 mid = (boxLo + boxHi) * 0.5;
            lo = mid - side * 0.5;
            hi = mid + side * 0.5;
        }
        // Snap to whole texels of a fixed grid: the map only ever moves by whole texels.
        const double texel = (hi.x - lo.x) / res;
        lo = glm::floor(lo / texel) * texel;
        hi = lo + texel * double(res);
        const glm::dmat4 proj = glm::orthoRH_ZO(lo.x, hi.x, lo.y, hi.y, -zNear, -zFar);
        plan.viewFromWorld[i] = lightView;
        plan.clipFromWorld[i] = proj * lightView;
        plan.texelWorld[i] = texel;
        plan.depthRange[i] = zNear - zFar;
        plan.splits[i] = splits[i];
        prev = splits[i];
    }
    plan.rendered = true;
    plan.reason = std::to_string(count) + (count == 1 ? " cascade" : " cascades") + " over " +
                  std::to_string(int(std::lround(farD - nearD))) + " m of view depth";
}

// Whether a spot cone (apex p, unit axis d, half-angle a, range r) can touch box b: a bounding
// sphere test, refined by splitting the box in eight up to `depth` times. Conservative.
bool coneReaches(const glm::dvec3& p, const glm::dvec3& d, double a, double r, const Bounds& b, int depth = 3) {
    if (r > 0 && distanceToBox(p, b) > r) return false;
    const glm::dvec3 c = b.center();
    const double radius = b.radius();
    const glm::dvec3 v = c - p;
    const double dist = glm::length(v);
    if (dist > radius) {
        const double angle = std::acos(std::clamp(glm::dot(v / dist, d), -1.0, 1.0));
        if (angle - std::asin(std::min(radius / dist, 1.0)) >= a) return false;
    }
    for (const glm::dvec3& corner : corners(b)) {
        const glm::dvec3 w = corner - p;
        const double len = glm::length(w);
        if (len > 0 && glm::dot(w / len, d) >= std::cos(a) && (r <= 0 || len <= r)) return true;
    }
    if (depth == 0) return true;
    for (int i = 0; i < 8; ++i) {
        Bounds child;
        child.add(c);
        child.add(corners(b)[size_t(i)]);
        if (coneReaches(p, d, a, r, child, depth - 1)) return true;
    }
    return false;
}

void planLocal(ShadowPlan& plan, const Light& light, const ShadowScene& scene, const ShadowView& view,
               const ShadowSettings& s) {
    const ViewFrustum f = viewFrustum(view);
    ShadowSettings unbounded = s;
    unbounded.maxDistance = 0;  // the shadow distance is a directional knob
    Bounds visible = visibleReceivers(f, shadowFar(f, view, scene, unbounded), scene);
    const double range = double(light.range);
    if (!visible.empty() && range > 0) {
        Bounds reach;
        reach.add(light.position - glm::dvec3(range));
        reach.add(light.position + glm::dvec3(range));
        visible = intersect(visible, reach);
    }
    const Bounds visibleBox = visible;  // receivers in the frustum's box, within reach
    if (visible.empty() || scene.casters.empty()) {
        plan.reason = visible.empty() ? "its light reaches no receiver in view" : "no shadow casters";
        return;
    }
    const glm::dvec3 dir = glm::normalize(light.direction);
    if (light.type == LightType::Spot && !coneReaches(light.position, dir, double(light.outerConeAngle), range, visible)) {
        plan.reason = "its cone reaches no receiver in view";
        return;
    }
    Bounds all = scene.receivers;
    all.add(scene.casters);
    double far = farthestCorner(light.position, all) * 1.01;
    if (range > 0) far = std::min(far, range);
    // D16 holds 65536 steps: a perspective map keeps near at far / 50 so the far end still
    // resolves centimetres (D32F resolves them down to far / 1000).
    const double nearFraction = s.format == VK_FORMAT_D16_UNORM ? 0.02 : 1e-3;
    const double near = std::max(distanceToBox(light.position, scene.casters) * 0.5, far * nearFraction);
    plan.nearPlane = near;
    plan.farPlane = far;
    // Depth clamp only where a caster may lie in front of the near plane: a spot's depth is
    // along its axis (the least over the casters' box corners, exact for a box), a cube face's is
    // at least the distance over sqrt(3) (its pyramid's corner direction).
    if (plan.depthClamp && !scene.casters.empty()) {
        double nearest = 1e300;
        if (light.type == LightType::Spot)
            for (const glm::dvec3& c : corners(scene.casters)) nearest = std::min(nearest, glm::dot(c - light.position, dir));
        else
            nearest = distanceToBox(light.position, scene.casters) / std::sqrt(3.0);
        plan.depthClamp = nearest < near;
    } else {
        plan.depthClamp = false;
    }
    const uint32_t res = boundByScreen(s.resolution, screenCoverage(visible, view), s.texelsPerPixel);
    plan.resolution = res;
    if (light.type == LightType::Spot) {
        // The cone's half-angle with one texel of margin, so the outer cone edge is inside the map.
        const double half = std::min(double(light.outerConeAngle) * (1.0 + 2.0 / res) + 1e-3, 1.5);
        glm::dmat4 proj = glm::perspectiveRH_ZO(2 * half, 1.0, near, far);
        const glm::dmat4 lightView = glm::lookAtRH(light.position, light.position + dir, stableUp(dir));
        plan.layers = 1;
        plan.viewFromWorld[0] = lightView;
        plan.clipFromWorld[0] = proj * lightView;
        plan.texelWorld[0] = 2 * std::tan(half) / res;
        plan.reason = "spot cone of " + std::to_string(int(std::lround(glm::degrees(2 * half)))) + " degrees";
    } else {
        const glm::dmat4 proj = glm::perspectiveRH_ZO(glm::radians(90.0), 1.0, near, far);
        plan.layers = 6;
        for (uint32_t face = 0; face < 6; ++face) {
            plan.viewFromWorld[face] = cubeFaceView(light.position, face);
            plan.clipFromWorld[face] = proj * plan.viewFromWorld[face];
            plan.texelWorld[face] = 2.0 / res;
        }
        plan.reason = "cube map, near " + std::to_string(near) + " m, far " + std::to_string(far) + " m";
        if (s.cullCubeFaces) {
            // The faces that see a receiver in view: the view's frustum (to the shadow distance)
            // and the receivers' bounds within the light's reach, against each face's pyramid
            // widened by the lookup's reach (a texel is 2 / res in tangent units at the face's edge).
            std::vector<HalfSpace> region = frustumHalfSpaces(f, f.nearDistance, shadowFar(f, view, scene, unbounded));
            const Bounds box = visibleBox;
            for (int axis = 0; axis < 3; ++axis) {
                glm::dvec3 n(0.0);
                n[axis] = 1;
                region.push_back(halfSpace(n, box.max));
                region.push_back(halfSpace(-n, box.min));
            }
            const double t = 1.0 + 2.0 * filterReachTexels(s) / res;
            const double eps = 1e-9 * std::max(glm::length(box.extent()), glm::length(box.center() - light.position) + 1e-300);
            plan.faceMask = cubeFacesMeeting(light.position, region, t, eps);
            // No face at all means the regions only touch within rounding: keep every face
            // rather than leave a map that is planned but never drawn.
            if (plan.faceMask == 0) plan.faceMask = 0x3f;
            const int culled = 6 - std::popcount(plan.faceMask);
            if (culled > 0)
                plan.reason += ", " + std::to_string(culled) + " face(s) culled (no receiver in view)";
        }
    }
    plan.rendered = true;
}

}  // namespace

glm::dmat4 cubeFaceView(const glm::dvec3& p, uint32_t face) {
    // Vulkan's cube-face selection (same as OpenGL's): forward and up of each face.
    static const glm::dvec3 forward[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const glm::dvec3 up[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    return glm::lookAtRH(p, p + forward[face % 6], up[face % 6]);
}

uint32_t chooseCascadeCount(double nearPlane, double farPlane) {
    const double ratio = farPlane / std::max(nearPlane, 1e-12);
    uint32_t n = 1;
    for (double r = 8.0 * 8.0; r < ratio && n < 4; r *= 8.0) ++n;
    return n;
}

std::array<double, 4> practicalSplits(double n, double f, uint32_t count, double lambda) {
    std::array<double, 4> out{};
    count = std::clamp(count, 1u, 4u);
    for (uint32_t i = 1; i <= count; ++i) {
        const double t = double(i) / count;
        const double logSplit = n * std::pow(f / n, t), uniSplit = n + (f - n) * t;
        out[i - 1] = lambda * logSplit + (1 - lambda) * uniSplit;
    }
    out[count - 1] = f;
    return out;
}


ShadowView shadowView(const Camera& camera, uint32_t width, uint32_t height) {
    PENUMBRA_CHECK(width > 0 && height > 0, "shadowView: empty view");
    ShadowView v;
    v.viewFromWorld = viewMatrix(camera);
    v.clipFromView = projectionMatrix(camera, double(width) / double(height));
    v.width = width;
    v.height = height;
    return v;
}

namespace {
// The view-space point that clip-space (x, y, depth) maps to; w = 0 for a point at infinity.
glm::dvec4 unproject(const glm::dmat4& viewFromClip, double x, double y, double depth) {
    return viewFromClip * glm::dvec4(x, y, depth, 1.0);
}
}  // namespace

ViewFrustum viewFrustum(const ShadowView& view) {
    ViewFrustum f;
    f.worldFromView = glm::inverse(view.viewFromWorld);
    f.viewFromClip = glm::inverse(view.clipFromView);
    f.position = glm::dvec3(f.worldFromView[3]);
    f.forward = -glm::normalize(glm::dvec3(f.worldFromView[2]));
    // Orthographic: clip w does not depend on view z.
    f.orthographic = std::abs(view.clipFromView[2][3]) < 1e-12;
    // The two depth planes (clip depth 0 and 1), whichever is near: a reversed or infinite
    // projection maps them the other way, or one of them to infinity (w = 0).
    double d[2];
    for (int i = 0; i < 2; ++i) {
        const glm::dvec4 p = unproject(f.viewFromClip, 0.0, 0.0, double(i));
        d[i] = std::abs(p.w) < 1e-300 * std::abs(p.z) || !std::isfinite(-p.z / p.w) ? HUGE_VAL : -p.z / p.w;
        if (std::isfinite(d[i]) && d[i] < 0) d[i] = HUGE_VAL;  // behind the eye: the far end at infinity
    }
    f.nearDistance = std::min(d[0], d[1]);
    f.farDistance = std::max(d[0], d[1]);
    return f;
}

std::array<glm::dvec3, 8> ViewFrustum::slice(double d0, double d1) const {
    // Each corner ray through two finite points (view space) of the frustum's edge, at clip
    // depths 1/4 and 3/4 (finite for every projection, an infinite one included); the corners
    // are where each ray reaches view depths d0 and d1. Exact for off-axis and jittered frusta.
    std::array<glm::dvec3, 8> out;
    for (int i = 0; i < 4; ++i) {
        const double x = (i & 1) ? 1.0 : -1.0, y = (i & 2) ? 1.0 : -1.0;
        const glm::dvec4 a4 = unproject(viewFromClip, x, y, 0.25), b4 = unproject(viewFromClip, x, y, 0.75);
        const glm::dvec3 a = glm::dvec3(a4) / a4.w, b = glm::dvec3(b4) / b4.w;
        for (int k = 0; k < 2; ++k) {
            const double depth = k ? d1 : d0;
            const double t = (-depth - a.z) / (b.z - a.z);
            out[size_t(i + 4 * k)] = glm::dvec3(worldFromView * glm::dvec4(a + (b - a) * t, 1.0));
        }
    }
    return out;
}

ShadowPlan planShadow(const Light& light, const ShadowScene& scene, const Camera& camera, uint32_t viewWidth,
                      uint32_t viewHeight, const ShadowSettings& s, bool depthClamp) {
    PENUMBRA_CHECK(viewWidth > 0 && viewHeight > 0, "planShadow: empty view");
    return planShadow(light, scene, shadowView(camera, viewWidth, viewHeight), s, depthClamp);
}

ShadowPlan planShadow(const Light& light, const ShadowScene& scene, const ShadowView& view, const ShadowSettings& s,
                      bool depthClamp) {
    const uint32_t viewWidth = view.width, viewHeight = view.height;
    PENUMBRA_CHECK(s.resolution >= 16 && s.resolution <= 16384, "ShadowSettings::resolution must be in 16..16384");
    PENUMBRA_CHECK(s.cascades <= 4, "ShadowSettings::cascades must be 0..4");
    PENUMBRA_CHECK(s.cascadeLambda >= 0.0f && s.cascadeLambda <= 1.0f, "ShadowSettings::cascadeLambda must be in 0..1");
    PENUMBRA_CHECK(s.cascadeBlend >= 0.0f && s.cascadeBlend <= 0.5f, "ShadowSettings::cascadeBlend must be in 0..0.5");
    PENUMBRA_CHECK(s.pcfSize == 3 || s.pcfSize == 5 || s.pcfSize == 7, "ShadowSettings::pcfSize must be 3, 5 or 7");
    PENUMBRA_CHECK(s.poissonTaps >= 4 && s.poissonTaps <= 64, "ShadowSettings::poissonTaps must be in 4..64");
    PENUMBRA_CHECK(s.pcssBlockerTaps >= 4 && s.pcssBlockerTaps <= 64 && s.pcssFilterTaps >= 4 && s.pcssFilterTaps <= 64,
                   "ShadowSettings::pcss taps must be in 4..64");
    PENUMBRA_CHECK(s.momentBlurTexels <= 16, "ShadowSettings::momentBlurTexels must be in 0..16");
    PENUMBRA_CHECK(s.momentDownsample == 1 || s.momentDownsample == 2, "ShadowSettings::momentDownsample must be 1 or 2");
    PENUMBRA_CHECK(s.momentBias >= 0.0f && s.momentBias <= 0.1f, "ShadowSettings::momentBias must be in 0..0.1");
    PENUMBRA_CHECK(s.momentBleedReduction >= 0.0f && s.momentBleedReduction <= 0.9f,
                   "ShadowSettings::momentBleedReduction must be in 0..0.9");
    PENUMBRA_CHECK(viewWidth > 0 && viewHeight > 0, "planShadow: empty view");
    ShadowPlan plan;
    plan.type = light.type;
    plan.depthClamp = depthClamp;
    if (!s.enabled) {
        plan.reason = "shadows off";
        return plan;
    }
    if (!light.castsShadow) {
        plan.reason = "the light casts no shadow";
        return plan;
    }
    if (light.type == LightType::Directional) planDirectional(plan, light, scene, view, s);
    else planLocal(plan, light, scene, view, s);
    return plan;
}

int shaderFilterCode(ShadowFilter f, bool shaderBilinear, bool hardwareBilinear) {
    switch (f) {
    case ShadowFilter::Hard: return PENUMBRA_FILTER_HARD;
    case ShadowFilter::Bilinear:
        return shaderBilinear || !hardwareBilinear ? PENUMBRA_FILTER_BILINEAR_SHADER : PENUMBRA_FILTER_BILINEAR;
    case ShadowFilter::Box: return PENUMBRA_FILTER_BOX;
    case ShadowFilter::Poisson: return PENUMBRA_FILTER_POISSON;
    case ShadowFilter::Pcss: return PENUMBRA_FILTER_PCSS;
    case ShadowFilter::Moments: return PENUMBRA_FILTER_MOMENTS;
    }
    return PENUMBRA_FILTER_BILINEAR;
}

ShadowUniforms makeShadowUniforms(const ShadowPlan& plan, const ShadowSettings& s, const Light& light,
                                  const Camera& camera, bool hardwareBilinear) {
    // Only the camera's position and forward matter here, not the aspect ratio.
    return makeShadowUniforms(plan, s, light, shadowView(camera, 1, 1), hardwareBilinear);
}

ShadowUniforms makeShadowUniforms(const ShadowPlan& plan, const ShadowSettings& s, const Light& light,
                                  const ShadowView& view, bool hardwareBilinear) {
    ShadowUniforms u{};
    const ViewFrustum f = viewFrustum(view);
    const glm::dmat4 toWorld = glm::translate(glm::dmat4(1.0), f.position);
    // The test-only lookup shift (ShadowSettings::testLookupShiftTexels): one texel is 2 / res of
    // NDC, added in clip space as that much of w so perspective maps shift alike.
    glm::dmat4 shifted(1.0);
    if (plan.resolution > 0 && plan.type != LightType::Point) {
        shifted[3][0] = 2.0 * double(s.testLookupShiftTexels.x) / plan.resolution;
        shifted[3][1] = 2.0 * double(s.testLookupShiftTexels.y) / plan.resolution;
    }
    for (uint32_t i = 0; i < 6; ++i) {
        u.clipFromWorld[i] = glm::mat4(shifted * plan.clipFromWorld[i] * toWorld);
        u.texelWorld[i / 4][i % 4] = float(plan.texelWorld[i]);
        u.depthRange[i / 4][i % 4] = float(plan.depthRange[i]);
    }
    // Cascade splits are view depths measured from the camera (camera-relative dot with forward).
    for (uint32_t i = 0; i < 4; ++i) u.splits[i] = float(plan.splits[i]);
    u.params = {plan.rendered ? s.strength : 0.0f, s.normalOffsetTexels,
                float(shaderFilterCode(s.filter, s.shaderBilinear, hardwareBilinear)), float(plan.resolution)};
    const float taps = s.filter == ShadowFilter::Box ? float(s.pcfSize) : float(s.poissonTaps);
    u.kernel = {taps, s.poissonRadiusTexels, float(s.pcssBlockerTaps), float(s.pcssFilterTaps)};
    if (s.filter == ShadowFilter::Moments)
        u.kernel = {s.momentBias, s.momentBleedReduction, float(s.momentBlurTexels), float(s.momentDownsample)};
    u.layout = {float(plan.layers), s.cascadeBlend, float(plan.nearPlane), float(plan.farPlane)};
    const float size = light.type == LightType::Directional ? float(std::tan(double(light.angularRadius))) : light.radius;
    u.light = glm::vec4(glm::vec3(light.position - f.position), size);
    u.color = glm::vec4(s.color, s.pcssMaxRadiusTexels);
    u.viewForward = glm::vec4(glm::vec3(f.forward), light.type == LightType::Directional ? 1.0f : 0.0f);
    return u;
}

}  // namespace penumbra
