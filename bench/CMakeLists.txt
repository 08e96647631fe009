find_package(benchmark REQUIRED)
add_executable(gcmap_bench bench_io_prepare.cpp)
target_link_libraries(gcmap_bench PRIVATE gcmap::gcmap benchmark::benchmark)
