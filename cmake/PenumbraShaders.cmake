# Build-time shader compilation: GLSL 4.60 -> SPIR-V (glslangValidator) -> spirv-val ->
# a generated C++ header holding the words, so the library never looks up a file at run time.
# SPIR-V only ever lives in the build tree.
# Target environment Vulkan 1.2 (SPIR-V 1.5): the oldest version Penumbra runs at
# (docs/embedding.md, "Vulkan 1.2 devices"); a 1.2 device need not accept SPIR-V 1.6, and a 1.3
# device accepts 1.5. One set of modules serves both.

find_program(PENUMBRA_GLSLANG glslangValidator REQUIRED)
find_program(PENUMBRA_SPIRV_VAL spirv-val REQUIRED)

# penumbra_compile_shaders(OUT_HEADERS <var> INCLUDE_DIRS <dirs> DEPENDS <shared headers>
#                          SOURCES <files> [DEFINES <NAME=VALUE ...>])
# For each shaders/foo.frag it makes <build>/generated/spv/foo_frag.h with
#   inline constexpr uint32_t foo_frag_spv[] = {...};
function(penumbra_compile_shaders)
  cmake_parse_arguments(ARG "" "OUT_HEADERS" "INCLUDE_DIRS;DEPENDS;SOURCES;DEFINES" ${ARGN})
  set(target_env vulkan1.2)
  set(out_dir ${PROJECT_BINARY_DIR}/generated/spv)
  file(MAKE_DIRECTORY ${out_dir})
  set(include_flags "")
  foreach(dir IN LISTS ARG_INCLUDE_DIRS)
    list(APPEND include_flags -I${dir})
  endforeach()
  foreach(def IN LISTS ARG_DEFINES)
    list(APPEND include_flags -D${def})
  endforeach()
  set(headers "")
  foreach(src IN LISTS ARG_SOURCES)
    get_filename_component(abs ${src} ABSOLUTE)
    get_filename_component(name ${src} NAME)
    string(REPLACE "." "_" ident ${name})
    set(spv ${out_dir}/${ident}.spv)
    set(hdr ${out_dir}/${ident}.h)
    add_custom_command(
      OUTPUT ${hdr}
      COMMAND ${PENUMBRA_GLSLANG} -V --target-env ${target_env} ${include_flags} -o ${spv} ${abs}
      COMMAND ${PENUMBRA_SPIRV_VAL} --target-env ${target_env} ${spv}
      COMMAND ${CMAKE_COMMAND} -DSPV=${spv} -DHDR=${hdr} -DIDENT=${ident}
              -P ${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake
      DEPENDS ${abs} ${ARG_DEPENDS} ${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake
      COMMENT "Compiling shader ${name}"
      VERBATIM)
    list(APPEND headers ${hdr})
  endforeach()
  set(${ARG_OUT_HEADERS} ${headers} PARENT_SCOPE)
endfunction()
