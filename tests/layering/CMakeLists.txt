# The dependency rules of docs/architecture.md, checked over the whole source tree, and the
# checker's own tests on fake trees. python3 (standard library only).
find_program(BPMCAL_PYTHON3 python3 REQUIRED)
add_test(NAME layering.check
         COMMAND ${BPMCAL_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/check-layering.py
                 --root ${CMAKE_SOURCE_DIR})
add_test(NAME layering.checker_test
         COMMAND ${BPMCAL_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering_test.py)
set_tests_properties(layering.check layering.checker_test PROPERTIES LABELS unit TIMEOUT 60)
