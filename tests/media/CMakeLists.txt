# SPDX-License-Identifier: MIT
# CLI smoke tests for the --medium form of mie-props (label media).
if(TARGET mie-props)
  set(_mp $<TARGET_FILE:mie-props>)
  # Failing inputs: expect_exit.cmake checks the exit code and the message (not WILL_FAIL).
  set(_expect_exit ${PROJECT_SOURCE_DIR}/tests/support/expect_exit.cmake)
  add_test(NAME mie_props_medium_milk_json COMMAND ${_mp} --medium milk --fat 3.5 --protein 3.0
    --homogenization-mpa 20 --json --quiet)
  set_tests_properties(mie_props_medium_milk_json PROPERTIES LABELS media
    PASS_REGULAR_EXPRESSION "\"medium\": \"milk\",.*\"wavelengths_nm\": \\[375, 400,.*775\\],.*\"sigma_s_per_mm\": \\[.*\"rgb\": {\"sigma_s_per_mm\": \\[[0-9.]+, [0-9.]+, [0-9.]+\\], \"sigma_a_per_mm\": .*\"g\": \\[0\\.[0-9]+, 0\\.[0-9]+, 0\\.[0-9]+\\]}")
  add_test(NAME mie_props_medium_water COMMAND ${_mp} --medium water --salinity 35
    --minerals 1e-6 --algae 1e-6 --quiet)
  set_tests_properties(mie_props_medium_water PROPERTIES LABELS media
    PASS_REGULAR_EXPRESSION "water.*550\\.0.*RGB: CIE 1931")
  add_test(NAME mie_props_medium_ice_json COMMAND ${_mp} --medium ice --temperature -5
    --salinity 4 --density 0.9 --json --quiet)
  set_tests_properties(mie_props_medium_ice_json PROPERTIES LABELS media
    PASS_REGULAR_EXPRESSION "\"medium\": \"ice\"")
  # Bad inputs: exit code 1 with a message naming the fault and what is allowed.
  add_test(NAME mie_props_medium_unknown COMMAND ${_mp} --medium juice --quiet)
  set_tests_properties(mie_props_medium_unknown PROPERTIES LABELS media
    PASS_REGULAR_EXPRESSION "unknown medium 'juice' \\(valid: milk, water, ice\\)")
  add_test(NAME mie_props_medium_unknown_rc COMMAND ${CMAKE_COMMAND} -DRC=1
    "-DMESSAGE=unknown medium 'juice' (valid: milk, water, ice)"
    -P ${_expect_exit} -- ${_mp} --medium juice --quiet)
  set_tests_properties(mie_props_medium_unknown_rc PROPERTIES LABELS media)
  add_test(NAME mie_props_medium_cold_ice COMMAND ${_mp} --medium ice --temperature -40 --quiet)
  set_tests_properties(mie_props_medium_cold_ice PROPERTIES LABELS media
    PASS_REGULAR_EXPRESSION "temperature -40 C outside \\[-30, -0.5\\] C")
  add_test(NAME mie_props_medium_too_much COMMAND ${CMAKE_COMMAND} -DRC=1
    "-DMESSAGE=milk: fat + protein = 110 weight-% exceeds 100"
    -P ${_expect_exit} -- ${_mp} --medium milk --fat 60 --protein 50
    --quiet)
  set_tests_properties(mie_props_medium_too_much PROPERTIES LABELS media)
  add_test(NAME mie_props_medium_wrong_flag COMMAND ${_mp} --medium milk --density 0.9 --quiet)
  set_tests_properties(mie_props_medium_wrong_flag PROPERTIES LABELS media
    PASS_REGULAR_EXPRESSION "--density does not apply to --medium milk")
endif()
# --export pbrt-v4|mitsuba3: the written files parsed and checked against --json (issue #14).
if(TARGET mie-props)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME mie_props_export COMMAND ${Python3_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/export_check.py $<TARGET_FILE:mie-props>
    ${CMAKE_CURRENT_BINARY_DIR}/export_check)
  set_tests_properties(mie_props_export PROPERTIES LABELS media)
endif()
