#!/usr/bin/env bash
# Installs what is missing, builds (warnings as errors), runs every test with ctest (the lavapipe
# GPU tests included), then rebuilds with AddressSanitizer + UndefinedBehaviorSanitizer and runs
# the tests again, then fuzzes the glTF loader for two minutes (scripts/fuzz.sh). Exits non-zero on
# any failure.
#   PENUMBRA_SKIP_SANITIZE=1  skip the sanitizer pass
#   PENUMBRA_SKIP_FUZZ=1      skip the fuzzer
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh

# lavapipe (and the loader) want a runtime dir; CI machines may not have one.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
jobs="$(nproc)"

echo "== build (Release, -Werror)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPENUMBRA_WERROR=ON
cmake --build build -j "$jobs"
echo "== dependency check (every package the build and tests use comes from install-deps.sh)"
scripts/check-deps.sh build
echo "== tests"
ctest --test-dir build --output-on-failure -j "$jobs"

if [ "${PENUMBRA_SKIP_SANITIZE:-0}" != "1" ]; then
  echo "== build (ASan + UBSan)"
  cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Debug -DPENUMBRA_WERROR=ON \
        -DPENUMBRA_SANITIZE=ON -DPENUMBRA_BUILD_BENCHMARKS=OFF
  cmake --build build-sanitize -j "$jobs"
  echo "== tests under sanitizers (CPU tests with leak checks; GPU tests without: the Mesa driver"
  echo "   keeps process-lifetime allocations that LeakSanitizer would report)"
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-sanitize --output-on-failure -j "$jobs" -L cpu
  # "slow": tests whose cost under the sanitizers is out of proportion to the code they reach
  # (tests/CMakeLists.txt says which and why); they run in the Release pass above.
  ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-sanitize --output-on-failure -j "$jobs" -L gpu -LE slow
fi
if [ "${PENUMBRA_SKIP_FUZZ:-0}" != "1" ]; then
  echo "== fuzz the glTF loader (libFuzzer + ASan + UBSan, clang-14, 120 s)"
  scripts/fuzz.sh 120
  scripts/check-deps.sh build-fuzz
fi
echo "== all tests passed"
