# A project outside gcmap's tree that uses one component of an installed gcmap (tests/install/check_install.cmake):
# -DCOMPONENT=morph|cohort|learn builds COMPONENT.cpp against gcmap::COMPONENT, found with find_package(... COMPONENTS).
cmake_minimum_required(VERSION 3.20)
project(gcmap_component_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
if(NOT COMPONENT)
  message(FATAL_ERROR "configure with -DCOMPONENT=morph|cohort|learn")
endif()
find_package(gcmap 0.1 REQUIRED COMPONENTS ${COMPONENT})
if(NOT TARGET gcmap::${COMPONENT})
  message(FATAL_ERROR "find_package(gcmap COMPONENTS ${COMPONENT}) succeeded without defining gcmap::${COMPONENT}")
endif()
add_executable(consumer_${COMPONENT} ${COMPONENT}.cpp)
target_link_libraries(consumer_${COMPONENT} PRIVATE gcmap::${COMPONENT})
