# Tests. Labels: cpu, gpu, graph, shadow, scene, consumer, bench ... (ctest -L cpu runs the
# CPU-only subset). Every GPU test runs on the standalone device with validation on.
find_package(GTest REQUIRED)
include(GoogleTest)

find_package(nlohmann_json REQUIRED CONFIG)
# The shared glTF sample models: beside the checkout (../shared), or where PENUMBRA_ASSETS_DIR
# (cache or environment) points. Without them configure warns and the model tests fail, naming
# the missing manifest.
if(NOT PENUMBRA_ASSETS_DIR)
  foreach(candidate "$ENV{PENUMBRA_ASSETS_DIR}" "${PROJECT_SOURCE_DIR}/../shared/assets/gltf" "/work/shared/assets/gltf")
    if(candidate AND EXISTS "${candidate}/manifest.json")
      set(PENUMBRA_ASSETS_DIR "${candidate}")
      break()
    endif()
  endforeach()
endif()
if(PENUMBRA_ASSETS_DIR)
  get_filename_component(PENUMBRA_ASSETS_DIR "${PENUMBRA_ASSETS_DIR}" ABSOLUTE)
  message(STATUS "penumbra: shared glTF models in ${PENUMBRA_ASSETS_DIR}")
else()
  message(WARNING "penumbra: no shared glTF models found (set PENUMBRA_ASSETS_DIR); the model tests will fail")
  set(PENUMBRA_ASSETS_DIR "/nonexistent")
endif()

add_executable(penumbra_cpu_tests cpu/graph_test.cpp cpu/scene_test.cpp cpu/gltf_test.cpp cpu/gltf_pose_test.cpp cpu/shadow_plan_test.cpp
               cpu/planar_test.cpp cpu/shadow_atlas_test.cpp cpu/planar_receivers_test.cpp cpu/moments_test.cpp
               cpu/virtual_shadow_test.cpp)
target_link_libraries(penumbra_cpu_tests PRIVATE penumbra::forward penumbra::gltf nlohmann_json::nlohmann_json GTest::gtest_main)
# moments_test.cpp compiles shaders/include/penumbra_moments.glsl as C++.
target_include_directories(penumbra_cpu_tests PRIVATE support ${PROJECT_SOURCE_DIR}/shaders/include)
target_compile_definitions(penumbra_cpu_tests PRIVATE PENUMBRA_ASSETS_DIR="${PENUMBRA_ASSETS_DIR}"
                           PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
penumbra_set_warnings(penumbra_cpu_tests)
# gtest_add_tests scans the sources at configure time, so each test gets its own labels.
gtest_add_tests(TARGET penumbra_cpu_tests SOURCES cpu/graph_test.cpp TEST_LIST cpu_graph_tests)
gtest_add_tests(TARGET penumbra_cpu_tests SOURCES cpu/scene_test.cpp TEST_LIST cpu_scene_tests)
set_tests_properties(${cpu_graph_tests} PROPERTIES LABELS "cpu;graph")
gtest_add_tests(TARGET penumbra_cpu_tests SOURCES cpu/gltf_test.cpp cpu/gltf_pose_test.cpp TEST_LIST cpu_gltf_tests)
gtest_add_tests(TARGET penumbra_cpu_tests SOURCES cpu/shadow_plan_test.cpp cpu/moments_test.cpp cpu/virtual_shadow_test.cpp
                TEST_LIST cpu_shadow_tests)
gtest_add_tests(TARGET penumbra_cpu_tests SOURCES cpu/planar_test.cpp TEST_LIST cpu_planar_tests)
gtest_add_tests(TARGET penumbra_cpu_tests SOURCES cpu/planar_receivers_test.cpp TEST_LIST cpu_planar_receiver_tests)
set_tests_properties(${cpu_planar_receiver_tests} PROPERTIES LABELS "cpu;planar")
gtest_add_tests(TARGET penumbra_cpu_tests SOURCES cpu/shadow_atlas_test.cpp TEST_LIST cpu_atlas_tests)
set_tests_properties(${cpu_atlas_tests} PROPERTIES LABELS "cpu;shadow")
set_tests_properties(${cpu_planar_tests} PROPERTIES LABELS "cpu;planar")
set_tests_properties(${cpu_shadow_tests} PROPERTIES LABELS "cpu;shadow")
set_tests_properties(${cpu_scene_tests} ${cpu_gltf_tests} PROPERTIES LABELS "cpu;scene")

add_executable(penumbra_gpu_tests gpu/gpu_fixture.cpp gpu/foundation_test.cpp gpu/graph_gpu_test.cpp
               gpu/first_picture_test.cpp gpu/scene_gpu_test.cpp gpu/shadow_reference_test.cpp
               gpu/shadow_behaviour_test.cpp gpu/dump_test.cpp gpu/planar_gpu_test.cpp
               gpu/stability_test.cpp gpu/lightmap_gpu_test.cpp gpu/several_lights_test.cpp gpu/host_camera_test.cpp
               gpu/exposure_test.cpp
               gpu/vulkan12_test.cpp)
target_link_libraries(penumbra_gpu_tests PRIVATE penumbra_toolkit penumbra_reference penumbra_dumpmaps penumbra_bake nlohmann_json::nlohmann_json GTest::gtest)
target_include_directories(penumbra_gpu_tests PRIVATE support)
target_compile_definitions(penumbra_gpu_tests PRIVATE PENUMBRA_ASSETS_DIR="${PENUMBRA_ASSETS_DIR}")
penumbra_set_warnings(penumbra_gpu_tests)
set(gpu_env "PENUMBRA_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out")
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/foundation_test.cpp TEST_LIST gpu_foundation_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/graph_gpu_test.cpp TEST_LIST gpu_graph_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/first_picture_test.cpp TEST_LIST gpu_shadow_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/scene_gpu_test.cpp TEST_LIST gpu_scene_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/dump_test.cpp TEST_LIST gpu_dump_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/planar_gpu_test.cpp gpu/several_lights_test.cpp TEST_LIST gpu_planar_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/stability_test.cpp TEST_LIST gpu_stability_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/lightmap_gpu_test.cpp TEST_LIST gpu_lightmap_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/host_camera_test.cpp TEST_LIST gpu_host_camera_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/exposure_test.cpp TEST_LIST gpu_exposure_tests)
set_tests_properties(${gpu_exposure_tests} PROPERTIES LABELS "gpu;scene" ENVIRONMENT "${gpu_env}")
# 16 scenes metered and rendered five ways each: 30 s in Release, 200 s under the sanitizers, where
# scripts/test.sh leaves out the "slow" label (its code paths, the tone-map pass and the metering,
# run there in Exposure.ToneMapperFollowsPbrNeutral and the viewer's tests).
set_tests_properties(Exposure.EveryScenesShadowsShowAndLittleIsClipped PROPERTIES LABELS "gpu;scene;slow")
set_tests_properties(${gpu_host_camera_tests} PROPERTIES LABELS "gpu;shadow" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_lightmap_tests} PROPERTIES LABELS "gpu;lightmap" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_stability_tests} PROPERTIES LABELS "gpu;shadow;stability" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_planar_tests} PROPERTIES LABELS "gpu;planar" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_dump_tests} PROPERTIES LABELS "gpu;dump" ENVIRONMENT "${gpu_env}")
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/shadow_reference_test.cpp gpu/shadow_behaviour_test.cpp TEST_LIST gpu_shadowref_tests)
set_tests_properties(${gpu_shadowref_tests} PROPERTIES LABELS "gpu;shadow" ENVIRONMENT "${gpu_env}")
# Shadow edges and injected faults at 1280x720 (docs/testing.md).
target_sources(penumbra_gpu_tests PRIVATE gpu/edge_accuracy_test.cpp gpu/timing_test.cpp)
# A map drawn every N frames, sampled with the plan it was drawn with (ShadowSettings::updateEveryFrames).
target_sources(penumbra_gpu_tests PRIVATE gpu/shadow_update_test.cpp)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/shadow_update_test.cpp TEST_LIST gpu_update_tests)
set_tests_properties(${gpu_update_tests} PROPERTIES LABELS "gpu;shadow" ENVIRONMENT "${gpu_env}")
# The shadow atlas: tiles placed within it, drawn on the device, redrawn only where a move reaches.
target_sources(penumbra_gpu_tests PRIVATE gpu/shadow_atlas_gpu_test.cpp)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/shadow_atlas_gpu_test.cpp TEST_LIST gpu_atlas_tests)
set_tests_properties(${gpu_atlas_tests} PROPERTIES LABELS "gpu;shadow" ENVIRONMENT "${gpu_env}")
# Virtual shadow maps on the device against the reference, beside cascades at equal memory.
target_sources(penumbra_gpu_tests PRIVATE gpu/virtual_shadow_gpu_test.cpp)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/virtual_shadow_gpu_test.cpp TEST_LIST gpu_virtual_tests)
set_tests_properties(${gpu_virtual_tests} PROPERTIES LABELS "gpu;shadow;accuracy" ENVIRONMENT "${gpu_env}")
# Posed glTF (instancing, morphs, skins) against the reference of the test's own placement.
target_sources(penumbra_gpu_tests PRIVATE gpu/posed_gltf_test.cpp)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/posed_gltf_test.cpp TEST_LIST gpu_posed_tests)
set_tests_properties(${gpu_posed_tests} PROPERTIES LABELS "gpu;scene;accuracy" ENVIRONMENT "${gpu_env}")
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/edge_accuracy_test.cpp TEST_LIST gpu_edge_tests)
set_tests_properties(${gpu_edge_tests} PROPERTIES LABELS "gpu;shadow;accuracy" ENVIRONMENT "${gpu_env}")
# Timings of known workloads against each other (more taps cost more), never against a clock.
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/timing_test.cpp TEST_LIST gpu_timing_tests)
set_tests_properties(${gpu_timing_tests} PROPERTIES LABELS "gpu;shadow;timing" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_foundation_tests} PROPERTIES LABELS "gpu" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_graph_tests} PROPERTIES LABELS "gpu;graph" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_shadow_tests} PROPERTIES LABELS "gpu;shadow" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_scene_tests} PROPERTIES LABELS "gpu;scene" ENVIRONMENT "${gpu_env}")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/out)

