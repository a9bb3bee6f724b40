# SPDX-License-Identifier: MIT
# Extras of hdr_tonemap_tests, and the CLI smoke tests for tone-map: each case runs
# tests/tonemap/cli_smoke.cmake in a fresh directory of its own and checks exit codes, messages
# and the files written.

# The O(n²) reference veils of the glare tests (test code, not shipped in libhdr).
if(TARGET hdr_tonemap_tests)
  target_sources(hdr_tonemap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/veil_oracles.cpp)
endif()

if(NOT TARGET tone-map)
  return()
endif()
foreach(case ward linear flags bad_op bad_input overwrite usage)
  add_test(NAME tonemap.cli.${case}
    COMMAND ${CMAKE_COMMAND}
      -DCASE=${case}
      -DTOOL=$<TARGET_FILE:tone-map>
      -DDATA=${HDR_SHARED_DATA_DIR}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli-${case}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.cmake)
  set_tests_properties(tonemap.cli.${case} PROPERTIES LABELS tonemap)
endforeach()
