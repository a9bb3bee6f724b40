# SPDX-License-Identifier: MIT
# CTest sample.demo_data_matches_committed: the files make_demo_data regenerates (GENERATED)
# are byte for byte the ones committed in samples/data (COMMITTED), and every committed input
# is among them, so the demo's bundled data stays reproducible from source (issue #15).
#   cmake -DGENERATED=DIR -DCOMMITTED=DIR -P compare_demo_data.cmake
file(GLOB generated RELATIVE "${GENERATED}" "${GENERATED}/*")
file(GLOB committed RELATIVE "${COMMITTED}" "${COMMITTED}/*")
list(FILTER committed EXCLUDE REGEX "(\\.md|\\.cpp|\\.cmake)$")
if(NOT generated)
  message(FATAL_ERROR "${GENERATED}: make_demo_data wrote nothing")
endif()
foreach(name IN LISTS committed)
  if(NOT EXISTS "${GENERATED}/${name}")
    message(FATAL_ERROR "samples/data/${name} is committed but make_demo_data does not write it")
  endif()
endforeach()
foreach(name IN LISTS generated)
  if(NOT EXISTS "${COMMITTED}/${name}")
    message(FATAL_ERROR "make_demo_data writes ${name}, which samples/data does not hold")
  endif()
  execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${GENERATED}/${name}"
                          "${COMMITTED}/${name}" RESULT_VARIABLE differs)
  if(differs)
    message(FATAL_ERROR "samples/data/${name} differs from what make_demo_data writes now "
                        "(${GENERATED}/${name}): regenerate and commit it, or fix the generator")
  endif()
endforeach()
list(LENGTH generated n)
message(STATUS "${n} demo data files identical to samples/data")
