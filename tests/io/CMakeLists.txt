# SPDX-License-Identifier: MIT
# Extras for the io tests. The test binary writes a few special EXR files (uint channels, data
# window offsets, luminance/chroma) with OpenEXR directly, so it links OpenEXR itself.
target_link_libraries(hdr_io_tests PRIVATE OpenEXR::OpenEXR)

if(NOT TARGET hdr-convert)
  return()
endif()

# CLI smoke tests: each runs tests/io/cli_smoke.cmake in a fresh directory of its own, which
# runs hdr-convert (and OpenEXR's own tools on what it wrote) and checks exit codes and files.
find_program(HDR_EXRHEADER exrheader)
find_program(HDR_EXRMAKETILED exrmaketiled)
foreach(case convert info exr_tools bad_input overwrite usage limits format_flags exif_info outputs)
  add_test(NAME io.cli.${case}
    COMMAND ${CMAKE_COMMAND}
      -DCASE=${case}
      -DTOOL=$<TARGET_FILE:hdr-convert>
      -DDATA=${HDR_SHARED_DATA_DIR}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli-${case}
      -DEXRHEADER=${HDR_EXRHEADER}
      -DEXRMAKETILED=${HDR_EXRMAKETILED}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.cmake)
  set_tests_properties(io.cli.${case} PROPERTIES LABELS io)
endforeach()
