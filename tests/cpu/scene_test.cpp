// CPU tests of scene geometry and camera conventions against hand-computed values.
#include <penumbra/forward.h>
#include <penumbra/scene.h>

#include <gtest/gtest.h>

using namespace penumbra;

TEST(Geometry, BoxTrianglesWindCounterClockwiseAroundTheirNormals) {
    const Mesh box = makeBox({0.5f, 1.0f, 2.0f});
    ASSERT_EQ(box.indices.size(), 36u);
    for (size_t t = 0; t < box.indices.size(); t += 3) {
        const glm::vec3 a = box.positions[box.indices[t]], b = box.positions[box.indices[t + 1]],
                        c = box.positions[box.indices[t + 2]];
        const glm::vec3 n = box.normals[box.indices[t]];
        EXPECT_GT(glm::dot(glm::cross(b - a, c - a), n), 0.0f) << "triangle " << t / 3;
        // Every vertex of a face lies on the face plane |p . n| = half extent along n.
        EXPECT_NEAR(std::abs(glm::dot(a, n)), std::abs(glm::dot(glm::vec3(0.5f, 1.0f, 2.0f), glm::abs(n))), 1e-6f);
    }
}

TEST(Geometry, SphereFacesOutward) {
    const Mesh s = makeSphere(2.0f, 16, 8);
    for (size_t t = 0; t < s.indices.size(); t += 3) {
        const glm::vec3 a = s.positions[s.indices[t]], b = s.positions[s.indices[t + 1]], c = s.positions[s.indices[t + 2]];
        const glm::vec3 n = glm::cross(b - a, c - a);
        if (glm::length(n) < 1e-9f) continue;  // degenerate pole triangles
        EXPECT_GT(glm::dot(n, a + b + c), 0.0f);
    }
}

TEST(Camera, ProjectionMapsToVulkanClipSpace) {
    Camera cam;
    cam.position = {0, 0, 0};
    cam.target = {0, 0, -1};
    cam.znear = 0.5;
    cam.zfar = 10.0;
    cam.yfov = 1.0;
    const glm::dmat4 clip = projectionMatrix(cam, 2.0) * viewMatrix(cam);
    auto ndc = [&](glm::dvec3 p) {
        const glm::dvec4 c = clip * glm::dvec4(p, 1.0);
        return glm::dvec3(c) / c.w;
    };
    EXPECT_NEAR(ndc({0, 0, -0.5}).z, 0.0, 1e-12);   // near plane -> depth 0
    EXPECT_NEAR(ndc({0, 0, -10}).z, 1.0, 1e-12);    // far plane -> depth 1
    // A point above the axis lands in the top half: Vulkan's y points down.
    const double h = std::tan(0.5) * 2.0;           // half-height at distance 2
    EXPECT_NEAR(ndc({0, h, -2}).y, -1.0, 1e-12);
    EXPECT_NEAR(ndc({2 * h, 0, -2}).x, 1.0, 1e-12); // aspect 2
}
