find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(gcmap_tests
  test_support.cpp
  mesh/test_topology.cpp
  mesh/test_validate.cpp
  mesh/test_correspondence.cpp
  io/test_formats.cpp
  io/test_real_data.cpp
  io/test_bad_input.cpp
  prepare/test_prepare.cpp
  synth/test_synth.cpp
  map/test_maps.cpp
  register/test_compare.cpp
  register/test_register.cpp
  cli/test_cli.cpp
  cohort/test_learn.cpp
)
target_link_libraries(gcmap_tests PRIVATE gcmap::gcmap gcmap::learn GTest::gtest GTest::gtest_main)
target_include_directories(gcmap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gcmap_tests PRIVATE
  GCMAP_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  GCMAP_CLI="$<TARGET_FILE:gcmap_cli>")
add_dependencies(gcmap_tests gcmap_cli)
gtest_discover_tests(gcmap_tests DISCOVERY_TIMEOUT 60 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

add_test(NAME nibabel_agreement
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/io/compare_nibabel.py --gcmap $<TARGET_FILE:gcmap_cli>
          --data ${PROJECT_SOURCE_DIR}/../shared/data)
set_tests_properties(nibabel_agreement PROPERTIES SKIP_RETURN_CODE 77)

add_test(NAME sklearn_agreement
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cohort/compare_sklearn.py --gcmap $<TARGET_FILE:gcmap_cli>)
set_tests_properties(sklearn_agreement PROPERTIES SKIP_RETURN_CODE 77)
