# bench/: Google Benchmark micro-benchmarks of the solver's inner loops (one reprojection evaluation per
# variant, the solver's analytic form against automatic differentiation). The whole-pipeline figures come from
# `cellcal bench` (tools/command_bench.cc); docs/performance.md has both and the commands.
find_package(benchmark REQUIRED)
add_executable(cellcal_microbench reprojection_benchmark.cc)
target_include_directories(cellcal_microbench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_microbench PRIVATE cellcal_problems benchmark::benchmark)
