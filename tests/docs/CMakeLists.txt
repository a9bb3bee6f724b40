# SPDX-License-Identifier: MIT
# Numbers live in one place (issue #15): no measured figure in a public header without a
# pointer to its section of docs/measurements.md, where the command that reproduces it is
# (check_figures.py states the rule), and the checker's self-test (one planted figure per cue
# caught, specification figures and pointed-to figures passing).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs.figures
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_figures.py ${PROJECT_SOURCE_DIR})
add_test(NAME docs.figures_self_test
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_figures.py --self-test)
set_tests_properties(docs.figures docs.figures_self_test PROPERTIES LABELS docs)
