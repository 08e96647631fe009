cmake_minimum_required(VERSION 3.20)
project(gcmap VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GCMAP_BUILD_TESTS "Build the test suite" ON)
option(GCMAP_BUILD_BENCH "Build the benchmarks" OFF)
option(GCMAP_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(GCMAP_BUILD_MORPH "Build the image registration and morphing library gcmap_morph (CGAL, OpenCV, dlib)" ON)
option(GCMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The one place the Python interpreter is named: Debian's, which sees python3-numpy and python3-nibabel (the python3
# on PATH may be another one). Tests and scripts take it from here or from the GCMAP_PYTHON environment variable.
set(GCMAP_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter with numpy and nibabel, for tests and scripts")

# Every target, ours and the tests', benchmarks' and fuzzers'.
add_compile_options(-Wall -Wextra)

if(GCMAP_BUILD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GCMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(GIF REQUIRED)
# SuiteSparse's UMFPACK (through Eigen's UmfPackSupport) for the non-symmetric mean-value systems.
find_path(UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

find_path(EXPAT_INCLUDE_DIR expat.h REQUIRED)
find_library(EXPAT_LIBRARY expat REQUIRED)

set(GCMAP_SOURCES
  src/mesh/mesh.cpp
  src/mesh/topology.cpp
  src/mesh/labels.cpp
  src/mesh/validate.cpp
  src/mesh/correspondence.cpp
  src/mesh/point_locator.cpp
  src/mesh/label_space.cpp
  src/mesh/insert_points.cpp
  src/io/cursor.cpp
  src/io/file_names.cpp
  src/io/limits.cpp
  src/io/read_file.cpp
  src/io/temporaries.cpp
  src/io/write_file.cpp
  src/util/number_format.cpp
  src/util/text_encoding.cpp
  src/util/peak_memory.cpp
  src/io/freesurfer.cpp
  src/io/gifti.cpp
  src/io/obj.cpp
  src/io/ply.cpp
  src/io/off.cpp
  src/io/vtk.cpp
  src/io/csv.cpp
  src/io/landmarks.cpp
  src/io/image_landmarks.cpp
  src/io/correspondence.cpp
  src/io/io.cpp
  src/io/output_set.cpp
  src/mesh/labeled_surface.cpp
  src/prepare/cut_to_disk.cpp
  src/prepare/clean_regions.cpp
  src/prepare/face_labels.cpp
  src/prepare/prepare.cpp
  src/prepare/prepare_scan.cpp
  src/mesh/split_edges.cpp
  src/mesh/planar_geometry.cpp
  src/mesh/shape_measures.cpp
  src/graph/graph_chains.cpp
  src/graph/atlas_graph.cpp
  src/graph/constraint_graph.cpp
  src/graph/split_chords.cpp
  src/map/weights.cpp
  src/map/region_solve.cpp
  src/map/disk_map.cpp
  src/map/uniform_map.cpp
  src/map/intrinsic_map.cpp
  src/map/area_map.cpp
  src/map/map_checks.cpp
  src/map/map_surface.cpp
  src/map/map_report.cpp
  src/map/injective_spread.cpp
  src/map/spread_map_regions.cpp
  src/register/compare_graphs.cpp
  src/register/label_parts.cpp
  src/register/match_labels.cpp
  src/register/align_features.cpp
  src/register/register_pair.cpp
  src/register/registration_report.cpp
  src/register/register_surfaces.cpp
  src/register/pull_points.cpp
  src/register/refine_common.cpp
  src/register/refine_contraction.cpp
  src/register/refine_graphs.cpp
  src/register/refine_merge.cpp
  src/register/refine_two_edged.cpp
  src/mesh/sphere_correspondence.cpp
  src/eval/dice.cpp
  src/eval/curvature.cpp
  src/eval/score_registration.cpp
  src/eval/reference_distance.cpp
  src/synth/synth_cortex.cpp
  src/synth/synth_cohort.cpp
  src/cohort/attributes.cpp
  src/cohort/study.cpp
  src/io/text_table.cpp
  src/synth/synth_differences.cpp
  src/synth/plant_table.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/synth_effect_tables.cpp
  src/render/render_surface.cpp
  src/render/render_map.cpp
  src/render/map_page.cpp
  src/render/render_registration.cpp
  src/render/cairo_output.cpp
  src/render/animation.cpp
  src/render/html_page.cpp
  src/render/register_page.cpp
)
# The built-in Cohen's d tables of `gcmap synth --effects NAME` (data/effects/*.csv, the one copy) compiled in.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/data/effects/ad_thickness_dk.csv GCMAP_EFFECTS_AD)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/effects/ad_thickness_dk.csv)
configure_file(src/synth/synth_effect_tables.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/synth_effect_tables.cpp @ONLY)
add_library(gcmap ${GCMAP_SOURCES})
add_library(gcmap::gcmap ALIAS gcmap)
# Position-independent, so the static library can go into a shared one (Python bindings, plugins).
set_target_properties(gcmap PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(gcmap PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${UMFPACK_INCLUDE_DIR})
target_link_libraries(gcmap PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ${EXPAT_LIBRARY}
          ${UMFPACK_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY} ZLIB::ZLIB PkgConfig::CAIRO GIF::GIF Threads::Threads)
target_compile_options(gcmap PRIVATE -Wall -Wextra)
# Where html_page finds the Niivue bundle: the checkout's web/node_modules (npm ci), or the installed copy.
target_compile_definitions(gcmap PRIVATE
  GCMAP_NIIVUE_SOURCE_BUNDLE="${PROJECT_SOURCE_DIR}/web/node_modules/@niivue/niivue/dist/niivue.umd.js"
  GCMAP_NIIVUE_INSTALLED_BUNDLE="${CMAKE_INSTALL_PREFIX}/share/gcmap/niivue.umd.js")

# Image registration and morphing (include/gcmap/morph, src/morph): its own library, so that the core does not depend
# on CGAL (the constrained Delaunay mesher), OpenCV (image files) or dlib (face landmarks).
if(GCMAP_BUILD_MORPH)
  find_package(CGAL REQUIRED)
  find_package(dlib REQUIRED)
  find_path(OPENCV_INCLUDE_DIR opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
  find_library(OPENCV_CORE_LIBRARY opencv_core REQUIRED)
  find_library(OPENCV_IMGCODECS_LIBRARY opencv_imgcodecs REQUIRED)
  find_library(OPENCV_IMGPROC_LIBRARY opencv_imgproc REQUIRED)
  add_library(gcmap_morph
    src/morph/feature_graph.cpp
    src/morph/triangulate_image.cpp
    src/morph/register_images.cpp
    src/morph/warp.cpp
    src/morph/morph_images.cpp
    src/morph/image_io.cpp
    src/morph/face_landmarks.cpp
    src/morph/known_warp.cpp
    src/morph/morph_page.cpp
    src/morph/label_graph.cpp
    src/morph/label_image.cpp
    src/morph/surface_graph.cpp
    src/morph/surface_graph_design.cpp
    src/morph/disk_embedding.cpp
    src/morph/cut_segments.cpp
    src/morph/common_domain.cpp
    src/morph/morph_surfaces.cpp
    src/morph/register_image_pair.cpp
    src/morph/self_intersections.cpp
    src/morph/arap_interpolation.cpp
    src/morph/register_face_pair.cpp
    src/morph/target_region.cpp
    src/morph/three_connected.cpp
    src/morph/remove_handles.cpp
    src/morph/face_morph_output.cpp
  )
  add_library(gcmap::morph ALIAS gcmap_morph)
  set_target_properties(gcmap_morph PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module too
  target_link_libraries(gcmap_morph PUBLIC gcmap::gcmap PRIVATE CGAL::CGAL dlib::dlib PkgConfig::CAIRO
    ${OPENCV_IMGCODECS_LIBRARY} ${OPENCV_IMGPROC_LIBRARY} ${OPENCV_CORE_LIBRARY})
  target_include_directories(gcmap_morph SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
  target_compile_options(gcmap_morph PRIVATE -Wall -Wextra)
  target_compile_definitions(gcmap_morph PRIVATE GCMAP_DLIB_MODEL="/usr/share/dlib/shape_predictor_68_face_landmarks.dat")
endif()
# The cohort store (HDF5) is linked only by the cohort stage.
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(gcmap_cohort src/cohort/cohort_store.cpp src/cohort/cohort_store_writer.cpp
  src/cohort/subject_result.cpp src/cohort/hdf5_support.cpp src/cohort/register_cohort.cpp src/cohort/cohort_page.cpp)
add_library(gcmap::cohort ALIAS gcmap_cohort)
set_target_properties(gcmap_cohort PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module too
target_link_libraries(gcmap_cohort PUBLIC gcmap::gcmap PRIVATE ${HDF5_C_LIBRARIES} Threads::Threads)
target_include_directories(gcmap_cohort PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(gcmap_cohort PRIVATE ${HDF5_C_DEFINITIONS})
target_compile_options(gcmap_cohort PRIVATE -Wall -Wextra)

# CLI11 only for the command-line tool.
find_package(CLI11 CONFIG REQUIRED)
# Cohort learning (features, classifiers, validation, selection, group maps; issue 10): its own library, the only one
# that links OpenCV's ml module (KNN, SVM from libsvm's solver, random forests in one well-kept Debian package). It
# reads the cohort store through the cohort stage (gcmap::cohort), so HDF5 stays private to that one library.
# Debian's libopencv-ml-dev ships no CMake config, so the libraries are found by name.
find_path(OPENCV_INCLUDE_DIR opencv2/ml.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_ML_LIBRARY opencv_ml REQUIRED)
find_library(OPENCV_CORE_LIBRARY opencv_core REQUIRED)
add_library(gcmap_learn
  src/cohort/learn/classify.cpp
  src/cohort/learn/validate.cpp
  src/cohort/learn/select.cpp
  src/cohort/learn/group_stats.cpp
  src/cohort/learn/features.cpp
  src/cohort/learn/plots.cpp
  src/cohort/learn/run_classification.cpp
  src/cohort/learn/classification_report.cpp
  src/cohort/learn/plant_store.cpp
  src/cohort/stats/glm.cpp
  src/cohort/stats/smooth_fwhm.cpp
  src/cohort/stats/cohort_glm.cpp
  src/cohort/stats/cohort_glm_report.cpp
)
add_library(gcmap::learn ALIAS gcmap_learn)
set_target_properties(gcmap_learn PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module too
target_include_directories(gcmap_learn SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(gcmap_learn PUBLIC gcmap::gcmap gcmap::cohort
  PRIVATE ${OPENCV_ML_LIBRARY} ${OPENCV_CORE_LIBRARY} PkgConfig::CAIRO Threads::Threads)
target_compile_options(gcmap_learn PRIVATE -Wall -Wextra)

add_executable(gcmap_cli
  apps/gcmap/main.cpp
  apps/gcmap/common.cpp
  apps/gcmap/cmd_info.cpp
  apps/gcmap/cmd_convert.cpp
  apps/gcmap/cmd_prepare.cpp
  apps/gcmap/cmd_synth.cpp
  apps/gcmap/cmd_render.cpp
  apps/gcmap/cmd_graph.cpp
  apps/gcmap/cmd_map.cpp
  apps/gcmap/cmd_compare.cpp
  apps/gcmap/cmd_refine.cpp
  apps/gcmap/cmd_register.cpp
  apps/gcmap/cmd_transfer.cpp
  apps/gcmap/cmd_dump.cpp
  apps/gcmap/cmd_synth_cohort.cpp
  apps/gcmap/cmd_cohort.cpp
  apps/gcmap/cmd_cohort_learn.cpp
  apps/gcmap/cmd_cohort_stats.cpp
)
target_sources(gcmap_cli PRIVATE apps/gcmap/cmd_morph_image.cpp apps/gcmap/cmd_morph.cpp)
if(TARGET gcmap_morph)
  target_link_libraries(gcmap_cli PRIVATE gcmap::morph)
  target_compile_definitions(gcmap_cli PRIVATE GCMAP_WITH_MORPH=1)
endif()
set_target_properties(gcmap_cli PROPERTIES OUTPUT_NAME gcmap)
target_link_libraries(gcmap_cli PRIVATE gcmap::gcmap gcmap::cohort CLI11::CLI11)
target_compile_definitions(gcmap_cli PRIVATE GCMAP_DEFAULT_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
target_link_libraries(gcmap_cli PRIVATE gcmap::gcmap gcmap::learn CLI11::CLI11)
target_compile_options(gcmap_cli PRIVATE -Wall -Wextra)
# Install: headers, the libraries with their exported targets, the CLI. find_package(gcmap) gives gcmap::gcmap;
# find_package(gcmap COMPONENTS morph cohort learn) adds gcmap::morph, gcmap::cohort and gcmap::learn, each from its
# own export file (gcmap<Component>Targets.cmake) loaded only when asked for, so that a consumer of the core needs
# none of CGAL, dlib, OpenCV or HDF5. The config file finds each component's dependencies (cmake/gcmapConfig.cmake.in).
include(CMakePackageConfigHelpers)
set(GCMAP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gcmap)
if(TARGET gcmap_morph)
  install(DIRECTORY include/gcmap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
else()
  install(DIRECTORY include/gcmap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN morph EXCLUDE)
endif()
install(TARGETS gcmap EXPORT gcmapTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT gcmapTargets NAMESPACE gcmap:: DESTINATION ${GCMAP_CMAKE_DIR})
get_target_property(GCMAP_LIBRARY_TYPE gcmap TYPE)
# The components: target gcmap_<c>, exported as gcmap::<c>; GCMAP_COMPONENTS (the ones built) goes into the config.
set(GCMAP_COMPONENTS)
foreach(component morph cohort learn)
  if(NOT TARGET gcmap_${component})
    continue()
  endif()
  list(APPEND GCMAP_COMPONENTS ${component})
  set_target_properties(gcmap_${component} PROPERTIES EXPORT_NAME ${component})
  install(TARGETS gcmap_${component} EXPORT gcmap_${component}Targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT gcmap_${component}Targets NAMESPACE gcmap:: DESTINATION ${GCMAP_CMAKE_DIR})
  get_target_property(GCMAP_${component}_LIBRARY_TYPE gcmap_${component} TYPE)
endforeach()
install(TARGETS gcmap_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
configure_package_config_file(cmake/gcmapConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/gcmapConfig.cmake
                              INSTALL_DESTINATION ${GCMAP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gcmapConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gcmapConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/gcmapConfigVersion.cmake
        DESTINATION ${GCMAP_CMAKE_DIR})

if(GCMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GCMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GCMAP_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# Python module gcmap._gcmap (pybind11 from Debian's pybind11-dev); built when pybind11 is found.
option(GCMAP_BUILD_PYTHON "Build the Python module (needs pybind11)" ON)
if(GCMAP_BUILD_PYTHON)
  set(Python_EXECUTABLE ${GCMAP_PYTHON})
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND)
    set_target_properties(gcmap PROPERTIES POSITION_INDEPENDENT_CODE ON)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 not found: the Python module is not built")
  endif()
endif()
