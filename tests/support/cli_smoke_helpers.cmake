# SPDX-License-Identifier: MIT
# Helpers shared by the CLI smoke-test scripts (tests/<mod>/cli_smoke.cmake), which CTest runs
# as `cmake -DCASE=... -DTOOL=... -DWORK=... -P cli_smoke.cmake`. WORK is the case's own
# directory; TOOL the program under test.

# run(EXPECT_RC rc [PROGRAM exe] ARGS ...): runs PROGRAM (default TOOL) in WORK and fails
# unless the exit code is rc. Sets OUT and ERR in the caller.
function(run)
  cmake_parse_arguments(R "" "EXPECT_RC;PROGRAM" "ARGS" ${ARGN})
  if(NOT R_PROGRAM)
    set(R_PROGRAM "${TOOL}")
  endif()
  execute_process(COMMAND "${R_PROGRAM}" ${R_ARGS}
    WORKING_DIRECTORY "${WORK}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "$ ${R_PROGRAM} ${R_ARGS}  -> ${rc}\n${out}${err}")
  if(NOT "${rc}" STREQUAL "${R_EXPECT_RC}")
    message(FATAL_ERROR "expected exit code ${R_EXPECT_RC}, got ${rc}")
  endif()
  set(OUT "${out}" PARENT_SCOPE)
  set(ERR "${err}" PARENT_SCOPE)
endfunction()

function(expect_contains text pattern)
  string(FIND "${text}" "${pattern}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "expected to find '${pattern}' in:\n${text}")
  endif()
endfunction()

function(expect_not_contains text pattern)
  string(FIND "${text}" "${pattern}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "did not expect '${pattern}' in:\n${text}")
  endif()
endfunction()

function(expect_exists path)
  if(NOT EXISTS "${path}")
    message(FATAL_ERROR "expected ${path} to exist")
  endif()
endfunction()

# Fails unless WORK holds exactly the given file names (no output, no stray temporaries).
function(expect_dir_holds)
  file(GLOB entries RELATIVE "${WORK}" "${WORK}/*" "${WORK}/.*")
  list(SORT entries)
  set(want ${ARGN})
  list(SORT want)
  if(NOT "${entries}" STREQUAL "${want}")
    message(FATAL_ERROR "directory holds '${entries}', expected '${want}'")
  endif()
endfunction()
