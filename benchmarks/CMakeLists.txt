# Speed is measured here, never in tests. Run: build/benchmarks/femdem_bench_element_kernel
find_package(benchmark REQUIRED)
add_executable(femdem_bench_element_kernel element_kernel.cpp)
target_link_libraries(femdem_bench_element_kernel PRIVATE femdem::femdem benchmark::benchmark)
femdem_set_warnings(femdem_bench_element_kernel)
add_executable(femdem_bench_broad_phase broad_phase.cpp)
target_link_libraries(femdem_bench_broad_phase PRIVATE femdem::headers benchmark::benchmark)
femdem_set_warnings(femdem_bench_broad_phase)
