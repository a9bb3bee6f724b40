# SPDX-License-Identifier: MIT
# The Python binding's tests (pytest), one CTest per test file, label `python`. They run with
# the interpreter the module was built for (Debian's python3, python/CMakeLists.txt) and the
# package in the build tree on PYTHONPATH. The CLI tools (for results "against the C++") and
# the shared data are found through the environment (conftest.py).
if(NOT TARGET hdr_python)
  return()
endif()

execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy, cv2"
  RESULT_VARIABLE HDR_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
if(HDR_PYTEST_MISSING)
  message(WARNING "Python tests need python3-pytest, python3-numpy and python3-opencv for "
                  "${Python3_EXECUTABLE} (scripts/setup installs them); not registered")
  return()
endif()

# pytest's --basetemp (each test file's own, cleared at its start) lives in the build tree.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
file(GLOB HDR_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file ${HDR_PYTHON_TESTS})
  get_filename_component(name ${test_file} NAME_WE)
  string(REGEX REPLACE "^test_" "" name ${name})
  add_test(NAME python.${name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -rs
            --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp/${name} ${test_file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${name} PROPERTIES
    LABELS python
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;HDR_SHARED_DATA=${HDR_SHARED_DATA_DIR};HDR_APPS_DIR=${PROJECT_BINARY_DIR}/apps;HDR_BUILD_DIR=${PROJECT_BINARY_DIR};HDR_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
# The pip test builds in the main tree (-C build-dir): keep it away from tests that run the
# module while it relinks (it does not, being up to date, but ctest cannot know).
if(TEST python.packaging)
  set_tests_properties(python.packaging PROPERTIES RUN_SERIAL TRUE)
endif()
