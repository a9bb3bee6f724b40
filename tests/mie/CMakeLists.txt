# SPDX-License-Identifier: MIT
# CLI smoke tests for mie-props (label mie).
if(TARGET mie-props)
  set(_mp $<TARGET_FILE:mie-props>)
  # Failing inputs: expect_exit.cmake checks the exit code and the message (not WILL_FAIL).
  set(_expect_exit ${PROJECT_SOURCE_DIR}/tests/support/expect_exit.cmake)
  # B&H Appendix A: m = 1.55, x = 5.212820 -> Qext 3.10543, Qback 2.92534, g 0.63314.
  add_test(NAME mie_props_bh_json COMMAND ${_mp} --m 1.55 --x 5.212820 --angles 0,90,180 --json)
  set_tests_properties(mie_props_bh_json PROPERTIES LABELS mie
    PASS_REGULAR_EXPRESSION "\"qext\": 3\\.10542[0-9]*,.*\"qback\": 2\\.92533[0-9]*,.*\"g\": 0\\.633136[0-9]*,.*\"deg\": 180")
  add_test(NAME mie_props_bh_table COMMAND ${_mp} --m 1.55 --x 5.212820)
  set_tests_properties(mie_props_bh_table PROPERTIES LABELS mie
    PASS_REGULAR_EXPRESSION "Qext +3\\.10542")
  add_test(NAME mie_props_physical COMMAND ${_mp} --n-medium 1.0 --n-particle 1.55
    --radius-um 0.525 --wavelength-nm 632.8 --json)
  set_tests_properties(mie_props_physical PROPERTIES LABELS mie
    PASS_REGULAR_EXPRESSION "\"qext\": 3\\.10542.*\"csca\": 2\\.68")
  # Bad inputs exit with 1 (usage / invalid argument) and a message naming the fault.
  add_test(NAME mie_props_absurd_x COMMAND ${CMAKE_COMMAND} -DRC=1
    "-DMESSAGE=|x| exceeds the supported maximum 1e6"
    -P ${_expect_exit} -- ${_mp} --m 1.5 --x 1e8)
  set_tests_properties(mie_props_absurd_x PROPERTIES LABELS mie)
  add_test(NAME mie_props_bad_index COMMAND ${CMAKE_COMMAND} -DRC=1
    "-DMESSAGE=--m: complex number '1.5x': trailing characters 'x'"
    -P ${_expect_exit} -- ${_mp} --m 1.5x --x 1)
  set_tests_properties(mie_props_bad_index PROPERTIES LABELS mie)
  add_test(NAME mie_props_negative_radius COMMAND ${CMAKE_COMMAND} -DRC=1
    "-DMESSAGE=radius -1 µm: must be finite and > 0"
    -P ${_expect_exit} -- ${_mp} --n-medium 1.33 --n-particle 1.5
    --radius-um -1 --wavelength-nm 500)
  set_tests_properties(mie_props_negative_radius PROPERTIES LABELS mie)
  add_test(NAME mie_props_no_form COMMAND ${CMAKE_COMMAND} -DRC=1
    "-DMESSAGE=no form selected"
    -P ${_expect_exit} -- ${_mp})
  set_tests_properties(mie_props_no_form PROPERTIES LABELS mie)
  # The conventions of every tool (issue #20): -q/--quiet and --threads in every form, and a
  # mistyped flag named with the one that was meant.
  add_test(NAME mie_props_quiet_threads COMMAND ${_mp} --m 1.55 --x 5.212820 -q --threads 2)
  set_tests_properties(mie_props_quiet_threads PROPERTIES LABELS mie
    PASS_REGULAR_EXPRESSION "Qext +3\\.10542")
  add_test(NAME mie_props_medium_q COMMAND ${_mp} --medium ice -q --threads 1 --json)
  set_tests_properties(mie_props_medium_q PROPERTIES LABELS mie
    PASS_REGULAR_EXPRESSION "\"medium\": \"ice\"")
  add_test(NAME mie_props_typo COMMAND ${_mp} --m 1.5 --x 1 --angels 10)
  set_tests_properties(mie_props_typo PROPERTIES LABELS mie
    PASS_REGULAR_EXPRESSION "mie-props: error: unknown option --angels; did you mean --angles\\?")
  add_test(NAME mie_props_typo_rc COMMAND ${CMAKE_COMMAND} -DRC=1
    "-DMESSAGE=unknown option --angels"
    -P ${_expect_exit} -- ${_mp} --m 1.5 --x 1 --angels 10)
  set_tests_properties(mie_props_typo_rc PROPERTIES LABELS mie)
endif()
