# SPDX-License-Identifier: MIT
# CLI tests that check the content of what the tools write (content_checks.py: each flag moves
# the output in the direction its model says), labelled with the tool's module so that the
# sanitizer stage of scripts/test runs them on the sanitized tools too.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_checks ${CMAKE_CURRENT_SOURCE_DIR}/content_checks.py)
set(_cases
  "tonemap_gamma|tone-map|tonemap"
  "tonemap_ld_max|tone-map|tonemap"
  "tonemap_bits16|tone-map|tonemap"
  "merge_mean|hdr-merge|merge"
  "merge_equal|hdr-merge|merge")
foreach(entry ${_cases})
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 case)
  list(GET parts 1 tool)
  list(GET parts 2 label)
  if(NOT TARGET ${tool})
    continue()
  endif()
  add_test(NAME cli.content.${case}
    COMMAND ${Python3_EXECUTABLE} ${_checks} ${case}
      --tool $<TARGET_FILE:${tool}>
      --data ${HDR_SHARED_DATA_DIR}
      --samples ${PROJECT_SOURCE_DIR}/samples/data
      --work ${CMAKE_CURRENT_BINARY_DIR}/${case})
  set_tests_properties(cli.content.${case} PROPERTIES LABELS ${label} TIMEOUT 300)
endforeach()