# Reads back what a tool wrote (tests/cli/check_outputs.cpp), for the tests below that would
# otherwise check exit 0 only.
add_executable(penumbra_check_outputs cli/check_outputs.cpp)
target_link_libraries(penumbra_check_outputs PRIVATE penumbra::dump nlohmann_json::nlohmann_json PkgConfig::STB)
penumbra_set_warnings(penumbra_check_outputs)
# penumbra_run_then_check(NAME LABELS RUN <cmd...> OUTPUTS <files...> CHECK <cmd...> [CHECK2 <cmd...>]
#                         [STDOUT_HAS <strings...>])
function(penumbra_run_then_check name labels)
  cmake_parse_arguments(PARSE_ARGV 2 A "" "" "RUN;OUTPUTS;CHECK;CHECK2;STDOUT_HAS")
  set(args "")
  foreach(key RUN OUTPUTS CHECK CHECK2 STDOUT_HAS)
    if(DEFINED A_${key})
      string(REPLACE ";" "|" v "${A_${key}}")
      list(APPEND args "-D${key}=${v}")
    endif()
  endforeach()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} ${args} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_then_check.cmake)
  set_tests_properties(${name} PROPERTIES LABELS "${labels}")
endfunction()

# The viewer as a user runs it, with validation: exit 0 with zero messages (it exits 1 on any),
# and the image and graph it wrote read back: a 960x540 picture, a digraph with the light and
# main passes.
set(view_default ${CMAKE_CURRENT_BINARY_DIR}/out/view_default)
penumbra_run_then_check(view.default.validated "gpu;scene"
  RUN $<TARGET_FILE:penumbra-view> default --out ${view_default}.png --graph-dot ${view_default}.dot --validate --frames 2
  OUTPUTS ${view_default}.png ${view_default}.dot
  CHECK $<TARGET_FILE:penumbra_check_outputs> png ${view_default}.png 960 540
  CHECK2 $<TARGET_FILE:penumbra_check_outputs> dot ${view_default}.dot main shadow.)
# The GLSL contract against the compiled SPIR-V (docs/embedding.md's bindings table).
find_program(PENUMBRA_SPIRV_CROSS spirv-cross REQUIRED)
add_executable(penumbra_glsl_contract_test cpu/glsl_contract_test.cpp)
target_link_libraries(penumbra_glsl_contract_test PRIVATE penumbra::penumbra nlohmann_json::nlohmann_json GTest::gtest)
add_dependencies(penumbra_glsl_contract_test penumbra_forward_shaders penumbra_core_shaders embed_shaders)
penumbra_set_warnings(penumbra_glsl_contract_test)
add_test(NAME glsl.contract.reflection
         COMMAND penumbra_glsl_contract_test ${PENUMBRA_SPIRV_CROSS} ${PENUMBRA_GLSLANG} ${PROJECT_BINARY_DIR}/generated/spv
                 ${PROJECT_SOURCE_DIR}/docs/embedding.md ${CMAKE_CURRENT_SOURCE_DIR}/cpu/glsl/override_probe.frag
                 ${CMAKE_CURRENT_BINARY_DIR}/out ${PROJECT_SOURCE_DIR}/shaders/include ${PROJECT_SOURCE_DIR}/engine/include)
