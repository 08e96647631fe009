# The module lands in <build>/python/gcmap/ next to a copy of the package's Python files, so the build tree is
# importable with PYTHONPATH=<build>/python (the tests do that; setup.py copies the same files into a wheel).
pybind11_add_module(_gcmap src/gcmap_python.cpp src/bind_io.cpp src/bind_map.cpp src/bind_register.cpp)
target_link_libraries(_gcmap PRIVATE gcmap::gcmap)
if(TARGET gcmap_morph)  # the surface morph of faces (CGAL, OpenCV, dlib stay private to gcmap::morph)
  target_link_libraries(_gcmap PRIVATE gcmap::morph)
  target_compile_definitions(_gcmap PRIVATE GCMAP_PY_MORPH=1)
  target_sources(_gcmap PRIVATE src/bind_morph.cpp)
endif()
if(TARGET gcmap_cohort AND TARGET gcmap_learn)  # cohort registration and its store (HDF5 stays private to them)
  target_link_libraries(_gcmap PRIVATE gcmap::cohort gcmap::learn)
  target_compile_definitions(_gcmap PRIVATE GCMAP_PY_COHORT=1)
  target_sources(_gcmap PRIVATE src/bind_cohort.cpp)
endif()
target_compile_options(_gcmap PRIVATE -Wall -Wextra)
set_target_properties(_gcmap PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/gcmap)
configure_file(gcmap/__init__.py ${CMAKE_BINARY_DIR}/python/gcmap/__init__.py COPYONLY)

if(GCMAP_BUILD_TESTS)
  # The bindings against the CLI on the same inputs, and round trips with nibabel (pytest under GCMAP_PYTHON).
  add_test(NAME python_bindings
    COMMAND ${GCMAP_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_bindings PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GCMAP_CLI=$<TARGET_FILE:gcmap_cli>;GCMAP_DEFAULT_DATA=${PROJECT_SOURCE_DIR}/../shared/data"
    TIMEOUT 600)
  # pip install --no-build-isolation . into a fresh venv (system site packages: numpy, nibabel), reusing this build.
  add_test(NAME python_pip_install
    COMMAND ${CMAKE_COMMAND} -E env GCMAP_CMAKE_BUILD_DIR=${CMAKE_BINARY_DIR}
            bash ${PROJECT_SOURCE_DIR}/tests/python/pip_install.sh ${GCMAP_PYTHON} ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_pip_install PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
