# Every shader is compiled at build time and embedded into the library (engine/src/shaders.cpp).
set(PENUMBRA_SHADER_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/lit.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/lit.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadow2d.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadowcube.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/lit_aov.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadow2d_aov.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadowcube_aov.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/depth.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/planar.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/planar_mask.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/depth_masked.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/depth_masked.frag
)
penumbra_compile_shaders(
  OUT_HEADERS spv_headers
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/engine/include
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_common.glsl ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_shadow.glsl ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_shadow_types.glsl ${CMAKE_CURRENT_SOURCE_DIR}/lit.frag.glsl ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_planar.glsl
          ${PROJECT_SOURCE_DIR}/engine/include/penumbra/shader_interface.h
  SOURCES ${PENUMBRA_SHADER_SOURCES})
add_custom_target(penumbra_shaders DEPENDS ${spv_headers})