set_tests_properties(glsl.contract.reflection PROPERTIES LABELS "cpu;glsl")

# Light-map baking (CPU: Embree).
add_executable(penumbra_bake_tests cpu/bake_test.cpp)
target_link_libraries(penumbra_bake_tests PRIVATE penumbra_bake GTest::gtest_main)
penumbra_set_warnings(penumbra_bake_tests)
gtest_add_tests(TARGET penumbra_bake_tests SOURCES cpu/bake_test.cpp TEST_LIST cpu_bake_tests)
set_tests_properties(${cpu_bake_tests} PROPERTIES LABELS "cpu;lightmap")

# Bad input: each case exits 2 with one line naming the input and the problem, and leaves its
# output directory as it was (tests/cli/expect_clean_failure.cmake). The corpora are generated
# into the build tree: make_bad_inputs (malformed files), make_hostile_inputs (attacks,
# docs/robustness.md).
add_executable(penumbra_make_bad_inputs cli/make_bad_inputs.cpp)
target_link_libraries(penumbra_make_bad_inputs PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(penumbra_make_bad_inputs PRIVATE support)
add_executable(penumbra_make_hostile_inputs cli/make_hostile_inputs.cpp)
target_link_libraries(penumbra_make_hostile_inputs PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(penumbra_make_hostile_inputs PRIVATE support)
set(bad_dir ${CMAKE_CURRENT_BINARY_DIR}/out/bad_inputs)
set(hostile_dir ${CMAKE_CURRENT_BINARY_DIR}/out/hostile_inputs)
set(clean_dir ${CMAKE_CURRENT_BINARY_DIR}/out/clean)
file(MAKE_DIRECTORY ${bad_dir})
add_test(NAME view.bad.corpus COMMAND penumbra_make_bad_inputs ${bad_dir})
set_tests_properties(view.bad.corpus PROPERTIES LABELS "cpu;scene" FIXTURES_SETUP bad_inputs)
add_test(NAME hostile.corpus COMMAND penumbra_make_hostile_inputs ${hostile_dir})
set_tests_properties(hostile.corpus PROPERTIES LABELS "cpu;scene;robustness" FIXTURES_SETUP hostile_inputs)

# penumbra_expect_clean_failure(NAME NEEDLE INPUT LABELS COMMAND...): one test of the promise,
# its outputs in their own directory ${clean_dir}/NAME (the command refers to it as <OUT>).
# Extra -D options for the script go in the variable clean_extra before the call.
function(penumbra_expect_clean_failure name needle input labels)
  set(outdir ${clean_dir}/${name})
  string(REPLACE "<OUT>" "${outdir}" cmd "${ARGN}")
  string(REPLACE ";" "|" cmd "${cmd}")
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" "-DNEEDLE=${needle}" "-DINPUT=${input}" "-DOUTDIR=${outdir}"
                   ${clean_extra} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_clean_failure.cmake)
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 60
                       FIXTURES_REQUIRED "bad_inputs;hostile_inputs")
endfunction()

# Malformed files and bad options of penumbra-view.
function(penumbra_bad_input name needle input)
  penumbra_expect_clean_failure(view.bad.${name} "${needle}" "${input}" "cpu;scene"
                                $<TARGET_FILE:penumbra-view> ${ARGN} --out <OUT>/x.png --stats <OUT>/x.json)
endfunction()
penumbra_bad_input(missing_file "no such file" missing.gltf ${bad_dir}/missing.gltf)
penumbra_bad_input(truncated "truncated" truncated.glb ${bad_dir}/truncated.glb)
penumbra_bad_input(malformed "not valid JSON" malformed.gltf ${bad_dir}/malformed.gltf)
penumbra_bad_input(short_buffer "do not fit buffer view" short_buffer.glb ${bad_dir}/short_buffer.glb)
penumbra_bad_input(index_range "out of range" index_range.glb ${bad_dir}/index_range.glb)
penumbra_bad_input(nan "non-finite" nan.glb ${bad_dir}/nan.glb)
penumbra_bad_input(mode "11 is an unsupported primitive mode" bad_mode.glb ${bad_dir}/bad_mode.glb)
penumbra_bad_input(light_index "--light 5 is out of range" good.glb ${bad_dir}/good.glb --light 5)
penumbra_bad_input(camera_index "--camera 3 is out of range" good.glb ${bad_dir}/good.glb --camera 3)
# Planar receivers found in a file that marks none, or a warning (tests/cli/planar_receivers.cmake).
add_test(NAME view.planar.receivers_found
         COMMAND ${CMAKE_COMMAND} -DVIEW=$<TARGET_FILE:penumbra-view> -DDIR=${bad_dir}
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out/planar_receivers -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/planar_receivers.cmake)
set_tests_properties(view.planar.receivers_found PROPERTIES LABELS "gpu;planar" FIXTURES_REQUIRED bad_inputs)
# Posing options (docs/scenes-and-viewer.md, "Instancing, morph targets, skins and animation").
penumbra_bad_input(time_nan "--time 'nan' is not a finite number" --time ${bad_dir}/good.glb --time nan)
penumbra_bad_input(time_negative "--time -1 is out of range" --time ${bad_dir}/good.glb --time -1)
penumbra_bad_input(animation_missing "--animation 3: " --animation ${bad_dir}/good.glb --animation 3)
penumbra_bad_input(time_builtin "is a built-in scene" "'default'" default --time 1)
penumbra_bad_input(fps_static "does not move" "'default'" default --fps 30)
penumbra_bad_input(animation_builtin "one motion" "'animated'" animated --animation 0)
penumbra_bad_input(size_zero "is out of range" --width default --width 0)
penumbra_bad_input(size_huge "is out of range" --height default --height 100000)
penumbra_bad_input(bad_option "unknown option" --no-such-option default --no-such-option 1)
penumbra_bad_input(technique "is not available" "--technique 'raytraced'" default --technique raytraced)
penumbra_bad_input(unknown_scene "unknown built-in scene" no_such_scene no_such_scene)
penumbra_bad_input(nan_option "is not a finite number" --bias-slope default --bias-slope nan)
penumbra_bad_input(moment_blur "is out of range" --moment-blur default --technique moments --moment-blur 17)
penumbra_bad_input(cascade_blend "is out of range" --cascade-blend default --cascade-blend 0.7)
penumbra_bad_input(cascade_blend_nan "is not a finite number" --cascade-blend default --cascade-blend nan)
penumbra_bad_input(virtual_texels "is out of range" --virtual-texels default --technique virtual --virtual-texels 0)
penumbra_bad_input(virtual_pages "is not a square number" "--virtual-pages 300" default --technique virtual --virtual-pages 300)
penumbra_bad_input(virtual_pool "is not one of own, atlas" "--virtual-pool 'gpu'" default --technique virtual --virtual-pool gpu)
penumbra_bad_input(virtual_pool_too_big "more than half the 4096^2 atlas's side (at most 256 pages)" "--virtual-pages 1024"
                   default --technique virtual --virtual-pool atlas --virtual-pages 1024)
