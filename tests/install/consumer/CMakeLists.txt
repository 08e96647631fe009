# A project outside gcmap's tree that uses an installed gcmap through find_package (tests/install/check_install.cmake).
cmake_minimum_required(VERSION 3.20)
project(gcmap_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
# No component asked for: only the core is loaded (none of CGAL, dlib, OpenCV, HDF5 is looked for); an optional
# component that does not exist is reported missing without failing.
find_package(gcmap 0.1 REQUIRED OPTIONAL_COMPONENTS nosuch)
foreach(component morph cohort learn)
  if(TARGET gcmap::${component})
    message(FATAL_ERROR "find_package(gcmap) without components defined gcmap::${component}")
  endif()
endforeach()
if(NOT gcmap_FOUND OR gcmap_nosuch_FOUND)
  message(FATAL_ERROR "OPTIONAL_COMPONENTS nosuch: gcmap_FOUND=${gcmap_FOUND}, gcmap_nosuch_FOUND=${gcmap_nosuch_FOUND}")
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE gcmap::gcmap)
