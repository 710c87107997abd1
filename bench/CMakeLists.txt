# Benchmarks: built with the project, never run by CTest (see docs/PERFORMANCE.md).
add_executable(autocal_bench_solve solve_bench.cc)
target_include_directories(autocal_bench_solve PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(autocal_bench_solve PRIVATE autocal::solver autocal::sim)