penumbra_bad_input(virtual_without_technique "is for --technique virtual" --virtual-pool default --virtual-pool atlas)
penumbra_bad_input(virtual_not_a_sun "is a point light (pick a sun with --light)" "light 0 of pointroom" pointroom --technique virtual)
penumbra_bad_input(moment_bias_nan "is not a finite number" --moment-bias default --technique moments --moment-bias nan)
penumbra_bad_input(two_scenes "unexpected argument" "'cube_on_plane'" default cube_on_plane)
penumbra_bad_input(no_scene "missing SCENE" SCENE)
penumbra_bad_input(shadow_colour_junk "is not three numbers" "--shadow-color '1,0,0,junk'" default --shadow-color 1,0,0,junk)
penumbra_bad_input(shadow_colour_range "each value must be in [0, 1]" "--shadow-color" default --shadow-color 1e30,-7,0)
penumbra_bad_input(newline_in_path "no such file" "a\\nb.gltf" "./a<NL>b.gltf")
penumbra_bad_input(dev_zero "not a regular file" /dev/zero /dev/zero)
penumbra_bad_input(fifo_input "is a FIFO, not a regular file" input.fifo.gltf ${hostile_dir}/input.fifo.gltf)
penumbra_expect_clean_failure(view.bad.same_output "name the same file" "--stats and --out" "cpu;scene"
                              $<TARGET_FILE:penumbra-view> default --out <OUT>/x --stats <OUT>/./x)
penumbra_expect_clean_failure(view.bad.fifo_output "FIFO" out.fifo "cpu;scene"
                              $<TARGET_FILE:penumbra-view> default --out <OUT>/x.png --stats ${hostile_dir}/out.fifo)
penumbra_expect_clean_failure(view.bad.unwritable "/nonexistent-dir/x.png" "--out" "cpu;scene"
                              $<TARGET_FILE:penumbra-view> default --stats <OUT>/x.json --out /nonexistent-dir/x.png)
set(clean_extra -DPRE_DIRS=d)
penumbra_expect_clean_failure(view.bad.output_is_directory "it is a directory" "--out" "cpu;scene"
                              $<TARGET_FILE:penumbra-view> default --stats <OUT>/x.json --out <OUT>/d)
unset(clean_extra)
# Environment variables are input too: exit 2, the variable named.
penumbra_expect_clean_failure(view.bad.env_device "matches no Vulkan device" PENUMBRA_DEVICE "gpu;scene"
                              ${CMAKE_COMMAND} -E env PENUMBRA_DEVICE=no-such-gpu
                              $<TARGET_FILE:penumbra-view> default --out <OUT>/x.png)
penumbra_expect_clean_failure(view.bad.env_icd_missing "cannot be read" VK_ICD_FILENAMES "cpu;scene"
                              ${CMAKE_COMMAND} -E env VK_ICD_FILENAMES=/nonexistent/icd.json
                              $<TARGET_FILE:penumbra-view> default --out <OUT>/x.png)
penumbra_expect_clean_failure(view.bad.env_icd_broken "check the driver files they name" VK_ICD_FILENAMES "cpu;scene"
                              ${CMAKE_COMMAND} -E env VK_ICD_FILENAMES=${hostile_dir}/broken_icd.json
                              $<TARGET_FILE:penumbra-view> default --out <OUT>/x.png)
# A file-size limit (SIGXFSZ ignored) is a write error: no partial file, no temporary.
penumbra_expect_clean_failure(view.bad.file_size_limit "File too large" x.png "gpu;scene"
                              sh -c "ulimit -f 1 && exec \"$0\" \"$@\"" $<TARGET_FILE:penumbra-view> default
                              --width 128 --height 128 --out <OUT>/x.png --stats <OUT>/x.json)
penumbra_expect_clean_failure(view.bad.full_disk "No space left on device" "/dev/full" "gpu;scene"
                              $<TARGET_FILE:penumbra-view> default --width 64 --height 64 --out <OUT>/x.png --stats /dev/full)
set(clean_extra -DPRE_DIRS=light0.png)
penumbra_expect_clean_failure(dump.bad.png_is_directory "it is a directory" "light0.png" "cpu;dump"
                              $<TARGET_FILE:penumbra-dump> default --out <OUT> --png)
unset(clean_extra)
penumbra_expect_clean_failure(bench.bad.unknown_scene "unknown built-in scene" "'nosuch'" "cpu;bench"
                              $<TARGET_FILE:penumbra-bench> --scenes default,nosuch --out <OUT>/bench)
set(clean_extra -DSTDOUT_EMPTY=1)
penumbra_expect_clean_failure(bench.bad.extra_argument "unexpected argument" "'extra'" "cpu;bench"
                              $<TARGET_FILE:penumbra-bench> extra --out <OUT>/bench)
unset(clean_extra)
add_test(NAME view.output.long_name
         COMMAND ${CMAKE_COMMAND} -DVIEW=$<TARGET_FILE:penumbra-view> -DOUT=${clean_dir}/long_name
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/long_output_name.cmake)
add_test(NAME view.help.defaults
         COMMAND ${CMAKE_COMMAND} -DVIEW=$<TARGET_FILE:penumbra-view> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/help_defaults.cmake)
set_tests_properties(view.output.long_name view.help.defaults PROPERTIES LABELS "gpu;scene")
# Out of memory while loading (an address-space limit below what a valid 36 MB file needs) is a
# message naming the input, not "terminate called". Not under ASan, which reserves terabytes.
if(NOT PENUMBRA_SANITIZE)
  penumbra_expect_clean_failure(dump.bad.out_of_memory "out of memory" "big_valid.glb" "cpu;dump;robustness"
                                sh -c "ulimit -v 150000 && exec \"$0\" \"$@\"" $<TARGET_FILE:penumbra-dump>
                                ${hostile_dir}/big_valid.glb --out <OUT>)
endif()

# Hostile files (tests/cli/make_hostile_inputs.cpp): every tool that reads scenes keeps the
# promise on each, and none hangs (TIMEOUT).
function(penumbra_hostile name needle)
  set(file ${hostile_dir}/${name})
  penumbra_expect_clean_failure(view.hostile.${name} "${needle}" "${name}" "cpu;scene;robustness"
                                $<TARGET_FILE:penumbra-view> ${file} --out <OUT>/x.png --stats <OUT>/x.json --aov <OUT>/x.exr)
  penumbra_expect_clean_failure(dump.hostile.${name} "${needle}" "${name}" "cpu;dump;robustness"
                                $<TARGET_FILE:penumbra-dump> ${file} --out <OUT> --png)
  penumbra_expect_clean_failure(bake.hostile.${name} "${needle}" "${name}" "cpu;lightmap;robustness"
                                $<TARGET_FILE:penumbra-bake> ${file} --out <OUT>/x.exr)
