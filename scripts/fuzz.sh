#!/usr/bin/env bash
# Fuzzes the glTF loader (tests/fuzz/gltf_fuzz.cpp) with libFuzzer + ASan + UBSan for SECONDS
# (default 120), then prints the executions and coverage. Exits non-zero when the fuzzer found a
# crash, leak, out-of-memory or timeout; the inputs are copied to build-fuzz/artifacts/.
#   scripts/fuzz.sh            # 2 minutes (CI)
#   scripts/fuzz.sh 3600       # a longer run before a release or after touching the loader;
#                              # the corpus in build-fuzz/fuzz-corpus grows across runs
#   scripts/fuzz.sh 600 -fork=2 -ignore_crashes=1   # extra arguments go to libFuzzer: keep
#                              # fuzzing past known crashes and collect them all
# Needs clang-14 and its runtimes (Debian 12: clang-14 libclang-rt-14-dev llvm-14, installed by
# scripts/install-deps.sh). FUZZ_CC / FUZZ_CXX pick another clang.
# Builds into build-fuzz (configured once, with only the core, penumbra_gltf and the fuzzer).
set -euo pipefail
cd "$(dirname "$0")/.."

duration="${1:-120}"
shift $(( $# > 0 ? 1 : 0 ))
case "$duration" in ''|*[!0-9]*) echo "usage: scripts/fuzz.sh [SECONDS] [libFuzzer flags...]" >&2; exit 2 ;; esac

build=build-fuzz
fuzzer="$build/bin/penumbra_gltf_fuzz"
corpus="$build/fuzz-corpus"    # scratch corpus: seeds merged in, grows across runs
run_dir="$build/fuzz-run"      # this run's artifacts as libFuzzer writes them
artifacts="$build/artifacts"   # every crash/oom/timeout/leak input kept from all runs
log="$build/fuzz.log"

# ---- build (configure only when build-fuzz is not a fuzz build yet)
if ! grep -qs '^PENUMBRA_FUZZ:BOOL=ON' "$build/CMakeCache.txt"; then
  echo "== configure $build"
  CC="${FUZZ_CC:-clang-14}" CXX="${FUZZ_CXX:-clang++-14}" \
    cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPENUMBRA_FUZZ=ON \
          -DPENUMBRA_BUILD_TOOLS=OFF -DPENUMBRA_BUILD_TESTS=OFF -DPENUMBRA_BUILD_SAMPLES=OFF \
          -DPENUMBRA_BUILD_BENCHMARKS=OFF
fi
echo "== build $fuzzer"
cmake --build "$build" --target penumbra_gltf_fuzz -j "$(nproc)"

# ---- sanitizer settings: symbolized stacks (the sanitizers want a binary named exactly
# llvm-symbolizer: the one beside the compiler, from llvm-14); UBSan already aborts
cxx_real="$(readlink -f "$(grep -Po '^CMAKE_CXX_COMPILER:\w+=\K.*' "$build/CMakeCache.txt")")"
for s in "$(dirname "$cxx_real")/llvm-symbolizer" "$(command -v llvm-symbolizer || true)"; do
  if [ -x "$s" ]; then
    export ASAN_SYMBOLIZER_PATH="$s" UBSAN_SYMBOLIZER_PATH="$s"
    break
  fi
done
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# ---- seeds: the Khronos sample models (as tests/CMakeLists.txt finds them) + the regression files
seeds=(tests/fuzz/corpus)
for dir in "${PENUMBRA_ASSETS_DIR:-}" ../shared/assets/gltf /work/shared/assets/gltf; do
  if [ -n "$dir" ] && [ -d "$dir" ]; then
    tmp_seeds="$build/fuzz-seeds"
    rm -rf "$tmp_seeds" && mkdir -p "$tmp_seeds"
    find "$dir" -maxdepth 2 \( -name '*.glb' -o -name '*.gltf' \) -exec cp {} "$tmp_seeds/" \;
    seeds+=("$tmp_seeds")
    break
  fi
done
[ ${#seeds[@]} -gt 1 ] || echo "fuzz: no sample models found (set PENUMBRA_ASSETS_DIR); seeding from tests/fuzz/corpus only"

common=(-rss_limit_mb=2048 -max_len=1048576 -timeout=10 -dict=tests/fuzz/gltf.dict)
mkdir -p "$corpus" "$artifacts"
rm -rf "$run_dir" && mkdir -p "$run_dir"
# Merging is crash-tolerant: an input that crashes the current loader is left out of the scratch
# corpus (the test suite, not this script, replays tests/fuzz/corpus).
echo "== merge seeds (${seeds[*]}) into $corpus"
"$fuzzer" -merge=1 "${common[@]}" -artifact_prefix="$run_dir/merge-" "$corpus" "${seeds[@]}" \
  > "$build/fuzz-merge.log" 2>&1 || echo "fuzz: merge exited non-zero, see $build/fuzz-merge.log"
rm -f "$run_dir"/merge-*   # crashes of seeds during the merge are not this run's findings

# ---- fuzz
echo "== fuzz for ${duration}s (log: $log)"
set +e
"$fuzzer" "${common[@]}" -max_total_time="$duration" -print_final_stats=1 \
  -artifact_prefix="$run_dir/" "$@" "$corpus" 2>&1 | tee "$log" | grep -E '^(#[0-9]+.*(DONE|pulse)|==[0-9]+== ?ERROR|SUMMARY|stat::)|runtime error'
rc=${PIPESTATUS[0]}
set -e

# ---- report
last=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -n 1 || true)
execs=$(grep -Eo 'stat::number_of_executed_units: +[0-9]+' "$log" | tail -n 1 | grep -Eo '[0-9]+$' || true)
rate=$(grep -Eo 'stat::average_exec_per_sec: +[0-9]+' "$log" | tail -n 1 | grep -Eo '[0-9]+$' || true)
if [ -z "$execs" ]; then   # -fork=N prints no stat:: lines; its last "#N: cov: ... exec/s: R" has them
  execs=$(grep -Eo '^#[0-9]+: cov:' "$log" | tail -n 1 | grep -Eo '[0-9]+' || true)
  rate=$(grep -E '^#[0-9]+: cov:' "$log" | tail -n 1 | grep -Eo 'exec/s: [0-9]+' | grep -Eo '[0-9]+$' || true)
fi
echo "== fuzz: ${execs:-?} executions (${rate:-?}/s), final ${last:-cov: ? ft: ?}, corpus $(find "$corpus" -type f | wc -l) files"

found=()
for f in "$run_dir"/crash-* "$run_dir"/oom-* "$run_dir"/timeout-* "$run_dir"/leak-*; do
  [ -e "$f" ] || continue
  cp "$f" "$artifacts/"
  found+=("$artifacts/$(basename "$f")")
done
if [ ${#found[@]} -gt 0 ] || [ "$rc" -ne 0 ]; then
  echo "== fuzz: FAILED (libFuzzer exit $rc); inputs that crashed, leaked, ran out of memory or timed out:"
  for f in "${found[@]}"; do echo "   $f"; done
  grep -E -m 1 -A 12 '==[0-9]+== ?ERROR|runtime error' "$log" | sed 's/^/   | /' || true
  echo "   Reproduce: $fuzzer <file>   (full log: $log)"
  echo "   After fixing the loader, add each file to tests/fuzz/corpus/ named after its bug class."
  exit 1
fi
echo "== fuzz: no crashes"
