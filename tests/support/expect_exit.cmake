# SPDX-License-Identifier: MIT
# Runs a command and passes only if it exits with the expected code AND prints the expected
# message (on stdout or stderr), so a failing-input test cannot pass by failing for another
# reason (a crash, a missing file, a different error). CTest's WILL_FAIL checks neither.
#
#   add_test(NAME x COMMAND ${CMAKE_COMMAND} -DRC=1 "-DMESSAGE=unknown medium 'juice'"
#            -P ${PROJECT_SOURCE_DIR}/tests/support/expect_exit.cmake -- PROGRAM ARGS...)
#
# MESSAGE is a plain substring (not a regular expression); pass several with ';' between
# them (each must appear). RC is the exact exit code.
if(NOT DEFINED RC OR NOT DEFINED MESSAGE)
  message(FATAL_ERROR "expect_exit.cmake: pass -DRC=<code> -DMESSAGE=<text> -- PROGRAM ARGS...")
endif()
set(cmd)
set(after_dashes FALSE)
math(EXPR last "${CMAKE_ARGC} - 1")
foreach(i RANGE ${last})
  if(after_dashes)
    list(APPEND cmd "${CMAKE_ARGV${i}}")
  elseif("${CMAKE_ARGV${i}}" STREQUAL "--")
    set(after_dashes TRUE)
  endif()
endforeach()
if(NOT cmd)
  message(FATAL_ERROR "expect_exit.cmake: no command after --")
endif()
execute_process(COMMAND ${cmd} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "$ ${cmd}  -> ${rc}\n${out}${err}")
if(NOT "${rc}" STREQUAL "${RC}")
  message(FATAL_ERROR "expected exit code ${RC}, got ${rc}")
endif()
foreach(m IN LISTS MESSAGE)
  string(FIND "${out}${err}" "${m}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "expected the message '${m}' in the output above")
  endif()
endforeach()
