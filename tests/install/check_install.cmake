# ctest install_consumer: installs the already built tree into a fresh prefix with `cmake --install`, then configures,
# builds and runs a consumer project that finds it with find_package(gcmap), and runs the installed CLI.
# Arguments (-D): BUILD_DIR, SOURCE_DIR (this folder), WORK (scratch folder, emptied first); CXX and LAUNCHER
# (optional: the compiler and launcher of the main build, so ccache can serve the consumer too).
foreach(v BUILD_DIR SOURCE_DIR WORK)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "check_install.cmake needs -D${v}=...")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK}")
set(prefix "${WORK}/prefix")
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f include/gcmap/map/map_surface.hpp bin/gcmap)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
file(GLOB config "${prefix}/lib*/cmake/gcmap/gcmapConfig.cmake")
if(NOT config)
  message(FATAL_ERROR "no gcmapConfig.cmake under ${prefix}/lib*/cmake/gcmap")
endif()
# Only the install prefix: the build tree must not be found instead.
run("configure the consumer" ${CMAKE_COMMAND} -S "${SOURCE_DIR}/consumer" -B "${WORK}/consumer" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF "-DCMAKE_CXX_COMPILER=${CXX}"
    "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}")
run("build the consumer" ${CMAKE_COMMAND} --build "${WORK}/consumer")
run("run the consumer" "${WORK}/consumer/consumer")
message(STATUS "consumer: ${last_output}")
run("installed gcmap --help" "${prefix}/bin/gcmap" --help)
file(REMOVE_RECURSE "${WORK}")
