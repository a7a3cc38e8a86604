#include "reference.h"
#include "reference_internal.h"

#include <embree3/rtcore.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>

namespace penumbra::reference {

struct RayCaster::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    glm::dvec3 origin{0.0};
    std::vector<uint32_t> instanceOfGeometry;
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
};

namespace {
// Intersection context with the caller's choice of culling (Embree's pattern: the context is the
// first member, so the filter can cast back to it).
struct CullContext {
    RTCIntersectContext ctx;
    bool cullBackFaces = false;
};

// On single-sided geometry: drops a hit on the back face (Embree's geometric normal points out of
// the counter-clockwise front face) when the ray's context asks, as the main pass's culling does.
void cullBackFace(const RTCFilterFunctionNArguments* args) {
    const auto* context = reinterpret_cast<const CullContext*>(args->context);
    if (!context->cullBackFaces) return;
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const RTCRay ray = rtcGetRayFromRayN(args->ray, args->N, i);
        const RTCHit hit = rtcGetHitFromHitN(args->hit, args->N, i);
        if (ray.dir_x * hit.Ng_x + ray.dir_y * hit.Ng_y + ray.dir_z * hit.Ng_z > 0.0f) args->valid[i] = 0;
    }
}
}  // namespace

RayCaster::~RayCaster() = default;

Result<std::unique_ptr<RayCaster>> RayCaster::create(const Scene& scene, bool castersOnly) {
    std::unique_ptr<RayCaster> rc(new RayCaster());
    rc->impl_ = std::make_unique<Impl>();
    Impl& I = *rc->impl_;
    I.device = rtcNewDevice("threads=0");
    if (!I.device) return makeError(Errc::MissingFeature, "Embree: rtcNewDevice failed");
    I.scene = rtcNewScene(I.device);
    rtcSetSceneBuildQuality(I.scene, RTC_BUILD_QUALITY_HIGH);
    const Bounds bounds = scene.worldBounds();
    if (bounds.empty()) return makeError(Errc::InvalidArgument, "reference: empty scene");
    I.origin = bounds.center();
    rc->scale_ = std::max(bounds.radius(), 1e-9);
    for (uint32_t i = 0; i < scene.instances.size(); ++i) {
        const MeshInstance& inst = scene.instances[i];
        const Material& mat = scene.materials[inst.material];
        const bool caster = inst.castsShadow && (mat.alphaMode != AlphaMode::Blend || mat.castsShadowWhenBlended);
        if (castersOnly && !caster) continue;
        const Mesh& m = scene.meshes[inst.mesh];
        if (m.indices.empty()) continue;
        RTCGeometry g = rtcNewGeometry(I.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                              3 * sizeof(float), m.positions.size()));
        for (size_t k = 0; k < m.positions.size(); ++k) {
            const glm::dvec3 w = glm::dvec3(inst.worldFromObject * glm::dvec4(glm::dvec3(m.positions[k]), 1.0)) - I.origin;
            v[3 * k] = float(w.x);
            v[3 * k + 1] = float(w.y);
            v[3 * k + 2] = float(w.z);
        }
        auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(uint32_t), m.indices.size() / 3));
        const bool mirrored = glm::determinant(glm::dmat3(inst.worldFromObject)) < 0;
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            idx[t] = m.indices[t];
            idx[t + 1] = m.indices[t + (mirrored ? 2 : 1)];
            idx[t + 2] = m.indices[t + (mirrored ? 1 : 2)];
        }
        if (!mat.doubleSided) rtcSetGeometryIntersectFilterFunction(g, cullBackFace);
        rtcCommitGeometry(g);
        rtcAttachGeometry(I.scene, g);
        rtcReleaseGeometry(g);
        I.instanceOfGeometry.push_back(i);
    }
    rtcCommitScene(I.scene);
    return rc;
}

bool RayCaster::occluded(const glm::dvec3& o, const glm::dvec3& d, double tMax) const {
    const glm::dvec3 ro = o - impl_->origin;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray{};
    ray.org_x = float(ro.x);
    ray.org_y = float(ro.y);
    ray.org_z = float(ro.z);
    ray.dir_x = float(d.x);
    ray.dir_y = float(d.y);
    ray.dir_z = float(d.z);
    ray.tnear = 0.0f;
    ray.tfar = float(std::min(tMax, 1e30));
    ray.mask = 0xffffffffu;
    rtcOccluded1(impl_->scene, &ctx, &ray);
    return ray.tfar < 0.0f;
}


