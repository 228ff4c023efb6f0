# The kernels' Google Benchmark suite (not a test: figures, run by hand).
find_package(benchmark REQUIRED)
add_executable(stepguard_kernel_bench kernels_bench.cpp)
target_link_libraries(stepguard_kernel_bench PRIVATE stepguard_pipeline benchmark::benchmark)
