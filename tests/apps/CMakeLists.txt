# SPDX-License-Identifier: MIT
# Tests of apps/common (the shared CLI helpers, hdr_apps_tests) and of the conventions every
# tool follows (issue #20): the same flags, exit codes and messages across hdr-merge,
# hdr-convert, tone-map, mie-props and hdr-render. Label apps.
if(NOT TARGET hdr_cli)
  return()
endif()
add_executable(hdr_apps_tests ${CMAKE_CURRENT_SOURCE_DIR}/cli_helpers.cpp)
target_link_libraries(hdr_apps_tests PRIVATE hdr_cli hdr_test_support GTest::gtest_main
                      hdr_warnings)
gtest_discover_tests(hdr_apps_tests PROPERTIES LABELS apps DISCOVERY_TIMEOUT 60)

# Each case runs cli_conventions.cmake in a fresh directory of its own.
foreach(case typos common_flags thread_cap range_messages bad_extension merge_flags
             convert_flags)
  add_test(NAME apps.cli.${case}
    COMMAND ${CMAKE_COMMAND}
      -DCASE=${case}
      -DMERGE=$<TARGET_FILE:hdr-merge>
      -DCONVERT=$<TARGET_FILE:hdr-convert>
      -DTONEMAP=$<TARGET_FILE:tone-map>
      -DMIE=$<TARGET_FILE:mie-props>
      -DRENDER=$<TARGET_FILE:hdr-render>
      -DDATA=${HDR_SHARED_DATA_DIR}
      -DSAMPLES=${PROJECT_SOURCE_DIR}/samples/data
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli-${case}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_conventions.cmake)
  # A hang (hdr-merge --threads 100000 ran for minutes) fails instead of stalling the suite.
  set_tests_properties(apps.cli.${case} PROPERTIES LABELS apps TIMEOUT 120)
endforeach()
