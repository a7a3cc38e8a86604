# samples/embed: a minimal host that owns its Vulkan device, geometry, render loop and main-pass
# shader, and uses Penumbra only for the light pass (penumbra::ShadowPass) and penumbra_shadow.glsl.
penumbra_compile_shaders(
  OUT_HEADERS embed_spv
  INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/shaders/include ${PROJECT_SOURCE_DIR}/engine/include
  DEPENDS ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_shadow.glsl ${PROJECT_SOURCE_DIR}/shaders/include/penumbra_shadow_types.glsl
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/host.vert ${CMAKE_CURRENT_SOURCE_DIR}/host.frag)
add_custom_target(embed_shaders DEPENDS ${embed_spv})
add_executable(penumbra-embed-sample main.cpp)
add_dependencies(penumbra-embed-sample embed_shaders)
target_include_directories(penumbra-embed-sample PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(penumbra-embed-sample PRIVATE penumbra::penumbra Vulkan::Vulkan PkgConfig::STB)
# The host calls the loader itself, as a host engine does: Penumbra defines nothing for it.
penumbra_set_warnings(penumbra-embed-sample)
