# Tests. Labels: cpu, gpu, graph, shadow, scene, consumer, bench ... (ctest -L cpu runs the
# CPU-only subset). Every GPU test runs on the standalone device with validation on.
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(penumbra_cpu_tests cpu/graph_test.cpp cpu/scene_test.cpp)
target_link_libraries(penumbra_cpu_tests PRIVATE penumbra::penumbra GTest::gtest_main)
penumbra_set_warnings(penumbra_cpu_tests)
# gtest_add_tests scans the sources at configure time, so each test gets its own labels.
gtest_add_tests(TARGET penumbra_cpu_tests SOURCES cpu/graph_test.cpp TEST_LIST cpu_graph_tests)
gtest_add_tests(TARGET penumbra_cpu_tests SOURCES cpu/scene_test.cpp TEST_LIST cpu_scene_tests)
set_tests_properties(${cpu_graph_tests} PROPERTIES LABELS "cpu;graph")
set_tests_properties(${cpu_scene_tests} PROPERTIES LABELS "cpu;scene")

add_executable(penumbra_gpu_tests gpu/gpu_fixture.cpp gpu/foundation_test.cpp gpu/graph_gpu_test.cpp
               gpu/first_picture_test.cpp)
target_link_libraries(penumbra_gpu_tests PRIVATE penumbra_toolkit GTest::gtest)
penumbra_set_warnings(penumbra_gpu_tests)
set(gpu_env "PENUMBRA_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out")
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/foundation_test.cpp TEST_LIST gpu_foundation_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/graph_gpu_test.cpp TEST_LIST gpu_graph_tests)
gtest_add_tests(TARGET penumbra_gpu_tests SOURCES gpu/first_picture_test.cpp TEST_LIST gpu_shadow_tests)
set_tests_properties(${gpu_foundation_tests} PROPERTIES LABELS "gpu" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_graph_tests} PROPERTIES LABELS "gpu;graph" ENVIRONMENT "${gpu_env}")
set_tests_properties(${gpu_shadow_tests} PROPERTIES LABELS "gpu;shadow" ENVIRONMENT "${gpu_env}")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/out)

# The viewer as a user runs it, with validation: must exit 0 with zero messages.
add_test(NAME view.default.validated
         COMMAND penumbra-view default --out ${CMAKE_CURRENT_BINARY_DIR}/out/view_default.png
                 --graph-dot ${CMAKE_CURRENT_BINARY_DIR}/out/view_default.dot --validate --frames 2)
set_tests_properties(view.default.validated PROPERTIES LABELS "gpu;scene")
add_test(NAME view.bad_option COMMAND penumbra-view default --width 0)
set_tests_properties(view.bad_option PROPERTIES LABELS "cpu;scene" WILL_FAIL TRUE)
add_test(NAME view.unknown_scene COMMAND penumbra-view no_such_scene)
set_tests_properties(view.unknown_scene PROPERTIES LABELS "cpu;scene" WILL_FAIL TRUE)

# An installed-package consumer: install into the build tree, then configure and build
# tests/consumer against it with find_package(penumbra CONFIG).
if(NOT PENUMBRA_SANITIZE)
  add_test(NAME consumer.install
           COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix)
  add_test(NAME consumer.build
           COMMAND ${CMAKE_COMMAND} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix
                   -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DBIN=${CMAKE_CURRENT_BINARY_DIR}/consumer-build
                   -DGENERATOR=${CMAKE_GENERATOR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  set_tests_properties(consumer.install PROPERTIES LABELS "cpu;consumer" FIXTURES_SETUP consumer)
  set_tests_properties(consumer.build PROPERTIES LABELS "cpu;consumer" FIXTURES_REQUIRED consumer)
endif()

if(PENUMBRA_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
