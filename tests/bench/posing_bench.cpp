// What posing glTF content costs the way Penumbra does it, against the other way, measured in one
// run (docs/scenes-and-viewer.md, "Instancing, morph targets, skins and animation: the choice,
// measured"):
//   1. Instances. The loader expands EXT_mesh_gpu_instancing into MeshInstances sharing one mesh,
//      and the forward renderer draws each as a draw of its own (static opaque casters merged
//      into one light-pass draw). For 125, 1000 and 8000 copies of a 960-triangle sphere at
//      1280x720: Penumbra's main pass and light pass (GPU) and its CPU time to declare, compile and
//      record the frame, and the draw floor both ways: a draw per copy (its matrix pushed)
//      against one instanced draw (the matrices in an instance buffer).
//   2. Skins. The loader skins on the CPU, in double, at each pose (GltfPlayer::at); a played
//      skinned scene is uploaded again each frame. For a skinned triangle soup of 12k and 96k
//      vertices bending at a joint: CPU ms a frame to pose and to upload, against what skinning
//      on the GPU would add: the skinning floor's extra ms per pass (four influences a vertex
//      against the same vertices already posed), twice a frame (the light pass and the main pass).
// Run: build/bin/penumbra_bench_posing [--quick] [--frames N]
// It asserts what it measures (exit 1, each failure on stderr): every time positive and finite.
#include "bench_checks.h"
#include "extreme_scenes.h"
#include "floors.h"
#include "gltf_builder.h"

#include <penumbra/gltf.h>
#include <penumbra/standalone.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

using namespace penumbra;

