find_package(benchmark REQUIRED)
add_executable(penumbra_bench_graph graph_bench.cpp)
target_link_libraries(penumbra_bench_graph PRIVATE penumbra::penumbra benchmark::benchmark)
penumbra_set_warnings(penumbra_bench_graph)
# A short run in ctest keeps the benchmark building and running and checks what it reports
# (graph_smoke.cmake); the figures in docs/render-graph.md come from a full run.
add_test(NAME bench.graph.smoke
         COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:penumbra_bench_graph> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/graph_smoke.json
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/graph_smoke.cmake)
set_tests_properties(bench.graph.smoke PROPERTIES LABELS "cpu;graph;bench")

# Shadow-map GPU costs against floors measured in the same run (docs/shadow-maps.md).
add_executable(penumbra_bench_shadow shadow_bench.cpp)
target_include_directories(penumbra_bench_shadow PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(penumbra_bench_shadow PRIVATE penumbra_floors penumbra_reference)
penumbra_set_warnings(penumbra_bench_shadow)
add_test(NAME bench.shadow.quick COMMAND penumbra_bench_shadow --quick)
set_tests_properties(bench.shadow.quick PROPERTIES LABELS "gpu;shadow;bench" ENVIRONMENT PENUMBRA_VALIDATE=1)

# Many shadowed lights: 1, 8, 32 and 128 lights over one scene, cached and uncached frames and
# CPU time, measured in one run (docs/shadow-maps.md "Many lights").
add_executable(penumbra_bench_lights lights_bench.cpp)
target_link_libraries(penumbra_bench_lights PRIVATE penumbra_toolkit penumbra_reference penumbra_floors)
penumbra_set_warnings(penumbra_bench_lights)
add_test(NAME bench.lights.quick COMMAND penumbra_bench_lights --quick)
set_tests_properties(bench.lights.quick PROPERTIES LABELS "gpu;shadow;bench" ENVIRONMENT PENUMBRA_VALIDATE=1)

# Posing glTF content (instances, skins) the way Penumbra does it against the other way, as
# floors measured in the same run (docs/scenes-and-viewer.md).
add_executable(penumbra_bench_posing posing_bench.cpp)
target_include_directories(penumbra_bench_posing PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(penumbra_bench_posing PRIVATE penumbra_floors nlohmann_json::nlohmann_json)
penumbra_set_warnings(penumbra_bench_posing)
add_test(NAME bench.posing.quick COMMAND penumbra_bench_posing --quick)
set_tests_properties(bench.posing.quick PROPERTIES LABELS "gpu;scene;bench" ENVIRONMENT PENUMBRA_VALIDATE=1)
