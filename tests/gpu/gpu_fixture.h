// Shared GPU test fixture: one standalone device (lavapipe in CI) with VK_LAYER_KHRONOS_validation
// and synchronization validation on. Any validation message fails the test that produced it.
#pragma once

#include <penumbra/standalone.h>

#include <gtest/gtest.h>

#include <string>

namespace penumbra::test {

StandaloneDevice& device();
std::string outDir();  // $PENUMBRA_TEST_OUT (build tree), or /tmp

class GpuTest : public ::testing::Test {
protected:
    void SetUp() override { device().clearValidationMessages(); }
    void TearDown() override {
        const auto messages = device().validationMessages();
        for (const std::string& m : messages) ADD_FAILURE() << "validation: " << m;
        device().clearValidationMessages();
    }
    const Context& ctx() { return device().context(); }
};

}  // namespace penumbra::test