namespace {

using bench::positive;
void check(bool ok, const std::string& what) { bench::check("penumbra_bench_posing", ok, what); }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// `count` copies of one sphere on a grid over a floor, as the loader leaves an instanced node.
Scene copies(size_t count) {
    Scene s;
    s.name = "copies";
    test::addBox(s, {0, -0.05, 0}, {24, 0.1, 24}, {0.8f, 0.8f, 0.8f}, true);
    s.meshes.push_back(makeSphere(0.3f, 24, 20));  // 960 triangles
    const int side = int(std::ceil(std::sqrt(double(count))));
    for (size_t k = 0; k < count; ++k) {
        MeshInstance inst;
        inst.mesh = uint32_t(s.meshes.size() - 1);
        const double step = 20.0 / side;
        inst.worldFromObject = glm::translate(glm::dmat4(1.0), {-10 + step * (double(k % size_t(side)) + 0.5), 0.4,
                                                                -10 + step * (double(k / size_t(side)) + 0.5)}) *
                               glm::scale(glm::dmat4(1.0), glm::dvec3(std::min(1.0, step * 1.2)));
        s.instances.push_back(inst);
    }
    s.lights.push_back(test::sunFromElevation(50.0, 30.0));
    s.cameras.push_back(test::lookAt({14, 11, 14}, {0, 0, 0}, 0.5, 80.0));
    return s;
}

// A skinned column of `rings` x 32 quads (a triangle soup, 6 vertices a quad): joint 0 at its
// foot, joint 1 halfway up, each vertex's weight for joint 1 rising from 0 to 1 across the middle
// third; animation 0 turns joint 1 from 0 to 60 degrees about z over 1 s. Returns the file's bytes
// and the soup as the skinning floor takes it.
struct Column {
    std::vector<uint8_t> glb;
    std::vector<tools::Floors::SkinnedVertex> vertices;
};
Column column(int rings) {
    const int around = 32;
    const double height = 2.0, radius = 0.2;
    std::vector<float> pos, weights;
    std::vector<uint8_t> joints;
    Column c;
    auto vertex = [&](int ring, int k) {
        const double a = 2.0 * 3.14159265358979 * k / around, y = height * ring / rings;
        const glm::vec3 p(float(radius * std::cos(a)), float(y), float(radius * std::sin(a)));
        const float w = float(std::clamp((y / height - 1.0 / 3.0) * 3.0, 0.0, 1.0));
        pos.insert(pos.end(), {p.x, p.y, p.z});
        weights.insert(weights.end(), {1.0f - w, w, 0.0f, 0.0f});
        joints.insert(joints.end(), {0, 1, 0, 0});
        c.vertices.push_back({p, glm::vec4(1.0f - w, w, 0.0f, 0.0f), {0, 1, 0, 0}});
    };
    for (int r = 0; r < rings; ++r)
        for (int k = 0; k < around; ++k)
            for (auto [dr, dk] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}}) vertex(r + dr, (k + dk) % around);
    test::GltfBuilder b;
    const int mesh = b.mesh({{"POSITION", b.floats(pos, "VEC3", 3)}, {"JOINTS_0", b.ubytes(joints, "VEC4", 4)},
                             {"WEIGHTS_0", b.floats(weights, "VEC4", 4)}});
    // Inverse bind matrices: the joints' rest places undone (translations only).
    std::vector<float> ibm;
    for (double y : {0.0, height / 2}) {
        const glm::dmat4 m = glm::inverse(glm::translate(glm::dmat4(1.0), {0.0, y, 0.0}));
        for (int col = 0; col < 4; ++col)
            for (int row = 0; row < 4; ++row) ibm.push_back(float(m[col][row]));
    }
    const int skin = b.skin({1, 2}, b.floats(ibm, "MAT4", 16));
    b.node({{"mesh", mesh}, {"skin", skin}});
    b.node({{"children", {2}}});
    b.node({{"translation", {0.0, height / 2, 0.0}}}, false);
    const glm::dquat turned = glm::angleAxis(glm::radians(60.0), glm::dvec3(0, 0, 1));
    b.animation({{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}},
                {{{"input", b.floats({0.0f, 1.0f}, "SCALAR", 1)},
                  {"output", b.floats({0, 0, 0, 1, float(turned.x), float(turned.y), float(turned.z), float(turned.w)}, "VEC4", 4)},
                  {"interpolation", "LINEAR"}}},
                "bend");
    c.glb = b.glb();
    return c;
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false;
    uint32_t frames = 7;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") quick = true;
        else if (a == "--frames" && i + 1 < argc) frames = uint32_t(std::max(3, std::atoi(argv[++i])));
        else {
            std::fprintf(stderr, "usage: penumbra_bench_posing [--quick] [--frames N]\n");
            return 2;
        }
    }
    if (quick) frames = 3;
    auto dev = StandaloneDevice::create({});
    if (!dev) {
        std::fprintf(stderr, "penumbra_bench_posing: %s\n", dev.error().describe().c_str());
        return 1;
    }
    const uint32_t W = quick ? 320 : 1280, H = quick ? 180 : 720;
    std::printf("device: %s, %ux%u, median of %u frames\n\n", (*dev)->context().caps().deviceName.c_str(), W, H, frames);
    tools::Floors floors(**dev);

    // 1. Instances.
    std::printf("copies  main ms  light ms (merged)  CPU ms  floor: a draw each  one instanced draw  x\n");
    for (size_t n : quick ? std::vector<size_t>{125} : std::vector<size_t>{125, 1000, 8000}) {
        const Scene s = copies(n);
        tools::RenderRequest req;
        req.width = W;
        req.height = H;
        req.frames = frames;
        req.timing = true;
        req.exposure = 0.3f;
        req.shadows.cache = false;  // the light pass every frame
        auto r = tools::renderOffscreen(**dev, s, req);
        if (!r) {
            std::fprintf(stderr, "penumbra_bench_posing: %s\n", r.error().describe().c_str());
            return 1;
        }
        std::vector<glm::dmat4> worlds;
        for (size_t i = 1; i < s.instances.size(); ++i) worlds.push_back(s.instances[i].worldFromObject);
        const glm::dmat4 clip = r->proj * r->view;
        const Mesh& sphere = s.meshes.back();
        // Alternating rounds, each way's median.
        std::vector<double> each, once;
        for (int round = 0; round < 3; ++round) {
            each.push_back(floors.drawsPass(sphere, worlds, clip, false, W, H, frames));
            once.push_back(floors.drawsPass(sphere, worlds, clip, true, W, H, frames));
        }
        const double main = r->medianMs["main"], light = bench::lightPassMs(*r), a = median(each), b = median(once);
        // One light: the floor, then every copy in one instanced draw.
        const uint32_t calls = r->frameLog.empty() ? 0 : r->frameLog.back().mainDrawCalls;
        check(calls == 2, std::to_string(n) + " copies took " + std::to_string(calls) + " main-pass draws, not 2 (the floor and one instanced draw)");
        std::printf("%6zu  %7.2f  %17.2f  %6.2f  %18.2f  %18.2f  %5.2fx\n", n, main, light, r->cpuMs, a, b, a / b);
        check(positive(main) && positive(light) && positive(a) && positive(b),
              std::to_string(n) + " copies: main " + std::to_string(main) + " ms, light " + std::to_string(light) + " ms, floors " +
                  std::to_string(a) + " and " + std::to_string(b) + " ms");
    }

    // 2. Skins.
    std::printf("\nvertices  pose ms (CPU)  upload ms (CPU)  GPU skinning floor: posed ms  skinned ms  extra a frame (2 passes)\n");
    for (int rings : quick ? std::vector<int>{64} : std::vector<int>{64, 512}) {
        Column c = column(rings);
        char path[] = "/tmp/penumbra-bench-posing-XXXXXX";
        const int fd = mkstemp(path);
        if (fd < 0) {
            std::fprintf(stderr, "penumbra_bench_posing: cannot make a temporary file\n");
            return 1;
        }
        close(fd);
        std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(c.glb.data()), std::streamsize(c.glb.size()));
        auto player = GltfPlayer::open(path);
        std::remove(path);
        if (!player) {
            std::fprintf(stderr, "penumbra_bench_posing: %s\n", player.error().describe().c_str());
            return 1;
        }
        auto pose = [&](double t) -> Result<Scene> {
            auto g = (*player)->at(t, 0);
            if (!g) return penumbra::Unexpected(g.error());
            test::addBox(g->scene, {0, -0.05, 0}, {6, 0.1, 6}, {0.8f, 0.8f, 0.8f}, true);
            g->scene.lights = {test::sunFromElevation(50.0, 30.0)};
            g->scene.cameras = {test::lookAt({3, 2.5, 4}, {0, 1, 0}, 0.1, 30.0)};
            return std::move(g->scene);
        };
        auto first = pose(0.0);
        if (!first) {
            std::fprintf(stderr, "penumbra_bench_posing: %s\n", first.error().describe().c_str());
            return 1;
        }
        auto fr = tools::FrameRenderer::create(**dev, *first, 320, 180, false, false);
        if (!fr) {
            std::fprintf(stderr, "penumbra_bench_posing: %s\n", fr.error().describe().c_str());
            return 1;
        }
        std::vector<double> poseMs, uploadMs;
        for (uint32_t f = 1; f <= frames; ++f) {
            const auto t0 = std::chrono::steady_clock::now();
            auto posed = pose(double(f) / double(frames + 1));
            const auto t1 = std::chrono::steady_clock::now();
            if (!posed || !(*fr)->uploadScene(*posed)) {
                std::fprintf(stderr, "penumbra_bench_posing: a pose or its upload failed\n");
                return 1;
            }
            const auto t2 = std::chrono::steady_clock::now();
            poseMs.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
            uploadMs.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
        }
        // The GPU way: the bind pose and the joints' matrices at t = 0.5 (the bend halfway).
        const glm::dmat4 clip = glm::perspectiveRH_ZO(1.0, 1.0, 0.5, 10.0) * glm::lookAtRH(glm::dvec3(0, 5, 0.01), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
        const glm::dmat4 joint1 = glm::translate(glm::dmat4(1.0), {0.0, 1.0, 0.0}) *
                                  glm::mat4_cast(glm::angleAxis(glm::radians(30.0), glm::dvec3(0, 0, 1))) *
                                  glm::translate(glm::dmat4(1.0), {0.0, -1.0, 0.0});
        const glm::dmat4 clipFromBind[2] = {clip, clip * joint1};
        std::vector<double> posed, skinned;
        for (int round = 0; round < 3; ++round) {
            posed.push_back(floors.skinnedPass(c.vertices, clipFromBind, false, 2048, frames));
            skinned.push_back(floors.skinnedPass(c.vertices, clipFromBind, true, 2048, frames));
        }
        const double p = median(poseMs), u = median(uploadMs), a = median(posed), b = median(skinned);
        std::printf("%8zu  %13.2f  %15.2f  %27.2f  %10.2f  %24.2f\n", c.vertices.size(), p, u, a, b, 2.0 * (b - a));
        check(positive(p) && positive(u) && positive(a) && positive(b),
              std::to_string(c.vertices.size()) + " skinned vertices: pose " + std::to_string(p) + " ms, upload " + std::to_string(u) +
                  " ms, floors " + std::to_string(a) + " and " + std::to_string(b) + " ms");
    }
    bench::checkValidation("penumbra_bench_posing", **dev);
    if (bench::failures()) std::fprintf(stderr, "penumbra_bench_posing: %d check(s) failed\n", bench::failures());
    return bench::failures() ? 1 : 0;
}
