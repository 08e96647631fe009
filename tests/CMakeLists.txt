# GoogleTest only here, for the test executable.
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(gcmap_tests
  test_support.cpp
  mesh/test_topology.cpp
  mesh/test_validate.cpp
  mesh/test_correspondence.cpp
  mesh/test_labeled_surface.cpp
  mesh/test_planar_geometry.cpp
  io/test_formats.cpp
  io/test_real_data.cpp
  io/test_bad_input.cpp
  io/test_faults.cpp
  prepare/test_prepare.cpp
  prepare/test_prepare_scan.cpp
  graph/test_graph.cpp
  synth/test_synth.cpp
  map/test_maps.cpp
  map/test_injective_spread.cpp
  eval/test_eval.cpp
  register/test_compare.cpp
  register/test_register.cpp
  register/test_register_pair.cpp
  register/test_align_features.cpp
  register/test_label_parts.cpp
  register/test_refine_fallback.cpp
  render/test_render_bytes.cpp
  register/test_refine_stress.cpp
  cli/test_cli.cpp
  cli/test_cli_refine.cpp
  cli/test_cli_faults.cpp
  cohort/test_learn.cpp
)
target_link_libraries(gcmap_tests PRIVATE gcmap::gcmap gcmap::learn GTest::gtest GTest::gtest_main)
target_include_directories(gcmap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gcmap_tests PRIVATE
  GCMAP_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  GCMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GCMAP_CLI="$<TARGET_FILE:gcmap_cli>")
