# Every shader is compiled at build time and embedded: the light pass's (and the moment pass's,
# the full-screen triangle both use, and the virtual shadow map's compute passes) into the core
# (engine/src/shaders.cpp), the forward renderer's into penumbra_forward
# (engine/src/forward_shaders.cpp).
set(penumbra_glsl_includes
  ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_common.glsl ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_shadow.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_shadow_types.glsl ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_planar.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_lights.glsl ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_atlas.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_moments.glsl ${CMAKE_CURRENT_SOURCE_DIR}/include/penumbra_virtual.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/depth.vert.glsl ${CMAKE_CURRENT_SOURCE_DIR}/depth_masked.vert.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/lit.frag.glsl ${CMAKE_CURRENT_SOURCE_DIR}/lit.vert.glsl ${CMAKE_CURRENT_SOURCE_DIR}/lit_clustered.frag.glsl ${PROJECT_SOURCE_DIR}/engine/include/penumbra/shader_interface.h)
set(penumbra_glsl_dirs ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/engine/include)

penumbra_compile_shaders(
  OUT_HEADERS core_spv
  INCLUDE_DIRS ${penumbra_glsl_dirs}
  DEPENDS ${penumbra_glsl_includes}
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/depth.vert ${CMAKE_CURRENT_SOURCE_DIR}/depth_masked.vert
          ${CMAKE_CURRENT_SOURCE_DIR}/depth_instanced.vert ${CMAKE_CURRENT_SOURCE_DIR}/depth_masked_instanced.vert
          ${CMAKE_CURRENT_SOURCE_DIR}/depth_masked.frag ${CMAKE_CURRENT_SOURCE_DIR}/fullscreen.vert
          ${CMAKE_CURRENT_SOURCE_DIR}/moments_rows.frag ${CMAKE_CURRENT_SOURCE_DIR}/moments_columns.frag
          ${CMAKE_CURRENT_SOURCE_DIR}/virtual_mark.comp ${CMAKE_CURRENT_SOURCE_DIR}/virtual_mask.comp)
add_custom_target(penumbra_core_shaders DEPENDS ${core_spv})

# Measurement only: a bit set of main-pass features compiled out (PENUMBRA_MEASURE_SKIP in
# lit.frag.glsl and penumbra_shadow.glsl), so scripts/measure-main-pass.sh can time what each
# costs (docs/shadow-maps.md, "Where the main pass's time goes"). 0, the default, removes nothing;
# any other value renders wrong images on purpose.
set(PENUMBRA_MEASURE_SKIP 0 CACHE STRING "measurement only: main-pass features compiled out (bit set, 0: none)")
penumbra_compile_shaders(
  OUT_HEADERS forward_spv
  DEFINES PENUMBRA_MEASURE_SKIP=${PENUMBRA_MEASURE_SKIP}
  INCLUDE_DIRS ${penumbra_glsl_dirs}
  DEPENDS ${penumbra_glsl_includes}
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/lit.vert ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadow2d.vert ${CMAKE_CURRENT_SOURCE_DIR}/lit.frag
          ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadow2d.frag ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadowcube.frag
          ${CMAKE_CURRENT_SOURCE_DIR}/lit_aov.frag ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadow2d_aov.frag
          ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadowcube_aov.frag ${CMAKE_CURRENT_SOURCE_DIR}/planar.vert
          ${CMAKE_CURRENT_SOURCE_DIR}/planar_mask.frag
          ${CMAKE_CURRENT_SOURCE_DIR}/tonemap.frag ${CMAKE_CURRENT_SOURCE_DIR}/lit_clustered.frag
          ${CMAKE_CURRENT_SOURCE_DIR}/lit_clustered_aov.frag ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadowvirtual.frag
          ${CMAKE_CURRENT_SOURCE_DIR}/lit_shadowvirtual_aov.frag)
add_custom_target(penumbra_forward_shaders DEPENDS ${forward_spv})
