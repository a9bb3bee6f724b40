# SPDX-License-Identifier: MIT
# Small programs that show the library calls a renderer or photo tool makes. Each samples/*.cpp
# is one program, run by a test. This file also works as a standalone project against an
# installed libhdr: cmake -S samples -B build-samples -DCMAKE_PREFIX_PATH=<prefix>.
cmake_minimum_required(VERSION 3.22)
if(NOT TARGET hdr::hdr)
  project(libhdr_samples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  find_package(libhdr CONFIG REQUIRED)
  enable_testing()
endif()
file(GLOB HDR_SAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${HDR_SAMPLE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(sample_${name} ${src})
  target_link_libraries(sample_${name} PRIVATE hdr::hdr)
  add_test(NAME sample.${name}
    COMMAND sample_${name} ${CMAKE_CURRENT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/out_${name})
  set_tests_properties(sample.${name} PROPERTIES LABELS samples)
endforeach()

# The generator of the demo's bundled inputs (samples/data). The test re-runs it into the build
# tree, so the committed files stay reproducible from source.
add_executable(make_demo_data ${CMAKE_CURRENT_SOURCE_DIR}/data/make_demo_data.cpp)
target_link_libraries(make_demo_data PRIVATE hdr::hdr)
add_test(NAME sample.make_demo_data
  COMMAND make_demo_data ${CMAKE_CURRENT_BINARY_DIR}/demo_data)
set_tests_properties(sample.make_demo_data PROPERTIES LABELS samples FIXTURES_SETUP demo_data)
add_test(NAME sample.demo_data_matches_committed
  COMMAND ${CMAKE_COMMAND} -DGENERATED=${CMAKE_CURRENT_BINARY_DIR}/demo_data
          -DCOMMITTED=${CMAKE_CURRENT_SOURCE_DIR}/data -P ${CMAKE_CURRENT_SOURCE_DIR}/data/compare_demo_data.cmake)
set_tests_properties(sample.demo_data_matches_committed
  PROPERTIES LABELS samples FIXTURES_REQUIRED demo_data)
