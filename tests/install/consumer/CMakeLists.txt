# A project outside gcmap's tree that uses an installed gcmap through find_package (tests/install/check_install.cmake).
cmake_minimum_required(VERSION 3.20)
project(gcmap_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(gcmap 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE gcmap::gcmap)
