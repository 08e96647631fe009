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
option(GCMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(GCMAP_BUILD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GCMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
# SuiteSparse's UMFPACK (through Eigen's UmfPackSupport) for the non-symmetric mean-value systems.
find_path(UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

# gifticlib ships no CMake or pkg-config files in Debian.
find_path(GIFTI_INCLUDE_DIR gifti_io.h PATH_SUFFIXES gifti REQUIRED)
find_library(GIFTI_LIBRARY giftiio REQUIRED)
find_path(EXPAT_INCLUDE_DIR expat.h REQUIRED)
find_library(EXPAT_LIBRARY expat REQUIRED)
find_path(NIFTI_INCLUDE_DIR nifti1_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI_LIBRARY niftiio REQUIRED)

set(GCMAP_SOURCES
  src/mesh/mesh.cpp
  src/mesh/topology.cpp
  src/mesh/labels.cpp
  src/mesh/validate.cpp
  src/mesh/correspondence.cpp
  src/io/bytes.cpp
  src/io/freesurfer.cpp
  src/io/gifti.cpp
  src/io/obj.cpp
  src/io/ply.cpp
  src/io/off.cpp
  src/io/vtk.cpp
  src/io/csv.cpp
  src/io/correspondence.cpp
  src/io/io.cpp
  src/prepare/labeled_surface.cpp
  src/prepare/cut_to_disk.cpp
  src/prepare/clean_regions.cpp
  src/prepare/face_labels.cpp
  src/prepare/prepare.cpp
  src/prepare/split_edges.cpp
  src/graph/graph_chains.cpp
  src/graph/atlas_graph.cpp
  src/graph/constraint_graph.cpp
  src/graph/split_chords.cpp
  src/map/weights.cpp
  src/map/region_solve.cpp
  src/map/disk_map.cpp
  src/map/uniform_map.cpp
  src/map/intrinsic_map.cpp
  src/map/map_checks.cpp
  src/map/map_surface.cpp
  src/register/compare_graphs.cpp
  src/register/register_surfaces.cpp
  src/register/refine_graphs.cpp
  src/register/sphere_correspondence.cpp
  src/eval/dice.cpp
  src/eval/curvature.cpp
  src/synth/synth_cortex.cpp
  src/render/render_surface.cpp
  src/render/render_map.cpp
  src/render/cairo_output.cpp
)
add_library(gcmap ${GCMAP_SOURCES})
add_library(gcmap::gcmap ALIAS gcmap)
target_include_directories(gcmap PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${GIFTI_INCLUDE_DIR} ${NIFTI_INCLUDE_DIR} ${UMFPACK_INCLUDE_DIR})
target_link_libraries(gcmap PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ${GIFTI_LIBRARY} ${NIFTI_LIBRARY} ${EXPAT_LIBRARY}
          ${UMFPACK_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY} ZLIB::ZLIB PkgConfig::CAIRO Threads::Threads)
target_compile_options(gcmap PRIVATE -Wall -Wextra)

# Cohort learning (features, classifiers, validation, selection, group maps; issue 10): its own library, the only one
# that links OpenCV's ml module (KNN, SVM from libsvm's solver, random forests in one well-kept Debian package) and
# HDF5 (the cohort store). Debian's libopencv-ml-dev ships no CMake config, so the libraries are found by name.
find_path(OPENCV_INCLUDE_DIR opencv2/ml.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_ML_LIBRARY opencv_ml REQUIRED)
find_library(OPENCV_CORE_LIBRARY opencv_core REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(gcmap_learn
  src/cohort/learn/classify.cpp
  src/cohort/learn/validate.cpp
  src/cohort/learn/select.cpp
  src/cohort/learn/group_stats.cpp
  src/cohort/learn/features.cpp
  src/cohort/learn/learn_store_reader.cpp
  src/cohort/learn/plots.cpp
)
add_library(gcmap::learn ALIAS gcmap_learn)
target_include_directories(gcmap_learn SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(gcmap_learn PUBLIC gcmap::gcmap
  PRIVATE ${OPENCV_ML_LIBRARY} ${OPENCV_CORE_LIBRARY} ${HDF5_C_LIBRARIES} PkgConfig::CAIRO Threads::Threads)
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
  apps/gcmap/cmd_cohort_learn.cpp
)
set_target_properties(gcmap_cli PROPERTIES OUTPUT_NAME gcmap)
target_link_libraries(gcmap_cli PRIVATE gcmap::gcmap gcmap::learn CLI11::CLI11)
target_compile_options(gcmap_cli PRIVATE -Wall -Wextra)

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
