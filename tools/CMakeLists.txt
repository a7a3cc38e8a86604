# Tools and their shared helpers (offscreen rendering, scene input, PNG/EXR/JSON output, argument
# parsing).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET GLOBAL stb)
find_package(OpenEXR REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)

add_executable(penumbra_image_diff common/image_diff.cpp)
target_link_libraries(penumbra_image_diff PRIVATE PkgConfig::STB)
penumbra_set_warnings(penumbra_image_diff)

add_library(penumbra_toolkit STATIC common/offscreen.cpp common/image_io.cpp common/args.cpp
            common/aov_io.cpp common/scene_input.cpp common/cli.cpp common/renderdoc.cpp)
target_include_directories(penumbra_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(penumbra_toolkit PUBLIC penumbra::forward penumbra::standalone penumbra::gltf penumbra::dump
                      PRIVATE PkgConfig::STB nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
penumbra_set_warnings(penumbra_toolkit)

# The CPU ray-cast reference (Embree 3) for tests, benchmarks and the baker.
find_package(embree 3 CONFIG REQUIRED)
add_library(penumbra_reference STATIC reference/reference.cpp reference/frame_check.cpp reference/edges.cpp
            reference/metering.cpp)
target_include_directories(penumbra_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/reference)
target_link_libraries(penumbra_reference PUBLIC penumbra_toolkit PRIVATE embree)
penumbra_set_warnings(penumbra_reference)

# Light-map baking (Embree) and penumbra-bake.
add_library(penumbra_bake STATIC bake/bake.cpp)
target_include_directories(penumbra_bake PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bake)
target_link_libraries(penumbra_bake PUBLIC penumbra_reference)
penumbra_set_warnings(penumbra_bake)
# The interactive window (--window) when GLFW and X11 are there; headless use never needs them.
find_package(glfw3 3.3 CONFIG QUIET)
find_package(X11 QUIET)
add_executable(penumbra-view view/main.cpp)
target_link_libraries(penumbra-view PRIVATE penumbra_toolkit penumbra_reference penumbra_bake)
if(glfw3_FOUND AND X11_FOUND)
  target_sources(penumbra-view PRIVATE view/window.cpp)
  # window.cpp calls the loader's swapchain entry points directly (Vulkan::Vulkan).
  target_link_libraries(penumbra-view PRIVATE glfw X11::X11 Vulkan::Vulkan)
  target_compile_definitions(penumbra-view PRIVATE PENUMBRA_HAVE_WINDOW=1)
  set(PENUMBRA_HAVE_WINDOW ON PARENT_SCOPE)
else()
  message(STATUS "penumbra-view: no GLFW/X11, --window disabled (Debian: libglfw3-dev)")
endif()
penumbra_set_warnings(penumbra-view)
install(TARGETS penumbra-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_library(penumbra_dumpmaps STATIC dump/dump_maps.cpp)
target_include_directories(penumbra_dumpmaps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dump)
target_link_libraries(penumbra_dumpmaps PUBLIC penumbra_toolkit)
penumbra_set_warnings(penumbra_dumpmaps)
add_executable(penumbra-dump dump/main.cpp)
target_link_libraries(penumbra-dump PRIVATE penumbra_dumpmaps)
penumbra_set_warnings(penumbra-dump)
install(TARGETS penumbra-dump RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The benchmarks' floors, and penumbra-bench (the speed/accuracy report, docs/tradeoffs.md).
penumbra_compile_shaders(
  OUT_HEADERS floor_spv
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_depth.vert ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_compare.vert
          ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_compare.frag ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_main.vert
          ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_main.frag ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_instanced.vert
          ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_skinned.vert ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_cascades.vert
          ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_cascades.frag ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_cube.vert
          ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_cube.frag)
add_custom_target(floor_shaders DEPENDS ${floor_spv})
add_library(penumbra_floors STATIC bench/floors.cpp)
add_dependencies(penumbra_floors floor_shaders)
target_include_directories(penumbra_floors PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bench PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(penumbra_floors PUBLIC penumbra_toolkit)
penumbra_set_warnings(penumbra_floors)
add_executable(penumbra-bench bench/main.cpp)
target_link_libraries(penumbra-bench PRIVATE penumbra_floors penumbra_reference nlohmann_json::nlohmann_json)
if(NOT PENUMBRA_ASSETS_DIR)
  set(bench_assets "${PROJECT_SOURCE_DIR}/../shared/assets/gltf")
else()
  set(bench_assets "${PENUMBRA_ASSETS_DIR}")
endif()
target_compile_definitions(penumbra-bench PRIVATE PENUMBRA_ASSETS_DIR="${bench_assets}")
penumbra_set_warnings(penumbra-bench)
install(TARGETS penumbra-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(penumbra-bake bake/main.cpp)
target_link_libraries(penumbra-bake PRIVATE penumbra_bake)
penumbra_set_warnings(penumbra-bake)
install(TARGETS penumbra-bake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
