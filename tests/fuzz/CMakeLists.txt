# SPDX-License-Identifier: MIT
# libFuzzer targets, one per parser of outside bytes or text (tests/fuzz/README.md lists them
# and their seeds). Built only with -DHDR_BUILD_FUZZERS=ON and clang; run them with
# tests/fuzz/run-fuzz (scripts/test does).
#
# The library sources the parsers need are compiled once more into hdr_fuzz_lib with
# -fsanitize=fuzzer-no-link (coverage for libFuzzer), ASan and UBSan; each target links that
# and its third-party readers (OpenCV for LDR stacks, OpenEXR, Exiv2).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "HDR_BUILD_FUZZERS needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}")
  return()
endif()

set(HDR_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer)
file(GLOB HDR_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/libhdr/src/core/*.cpp
  ${PROJECT_SOURCE_DIR}/libhdr/src/io/*.cpp
  # The diffuse-profile table (render/bssrdf.cpp) and what it links: the render, media and mie
  # modules (a static library: a target pulls in only the objects it uses).
  ${PROJECT_SOURCE_DIR}/libhdr/src/render/*.cpp
  ${PROJECT_SOURCE_DIR}/libhdr/src/mie/*.cpp
  ${PROJECT_SOURCE_DIR}/libhdr/src/media/*.cpp)
list(APPEND HDR_FUZZ_LIB_SOURCES
  ${PROJECT_SOURCE_DIR}/libhdr/src/response/response_curve.cpp
  ${PROJECT_SOURCE_DIR}/libhdr/src/pipeline/response_csv.cpp
  ${PROJECT_SOURCE_DIR}/libhdr/src/tonemap/ward_human.cpp)
add_library(hdr_fuzz_lib STATIC ${HDR_FUZZ_LIB_SOURCES})
target_include_directories(hdr_fuzz_lib PUBLIC
  ${PROJECT_SOURCE_DIR}/libhdr/include ${PROJECT_SOURCE_DIR}/libhdr/src)
target_compile_definitions(hdr_fuzz_lib PRIVATE HDR_VERSION_STRING="${PROJECT_VERSION}")
target_compile_options(hdr_fuzz_lib PRIVATE -g -fsanitize=fuzzer-no-link ${HDR_FUZZ_SANITIZE})
target_link_libraries(hdr_fuzz_lib
  PUBLIC Eigen3::Eigen TBB::tbb Threads::Threads
  PRIVATE ${OpenCV_LIBS} OpenEXR::OpenEXR PkgConfig::EXIV2 PkgConfig::LIBRAW ZLIB::ZLIB JPEG::JPEG
          TIFF::TIFF hdr_warnings)

set(HDR_FUZZ_TARGETS rgbe pfm exr stack_file manifest response_csv complex view profile)
foreach(name ${HDR_FUZZ_TARGETS})
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_compile_options(${name}_fuzz PRIVATE -g -fsanitize=fuzzer ${HDR_FUZZ_SANITIZE})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name}_fuzz PRIVATE hdr_fuzz_lib ${OpenCV_LIBS} hdr_warnings)
endforeach()
add_custom_target(hdr_fuzzers)
foreach(name ${HDR_FUZZ_TARGETS})
  add_dependencies(hdr_fuzzers ${name}_fuzz)
endforeach()
