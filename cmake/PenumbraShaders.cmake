# Build-time shader compilation: GLSL 4.60 -> SPIR-V (glslangValidator) -> spirv-val ->
# a generated C++ header holding the words, so the library never looks up a file at run time.
# SPIR-V only ever lives in the build tree.

find_program(PENUMBRA_GLSLANG glslangValidator REQUIRED)
find_program(PENUMBRA_SPIRV_VAL spirv-val REQUIRED)

# penumbra_compile_shaders(OUT_HEADERS <var> INCLUDE_DIRS <dirs> DEPENDS <shared headers>
#                          SOURCES <files>)
# For each shaders/foo.frag it makes <build>/generated/spv/foo_frag.h with
#   inline constexpr uint32_t foo_frag_spv[] = {...};
function(penumbra_compile_shaders)
  cmake_parse_arguments(ARG "" "OUT_HEADERS" "INCLUDE_DIRS;DEPENDS;SOURCES" ${ARGN})
  set(out_dir ${PROJECT_BINARY_DIR}/generated/spv)
  file(MAKE_DIRECTORY ${out_dir})
  set(include_flags "")
  foreach(dir IN LISTS ARG_INCLUDE_DIRS)
    list(APPEND include_flags -I${dir})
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
      COMMAND ${PENUMBRA_GLSLANG} -V --target-env vulkan1.3 ${include_flags} -o ${spv} ${abs}
      COMMAND ${PENUMBRA_SPIRV_VAL} --target-env vulkan1.3 ${spv}
      COMMAND ${CMAKE_COMMAND} -DSPV=${spv} -DHDR=${hdr} -DIDENT=${ident}
              -P ${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake
      DEPENDS ${abs} ${ARG_DEPENDS} ${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake
      COMMENT "Compiling shader ${name}"
      VERBATIM)
    list(APPEND headers ${hdr})
  endforeach()
  set(${ARG_OUT_HEADERS} ${headers} PARENT_SCOPE)
endfunction()
