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
foreach(case ward linear display flags stream bad_op bad_input overwrite usage)
  add_test(NAME tonemap.cli.${case}
    COMMAND ${CMAKE_COMMAND}
      -DCASE=${case}
      -DTOOL=$<TARGET_FILE:tone-map>
      -DDATA=${HDR_SHARED_DATA_DIR}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli-${case}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.cmake)
  set_tests_properties(tonemap.cli.${case} PROPERTIES LABELS tonemap)
endforeach()

# Side by side with Radiance's pcond (issue #19): runs ../shared/tools/radiance/bin/pcond on two
# small images and checks the mean difference of the 8-bit sRGB results and pcond's -x curve.
# Skipped (return code 77) when the tools are not there.
get_filename_component(HDR_RADIANCE_BIN ${PROJECT_SOURCE_DIR}/../shared/tools/radiance/bin ABSOLUTE)
add_executable(pcond_compare ${CMAKE_CURRENT_SOURCE_DIR}/pcond_compare.cpp)
target_link_libraries(pcond_compare PRIVATE hdr hdr_warnings)
# Defaults (the paper where it and pcond differ) on two small shared images, each part of -h
# alone and all of it.
add_test(NAME tonemap.pcond.defaults
  COMMAND pcond_compare --bin ${HDR_RADIANCE_BIN} --work ${CMAKE_CURRENT_BINARY_DIR}/pcond-defaults
    --parts --plain-bound 3 --human-bound 4 --map-bound 0.04
    ${HDR_SHARED_DATA_DIR}/hdr/grace.hdr ${HDR_SHARED_DATA_DIR}/hdr/uffizi.hdr)
# pcond's choices (WardCompat::pcond()) on night versions of the same images (pixels x 1e-3),
# where colour loss and acuity loss do act; tighter bounds.
add_test(NAME tonemap.pcond.compat_night
  COMMAND pcond_compare --bin ${HDR_RADIANCE_BIN} --work ${CMAKE_CURRENT_BINARY_DIR}/pcond-night
    --parts --pcond-compat --dim 0.001 --plain-bound 1 --human-bound 1 --map-bound 0.01
    ${HDR_SHARED_DATA_DIR}/hdr/grace.hdr ${HDR_SHARED_DATA_DIR}/hdr/uffizi.hdr)
set_tests_properties(tonemap.pcond.defaults tonemap.pcond.compat_night PROPERTIES
  LABELS tonemap SKIP_RETURN_CODE 77)
