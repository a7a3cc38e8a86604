# penumbra: the library a host links. penumbra_standalone: the headless device helper for tools,
# samples and tests (the only part that links the Vulkan loader).
add_library(penumbra
  src/result.cpp
  src/vulkan_functions.cpp
  src/context.cpp
  src/resources.cpp
  src/timing.cpp
  src/graph.cpp
  src/graph_uses.cpp
  src/graph_execute.cpp
  src/graph_debug.cpp
  src/shaders.cpp
  src/scene.cpp
  src/scene_builtin.cpp
  src/planar.cpp
  src/shadow_plan.cpp
  src/shadow_pass.cpp
  src/forward.cpp
  src/forward_planar.cpp
  src/forward_pipelines.cpp
)
add_library(penumbra::penumbra ALIAS penumbra)
target_compile_features(penumbra PUBLIC cxx_std_23)
target_compile_definitions(penumbra PUBLIC VK_NO_PROTOTYPES GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
target_include_directories(penumbra
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(penumbra PUBLIC Vulkan::Headers glm::glm)
add_dependencies(penumbra penumbra_shaders)
set_target_properties(penumbra PROPERTIES POSITION_INDEPENDENT_CODE ON)
penumbra_set_warnings(penumbra)

add_library(penumbra_standalone src/standalone.cpp)
add_library(penumbra::standalone ALIAS penumbra_standalone)
target_link_libraries(penumbra_standalone PUBLIC penumbra PRIVATE Vulkan::Vulkan)
# standalone.cpp calls the loader directly, so it needs the prototypes back.
set_source_files_properties(src/standalone.cpp PROPERTIES COMPILE_OPTIONS "-UVK_NO_PROTOTYPES")
set_target_properties(penumbra_standalone PROPERTIES POSITION_INDEPENDENT_CODE ON)
penumbra_set_warnings(penumbra_standalone)

# penumbra_gltf: glTF input for tools, samples and hosts that want it; the core never links tinygltf.
if(PENUMBRA_GLTF)
  add_library(penumbra_gltf src/gltf.cpp src/gltf_guard.cpp)
  add_library(penumbra::gltf ALIAS penumbra_gltf)
  # nlohmann_json is header-only and used inside gltf_guard.cpp alone: not part of the package.
  # stb_image decodes textures with the pixel cap checked first (Debian's libstb).
  find_package(nlohmann_json REQUIRED CONFIG)
  find_library(PENUMBRA_STB_LIBRARY stb REQUIRED)
  find_path(PENUMBRA_STB_INCLUDE stb/stb_image.h REQUIRED)
  target_include_directories(penumbra_gltf PRIVATE ${PENUMBRA_STB_INCLUDE})
  target_link_libraries(penumbra_gltf PUBLIC penumbra
                        PRIVATE TinyGLTF::TinyGLTF ${PENUMBRA_STB_LIBRARY} $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  set_target_properties(penumbra_gltf PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME gltf)
  penumbra_set_warnings(penumbra_gltf)
  set(penumbra_gltf_target penumbra_gltf)
endif()

# penumbra_dump: EXR output, atomic files and GraphDump (links OpenEXR; the core does not).
find_package(OpenEXR REQUIRED CONFIG)
add_library(penumbra_dump src/dump.cpp src/dump_exr.cpp src/dump_files.cpp)
add_library(penumbra::dump ALIAS penumbra_dump)
target_link_libraries(penumbra_dump PUBLIC penumbra PRIVATE OpenEXR::OpenEXR)
set_target_properties(penumbra_dump PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME dump)
penumbra_set_warnings(penumbra_dump)

# ---- Install: headers, the GLSL include, targets, config and version files ----
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY include/penumbra DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_common.glsl ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_shadow.glsl ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_shadow_types.glsl
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/penumbra/glsl)
install(TARGETS penumbra penumbra_standalone penumbra_dump ${penumbra_gltf_target} EXPORT penumbraTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set_target_properties(penumbra_standalone PROPERTIES EXPORT_NAME standalone)
install(EXPORT penumbraTargets NAMESPACE penumbra:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/penumbra)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/penumbraConfig.cmake.in
  ${PROJECT_BINARY_DIR}/penumbraConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/penumbra)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/penumbraConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/penumbraConfig.cmake ${PROJECT_BINARY_DIR}/penumbraConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/penumbra)
