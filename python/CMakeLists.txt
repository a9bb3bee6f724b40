# SPDX-License-Identifier: MIT
# The Python module, `import libhdr`: pybind11 over the same library (HDR_BUILD_PYTHON).
#
# The build tree holds a ready package: ${CMAKE_CURRENT_BINARY_DIR}/libhdr/ (the extension
# _libhdr.*.so beside __init__.py, the .pyi stubs and py.typed), so
#   PYTHONPATH=build/python /usr/bin/python3 -c "import libhdr"
# works without installing. `cmake --install` puts the package into HDR_PYTHON_INSTALL_DIR.

# Debian's interpreter by default: the python3 first on PATH may be another one (pyenv) without
# NumPy, and the module only loads into the interpreter it was built for.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is for")
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 REQUIRED CONFIG)

set(HDR_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/libhdr)

file(GLOB HDR_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO (it only slows the link; the library itself is not built with LTO).
pybind11_add_module(hdr_python MODULE NO_EXTRAS ${HDR_PYTHON_SOURCES})
set_target_properties(hdr_python PROPERTIES
  OUTPUT_NAME _libhdr
  LIBRARY_OUTPUT_DIRECTORY ${HDR_PYTHON_PACKAGE_DIR})
target_link_libraries(hdr_python PRIVATE hdr hdr_warnings TBB::tbb)

# The pure-Python part of the package, copied beside the extension (configure_file makes an
# edit re-run the copy).
set(HDR_PYTHON_PACKAGE_FILES __init__.py __init__.pyi mie.pyi media.pyi py.typed)
foreach(f ${HDR_PYTHON_PACKAGE_FILES})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/libhdr/${f} ${HDR_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

# Install location, relative to CMAKE_INSTALL_PREFIX: the interpreter's own site directory when
# it lies under the prefix (Debian: /usr/local/lib/python3.11/dist-packages for the default
# prefix /usr/local), else lib/pythonX.Y/site-packages under the prefix (then add that to
# PYTHONPATH). Override with -DHDR_PYTHON_INSTALL_DIR=...
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
  OUTPUT_VARIABLE HDR_PYTHON_PLATLIB OUTPUT_STRIP_TRAILING_WHITESPACE)
set(HDR_PYTHON_DEFAULT_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
string(LENGTH "${CMAKE_INSTALL_PREFIX}/" HDR_PREFIX_LENGTH)
string(SUBSTRING "${HDR_PYTHON_PLATLIB}" 0 ${HDR_PREFIX_LENGTH} HDR_PLATLIB_HEAD)
if(HDR_PLATLIB_HEAD STREQUAL "${CMAKE_INSTALL_PREFIX}/")
  string(SUBSTRING "${HDR_PYTHON_PLATLIB}" ${HDR_PREFIX_LENGTH} -1 HDR_PYTHON_DEFAULT_DIR)
endif()
set(HDR_PYTHON_INSTALL_DIR ${HDR_PYTHON_DEFAULT_DIR} CACHE STRING
  "Where cmake --install puts the libhdr package (relative to the prefix, or absolute)")
install(TARGETS hdr_python LIBRARY DESTINATION ${HDR_PYTHON_INSTALL_DIR}/libhdr COMPONENT python)
list(TRANSFORM HDR_PYTHON_PACKAGE_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/libhdr/)
install(FILES ${HDR_PYTHON_PACKAGE_FILES} DESTINATION ${HDR_PYTHON_INSTALL_DIR}/libhdr
  COMPONENT python)
