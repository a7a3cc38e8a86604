#include "bake.h"

#include "reference.h"

#include <penumbra/dump.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <thread>

namespace penumbra::bake {

namespace {

struct Chart {
    uint32_t instance = 0;
    std::vector<uint32_t> triangles;  // indices into the instance mesh's triangle list
    glm::dvec3 origin{0.0}, u{1, 0, 0}, v{0, 1, 0};  // plane frame (u, v in metres)
    bool fromUv1 = false;
    double uvScale = 1;               // uv1 charts: metres per uv unit
    glm::dvec2 lo{0.0}, hi{0.0};      // extent in metres (or uv1 units)
    uint32_t w = 0, h = 0;            // texels, padding included
    uint32_t x = 0, y = 0;            // placement
    bool uniform = false;
    glm::dvec3 mean{0.0};
};

struct WorldMesh {
    std::vector<glm::dvec3> p;
    std::vector<uint32_t> idx;
    std::vector<glm::vec2> uv1;
    bool mirrored = false;
};

glm::dvec3 triNormal(const WorldMesh& m, uint32_t t) {
    const glm::dvec3 a = m.p[m.idx[3 * t]], b = m.p[m.idx[3 * t + 1]], c = m.p[m.idx[3 * t + 2]];
    glm::dvec3 n = glm::cross(b - a, c - a);
    const double len = glm::length(n);
    if (len == 0) return {0, 0, 0};
    n /= len;
    return m.mirrored ? -n : n;
}

void frameOf(const glm::dvec3& n, glm::dvec3& u, glm::dvec3& v) {
    const glm::dvec3 helper = std::abs(n.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    u = glm::normalize(glm::cross(helper, n));
    v = glm::cross(n, u);
}

// Connected triangles within 30 degrees of the chart's first one.
std::vector<Chart> makeCharts(uint32_t instance, const WorldMesh& m) {
    const size_t nt = m.idx.size() / 3;
    std::map<std::tuple<long, long, long>, std::vector<uint32_t>> byVertex;  // welded positions
    auto key = [](const glm::dvec3& p) { return std::make_tuple(std::lround(p.x * 1e5), std::lround(p.y * 1e5), std::lround(p.z * 1e5)); };
    for (uint32_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) byVertex[key(m.p[m.idx[3 * t + size_t(k)]])].push_back(t);
    std::vector<int> chartOf(nt, -1);
    std::vector<Chart> charts;
    for (uint32_t seed = 0; seed < nt; ++seed) {
        if (chartOf[seed] >= 0) continue;
        const glm::dvec3 n0 = triNormal(m, seed);
        if (glm::length(n0) == 0) {
            chartOf[seed] = -2;
            continue;
        }
        Chart c;
        c.instance = instance;
        frameOf(n0, c.u, c.v);
        c.origin = m.p[m.idx[3 * seed]];
        std::vector<uint32_t> stack = {seed};
        chartOf[seed] = int(charts.size());
        while (!stack.empty()) {
            const uint32_t t = stack.back();
            stack.pop_back();
            c.triangles.push_back(t);
            for (int k = 0; k < 3; ++k)
                for (uint32_t nb : byVertex[key(m.p[m.idx[3 * t + size_t(k)]])]) {
                    if (chartOf[nb] != -1) continue;
                    const glm::dvec3 n = triNormal(m, nb);
                    if (glm::dot(n, n0) < std::cos(glm::radians(30.0))) continue;
                    chartOf[nb] = int(charts.size());
                    stack.push_back(nb);
                }
        }
        std::sort(c.triangles.begin(), c.triangles.end());  // deterministic order
        charts.push_back(std::move(c));
    }
    return charts;
}

glm::dvec2 chartCoord(const Chart& c, const WorldMesh& m, uint32_t vertex) {
    if (c.fromUv1) return glm::dvec2(m.uv1[vertex]) * c.uvScale;
    const glm::dvec3 d = m.p[vertex] - c.origin;
    return {glm::dot(d, c.u), glm::dot(d, c.v)};
}

// Shelf packing, tallest first; returns the atlas size or 0 when it does not fit in maxSize.
glm::uvec2 pack(std::vector<Chart*>& charts, uint32_t maxSize) {
    size_t area = 0;
    for (const Chart* c : charts) area += size_t(c->w) * c->h;
    uint32_t width = 16;
    while (size_t(width) * width < area * 5 / 4 && width < maxSize) width *= 2;
    std::vector<Chart*> order = charts;
    std::stable_sort(order.begin(), order.end(), [](const Chart* a, const Chart* b) { return a->h > b->h; });
    for (;;) {
        uint32_t x = 0, y = 0, shelf = 0;
        bool ok = true;
        for (Chart* c : order) {
            if (c->w > width) {
                ok = false;
                break;
            }
            if (x + c->w > width) {
                x = 0;
                y += shelf;
                shelf = 0;
            }
            c->x = x;
            c->y = y;
            x += c->w;
            shelf = std::max(shelf, c->h);
        }
        const uint32_t height = y + shelf;
        if (ok && height <= width) return {width, std::max(height, 1u)};
        if (width >= maxSize) return {0, 0};
        width *= 2;
    }
}

}  // namespace

glm::dvec3 irradiance(const Light& l, const glm::dvec3& p, const glm::dvec3& n) {
    const glm::dvec3 color = glm::dvec3(l.color) * double(l.intensity);
    if (l.type == LightType::Directional) return color * std::max(glm::dot(n, -glm::normalize(l.direction)), 0.0);
    const glm::dvec3 d = l.position - p;
    const double dist2 = std::max(glm::dot(d, d), 1e-12), dist = std::sqrt(dist2);
    double att = 1.0 / dist2;
    if (l.range > 0) att *= std::clamp(1.0 - std::pow(dist / double(l.range), 4.0), 0.0, 1.0);
    if (l.type == LightType::Spot) {
        const double cd = glm::dot(glm::normalize(l.direction), -d / dist);
        const double co = std::cos(double(l.outerConeAngle)), ci = std::cos(double(l.innerConeAngle));
        const double t = std::clamp((cd - co) / std::max(ci - co, 1e-4), 0.0, 1.0);
        att *= t * t;
    }
    return color * att * std::max(glm::dot(n, d / dist), 0.0);
}

Result<BakedScene> bakeLightMap(const Scene& input, const BakeSettings& s) {
    const auto start = std::chrono::steady_clock::now();
    if (!(s.texelSize > 0) || !std::isfinite(s.texelSize)) return makeError(Errc::InvalidArgument, "bake: --texel-size must be a positive number of metres");
    std::vector<const Light*> lights;
    for (const Light& l : input.lights) lights.push_back(&l);
    if (lights.empty()) return makeError(Errc::InvalidArgument, "bake: scene '" + input.name + "' has no static light to bake");
    // Static occluders only: dynamic objects are shadow-mapped at run time, never baked.
    Scene occluders = input;
    occluders.instances.clear();
    for (const MeshInstance& i : input.instances)
        if (!i.dynamic) occluders.instances.push_back(i);
    if (occluders.instances.empty()) return makeError(Errc::InvalidArgument, "bake: scene '" + input.name + "' has nothing static to bake");
    auto caster = reference::RayCaster::create(occluders);
    if (!caster) return penumbra::Unexpected(caster.error());

    // World meshes and charts of every static, non-blended instance.
    std::vector<WorldMesh> meshes(input.instances.size());
    std::vector<Chart> charts;
    for (uint32_t i = 0; i < input.instances.size(); ++i) {
        const MeshInstance& inst = input.instances[i];
        if (inst.dynamic || input.materials[inst.material].alphaMode == AlphaMode::Blend) continue;
        const Mesh& mesh = input.meshes[inst.mesh];
        WorldMesh& wm = meshes[i];
        for (const glm::vec3& p : mesh.positions) wm.p.push_back(glm::dvec3(inst.worldFromObject * glm::dvec4(glm::dvec3(p), 1.0)));
        wm.idx = mesh.indices;
        wm.uv1 = mesh.uv1;
        wm.mirrored = glm::determinant(glm::dmat3(inst.worldFromObject)) < 0;
        if (!mesh.uv1.empty()) {
            // TEXCOORD_1: one chart, scaled so a texel covers about texelSize of surface.
            double area = 0, uvArea = 0;
            Chart c;
            c.instance = i;
            c.fromUv1 = true;
            for (uint32_t t = 0; t < wm.idx.size() / 3; ++t) {
                c.triangles.push_back(t);
                const glm::dvec3 a = wm.p[wm.idx[3 * t]], b = wm.p[wm.idx[3 * t + 1]], d = wm.p[wm.idx[3 * t + 2]];
                area += glm::length(glm::cross(b - a, d - a)) * 0.5;
                const glm::dvec2 ua(wm.uv1[wm.idx[3 * t]]), ub(wm.uv1[wm.idx[3 * t + 1]]), ud(wm.uv1[wm.idx[3 * t + 2]]);
                uvArea += std::abs((ub.x - ua.x) * (ud.y - ua.y) - (ub.y - ua.y) * (ud.x - ua.x)) * 0.5;
            }
            c.uvScale = uvArea > 0 ? std::sqrt(area / uvArea) : 1.0;
            charts.push_back(std::move(c));
        } else {
            for (Chart& c : makeCharts(i, wm)) charts.push_back(std::move(c));
        }
    }
    for (Chart& c : charts) {
        c.lo = glm::dvec2(1e300);
        c.hi = glm::dvec2(-1e300);
        for (uint32_t t : c.triangles)
            for (int k = 0; k < 3; ++k) {
                const glm::dvec2 q = chartCoord(c, meshes[c.instance], meshes[c.instance].idx[3 * t + size_t(k)]);
                c.lo = glm::min(c.lo, q);
                c.hi = glm::max(c.hi, q);
            }
        c.w = uint32_t(std::ceil((c.hi.x - c.lo.x) / s.texelSize)) + 1 + 2 * uint32_t(s.padding);
        c.h = uint32_t(std::ceil((c.hi.y - c.lo.y) / s.texelSize)) + 1 + 2 * uint32_t(s.padding);
    }
    std::vector<Chart*> ptrs;
    for (Chart& c : charts) ptrs.push_back(&c);
    glm::uvec2 size = pack(ptrs, s.maxSize);
    if (size.x == 0) return makeError(Errc::InvalidArgument, "bake: the charts do not fit a " + std::to_string(s.maxSize) +
                                                                 "^2 atlas at --texel-size " + std::to_string(s.texelSize) + " m");

    // Rasterise texel centres into triangles: world position and normal per covered texel.
    auto rasterise = [&](LightMap& map, const glm::uvec2& atlas, std::vector<int>& chartAt) {
        map.width = atlas.x;
        map.height = atlas.y;
        const size_t n = size_t(atlas.x) * atlas.y;
        map.irradiance.assign(n * 3, 0.0f);
        map.position.assign(n * 3, 0.0f);
        map.normal.assign(n * 3, 0.0f);
        map.coverage.assign(n, 0.0f);
        map.visibility.assign(n, 0.0f);
        chartAt.assign(n, -1);
        for (size_t ci = 0; ci < charts.size(); ++ci) {
            const Chart& c = charts[ci];
            const WorldMesh& m = meshes[c.instance];
            for (uint32_t t : c.triangles) {
                glm::dvec2 q[3];
                glm::dvec3 p[3];
                for (int k = 0; k < 3; ++k) {
                    const uint32_t vi = m.idx[3 * t + size_t(k)];
                    q[k] = (chartCoord(c, m, vi) - c.lo) / s.texelSize + double(s.padding) + glm::dvec2(c.x, c.y);
                    p[k] = m.p[vi];
                }
                const glm::dvec3 nrm = triNormal(m, t);
                const double area = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
                if (std::abs(area) < 1e-12 || glm::length(nrm) == 0) continue;
                const int x0 = std::max(0, int(std::floor(std::min({q[0].x, q[1].x, q[2].x})))),
                          x1 = std::min(int(atlas.x) - 1, int(std::ceil(std::max({q[0].x, q[1].x, q[2].x}))));
                const int y0 = std::max(0, int(std::floor(std::min({q[0].y, q[1].y, q[2].y})))),
                          y1 = std::min(int(atlas.y) - 1, int(std::ceil(std::max({q[0].y, q[1].y, q[2].y}))));
                for (int y = y0; y <= y1; ++y)
                    for (int x = x0; x <= x1; ++x) {
                        const glm::dvec2 c2(x + 0.5, y + 0.5);
                        const double w0 = ((q[1].x - c2.x) * (q[2].y - c2.y) - (q[1].y - c2.y) * (q[2].x - c2.x)) / area;
                        const double w1 = ((q[2].x - c2.x) * (q[0].y - c2.y) - (q[2].y - c2.y) * (q[0].x - c2.x)) / area;
                        const double w2 = 1 - w0 - w1;
                        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
                        const size_t i = size_t(y) * atlas.x + size_t(x);
                        const glm::dvec3 wp = p[0] * w0 + p[1] * w1 + p[2] * w2;
                        for (int k = 0; k < 3; ++k) {
                            map.position[i * 3 + size_t(k)] = float(wp[k]);
                            map.normal[i * 3 + size_t(k)] = float(nrm[k]);
                        }
                        map.coverage[i] = 1.0f;
                        chartAt[i] = int(ci);
                    }
            }
        }
    };
    LightMap map;
    std::vector<int> chartAt;
    rasterise(map, size, chartAt);

    // Irradiance per covered texel, in parallel; each texel's result depends on it alone.
    std::vector<size_t> covered;
    for (size_t i = 0; i < map.coverage.size(); ++i)
        if (map.coverage[i] > 0) covered.push_back(i);
    const int threads = s.threads > 0 ? s.threads : std::max(1, int(std::thread::hardware_concurrency()));
    std::atomic<size_t> next{0}, finished{0};
    std::atomic<size_t> rays{0};
    const double offset = caster.value()->sceneScale() * 1e-5 + s.texelSize * 1e-3;
    auto work = [&] {
        size_t local = 0;
        for (size_t k; (k = next.fetch_add(64)) < covered.size();) {
            for (size_t j = k; j < std::min(k + 64, covered.size()); ++j) {
                const size_t i = covered[j];
                const glm::dvec3 p(map.position[i * 3], map.position[i * 3 + 1], map.position[i * 3 + 2]);
                const glm::dvec3 n(map.normal[i * 3], map.normal[i * 3 + 1], map.normal[i * 3 + 2]);
                glm::dvec3 e(0.0);
                for (size_t li = 0; li < lights.size(); ++li) {
                    const Light& l = *lights[li];
                    const bool soft = (l.type == LightType::Directional ? l.angularRadius : l.radius) > 0;
                    const double vis = caster.value()->visibility(l, p, n, offset, soft ? s.samples : 1);
                    local += soft ? size_t(s.samples) : 1;
                    if (li == 0) map.visibility[i] = float(vis);
                    e += irradiance(l, p, n) * vis;
                }
                for (int c = 0; c < 3; ++c) map.irradiance[i * 3 + size_t(c)] = float(e[c]);
            }
            finished += std::min<size_t>(64, covered.size() - k);
        }
        rays += local;
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    while (s.progress && finished < covered.size()) {
        s.progress(finished, covered.size());
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    for (std::thread& t : pool) t.join();
    if (s.progress) s.progress(covered.size(), covered.size());
    map.texelSamples = rays;
    map.charts = charts.size();
    map.texelsUnclustered = size_t(map.width) * map.height;

    // Clustering: charts uniformly lit within the tolerance collapse to 2x2 texels of their mean.
    if (s.cluster) {
        std::vector<glm::dvec3> sum(charts.size(), glm::dvec3(0.0));
        std::vector<size_t> count(charts.size(), 0);
        for (size_t i = 0; i < chartAt.size(); ++i)
            if (chartAt[i] >= 0) {
                sum[size_t(chartAt[i])] += glm::dvec3(map.irradiance[i * 3], map.irradiance[i * 3 + 1], map.irradiance[i * 3 + 2]);
                ++count[size_t(chartAt[i])];
            }
        for (size_t c = 0; c < charts.size(); ++c) charts[c].mean = count[c] ? sum[c] / double(count[c]) : glm::dvec3(0.0);
        std::vector<double> spread(charts.size(), 0.0);
        for (size_t i = 0; i < chartAt.size(); ++i)
            if (chartAt[i] >= 0) {
                const Chart& c = charts[size_t(chartAt[i])];
                const glm::dvec3 e(map.irradiance[i * 3], map.irradiance[i * 3 + 1], map.irradiance[i * 3 + 2]);
                spread[size_t(chartAt[i])] = std::max(spread[size_t(chartAt[i])], glm::length(e - c.mean) / std::max(glm::length(c.mean), 1e-12));
            }
        const LightMap unclustered = map;
        const std::vector<int> unclusteredChart = chartAt;
        std::vector<std::pair<uint32_t, uint32_t>> oldPos;
        for (Chart& c : charts) {
            oldPos.emplace_back(c.x, c.y);
            c.uniform = count[size_t(&c - charts.data())] > 0 && spread[size_t(&c - charts.data())] <= s.clusterTolerance;
            if (c.uniform) {
                c.w = c.h = 2 + 2 * uint32_t(s.padding);
                ++map.chartsClustered;
            }
        }
        if (map.chartsClustered > 0) {
            size = pack(ptrs, s.maxSize);
            LightMap packed;
            rasterise(packed, size, chartAt);
            // Copy the baked texels of non-uniform charts; uniform ones get their mean.
            for (size_t i = 0; i < chartAt.size(); ++i) {
                if (chartAt[i] < 0) continue;
                const size_t ci = size_t(chartAt[i]);
                const Chart& c = charts[ci];
                glm::dvec3 e = c.mean;
                float vis = 0;
                if (!c.uniform) {
                    const uint32_t x = uint32_t(i % size.x) - c.x + oldPos[ci].first, y = uint32_t(i / size.x) - c.y + oldPos[ci].second;
                    const size_t o = size_t(y) * unclustered.width + x;
                    e = glm::dvec3(unclustered.irradiance[o * 3], unclustered.irradiance[o * 3 + 1], unclustered.irradiance[o * 3 + 2]);
                    vis = unclustered.visibility[o];
                } else {
                    // A uniform chart's visibility: 1 if lit, the mean otherwise (it is uniform).
                    double v = 0;
                    size_t k = 0;
                    for (size_t o = 0; o < unclusteredChart.size(); ++o)
                        if (unclusteredChart[o] == int(ci)) v += double(unclustered.visibility[o]), ++k;
                    vis = float(k ? v / double(k) : 0.0);
                }
                for (int ch = 0; ch < 3; ++ch) packed.irradiance[i * 3 + size_t(ch)] = float(e[ch]);
                packed.visibility[i] = vis;
            }
            // The error clustering adds, over the original covered texels.
            double err = 0, mean = 0;
            for (size_t o = 0; o < unclusteredChart.size(); ++o) {
                if (unclusteredChart[o] < 0) continue;
                const Chart& c = charts[size_t(unclusteredChart[o])];
                const glm::dvec3 e(unclustered.irradiance[o * 3], unclustered.irradiance[o * 3 + 1], unclustered.irradiance[o * 3 + 2]);
                if (c.uniform) err += glm::length(e - c.mean);
                mean += glm::length(e);
            }
            packed.texelsUnclustered = map.texelsUnclustered;
            packed.charts = map.charts;
            packed.chartsClustered = map.chartsClustered;
            packed.texelSamples = map.texelSamples;
            packed.clusterError = mean > 0 ? err / mean : 0.0;
            map = std::move(packed);
        }
    }

    // Dilation: padding texels take the mean of their filled neighbours, so bilinear filtering at
    // a chart's edge reads the chart's own values.
    std::vector<uint8_t> filled(map.coverage.size());
    for (size_t i = 0; i < filled.size(); ++i) filled[i] = map.coverage[i] > 0;
    for (int pass = 0; pass < s.padding + 1; ++pass) {
        std::vector<uint8_t> grown = filled;
        for (uint32_t y = 0; y < map.height; ++y)
            for (uint32_t x = 0; x < map.width; ++x) {
                const size_t i = size_t(y) * map.width + x;
                if (filled[i]) continue;
                glm::dvec3 e(0.0);
                double v = 0;
                int k = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int nx = int(x) + dx, ny = int(y) + dy;
                        if (nx < 0 || ny < 0 || nx >= int(map.width) || ny >= int(map.height)) continue;
                        const size_t j = size_t(ny) * map.width + size_t(nx);
                        if (!filled[j] || (chartAt[i] >= 0 && chartAt[j] != chartAt[i])) continue;
                        e += glm::dvec3(map.irradiance[j * 3], map.irradiance[j * 3 + 1], map.irradiance[j * 3 + 2]);
                        v += double(map.visibility[j]);
                        ++k;
                    }
                if (!k) continue;
                for (int c = 0; c < 3; ++c) map.irradiance[i * 3 + size_t(c)] = float(e[c] / k);
                map.visibility[i] = float(v / k);
                grown[i] = 1;
            }
        filled.swap(grown);
    }

    // The baked scene: each baked instance gets its own mesh whose uv1 addresses its charts.
    BakedScene out;
    out.scene = input;
    std::vector<std::vector<glm::vec2>> uv1(input.instances.size());
    std::vector<std::vector<uint32_t>> indices(input.instances.size());
    std::vector<std::vector<uint32_t>> sourceVertex(input.instances.size());
    for (const Chart& c : charts) {
        const WorldMesh& m = meshes[c.instance];
        for (uint32_t t : c.triangles)
            for (int k = 0; k < 3; ++k) {
                const uint32_t vi = m.idx[3 * t + size_t(k)];
                const glm::dvec2 q = (chartCoord(c, m, vi) - c.lo) / s.texelSize + double(s.padding) + glm::dvec2(c.x, c.y);
                const glm::dvec2 uniformCentre = glm::dvec2(c.x, c.y) + double(s.padding) + 1.0;
                const glm::dvec2 at = c.uniform ? uniformCentre : q;
                uv1[c.instance].push_back(glm::vec2(float(at.x / map.width), float(at.y / map.height)));
                indices[c.instance].push_back(uint32_t(sourceVertex[c.instance].size()));
                sourceVertex[c.instance].push_back(vi);
            }
    }
    for (uint32_t i = 0; i < input.instances.size(); ++i) {
        if (uv1[i].empty()) continue;
        const Mesh& src = input.meshes[input.instances[i].mesh];
        Mesh m;
        m.name = src.name + ".baked" + std::to_string(i);
        for (uint32_t vi : sourceVertex[i]) {
            m.positions.push_back(src.positions[vi]);
            m.normals.push_back(src.normals[vi]);
            if (!src.uv0.empty()) m.uv0.push_back(src.uv0[vi]);
        }
        m.uv1 = uv1[i];
        m.indices = indices[i];
        out.scene.meshes.push_back(std::move(m));
        out.scene.instances[i].mesh = uint32_t(out.scene.meshes.size() - 1);
        out.scene.instances[i].lightmapped = true;
    }
    map.bakeSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.map = std::move(map);
    return out;
}

Result<std::string> encodeLightMapExr(const LightMap& m) {
    ExrPart part;
    part.width = m.width;
    part.height = m.height;
    const size_t n = size_t(m.width) * m.height;
    const char* names[12] = {"R", "G", "B", "P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "A", "V", nullptr};
    const std::vector<float>* src[11] = {&m.irradiance, &m.irradiance, &m.irradiance, &m.position, &m.position, &m.position,
                                         &m.normal, &m.normal, &m.normal, &m.coverage, &m.visibility};
    for (int c = 0; c < 11; ++c) {
        ExrChannel ch{names[c], std::vector<float>(n)};
        const size_t stride = c < 9 ? 3 : 1, off = c < 9 ? size_t(c % 3) : 0;
        for (size_t i = 0; i < n; ++i) ch.pixels[i] = (*src[c])[i * stride + off];
        part.channels.push_back(std::move(ch));
    }
    part.attributes["penumbra.units"] = std::string("lux (R G B); metres (P)");
    part.attributes["penumbra.charts"] = int(m.charts);
    part.attributes["penumbra.chartsClustered"] = int(m.chartsClustered);
    return encodeExr({part});
}

std::vector<float> runtimeTexels(const LightMap& map) {
    const size_t n = size_t(map.width) * map.height;
    std::vector<float> texels(n * 4);
    for (size_t i = 0; i < n; ++i) {
        for (size_t c = 0; c < 3; ++c) texels[i * 4 + c] = map.irradiance[i * 3 + c];
        texels[i * 4 + 3] = map.visibility[i];
    }
    return texels;
}

}  // namespace penumbra::bake