endfunction()
penumbra_hostile(glb_bin_overrun.glb "chunk 1 claims 116 bytes but only 108 follow its header")
penumbra_hostile(glb_truncated.glb "(truncated)")
penumbra_hostile(deep_nesting.gltf "JSON nests deeper than 64 levels")
penumbra_hostile(number_overflow.gltf "number overflow")
penumbra_hostile(count_2_28.glb "accessors[0]: 268435456 elements of 12 bytes")
penumbra_hostile(count_2_26.glb "accessors[0]: 67108864 elements of 12 bytes")
penumbra_hostile(zero_accessor_huge.glb "larger than a file may be")
penumbra_hostile(stride_too_small.glb "byteStride is below the element size")
penumbra_hostile(image_huge.gltf "images[0]: 12000x12000 pixels, over GltfLimits::maxImagePixels")
penumbra_hostile(image_idat_forged.gltf "images[0]: a PNG whose chunks overrun its data")
penumbra_hostile(cycle.glb "nodes: form a cycle: 0 -> 1 -> 2 -> 0")
penumbra_hostile(shared_children_24.glb "GltfLimits::maxNodePlacements")
penumbra_hostile(shared_children_60.glb "GltfLimits::maxNodePlacements")
penumbra_hostile(zero_quaternion.glb "nodes[0].rotation: is not a unit quaternion")
penumbra_hostile(matrix_not_affine.glb "nodes[0].matrix: is not affine")
penumbra_hostile(translation_huge.glb "nodes[0].translation[0]: 1e+39")
penumbra_hostile(light_colour_huge.glb "extensions.KHR_lights_punctual.lights[0].color[0]: 1e+39")
penumbra_hostile(light_colour_negative.glb "extensions.KHR_lights_punctual.lights[0].color[0]: -1")
penumbra_hostile(light_intensity_huge.glb "lights[0].intensity: 1e+39 is out of range")
penumbra_hostile(light_range_zero.glb "lights[0].range: 0 is out of range (0,")
penumbra_hostile(spot_cone_inverted.glb "innerConeAngle must be below outerConeAngle")
penumbra_hostile(camera_up_parallel.glb "nodes[1]: its camera's transform is degenerate")
penumbra_hostile(camera_fov_zero.glb "cameras[0].perspective.yfov: 0 is out of range")
penumbra_hostile(base_colour_nan_like.glb "materials[0].pbrMetallicRoughness.baseColorFactor[0]: 1e+39")
penumbra_hostile(uri_traversal.gltf "buffers[0].uri: leaves the glTF file's directory")
penumbra_hostile(uri_traversal_percent.gltf "buffers[0].uri: leaves the glTF file's directory")
penumbra_hostile(uri_absolute.gltf "buffers[0].uri: is an absolute path")
penumbra_hostile(uri_scheme.gltf "names a scheme ('file:')")
penumbra_hostile(uri_symlink_out.gltf "resolves outside the glTF file's directory")
penumbra_hostile(uri_dot.gltf "names the glTF file's directory itself")
penumbra_hostile(uri_fifo.gltf "buffers[0].uri: is a FIFO, not a regular file")
penumbra_hostile(uri_nul.gltf "contains control characters")
penumbra_hostile(uri_wrong_length.gltf "byteLength is 4096 but its uri holds 108 bytes")
penumbra_hostile(uri_data_bad.gltf "not padded base64")
penumbra_hostile(input.fifo.gltf "is a FIFO, not a regular file")
penumbra_hostile(instancing_count_mismatch.glb "nodes[0].extensions.EXT_mesh_gpu_instancing.attributes: its accessors have unequal counts")
penumbra_hostile(instancing_rotation_nan.glb "EXT_mesh_gpu_instancing.attributes.ROTATION accessor 3 holds a non-finite value")
penumbra_hostile(instancing_huge.glb "GltfLimits::maxInstances")
penumbra_hostile(skin_joint_range.glb "meshes[0].primitives[0].attributes.JOINTS_0: vertex 1 names joint 5, but skins[0] has 2 joints")
penumbra_hostile(skin_bind_matrices_short.glb "skins[0].inverseBindMatrices: holds 1 matrices for 2 joints")
penumbra_hostile(morph_target_count.glb "meshes[0].primitives[0].targets[0].POSITION: has 3 elements but the primitive's POSITION has 4")
penumbra_hostile(animation_input_decreasing.glb "animations[0].samplers[0].input: keyframe times are not strictly increasing")
penumbra_hostile(animation_cubic_count.glb "animations[0].samplers[0].output: has 2 elements")
penumbra_hostile(texture_transform_huge.glb "baseColorTexture.extensions.KHR_texture_transform.offset[0]: 1e+39")
penumbra_hostile(emissive_strength_negative.glb "extensions.KHR_materials_emissive_strength.emissiveStrength: -1 is out of range")
# Every output of the viewer on a real model, validated, then parsed: the PNG, the AOV against
# contracts/aov.md, the stats' camera, lights and ground, and every covered P projecting into its
# own pixel with the stats' camera.
set(view_duck ${CMAKE_CURRENT_BINARY_DIR}/out/view_duck)
penumbra_run_then_check(view.gltf.outputs "gpu;scene"
  RUN $<TARGET_FILE:penumbra-view> ${PENUMBRA_ASSETS_DIR}/Duck/Duck.glb --ground --validate --width 320 --height 180
      --out ${view_duck}.png --aov ${view_duck}.exr --stats ${view_duck}.json
  OUTPUTS ${view_duck}.png ${view_duck}.exr ${view_duck}.json
  CHECK $<TARGET_FILE:penumbra_check_outputs> view ${view_duck}.png ${view_duck}.exr ${view_duck}.json 320 180 --ground)

