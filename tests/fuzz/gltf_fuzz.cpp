// libFuzzer target for the glTF loader: feeds arbitrary bytes (JSON .gltf or binary .glb) to
// penumbra::loadGltfFromMemory. The loader must never crash, abort, hang, leak or allocate
// without bound on any input; returning an error (Errc::ParseError ...) is the expected outcome
// for malformed input. ASan, UBSan and LeakSanitizer turn any violation into a saved crash input.
//
// baseDir is empty, so no external file is ever opened: URIs to .bin or images must fail cleanly.
//
// Run it with scripts/fuzz.sh [SECONDS] (builds build-fuzz, seeds the corpus, applies the
// dictionary and limits). By hand, after a build:
//   build-fuzz/bin/penumbra_gltf_fuzz -dict=tests/fuzz/gltf.dict -max_len=1048576 \
//       -rss_limit_mb=2048 -timeout=10 build-fuzz/fuzz-corpus
// Reproduce one input: build-fuzz/bin/penumbra_gltf_fuzz tests/fuzz/corpus/<file>
#include <penumbra/gltf.h>

#include <cstddef>
#include <cstdint>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // A Scene or an Error: both are fine. The result is built and destroyed inside this call, so
    // ASan and LeakSanitizer check the loader's whole lifetime for this input.
    const auto result = penumbra::loadGltfFromMemory(std::span<const uint8_t>(data, size), "fuzz-input");
    (void)result;
    return 0;
}
