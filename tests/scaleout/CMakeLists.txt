# SPDX-License-Identifier: MIT
# The scale-out path, run (issue #15): the READMEs' sharded merge and split render through GNU
# parallel on this machine (scaleout_test.py says what each checks). Label scaleout; about
# 15 s of CPU each.
if(NOT TARGET hdr-merge OR NOT TARGET hdr-render OR NOT TARGET hdr-convert)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(HDR_GNU_PARALLEL parallel)
if(NOT HDR_GNU_PARALLEL)
  message(WARNING "GNU parallel not found (scripts/setup installs it): scaleout tests fail")
endif()
set(_t ${CMAKE_CURRENT_SOURCE_DIR}/scaleout_test.py)
add_test(NAME scaleout.merge_shards
  COMMAND ${Python3_EXECUTABLE} ${_t} merge --tool $<TARGET_FILE:hdr-merge>
          --samples ${PROJECT_SOURCE_DIR}/samples/data --work ${CMAKE_CURRENT_BINARY_DIR}/merge)
add_test(NAME scaleout.render_parts
  COMMAND ${Python3_EXECUTABLE} ${_t} render --tool $<TARGET_FILE:hdr-render>
          --convert $<TARGET_FILE:hdr-convert> --work ${CMAKE_CURRENT_BINARY_DIR}/render)
set_tests_properties(scaleout.merge_shards scaleout.render_parts PROPERTIES
  LABELS scaleout TIMEOUT 300)
