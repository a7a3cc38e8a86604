# penumbra_add_glsl(<target> SOURCES <file>... [INCLUDE_DIRS <dir>...] [DEFINES <NAME=VALUE>...]
#                   [OUTPUT_DIR <dir>] [OUT_SPIRV <var>])
# Compiles a host's GLSL shaders to SPIR-V at build time against Penumbra's GLSL include
# (penumbra_shadow.glsl, penumbra/shader_interface.h: the target property
# PENUMBRA_GLSL_INCLUDE_DIRS of penumbra::penumbra), validates them with spirv-val when it is
# installed, and makes <target> depend on the result. Each foo.frag becomes OUTPUT_DIR/foo.frag.spv
# (default ${CMAKE_CURRENT_BINARY_DIR}/spv); OUT_SPIRV names a variable that receives the list.
# DEFINES override the GLSL contract's #defines (PENUMBRA_SET, PENUMBRA_BINDING_*, ...).
# Works from an installed package (find_package(penumbra)) and from add_subdirectory().
include_guard(GLOBAL)

function(penumbra_add_glsl target)
  cmake_parse_arguments(ARG "" "OUTPUT_DIR;OUT_SPIRV" "SOURCES;INCLUDE_DIRS;DEFINES" ${ARGN})
  if(NOT TARGET penumbra::penumbra)
    message(FATAL_ERROR "penumbra_add_glsl: penumbra::penumbra is not defined (find_package(penumbra) first)")
  endif()
  find_program(PENUMBRA_GLSLANG_VALIDATOR glslangValidator REQUIRED)
  find_program(PENUMBRA_SPIRV_VAL_TOOL spirv-val)
  get_target_property(penumbra_dirs penumbra::penumbra PENUMBRA_GLSL_INCLUDE_DIRS)
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/spv)
  endif()
  file(MAKE_DIRECTORY ${ARG_OUTPUT_DIR})
  set(flags "")
  foreach(dir IN LISTS penumbra_dirs ARG_INCLUDE_DIRS)
    list(APPEND flags -I${dir})
  endforeach()
  foreach(def IN LISTS ARG_DEFINES)
    list(APPEND flags -D${def})
  endforeach()
  file(GLOB penumbra_glsl_headers ${penumbra_dirs}/*.glsl)
  set(outputs "")
  foreach(src IN LISTS ARG_SOURCES)
    get_filename_component(abs ${src} ABSOLUTE)
    get_filename_component(name ${src} NAME)
    set(spv ${ARG_OUTPUT_DIR}/${name}.spv)
    set(validate "")
    if(PENUMBRA_SPIRV_VAL_TOOL)
      set(validate COMMAND ${PENUMBRA_SPIRV_VAL_TOOL} --target-env vulkan1.2 ${spv})
    endif()
    add_custom_command(OUTPUT ${spv}
      COMMAND ${PENUMBRA_GLSLANG_VALIDATOR} -V --target-env vulkan1.2 ${flags} -o ${spv} ${abs}
      ${validate}
      DEPENDS ${abs} ${penumbra_glsl_headers}
      COMMENT "GLSL ${name} (with Penumbra's include)" VERBATIM)
    list(APPEND outputs ${spv})
  endforeach()
  string(MAKE_C_IDENTIFIER "${target}_penumbra_glsl" custom)
  add_custom_target(${custom} DEPENDS ${outputs})
  add_dependencies(${target} ${custom})
  if(ARG_OUT_SPIRV)
    set(${ARG_OUT_SPIRV} ${outputs} PARENT_SCOPE)
  endif()
endfunction()
