find_package(benchmark REQUIRED)
add_executable(penumbra_bench_graph graph_bench.cpp)
target_link_libraries(penumbra_bench_graph PRIVATE penumbra::penumbra benchmark::benchmark)
penumbra_set_warnings(penumbra_bench_graph)
# A short run in ctest keeps the benchmark building and running; the figures come from a full
# run (docs/render-graph.md).
add_test(NAME bench.graph.smoke COMMAND penumbra_bench_graph --benchmark_min_time=0.01)
set_tests_properties(bench.graph.smoke PROPERTIES LABELS "cpu;graph;bench")
