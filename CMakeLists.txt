cmake_minimum_required(VERSION 3.25)
project(penumbra VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Vulkan shadow module for game engines")

# Options: few, prefixed PENUMBRA_. Defaults suit a host that add_subdirectory()s us.
option(PENUMBRA_BUILD_TOOLS "Build penumbra-view and the other tools" ${PROJECT_IS_TOP_LEVEL})
option(PENUMBRA_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(PENUMBRA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(PENUMBRA_WERROR "Treat warnings as errors" OFF)
option(PENUMBRA_GLTF "Build penumbra::gltf, the glTF loader (needs tinygltf)" ON)
option(PENUMBRA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(PenumbraWarnings)
include(PenumbraShaders)

find_package(Vulkan 1.3 REQUIRED)
find_package(glm REQUIRED CONFIG)
if(PENUMBRA_GLTF)
  find_package(TinyGLTF REQUIRED CONFIG)
endif()

add_subdirectory(shaders)
add_subdirectory(engine)

if(PENUMBRA_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(PENUMBRA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
