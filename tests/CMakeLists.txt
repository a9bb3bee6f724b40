# SPDX-License-Identifier: MIT
include(GoogleTest)

# Where the project's shared test data lives (../shared/data beside the checkout).
get_filename_component(HDR_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)

file(GLOB HDR_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(hdr_test_support STATIC ${HDR_SUPPORT_SOURCES})
target_include_directories(hdr_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(hdr_test_support PUBLIC
  HDR_SHARED_DATA_DIR="${HDR_SHARED_DATA_DIR}"
  HDR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  HDR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# libtiff (Debian libtiff-dev): support/dng_writer.cpp writes the synthetic raw brackets (#17)
find_package(TIFF REQUIRED)
target_link_libraries(hdr_test_support PUBLIC hdr GTest::gtest PRIVATE hdr_warnings ${OpenCV_LIBS}
                      TIFF::TIFF)

# One test binary per module folder: tests/<mod>/*_test.cpp -> hdr_<mod>_tests, label <mod>.
# A folder may add a CMakeLists.txt of its own for extras (CLI smoke tests).
# HDR_TEST_MODULES (a list, default all) restricts which folders are built: the sanitizer build
# of scripts/test uses it to build only the modules it runs.
set(HDR_TEST_MODULES "" CACHE STRING "Test folders to build (empty: all)")
file(GLOB HDR_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${HDR_TEST_DIRS})
  get_filename_component(mod ${dir} NAME)
  if(HDR_TEST_MODULES AND NOT mod IN_LIST HDR_TEST_MODULES)
    continue()
  endif()
  if(IS_DIRECTORY ${dir})
    file(GLOB mod_tests CONFIGURE_DEPENDS ${dir}/*_test.cpp)
    if(mod_tests)
      add_executable(hdr_${mod}_tests ${mod_tests})
      target_link_libraries(hdr_${mod}_tests PRIVATE hdr_test_support GTest::gtest_main
                            hdr_warnings ${OpenCV_LIBS} TBB::tbb)
      target_include_directories(hdr_${mod}_tests PRIVATE ${PROJECT_SOURCE_DIR}/libhdr/src)
      gtest_discover_tests(hdr_${mod}_tests PROPERTIES LABELS ${mod} DISCOVERY_TIMEOUT 60)
    endif()
    # tests/fuzz is added by the top level (HDR_BUILD_FUZZERS), not here.
    if(EXISTS ${dir}/CMakeLists.txt AND NOT mod STREQUAL "fuzz")
      add_subdirectory(${dir})
    endif()
  endif()
endforeach()
