# libFuzzer targets (PENUMBRA_FUZZ=ON). scripts/fuzz.sh configures, builds and runs them.
#
# Instrumentation: the fuzz target itself gets -fsanitize=fuzzer,address,undefined (libFuzzer's
# main plus the sanitizer runtimes); the libraries it exercises, penumbra_gltf and the core
# penumbra, get -fsanitize=fuzzer-no-link,address,undefined (coverage counters and checks, no
# main). They are set here, per target, rather than through CMAKE_CXX_FLAGS so that a plain
# `cmake -DPENUMBRA_FUZZ=ON` gives a correct build whatever the configure line, and nothing else
# in the tree is touched. target_compile_options() on a target from a sibling directory works
# (the targets are defined before this directory is added). tinygltf itself is Debian's prebuilt
# libtinygltf.so and stays uninstrumented: ASan still catches its out-of-bounds memcpy/memmove
# and stack overflows through the interceptors, but libFuzzer gets no coverage from inside it.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PENUMBRA_FUZZ needs Clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}. "
    "Configure a fresh build directory with CC=clang-14 CXX=clang++-14 "
    "(apt-get install clang-14 libclang-rt-14-dev llvm-14), or run scripts/fuzz.sh.")
endif()
if(NOT PENUMBRA_GLTF)
  message(FATAL_ERROR "PENUMBRA_FUZZ fuzzes the glTF loader: configure with PENUMBRA_GLTF=ON.")
endif()

# The libFuzzer and sanitizer runtimes are a separate package from the compiler.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer,address,undefined)
check_cxx_source_compiles("#include <cstddef>
#include <cstdint>
extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }" PENUMBRA_FUZZ_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(NOT PENUMBRA_FUZZ_HAVE_LIBFUZZER)
  message(FATAL_ERROR "Clang ${CMAKE_CXX_COMPILER_VERSION} cannot link -fsanitize=fuzzer,address,undefined: "
    "install its runtimes (clang-14: apt-get install libclang-rt-14-dev).")
endif()

# UBSan findings abort (so libFuzzer saves the input) instead of printing and carrying on.
set(penumbra_fuzz_common -fno-omit-frame-pointer -fno-sanitize-recover=all)
foreach(lib penumbra penumbra_gltf)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined ${penumbra_fuzz_common})
  # Only matters with BUILD_SHARED_LIBS=ON; a static library is never linked on its own.
  target_link_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endforeach()

add_executable(penumbra_gltf_fuzz gltf_fuzz.cpp)
target_link_libraries(penumbra_gltf_fuzz PRIVATE penumbra::gltf)
target_compile_options(penumbra_gltf_fuzz PRIVATE -fsanitize=fuzzer,address,undefined ${penumbra_fuzz_common})
target_link_options(penumbra_gltf_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
penumbra_set_warnings(penumbra_gltf_fuzz)
