find_package(benchmark REQUIRED)
add_executable(gcmap_bench bench_io_prepare.cpp)
target_link_libraries(gcmap_bench PRIVATE gcmap::gcmap benchmark::benchmark)

add_executable(gcmap_bench_map bench_map.cpp)
target_link_libraries(gcmap_bench_map PRIVATE gcmap::gcmap benchmark::benchmark)
# CGAL stays out of the library: only this comparison links it, when libcgal-dev is installed.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  target_compile_definitions(gcmap_bench_map PRIVATE GCMAP_BENCH_CGAL)
  target_link_libraries(gcmap_bench_map PRIVATE CGAL::CGAL ${UMFPACK_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
  target_include_directories(gcmap_bench_map PRIVATE ${UMFPACK_INCLUDE_DIR})
  message(STATUS "benchmarks: comparing with CGAL ${CGAL_VERSION}")
else()
  message(STATUS "benchmarks: CGAL not found, the comparison with CGAL is skipped")
endif()

# Image registration and morphing (Table 6.1) and the measurements of docs/morph-image.md.
if(TARGET gcmap_morph)
  add_executable(gcmap_bench_morph bench_morph.cpp)
  target_link_libraries(gcmap_bench_morph PRIVATE gcmap::morph benchmark::benchmark)
  add_executable(gcmap_morph_report morph_report.cpp)
  target_link_libraries(gcmap_morph_report PRIVATE gcmap::morph)
endif()
# Cohort store throughput (HDF5 through gcmap_cohort).
add_executable(gcmap_bench_cohort_store bench_cohort_store.cpp)
target_link_libraries(gcmap_bench_cohort_store PRIVATE gcmap::cohort)
add_executable(gcmap_bench_learn bench_learn.cpp)
target_link_libraries(gcmap_bench_learn PRIVATE gcmap::learn benchmark::benchmark)