add_dependencies(gcmap_tests gcmap_cli)
gtest_discover_tests(gcmap_tests DISCOVERY_TIMEOUT 60 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# Includes go one way: every #include "gcmap/STAGE/..." in src/ and include/ against the order in the README.
add_test(NAME layering
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.py ${PROJECT_SOURCE_DIR})

# The written style (.clang-format) on every tracked source; `make format` fixes what it lists.
add_test(NAME clang_format
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/format/check_format.py ${PROJECT_SOURCE_DIR} --self-test)

add_test(NAME nibabel_agreement
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/io/compare_nibabel.py --gcmap $<TARGET_FILE:gcmap_cli>
          --data ${PROJECT_SOURCE_DIR}/../shared/data)
set_tests_properties(nibabel_agreement PROPERTIES SKIP_RETURN_CODE 77)

# Image registration and morphing: its own test program, linked with gcmap_morph (CGAL, OpenCV, dlib).
if(TARGET gcmap_morph)
  add_executable(gcmap_morph_tests test_support.cpp morph/test_morph.cpp morph/test_label_graph.cpp morph/test_morph_surfaces.cpp
    morph/test_self_intersections.cpp morph/test_arap_interpolation.cpp
    morph/test_feature_graph.cpp morph/test_three_connected.cpp morph/test_face_pair.cpp
    morph/test_morph_faults.cpp morph/test_target_region.cpp
    morph/test_remove_handles.cpp morph/test_common_domain.cpp morph/test_cut_segments.cpp)
  target_link_libraries(gcmap_morph_tests PRIVATE gcmap::morph GIF::GIF GTest::gtest GTest::gtest_main)
  # ${PROJECT_SOURCE_DIR}/src: the morph library's internal headers (common_domain.hpp), tested directly.
  target_include_directories(gcmap_morph_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(gcmap_morph_tests PRIVATE
    GCMAP_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
    GCMAP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    GCMAP_CLI="$<TARGET_FILE:gcmap_cli>")
  add_dependencies(gcmap_morph_tests gcmap_cli)
  gtest_discover_tests(gcmap_morph_tests DISCOVERY_TIMEOUT 60 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
# The learning stage on its own small program, linked with the learning library only: vertex-wise statistics
# (issue 23 item 7: the GLM, FWHM smoothing, `cohort stats` end to end) and learn::run_classification with the data
# generators called directly (issue 26 item 1; one test compares the library's report with the CLI's).
add_executable(gcmap_stats_tests test_support.cpp cohort/stats/test_glm.cpp cohort/stats/test_smooth_fwhm.cpp
  cohort/stats/test_cohort_glm.cpp cohort/test_run_classification.cpp)
target_link_libraries(gcmap_stats_tests PRIVATE gcmap::gcmap gcmap::learn GTest::gtest GTest::gtest_main)
target_include_directories(gcmap_stats_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gcmap_stats_tests PRIVATE
  GCMAP_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data" GCMAP_CLI="$<TARGET_FILE:gcmap_cli>")
add_dependencies(gcmap_stats_tests gcmap_cli)
gtest_discover_tests(gcmap_stats_tests DISCOVERY_TIMEOUT 60 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
# The GLM against numpy/scipy and the overlays read back by nibabel.
add_test(NAME stats_scipy_nibabel
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cohort/stats/check_stats.py --gcmap $<TARGET_FILE:gcmap_cli>)
set_tests_properties(stats_scipy_nibabel PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
# Cohorts (issue 9): attribute formulas, and the CLI end to end with the store read by h5py and the Snakemake run.
add_executable(gcmap_cohort_tests test_support.cpp cohort/test_attributes.cpp)
target_link_libraries(gcmap_cohort_tests PRIVATE gcmap::gcmap GTest::gtest GTest::gtest_main)
target_include_directories(gcmap_cohort_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gcmap_cohort_tests PRIVATE
  GCMAP_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data" GCMAP_CLI="$<TARGET_FILE:gcmap_cli>")
gtest_discover_tests(gcmap_cohort_tests DISCOVERY_TIMEOUT 60 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
add_executable(gcmap_cohort_register_tests test_support.cpp cohort/test_register_cohort.cpp)
target_link_libraries(gcmap_cohort_register_tests PRIVATE gcmap::cohort GTest::gtest GTest::gtest_main)
target_include_directories(gcmap_cohort_register_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gcmap_cohort_register_tests PRIVATE
  GCMAP_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data" GCMAP_CLI="$<TARGET_FILE:gcmap_cli>")
add_dependencies(gcmap_cohort_register_tests gcmap_cli)
gtest_discover_tests(gcmap_cohort_register_tests DISCOVERY_TIMEOUT 60 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
add_test(NAME cohort_cli
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cohort/test_cohort_cli.py --gcmap $<TARGET_FILE:gcmap_cli>
          --snakefile ${PROJECT_SOURCE_DIR}/workflow/Snakefile)
set_tests_properties(cohort_cli PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# workflow/Snakefile through sbatch on a one-node SLURM cluster (munged, slurmctld, slurmd on the loopback) that the
# test starts and stops itself; needs root and slurm-wlm/munge (skips without, fails with GCMAP_REQUIRE_CLUSTER=1).
# Its own budget (220 s) ends it, and stops the cluster, before the TIMEOUT does; a detached reaper covers a kill.
add_test(NAME slurm_workflow
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster/test_slurm_workflow.sh --gcmap $<TARGET_FILE:gcmap_cli>)
set_tests_properties(slurm_workflow PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# classify / plant / plant-store / synth --cohort as a user meets them: -o, outputs never replacing inputs, nothing
# left after an error, a kill or a write limit, options named in refusals, group spellings, synthetic nulls and seeds.
add_test(NAME classify_cli
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cohort/test_classify_cli.py --gcmap $<TARGET_FILE:gcmap_cli>)
set_tests_properties(classify_cli PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# find_package(gcmap) from an install: cmake --install into a scratch prefix, then a consumer project built against it.
# The components built (top-level GCMAP_COMPONENTS), comma-separated so that add_test keeps them one argument.
string(REPLACE ";" "," gcmap_components "${GCMAP_COMPONENTS}")
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install-check -DCOMPONENTS=${gcmap_components} -DCXX=${CMAKE_CXX_COMPILER}
          "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}" -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
# The HTML page in a real browser (headless Chromium from Debian): console, canvas pixels, region names.
add_test(NAME html_page_in_chromium
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/render/test_html_page.py --gcmap $<TARGET_FILE:gcmap_cli>
          --keep ${CMAKE_BINARY_DIR}/screenshots)
set_tests_properties(html_page_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
# The pages of register, morph-image and cohort register in the same browser: console, canvas, regions, the slider.
add_test(NAME html_result_pages_in_chromium
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/render/test_result_pages.py --gcmap $<TARGET_FILE:gcmap_cli>
          --keep ${CMAKE_BINARY_DIR}/screenshots)
set_tests_properties(html_result_pages_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME sklearn_agreement
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cohort/compare_sklearn.py --gcmap $<TARGET_FILE:gcmap_cli>)
set_tests_properties(sklearn_agreement PROPERTIES SKIP_RETURN_CODE 77)
# Issue 26 item 5: every command's JSON report against docs/reports.md (keys documented, seconds an object, no
# retired names).
add_test(NAME report_keys
  COMMAND ${GCMAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reports/test_report_keys.py --gcmap $<TARGET_FILE:gcmap_cli>
          --doc ${PROJECT_SOURCE_DIR}/docs/reports.md)
set_tests_properties(report_keys PROPERTIES TIMEOUT 300)
