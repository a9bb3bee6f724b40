# SPDX-License-Identifier: MIT
# Each bench/*.cpp is one benchmark executable that runs our code and the peer side by side.
file(GLOB HDR_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${HDR_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE hdr hdr_warnings benchmark::benchmark ${OpenCV_LIBS}
                        TBB::tbb)
endforeach()
# The shared data beside the checkout (../shared/data), as an absolute path, so that a
# benchmark finds it from any working directory.
get_filename_component(HDR_BENCH_SHARED_DATA ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
foreach(name bench_response bench_merge)
  target_compile_definitions(${name} PRIVATE HDR_SHARED_DATA_DIR="${HDR_BENCH_SHARED_DATA}")
endforeach()
# The accuracy rows of bench_response use the synthetic camera of the tests (no GoogleTest).
target_sources(bench_response PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/synthetic_stack.cpp)

# Smoke runs: every benchmark once, on a tiny input, as a CTest (label bench), so that none can
# stop building or running unnoticed. They check that the run completes and prints its result
# lines (ours beside the peer); the figures themselves are not checked (docs/measurements.md
# has the real runs and their commands).
if(HDR_BUILD_TESTS)
  set(_smoke_dir ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  file(MAKE_DIRECTORY ${_smoke_dir})
  # name | arguments (comma-separated) | text the output must hold
  set(HDR_BENCH_SMOKE
    "bench_response|--smoke|OpenCV at its defaults"
    "bench_merge|--smoke|held-out score"
    "bench_rgbe|--size=256,--iterations=1,--benchmark_min_time=0.01|opencv"
    "bench_tonemap|--megapixels=0.05,--benchmark_min_time=0.01|ours"
    "bench_render|--benchmark_min_time=0.01|vertices"
    "bench_mie|--smoke|BHMIE"
    "bench_media|--smoke|sigma_s")
  foreach(entry ${HDR_BENCH_SMOKE})
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 name)
    list(GET parts 1 args)
    list(GET parts 2 expect)
    string(REPLACE "," ";" args "${args}")
    # expect_exit.cmake: exit code 0 and the text (PASS_REGULAR_EXPRESSION alone would ignore
    # the exit code).
    add_test(NAME bench.smoke.${name}
      COMMAND ${CMAKE_COMMAND} -DRC=0 "-DMESSAGE=${expect}"
        -P ${PROJECT_SOURCE_DIR}/tests/support/expect_exit.cmake -- $<TARGET_FILE:${name}> ${args}
      WORKING_DIRECTORY ${_smoke_dir})
    set_tests_properties(bench.smoke.${name} PROPERTIES LABELS bench TIMEOUT 300)
  endforeach()
endif()
# bench_merge --whole runs the hdr-merge executable beside an OpenCV process (issue #17).
if(TARGET hdr-merge)
  target_compile_definitions(bench_merge PRIVATE HDR_MERGE_EXE="$<TARGET_FILE:hdr-merge>")
  add_dependencies(bench_merge hdr-merge)
else()
  target_compile_definitions(bench_merge PRIVATE HDR_MERGE_EXE="")
endif()
