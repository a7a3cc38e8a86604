// Shared by the glTF loader's tests (gltf_test.cpp, gltf_pose_test.cpp): load a file built in
// memory, compare points, and expect an error that names its problem and the input.
#pragma once

#include "gltf_builder.h"

#include <penumbra/gltf.h>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace penumbra::test {

inline Result<GltfScene> load(const GltfBuilder& b, const std::string& name = "test.glb") {
    const std::vector<uint8_t> bytes = b.glb();
    return loadGltfFromMemory(bytes, name);
}

inline void expectNear(const glm::dvec3& a, const glm::dvec3& b, double tol, const char* what) {
    EXPECT_NEAR(a.x, b.x, tol) << what;
    EXPECT_NEAR(a.y, b.y, tol) << what;
    EXPECT_NEAR(a.z, b.z, tol) << what;
}

inline void expectError(const Result<GltfScene>& r, const std::string& needle) {
    ASSERT_FALSE(r) << "expected an error mentioning '" << needle << "'";
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("test.glb"), std::string::npos) << "the message names the input: " << r.error().message;
}

}  // namespace penumbra::test
