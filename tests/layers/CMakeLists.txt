# SPDX-License-Identifier: MIT
# The layering test: every #include of libhdr checked against STYLE.md section 1
# (check_layers.py holds the table), and the checker's self-test, which plants one violation
# per rule in a temporary tree and expects each to be caught (so the check cannot pass
# vacuously).
# scripts/setup installs python3; without it the rule would go unchecked, so it is required.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_test(NAME layers.includes
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
          ${PROJECT_SOURCE_DIR}/libhdr)
add_test(NAME layers.self_test
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test)
set_tests_properties(layers.includes layers.self_test PROPERTIES LABELS layers)
