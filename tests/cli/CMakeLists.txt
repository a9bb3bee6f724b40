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

# Checks that span the five tools (issue #20), label cli:
#   cli.interrupt  Ctrl-C / SIGTERM mid-write leave no temporary file (interrupt_test.py);
#   cli.outputs    every tool refuses an output it cannot write before doing any work;
#   cli.readme     README.md's install step, then every command of its tested block, verbatim.
if(NOT TARGET hdr-merge OR NOT TARGET hdr-convert OR NOT TARGET tone-map
   OR NOT TARGET hdr-render OR NOT TARGET mie-props)
  return()
endif()
add_test(NAME cli.interrupt
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_test.py
          $<TARGET_FILE:hdr-convert> $<TARGET_FILE:hdr-merge>
          ${PROJECT_SOURCE_DIR}/samples/data/stack.txt ${CMAKE_CURRENT_BINARY_DIR}/interrupt)

add_test(NAME cli.outputs
  COMMAND ${CMAKE_COMMAND}
    -DCASE=outputs
    -DTONEMAP=$<TARGET_FILE:tone-map>
    -DRENDER=$<TARGET_FILE:hdr-render>
    -DDATA=${HDR_SHARED_DATA_DIR}
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/outputs
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_checks.cmake)

if(NOT HDR_SANITIZE)  # the installed tools would need the sanitizer runtime
  add_test(NAME cli.readme
    COMMAND ${CMAKE_COMMAND}
      -DCASE=readme
      -DREADME=${PROJECT_SOURCE_DIR}/README.md
      -DSOURCE=${PROJECT_SOURCE_DIR}
      -DBUILD=${PROJECT_BINARY_DIR}
      -DTOOL_DIR=$<TARGET_FILE_DIR:hdr-merge>
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/readme
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_checks.cmake)
  set_tests_properties(cli.readme PROPERTIES LABELS cli TIMEOUT 600)
endif()
set_tests_properties(cli.interrupt cli.outputs PROPERTIES LABELS cli TIMEOUT 300)