std::optional<Hit> RayCaster::intersect(const glm::dvec3& o, const glm::dvec3& d, double tMax, double tMin,
                                        bool cullBackFaces) const {
    const glm::dvec3 ro = o - impl_->origin;
    CullContext cull;
    rtcInitIntersectContext(&cull.ctx);
    cull.cullBackFaces = cullBackFaces;
    RTCIntersectContext& ctx = cull.ctx;
    RTCRayHit rh{};
    rh.ray.org_x = float(ro.x);
    rh.ray.org_y = float(ro.y);
    rh.ray.org_z = float(ro.z);
    rh.ray.dir_x = float(d.x);
    rh.ray.dir_y = float(d.y);
    rh.ray.dir_z = float(d.z);
    rh.ray.tnear = float(tMin);
    rh.ray.tfar = float(std::min(tMax, 1e30));
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    Hit h;
    h.t = rh.ray.tfar;
    h.normal = glm::normalize(glm::dvec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
    h.instance = impl_->instanceOfGeometry[rh.hit.geomID];
    return h;
}

namespace {
// Stratified points on the unit disk (concentric mapping of an n x n grid, jittered by a fixed
// low-discrepancy offset so results are deterministic).
glm::dvec2 diskSample(int i, int n) {
    const int side = std::max(1, int(std::lround(std::sqrt(double(n)))));
    const double u = ((i % side) + 0.5) / side * 2 - 1, v = ((i / side) + 0.5) / side * 2 - 1;
    if (u == 0 && v == 0) return {0, 0};
    double r, phi;
    if (std::abs(u) > std::abs(v)) {
        r = u;
        phi = std::numbers::pi / 4 * (v / u);
    } else {
        r = v;
        phi = std::numbers::pi / 2 - std::numbers::pi / 4 * (u / v);
    }
    return {r * std::cos(phi), r * std::sin(phi)};
}
void basis(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
    t = glm::normalize(glm::cross(std::abs(n.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0), n));
    b = glm::cross(n, t);
}
}  // namespace

double RayCaster::visibility(const Light& light, const glm::dvec3& p, const glm::dvec3& n, double offset, int samples) const {
    const glm::dvec3 o = p + n * offset;
    if (light.type == LightType::Directional) {
        const glm::dvec3 toLight = -glm::normalize(light.direction);
        if (glm::dot(n, toLight) <= 0) return 0.0;
        if (light.angularRadius <= 0) return occluded(o, toLight, 1e30) ? 0.0 : 1.0;
        glm::dvec3 t, b;
        basis(toLight, t, b);
        const double tanR = std::tan(double(light.angularRadius));
        int visible = 0;
        const int side = std::max(1, int(std::lround(std::sqrt(double(samples)))));
        for (int i = 0; i < side * side; ++i) {
            const glm::dvec2 s = diskSample(i, side * side) * tanR;
            visible += !occluded(o, glm::normalize(toLight + t * s.x + b * s.y), 1e30);
        }
        return double(visible) / (side * side);
    }
    const glm::dvec3 toCenter = light.position - o;
    const double dist = glm::length(toCenter);
    if (glm::dot(n, light.position - p) <= 0) return 0.0;
    if (light.radius <= 0) return occluded(o, toCenter / dist, dist) ? 0.0 : 1.0;
    // The disk of the spherical source as seen from the point.
    glm::dvec3 t, b;
    const glm::dvec3 axis = toCenter / dist;
    basis(axis, t, b);
    int visible = 0;
    const int side = std::max(1, int(std::lround(std::sqrt(double(samples)))));
    for (int i = 0; i < side * side; ++i) {
        const glm::dvec2 s = diskSample(i, side * side) * double(light.radius);
        const glm::dvec3 target = light.position + t * s.x + b * s.y;
        const glm::dvec3 d = target - o;
        const double len = glm::length(d);
        visible += !occluded(o, d / len, len);
    }
    return double(visible) / (side * side);
}

std::string ShadowMetrics::describe() const {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "covered %zu judged %zu shadowed %zu | mismatch %.4f%% (%zu) acne %.4f%% (%zu) leaks %.4f%% (%zu) mae %.4f",
                  covered, judged, shadowed, mismatch * 100, mismatches, acneFraction * 100, acne, leakFraction * 100, leaks,
                  meanAbsError);
    return buf;
}

std::vector<uint32_t> pickInstances(const RayCaster& everything, const glm::dmat4& view, const glm::dmat4& proj,
                                    uint32_t width, uint32_t height) {
    const glm::dmat4 worldFromClip = glm::inverse(proj * view);
    const glm::dvec3 eye = glm::dvec3(glm::inverse(view)[3]);
    std::vector<uint32_t> out(size_t(width) * height, UINT32_MAX);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const double nx = (x + 0.5) / width * 2 - 1, ny = (y + 0.5) / height * 2 - 1;
            const glm::dvec4 a = worldFromClip * glm::dvec4(nx, ny, 0.0, 1.0), b = worldFromClip * glm::dvec4(nx, ny, 1.0, 1.0);
            const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
            const auto hit = everything.intersect(eye, glm::normalize(pb - pa));
            if (hit) out[size_t(y) * width + x] = hit->instance;
        }
    return out;
}


