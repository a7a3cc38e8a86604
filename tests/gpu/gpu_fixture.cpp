#include "gpu_fixture.h"

#include <cstdio>
#include <cstdlib>
#include <memory>

namespace penumbra::test {

namespace {
std::unique_ptr<StandaloneDevice> g_device;
}

StandaloneDevice& device() { return *g_device; }

std::string outDir() {
    const char* dir = std::getenv("PENUMBRA_TEST_OUT");
    return dir && *dir ? dir : "/tmp";
}

}  // namespace penumbra::test

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    // Test discovery (--gtest_list_tests) needs no device.
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]).rfind("--gtest_list_tests", 0) == 0) return RUN_ALL_TESTS();
    penumbra::StandaloneOptions options;
    options.validate = true;
    options.synchronizationValidation = true;
    auto device = penumbra::StandaloneDevice::create(options);
    if (!device) {
        std::fprintf(stderr, "cannot create the test device: %s\n", device.error().describe().c_str());
        return 1;
    }
    penumbra::test::g_device = std::move(*device);
    std::printf("GPU tests on %s\n", penumbra::test::g_device->context().caps().deviceName.c_str());
    const int result = RUN_ALL_TESTS();
    penumbra::test::g_device.reset();
    return result;
}
