# SPDX-License-Identifier: MIT
# Checks that span the five tools (issue #20), label cli:
#   cli.interrupt  Ctrl-C / SIGTERM mid-write leave no temporary file (interrupt_test.py);
#   cli.outputs    every tool refuses an output it cannot write before doing any work;
#   cli.readme     README.md's install step, then every command of its tested block, verbatim.
if(NOT TARGET hdr-merge OR NOT TARGET hdr-convert OR NOT TARGET tone-map
   OR NOT TARGET hdr-render OR NOT TARGET mie-props)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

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
