# SPDX-License-Identifier: MIT
# CLI smoke tests for hdr-merge: each case runs tests/merge/cli_smoke.cmake in a fresh
# directory of its own, on the bundled demo bracket (samples/data) and a few shared stacks,
# and checks exit codes, messages and which files exist afterwards.
if(NOT TARGET hdr-merge)
  return()
endif()

foreach(case help linear recover exif_align bad_input overwrite usage batch limits outputs equal
             stack_files verbose capture)
  add_test(NAME merge.cli.${case}
    COMMAND ${CMAKE_COMMAND}
      -DCASE=${case}
      -DTOOL=$<TARGET_FILE:hdr-merge>
      -DCONVERT=$<TARGET_FILE:hdr-convert>
      -DDATA=${HDR_SHARED_DATA_DIR}
      -DSAMPLES=${PROJECT_SOURCE_DIR}/samples/data
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli-${case}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.cmake)
  set_tests_properties(merge.cli.${case} PROPERTIES LABELS merge)
endforeach()

# raw_stack_test.cpp runs hdr-merge on a synthetic DNG bracket (issue #17), pipeline_test.cpp
# on the demo bracket of samples/data (--cross-channel against the library call).
target_compile_definitions(hdr_merge_tests PRIVATE HDR_MERGE_EXE="$<TARGET_FILE:hdr-merge>"
                           HDR_SAMPLES_DATA="${PROJECT_SOURCE_DIR}/samples/data")
add_dependencies(hdr_merge_tests hdr-merge)
