# Penumbra's libraries, one CMake component each (docs/embedding.md, "Building against Penumbra"):
#   penumbra::penumbra    the core: context, render graph, shadow planning, the light pass,
#                         planar math, the Vulkan helpers and the GLSL include. Needs Vulkan's
#                         headers and GLM only.
#   penumbra::forward     Penumbra's own forward renderer and the built-in sample scenes.
#   penumbra::gltf        glTF input (tinygltf, stb_image).
#   penumbra::dump        EXR dumps, atomic file output, GraphDump (OpenEXR).
#   penumbra::standalone  a headless device for tools, samples and tests (the Vulkan loader).
# What a host sees is C++20 with no compile definitions: Penumbra's sources build as C++23 with
# VK_NO_PROTOTYPES (they call Vulkan only through the host's vkGetInstanceProcAddr) and spell
# GLM's conventions out (glm::perspectiveRH_ZO ...), so nothing leaks into the host's files.

# penumbra_library(NAME EXPORT_NAME SOURCES...): a static, position-independent library with the
# project's warnings, C++20 in its interface and C++23 inside.
function(penumbra_library name export_name)
  add_library(${name} ${ARGN})
  add_library(penumbra::${export_name} ALIAS ${name})
  target_compile_features(${name} PUBLIC cxx_std_20)
  set_target_properties(${name} PROPERTIES CXX_STANDARD 23 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
                                           POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${export_name})
  target_compile_definitions(${name} PRIVATE VK_NO_PROTOTYPES)
  penumbra_set_warnings(${name})
endfunction()

penumbra_library(penumbra penumbra
  src/result.cpp
  src/vulkan_functions.cpp
  src/context.cpp
  src/resources.cpp
  src/timing.cpp
  src/graph.cpp
  src/graph_uses.cpp
  src/graph_execute.cpp
  src/graph_debug.cpp
  src/pipelines.cpp
  src/shaders.cpp
  src/scene.cpp
  src/planar.cpp
  src/planar_receivers.cpp
  src/shadow_plan.cpp
  src/shadow_pass.cpp
  src/shadow_pass_atlas.cpp
  src/shadow_pass_virtual.cpp
  src/shadow_atlas.cpp
  src/virtual_shadow.cpp
)
target_include_directories(penumbra
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(penumbra PUBLIC Vulkan::Headers glm::glm)
add_dependencies(penumbra penumbra_core_shaders)
# The GLSL a host's shaders include (penumbra_shadow.glsl and the C++/GLSL shared header): the
# target property PENUMBRA_GLSL_INCLUDE_DIRS, read by penumbra_add_glsl() (cmake/PenumbraGlsl.cmake).
# Here the source tree's folders; penumbraConfig.cmake sets the installed ones.
set_target_properties(penumbra PROPERTIES
  PENUMBRA_GLSL_INCLUDE_DIRS "${PROJECT_SOURCE_DIR}/shaders/include;${CMAKE_CURRENT_SOURCE_DIR}/include")

penumbra_library(penumbra_forward forward src/forward.cpp src/forward_draw.cpp src/forward_lights.cpp src/forward_resources.cpp src/forward_motion.cpp src/forward_pipelines.cpp src/forward_planar.cpp src/forward_shaders.cpp src/forward_virtual.cpp src/forward_upload.cpp
                 src/scene_builtin.cpp)
# meshoptimizer (Debian's libmeshoptimizer-dev) orders the merged casters' indices for the light pass.
find_package(meshoptimizer REQUIRED CONFIG)
target_link_libraries(penumbra_forward PUBLIC penumbra PRIVATE meshoptimizer::meshoptimizer)
target_include_directories(penumbra_forward PRIVATE ${PROJECT_BINARY_DIR}/generated)
add_dependencies(penumbra_forward penumbra_forward_shaders)

penumbra_library(penumbra_standalone standalone src/standalone.cpp)
target_link_libraries(penumbra_standalone PUBLIC penumbra PRIVATE Vulkan::Vulkan)
# standalone.cpp is the one file that calls the loader directly.
set_source_files_properties(src/standalone.cpp PROPERTIES COMPILE_OPTIONS "-UVK_NO_PROTOTYPES")

set(penumbra_components forward standalone)
if(PENUMBRA_GLTF)
  # nlohmann_json is header-only and used inside gltf_guard.cpp alone: not part of the package.
  # stb_image decodes textures with the pixel cap checked first (Debian's libstb).
  find_package(nlohmann_json REQUIRED CONFIG)
  find_library(PENUMBRA_STB_LIBRARY stb REQUIRED)
  find_path(PENUMBRA_STB_INCLUDE stb/stb_image.h REQUIRED)
  penumbra_library(penumbra_gltf gltf src/gltf.cpp src/gltf_guard.cpp src/gltf_pose.cpp)
  target_include_directories(penumbra_gltf PRIVATE ${PENUMBRA_STB_INCLUDE})
  target_link_libraries(penumbra_gltf PUBLIC penumbra
                        PRIVATE TinyGLTF::TinyGLTF ${PENUMBRA_STB_LIBRARY} $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  list(APPEND penumbra_components gltf)
endif()

if(PENUMBRA_DUMP)
  find_package(OpenEXR REQUIRED CONFIG)
  penumbra_library(penumbra_dump dump src/dump.cpp src/dump_exr.cpp src/dump_files.cpp)
  target_link_libraries(penumbra_dump PUBLIC penumbra PRIVATE OpenEXR::OpenEXR)
  list(APPEND penumbra_components dump)
endif()

# ---- Install: headers, the GLSL include, one export set per component, config and version ----
include(CMakePackageConfigHelpers)
install(DIRECTORY include/penumbra DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_common.glsl ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_shadow.glsl
              ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_shadow_types.glsl ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_lights.glsl
              ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_atlas.glsl ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_moments.glsl
              ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_virtual.glsl
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/penumbra/glsl)
set(penumbra_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/penumbra)
install(TARGETS penumbra EXPORT penumbraCoreTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT penumbraCoreTargets NAMESPACE penumbra:: DESTINATION ${penumbra_cmake_dir})
foreach(component IN LISTS penumbra_components)
  install(TARGETS penumbra_${component} EXPORT penumbra_${component}Targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT penumbra_${component}Targets NAMESPACE penumbra:: DESTINATION ${penumbra_cmake_dir})
endforeach()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/penumbraConfig.cmake.in
  ${PROJECT_BINARY_DIR}/penumbraConfig.cmake INSTALL_DESTINATION ${penumbra_cmake_dir} PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/penumbraConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/penumbraConfig.cmake ${PROJECT_BINARY_DIR}/penumbraConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/PenumbraGlsl.cmake
        DESTINATION ${penumbra_cmake_dir})