namespace detail {

// The per-pixel tallies of contracts/aov.md from exact visibility (-1: not judged) and V.
void tally(const std::vector<float>& exact, const std::vector<float>& normalVisibility, uint32_t w, uint32_t h,
           int boundaryPx, ShadowMetrics& m, size_t* edgePixels) {
    auto litAt = [&](int x, int y) -> int {
        if (x < 0 || y < 0 || x >= int(w) || y >= int(h)) return -1;
        const float e = exact[size_t(y) * w + size_t(x)];
        return e < 0 ? -1 : e >= 0.5f ? 1 : 0;
    };
    double absSum = 0;
    size_t edges = 0;
    for (uint32_t y = 0; y < h; ++y) {
        for (uint32_t x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            if (exact[i] < 0) continue;
            ++m.judged;
            const float v = normalVisibility[i * 4 + 3];
            const bool lit = exact[i] >= 0.5f;
            m.shadowed += !lit;
            absSum += std::abs(double(v) - double(exact[i]));
            if ((v >= 0.5f) != lit) ++m.mismatches;
            for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                const int l = litAt(int(x) + dx, int(y) + dy);
                if (l >= 0 && l != int(lit)) {
                    ++edges;
                    break;
                }
            }
            bool boundary = false;
            for (int dy = -boundaryPx; dy <= boundaryPx && !boundary; ++dy)
                for (int dx = -boundaryPx; dx <= boundaryPx && !boundary; ++dx) {
                    const int l = litAt(int(x) + dx, int(y) + dy);
                    boundary = l >= 0 && l != int(lit);
                }
            if (boundary) continue;
            if (lit && v < 0.5f) ++m.acne;
            if (!lit && v >= 0.5f) ++m.leaks;
        }
    }
    if (m.judged) {
        m.mismatch = double(m.mismatches) / double(m.judged);
        m.acneFraction = double(m.acne) / double(m.judged);
        m.leakFraction = double(m.leaks) / double(m.judged);
        m.meanAbsError = absSum / double(m.judged);
    }
    if (edgePixels) *edgePixels = edges;
}

SurfaceSample castOne(const RayCaster& everything, const CameraModel& cam, double x, double y) {
    glm::dvec3 o, d;
    double t0, t1;
    cam.ray(x, y, o, d, t0, t1);
    SurfaceSample s;
    const auto hit = everything.intersect(o, d, t1, t0, /*cullBackFaces=*/true);
    if (!hit) return s;
    s.p = o + d * hit->t;
    s.n = glm::dot(hit->normal, d) > 0 ? -hit->normal : hit->normal;
    s.depth = glm::dot(s.p - cam.eye, cam.forward);
    s.instance = hit->instance;
    return s;
}
}  // namespace detail

using namespace detail;

ShadowMetrics compareVisibility(const tools::AovImages& aov, const RayCaster& caster, const Light& light, int softSamples,
                                int boundaryPx, std::vector<float>* exactOut, const std::vector<uint8_t>* mask) {
    const uint32_t w = aov.width, h = aov.height;
    std::vector<float> exact(size_t(w) * h, -1.0f);
    const bool soft = softLight(light);
    ShadowMetrics m;
    for (uint32_t y = 0; y < h; ++y) {
        for (uint32_t x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            if (aov.position[i * 4 + 3] < 0.5f) continue;
            if (mask && !(*mask)[i]) continue;
            ++m.covered;
            // World P from the camera-relative copy when there is one (float world coordinates
            // far from the origin step in millimetres).
            const std::vector<float>& src = aov.relative.empty() ? aov.position : aov.relative;
            const glm::dvec3 p = glm::dvec3(src[i * 4], src[i * 4 + 1], src[i * 4 + 2]) + (aov.relative.empty() ? glm::dvec3(0.0) : aov.origin);
            const glm::dvec3 n = glm::normalize(glm::dvec3(aov.normalVisibility[i * 4], aov.normalVisibility[i * 4 + 1],
                                                           aov.normalVisibility[i * 4 + 2]));
            if (!inLightsReach(light, p)) continue;
            // Offset: 1e-5 of the scene's size, far below any feature the tests resolve.
            exact[i] = float(caster.visibility(light, p, n, caster.sceneScale() * 1e-5, soft ? softSamples : 1));
        }
    }
    tally(exact, aov.normalVisibility, w, h, boundaryPx, m, nullptr);
    if (exactOut) *exactOut = std::move(exact);
    return m;
}

}  // namespace penumbra::reference
