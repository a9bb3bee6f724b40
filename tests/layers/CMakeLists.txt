# SPDX-License-Identifier: MIT
# The layering test: every #include of libhdr checked against STYLE.md section 1
# (check_layers.py holds the table), and the checker's self-test, which plants one violation
# per rule in a temporary tree and expects each to be caught (so the check cannot pass
# vacuously).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(WARNING "python3 not found: the layers tests (tests/layers) are not registered")
  return()
endif()

add_test(NAME layers.includes
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
          ${PROJECT_SOURCE_DIR}/libhdr)
add_test(NAME layers.self_test
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test)
set_tests_properties(layers.includes layers.self_test PROPERTIES LABELS layers)
