# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.22)
project(libhdr VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HDR_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(HDR_BUILD_APPS "Build the command-line tools" ON)
option(HDR_BUILD_SAMPLES "Build the sample programs" ${PROJECT_IS_TOP_LEVEL})
option(HDR_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(HDR_BUILD_PYTHON "Build the Python module (import libhdr; needs pybind11-dev, python3-dev)" OFF)
option(HDR_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(HDR_WARNINGS_AS_ERRORS "Treat warnings as errors" OFF)
option(HDR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(hdr_warnings)

if(HDR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen turns EIGEN_MALLOC_ALREADY_ALIGNED off under __SANITIZE_ADDRESS__ and then frees with
  # its own aligned-free, while Debian's (non-ASan) libceres allocates Eigen matrices with plain
  # malloc: a matrix that crosses the boundary (ceres::GradientChecker's) is freed by the wrong
  # function. glibc's malloc is 16-byte aligned on x86-64, so both sides can use malloc.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  # -O1 -g1 (line tables: the reports keep file:line) instead of RelWithDebInfo's -O2 -g: the
  # sanitizer build is compiled on every fresh clone and -O1 is what ASan's documentation
  # recommends (docs/measurements.md #15 has the build times). Debug keeps its -O0 -g.
  if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
    add_compile_options(-O1 -g1)
  endif()
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs photo video)
find_package(OpenEXR 3 REQUIRED CONFIG)
find_package(Ceres 2 REQUIRED)
find_package(TBB REQUIRED CONFIG)
# zlib (Debian zlib1g-dev): io/png_rows.cpp compresses PNG image data in parallel segments (#19)
find_package(ZLIB REQUIRED)
# libjpeg and libtiff (Debian libjpeg-dev, libtiff-dev): io/ldr.cpp writes JPEG and TIFF through
# them, so that tone-map does not load OpenCV's imgcodecs at start-up (#19)
find_package(JPEG REQUIRED)
find_package(TIFF REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EXIV2 REQUIRED IMPORTED_TARGET exiv2)
# LibRaw (Debian libraw-dev), thread-safe build: io/raw.cpp reads camera raw files (#17)
pkg_check_modules(LIBRAW REQUIRED IMPORTED_TARGET libraw_r)

add_subdirectory(libhdr)

if(HDR_BUILD_APPS)
  find_package(CLI11 REQUIRED CONFIG)
  add_subdirectory(apps)
endif()

if(HDR_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(HDR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(HDR_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()

if(HDR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(HDR_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

# Export: find_package(libhdr CONFIG) + target_link_libraries(x hdr::hdr).
include(CMakePackageConfigHelpers)
if(BUILD_SHARED_LIBS)
  set(HDR_EXPORT_STATIC OFF)
else()
  set(HDR_EXPORT_STATIC ON)
endif()
install(TARGETS hdr EXPORT libhdrTargets FILE_SET HEADERS)
install(EXPORT libhdrTargets NAMESPACE hdr:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/libhdr)
configure_package_config_file(cmake/libhdrConfig.cmake.in
  ${PROJECT_BINARY_DIR}/libhdrConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/libhdr)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/libhdrConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/libhdrConfig.cmake ${PROJECT_BINARY_DIR}/libhdrConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/libhdr)