# Every light shaded with its own shadows, as the stats report it.
add_test(NAME view.lights.stats
         COMMAND ${CMAKE_COMMAND} -DVIEW=$<TARGET_FILE:penumbra-view> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out/view_lights
                 -DASSETS=${PENUMBRA_ASSETS_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/view_lights.cmake)
set_tests_properties(view.lights.stats PROPERTIES LABELS "gpu;scene;shadow")

# The embedding sample in each integration style (docs/embedding.md), its own device with
# validation and synchronization validation on: it fails on any message, on a descriptor set
# written more than once (the map's view must be stable) and on a missing shadow.
# Each run's picture is read back (640x360), its stdout must show the map cached after the first
# frame and the descriptor set written once; then graph and barriers (the same frame through the
# graph or through record()) must give the same picture.
if(TARGET penumbra-embed-sample)
  foreach(style graph barriers camera)
    set(png ${CMAKE_CURRENT_BINARY_DIR}/out/embed_${style}.png)
    penumbra_run_then_check(sample.embed.${style} "gpu;shadow"
      RUN $<TARGET_FILE:penumbra-embed-sample> --validate --frames 4 --style ${style} --out ${png}
      OUTPUTS ${png}
      CHECK $<TARGET_FILE:penumbra_check_outputs> png ${png} 640 360
      STDOUT_HAS "frame 1: " "(cached, no light pass)" "descriptor set writes: 1 over 4 frames")
    set_tests_properties(sample.embed.${style} PROPERTIES FIXTURES_SETUP embed_${style})
  endforeach()
  add_test(NAME sample.embed.styles_agree
           COMMAND penumbra_image_diff ${CMAKE_CURRENT_BINARY_DIR}/out/embed_graph.png
                   ${CMAKE_CURRENT_BINARY_DIR}/out/embed_barriers.png --tolerance 1 --max-fraction 0
                   --diff ${CMAKE_CURRENT_BINARY_DIR}/out/embed_graph_barriers_diff.png)
  set_tests_properties(sample.embed.styles_agree PROPERTIES LABELS "gpu;shadow" FIXTURES_REQUIRED "embed_graph;embed_barriers")
endif()

# penumbra-dump: files that Debian's OpenEXR tools accept, and its bad input.
add_test(NAME dump.files.openexr_tools
         COMMAND ${CMAKE_COMMAND} -DDUMP=$<TARGET_FILE:penumbra-dump> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out/dump
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/dump_files.cmake)
set_tests_properties(dump.files.openexr_tools PROPERTIES LABELS "gpu;dump")
function(penumbra_bad_dump name needle)
  string(REPLACE ";" "|" cmd "$<TARGET_FILE:penumbra-dump>;${ARGN}")
  add_test(NAME dump.bad.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" "-DNEEDLE=${needle}" -DOUT=${bad_dir}/light0.exr
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  set_tests_properties(dump.bad.${name} PROPERTIES LABELS "cpu;dump" FIXTURES_REQUIRED bad_inputs RESOURCE_LOCK bad_out)
endfunction()
penumbra_bad_dump(missing_scene "no such file" ${bad_dir}/missing.glb --out ${bad_dir})
penumbra_bad_dump(light_index "--light 7 is out of range" default --light 7 --out ${bad_dir})
penumbra_bad_dump(no_shadow_light "has no shadow-casting light" ${bad_dir}/no_shadow_light.glb --out ${bad_dir})
penumbra_bad_dump(not_a_directory "is not a directory" default --out ${bad_dir}/nowhere)
add_test(NAME dump.bad.full_disk
         COMMAND ${CMAKE_COMMAND} -DDUMP=$<TARGET_FILE:penumbra-dump> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out/dump_full
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/dump_full_disk.cmake)
set_tests_properties(dump.bad.full_disk PROPERTIES LABELS "gpu;dump")

# penumbra-bench --quick: the matrix runs and its CSV has every column and no NaN.
add_test(NAME bench.tradeoffs.quick
         COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:penumbra-bench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out/bench-quick
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_quick.cmake)
set_tests_properties(bench.tradeoffs.quick PROPERTIES LABELS "gpu;bench" ENVIRONMENT PENUMBRA_VALIDATE=1)
# docs/plot_tradeoffs.py (docs/tradeoffs.md, "Pareto fronts") over the checked-in matrix: every
# scene of docs/tradeoffs-results.csv gets its PNG (removed before, required after), and the
# first and last read back as 1200x750 images. Debian's matplotlib is for Debian's python3, so
# /usr/bin is searched first (PENUMBRA_PLOT_PYTHON3 overrides); without matplotlib the script
# says "matplotlib is not importable" (exit 77) and the test is skipped.
find_program(PENUMBRA_PLOT_PYTHON3 NAMES python3 HINTS /usr/bin)
set(plot_csv ${PROJECT_SOURCE_DIR}/docs/tradeoffs-results.csv)
set(plot_out ${CMAKE_CURRENT_BINARY_DIR}/out/plots)
file(MAKE_DIRECTORY ${plot_out})
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${plot_csv})
file(STRINGS ${plot_csv} plot_rows)
list(REMOVE_AT plot_rows 0)
set(plot_pngs "")
foreach(row IN LISTS plot_rows)
  string(REGEX MATCH "^[^,]+" plot_scene "${row}")
  list(APPEND plot_pngs ${plot_out}/pareto_${plot_scene}.png)
endforeach()
list(REMOVE_DUPLICATES plot_pngs)
if(PENUMBRA_PLOT_PYTHON3 AND plot_pngs)
  list(GET plot_pngs 0 plot_first)
  list(GET plot_pngs -1 plot_last)
  penumbra_run_then_check(docs.plots.tradeoffs "cpu;docs"
    RUN ${PENUMBRA_PLOT_PYTHON3} ${PROJECT_SOURCE_DIR}/docs/plot_tradeoffs.py ${plot_csv} --out ${plot_out} --machine ctest
    OUTPUTS ${plot_pngs}
    CHECK $<TARGET_FILE:penumbra_check_outputs> png ${plot_first} 1200 750
    CHECK2 $<TARGET_FILE:penumbra_check_outputs> png ${plot_last} 1200 750)
  set_tests_properties(docs.plots.tradeoffs PROPERTIES SKIP_REGULAR_EXPRESSION "matplotlib is not importable")
else()
  message(STATUS "penumbra: docs.plots.tradeoffs off (no python3 found)")
endif()

# penumbra-bake's bad input.
function(penumbra_bad_bake name needle)
  string(REPLACE ";" "|" cmd "$<TARGET_FILE:penumbra-bake>;${ARGN}")
  add_test(NAME bake.bad.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" "-DNEEDLE=${needle}" -DOUT=${bad_dir}/bake_out.exr
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.cmake)
  set_tests_properties(bake.bad.${name} PROPERTIES LABELS "cpu;lightmap" FIXTURES_REQUIRED bad_inputs RESOURCE_LOCK bad_out)
endfunction()
penumbra_bad_bake(missing_scene "no such file" ${bad_dir}/missing.glb --out ${bad_dir}/bake_out.exr)
penumbra_bad_bake(texel_size "--texel-size" lightmapped --texel-size 0 --out ${bad_dir}/bake_out.exr)
# An --out whose directory is missing, inside an output directory that exists: the message names
# the path it was given, and the output directory is unchanged afterwards (no file, no temporary,
# no directory made on the way).
penumbra_expect_clean_failure(bake.bad.unwritable "missing/lm.exr" "--out" "cpu;lightmap"
                              $<TARGET_FILE:penumbra-bake> lightmapped --out <OUT>/missing/lm.exr)
penumbra_bad_bake(malformed "malformed.gltf" ${bad_dir}/malformed.gltf --out ${bad_dir}/bake_out.exr)

# The window under Xvfb against the headless render of the same view.
find_program(XVFB_RUN xvfb-run)
if(PENUMBRA_HAVE_WINDOW AND XVFB_RUN)
  add_test(NAME view.window.screenshot
           COMMAND ${CMAKE_COMMAND} -DVIEW=$<TARGET_FILE:penumbra-view> -DDIFF=$<TARGET_FILE:penumbra_image_diff>
                   -DSCENE=default -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/window_screenshot.cmake)
  set_tests_properties(view.window.screenshot PROPERTIES LABELS "gpu;scene")
  # The animated scene plays in the window, frame for frame as headless (tests/cli/window_animated.cmake).
  add_test(NAME view.window.animated
           COMMAND ${CMAKE_COMMAND} -DVIEW=$<TARGET_FILE:penumbra-view> -DDIFF=$<TARGET_FILE:penumbra_image_diff>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/window_animated.cmake)
  set_tests_properties(view.window.animated PROPERTIES LABELS "gpu;scene")
endif()
# The animated built-in scene headless (docs/scenes-and-viewer.md, "The animated scene"): 120
# frames at 60 fps from t = 0 print each light's map per frame and the totals: the ball laps for
# 1.5 s (frames 0-89) and rests from frame 90, so the orbit spot's map is re-rendered on frames 0-90
# and kept on the other 29, the still spot's (which the ball never reaches) drawn once, the turning
# sun's on all 120.
set(view_animated ${CMAKE_CURRENT_BINARY_DIR}/out/view_animated)
penumbra_run_then_check(view.animated.frames "gpu;scene;stability"
  RUN $<TARGET_FILE:penumbra-view> animated --frames 120 --width 320 --height 180 --validate --out ${view_animated}.png
  OUTPUTS ${view_animated}.png
  CHECK $<TARGET_FILE:penumbra_check_outputs> png ${view_animated}.png 320 180
  STDOUT_HAS "frame 90 t=1.5000 s (moved):  light 0 rendered  light 1 cached  light 2 rendered"
             "frame 91 t=1.5167 s:  light 0 cached  light 1 cached  light 2 rendered"
             "light 0 'orbit spot': rendered 91 times (91 light passes), cached 29 times"
             "light 1 'still spot': rendered 1 times (1 light passes), cached 119 times"
             "light 2 'turning sun': rendered 120 times")
# A glTF file's animation played over --frames (GltfPlayer): animated_box.glb's box slides 2 m in
# 2 s; at 1 frame a second each later frame moves it (no upload), and the last pose is checked
# against the ray cast (no acne, no leak). The picture is six flat colours (untextured, one sun),
# so it is not read back as a picture.
set(view_gltf_plays ${CMAKE_CURRENT_BINARY_DIR}/out/view_gltf_plays)
penumbra_run_then_check(view.gltf.plays "gpu;scene"
  RUN $<TARGET_FILE:penumbra-view> ${bad_dir}/animated_box.glb --frames 3 --fps 1 --width 320 --height 180 --check --validate
      --out ${view_gltf_plays}.png
  OUTPUTS ${view_gltf_plays}.png
  STDOUT_HAS "frame 0 t=0.0000 s (uploaded):" "frame 1 t=1.0000 s (moved):  light 0 rendered" "frame 2 t=2.0000 s (moved):  light 0 rendered"
             "acne 0.0000% (0) leaks 0.0000% (0)")
set_tests_properties(view.gltf.plays PROPERTIES FIXTURES_REQUIRED bad_inputs)
# A sun's virtual shadow map in the viewer: five frames (its first pages come in the third),
# checked against the ray cast under validation.
set(view_virtual ${CMAKE_CURRENT_BINARY_DIR}/out/view_virtual)
penumbra_run_then_check(view.virtual.check "gpu;shadow"
  RUN $<TARGET_FILE:penumbra-view> default --technique virtual --width 320 --height 180 --check --validate --out ${view_virtual}.png
  OUTPUTS ${view_virtual}.png
  CHECK $<TARGET_FILE:penumbra_check_outputs> png ${view_virtual}.png 320 180
  STDOUT_HAS "5 frames at 320x180" "acne 0.0000% (0) leaks 0.0000% (0)")
# The same with its pool in a block of the shadow atlas (--virtual-pool atlas): the block is
# the far corner, so the pool's origin in the atlas is read.
set(view_virtual_atlas ${CMAKE_CURRENT_BINARY_DIR}/out/view_virtual_atlas)
penumbra_run_then_check(view.virtual_atlas.check "gpu;shadow"
  RUN $<TARGET_FILE:penumbra-view> default --technique virtual --virtual-pool atlas --width 320 --height 180 --check --validate
      --out ${view_virtual_atlas}.png
  OUTPUTS ${view_virtual_atlas}.png
  CHECK $<TARGET_FILE:penumbra_check_outputs> png ${view_virtual_atlas}.png 320 180
  STDOUT_HAS "virtual pool: 256 pages in the shadow atlas's 2048^2 block at (2048, 2048)" "frame 3 virtual pages:"
             "acne 0.0000% (0) leaks 0.0000% (0)")
# One pose by --time, checked against the ray cast (--check) with its stats.
penumbra_run_then_check(view.animated.time "gpu;scene"
  RUN $<TARGET_FILE:penumbra-view> animated --time 0.6 --width 320 --height 180 --check --validate
      --out ${view_animated}_t0.6.png
  OUTPUTS ${view_animated}_t0.6.png
  CHECK $<TARGET_FILE:penumbra_check_outputs> png ${view_animated}_t0.6.png 320 180
  STDOUT_HAS "check against the ray-cast reference")

# An installed-package consumer: install into the build tree, then configure and build
# tests/consumer against it with find_package(penumbra CONFIG).
if(NOT PENUMBRA_SANITIZE)
  add_test(NAME consumer.clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix)
  set_tests_properties(consumer.clean PROPERTIES LABELS "cpu;consumer" FIXTURES_SETUP consumer_clean)
  add_test(NAME consumer.install
           COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix)
  add_test(NAME consumer.build
           COMMAND ${CMAKE_COMMAND} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix
                   -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DBIN=${CMAKE_CURRENT_BINARY_DIR}/consumer-build
                   -DGENERATOR=${CMAKE_GENERATOR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  set_tests_properties(consumer.install PROPERTIES LABELS "cpu;consumer" FIXTURES_SETUP consumer
                       FIXTURES_REQUIRED consumer_clean)
  set_tests_properties(consumer.build PROPERTIES LABELS "cpu;consumer" FIXTURES_REQUIRED consumer)
endif()

if(PENUMBRA_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# ---- Vulkan 1.2 devices and RenderDoc (docs/embedding.md "Vulkan 1.2 devices", docs/debugging.md
# "RenderDoc") -------------------------------------------------------------------------------------
# gpu/vulkan12_test.cpp holds two programs: its GPU half runs in penumbra_gpu_tests (registered
# here by name, as gtest_add_tests cannot see the file's #ifdef), its fake-driver half in a CPU-only
# executable of its own.
add_test(NAME Vulkan12.RendersTheSameFramesAsVulkan13WithoutValidationMessages
         COMMAND penumbra_gpu_tests --gtest_filter=Vulkan12.RendersTheSameFramesAsVulkan13WithoutValidationMessages)
set_tests_properties(Vulkan12.RendersTheSameFramesAsVulkan13WithoutValidationMessages PROPERTIES
                     LABELS "gpu;vulkan12" ENVIRONMENT "${gpu_env}")
add_executable(penumbra_vulkan12_cpu_tests gpu/vulkan12_test.cpp)
target_compile_definitions(penumbra_vulkan12_cpu_tests PRIVATE PENUMBRA_FAKE_DRIVER_TESTS=1)
target_link_libraries(penumbra_vulkan12_cpu_tests PRIVATE penumbra::penumbra GTest::gtest_main)
penumbra_set_warnings(penumbra_vulkan12_cpu_tests)
add_test(NAME vulkan12.context.fake_driver COMMAND penumbra_vulkan12_cpu_tests)
set_tests_properties(vulkan12.context.fake_driver PROPERTIES LABELS "cpu;vulkan12")
# The viewer on the 1.2 path as a user runs it: zero validation messages.
add_test(NAME view.vulkan12.validated
         COMMAND ${CMAKE_COMMAND} -E env PENUMBRA_VULKAN_API=1.2
                 $<TARGET_FILE:penumbra-view> default --validate --out ${CMAKE_CURRENT_BINARY_DIR}/out/view_vulkan12.png)
set_tests_properties(view.vulkan12.validated PROPERTIES LABELS "gpu;vulkan12")
penumbra_expect_clean_failure(view.bad.env_vulkan_api "is not a Vulkan version Penumbra runs at" PENUMBRA_VULKAN_API
                              "cpu;vulkan12" ${CMAKE_COMMAND} -E env PENUMBRA_VULKAN_API=1.1
                              $<TARGET_FILE:penumbra-view> default --out <OUT>/x.png)
# RenderDoc (Debian: renderdoccmd, librenderdoc, python3-renderdoc; librenderdoc-dev to build
# --renderdoc-capture). python3-renderdoc's module is built for Debian's own python3 and lives in
# /usr/lib/python3/dist-packages, which another interpreter first on PATH (pyenv, a venv) does not
# search: take the first candidate that imports it, or PENUMBRA_RENDERDOC_PYTHON.
find_program(PENUMBRA_RENDERDOCCMD renderdoccmd)
find_file(PENUMBRA_RENDERDOC_APP_H renderdoc_app.h)
find_program(PENUMBRA_PATH_PYTHON3 python3)
set(PENUMBRA_RENDERDOC_PYTHON "" CACHE FILEPATH "a python3 that can import renderdoc (python3-renderdoc)")
if(NOT PENUMBRA_RENDERDOC_PYTHON)
  foreach(candidate ${PENUMBRA_PATH_PYTHON3} /usr/bin/python3)
    execute_process(COMMAND ${candidate} -c "import renderdoc" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(PENUMBRA_RENDERDOC_PYTHON ${candidate} CACHE FILEPATH "a python3 that can import renderdoc (python3-renderdoc)" FORCE)
      break()
    endif()
  endforeach()
endif()
if(PENUMBRA_RENDERDOC_APP_H)
  # Without RenderDoc in the process --renderdoc-capture is bad input: exit 2, nothing written.
  penumbra_expect_clean_failure(view.bad.renderdoc_absent "RenderDoc is not loaded in this process" "--renderdoc-capture"
                                "cpu;renderdoc" ${CMAKE_COMMAND} -E env --unset=ENABLE_VULKAN_RENDERDOC_CAPTURE
                                $<TARGET_FILE:penumbra-view> default --out <OUT>/x.png --renderdoc-capture <OUT>/x.rdc)
  penumbra_expect_clean_failure(view.bad.renderdoc_window "is for headless frames" "--renderdoc-capture" "cpu;renderdoc"
                                $<TARGET_FILE:penumbra-view> default --window --renderdoc-capture <OUT>/x.rdc)
endif()
# Not under the sanitizers: renderdoccmd preloads RenderDoc into the program, and ASan refuses to
# run unless its own runtime comes first ("ASan runtime does not come first in initial library
# list"); the Release pass runs the capture.
if(PENUMBRA_RENDERDOC_APP_H AND PENUMBRA_RENDERDOCCMD AND PENUMBRA_RENDERDOC_PYTHON AND NOT PENUMBRA_SANITIZE)
  # RenderDoc 1.24 reports lavapipe as Vulkan 1.2.0 (it lacks bufferDeviceAddressCaptureReplay),
  # so the captured device must have been made for the 1.2 path.
  add_test(NAME view.renderdoc.capture
           COMMAND ${CMAKE_COMMAND} -DVIEW=$<TARGET_FILE:penumbra-view> -DRENDERDOCCMD=${PENUMBRA_RENDERDOCCMD}
                   -DPYTHON=${PENUMBRA_RENDERDOC_PYTHON} -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/cli/renderdoc_check.py
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out/renderdoc -DEXPECT_API=1.2
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/renderdoc_capture.cmake)
  # Skipped, not passed, while the render graph labels no passes (docs/debugging.md, "RenderDoc").
  set_tests_properties(view.renderdoc.capture PROPERTIES LABELS "gpu;renderdoc" TIMEOUT 300
                       SKIP_REGULAR_EXPRESSION "RENDERDOC_LABELS_ABSENT")
elseif(PENUMBRA_SANITIZE)
  message(STATUS "penumbra: view.renderdoc.capture off under the sanitizers (RenderDoc's preload comes before ASan's runtime)")
else()
  message(STATUS "penumbra: RenderDoc tests off (need renderdoc_app.h, renderdoccmd and a python3 importing renderdoc: "
                 "Debian librenderdoc-dev renderdoccmd python3-renderdoc)")
endif()
# ---- end of Vulkan 1.2 devices and RenderDoc ------------------------------------------------------
