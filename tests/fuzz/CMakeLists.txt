# SPDX-License-Identifier: MIT
# libFuzzer target for the Radiance RGBE reader (and writer, on what it reads). Built only with
# -DHDR_BUILD_FUZZERS=ON and clang; compiled from the core + io/rgbe_read + io/rgbe_write + io/atomic_file sources
# alone, with ASan and UBSan. Run it with tests/fuzz/run-rgbe-fuzz (scripts/test does).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "HDR_BUILD_FUZZERS needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}")
  return()
endif()

file(GLOB HDR_FUZZ_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/libhdr/src/core/*.cpp)
add_executable(rgbe_fuzz
  rgbe_fuzz.cpp
  ${HDR_FUZZ_CORE_SOURCES}
  ${PROJECT_SOURCE_DIR}/libhdr/src/io/rgbe_read.cpp
  ${PROJECT_SOURCE_DIR}/libhdr/src/io/rgbe_write.cpp
  ${PROJECT_SOURCE_DIR}/libhdr/src/io/atomic_file.cpp)
target_include_directories(rgbe_fuzz PRIVATE
  ${PROJECT_SOURCE_DIR}/libhdr/include ${PROJECT_SOURCE_DIR}/libhdr/src)
target_compile_definitions(rgbe_fuzz PRIVATE HDR_VERSION_STRING="${PROJECT_VERSION}")
target_compile_options(rgbe_fuzz PRIVATE -g -fsanitize=fuzzer,address,undefined
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_link_options(rgbe_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(rgbe_fuzz PRIVATE Eigen3::Eigen TBB::tbb Threads::Threads hdr_warnings)
